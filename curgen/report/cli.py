"""`python -m curgen.report`: print report blocks, rewrite them in a markdown file, or check a rerun's claims;
``teachers --add DIR`` prints the teachers study's table with a teacher of one's own run alone on its seeds."""

from __future__ import annotations

import sys
from pathlib import Path

from curgen.analysis import findings
from curgen.checks import OneLineParser
from curgen.report import REPO, bind, compare
from curgen.report.blocks import ADDS, BLOCKS, render, update
from curgen.report.tables import ROSTER
from curgen.results import ResultsError, write_atomic


def main(argv: list[str] | None = None) -> int:
    parser = OneLineParser(label="curgen.report",
                           description="Print report blocks, or rewrite them in a markdown file; with --add, the "
                                       "teachers study's table with a teacher of your own.")
    parser.add_argument("names", nargs="*", help=f"blocks to print (default: all): {', '.join(BLOCKS)}")
    parser.add_argument("--results", type=Path, default=REPO / "results", help="folder of the CSVs")
    parser.add_argument("--write", type=Path, metavar="MARKDOWN", help="rewrite the blocks of this file in place")
    parser.add_argument("--compare", type=Path, metavar="DIR",
                        help="check the claims of the run in DIR against --results' (curgen.report.compare); "
                             "exit 1 if not")
    parser.add_argument("--add", type=Path, metavar="DIR",
                        help="a results folder of a teacher of your own run alone on the teachers study's seeds "
                             "(python replicate.py --teacher FILE.py:FACTORY --only teachers --out RUN: "
                             "RUN/results): print the teachers block with it as one more row, paired with the "
                             "study's natural curriculum and target-only on the same seeds and judged as every "
                             "other row; exit 2 if its rows do not pair with the study's. --results is only read. "
                             "The study's figure with it: python -m figures.teachers --add DIR "
                             "(into DIR/../figures)")
    parser.add_argument("--findings", action="store_true",
                        help="print every finding the prose is bound to (curgen.analysis.findings): its question, "
                             "its value and the numbers it rests on")
    args = parser.parse_args(argv)
    if args.findings:
        if args.write or args.names or args.add or args.compare:
            parser.error("--findings cannot be combined with --write, --add, --compare or block names")
        try:
            for name, found in findings.compute(args.results, ROSTER).items():
                print(f"{name}: {found.value}\n    {findings.FINDINGS[name][0]}\n    {found.evidence}")
        except (ResultsError, ValueError) as error:
            print(f"curgen.report: error: {error}", file=sys.stderr)
            return 2
        return 0
    if args.compare:
        if args.write or args.names or args.add:
            parser.error("--compare cannot be combined with --write, --add or block names")
        return compare.main([str(args.compare), "--reference", str(args.results)])
    if args.add and args.write:
        parser.error("--add cannot be combined with --write: the markdown's blocks are the committed study's")
    try:
        if args.write:
            try:
                text = args.write.read_text()
            except (OSError, UnicodeDecodeError) as error:
                raise ValueError(f"--write {str(args.write)!r}: cannot read it as markdown "
                                 f"({getattr(error, 'strerror', None) or error})") from None
            text = update(text, args.results)
            faults = bind.check(text, args.results, ROSTER, str(args.write))
            if faults:
                for fault in faults:
                    print(f"curgen.report: error: {fault}", file=sys.stderr)
                print(f"curgen.report: error: {args.write} not written: {len(faults)} sentence(s) no longer follow "
                      "their findings; mend the sentences or their markers (curgen.report.bind)", file=sys.stderr)
                return 1
            write_atomic(args.write, text.encode())
            print(f"updated {args.write}", file=sys.stderr)
            return 0
        for name in args.names or (ADDS if args.add else BLOCKS):
            print(render(name, args.results, args.add))
    except (ResultsError, ValueError) as error:
        print(f"curgen.report: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
