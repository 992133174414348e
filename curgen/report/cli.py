"""`python -m curgen.report`: print report blocks, rewrite them in a markdown file, or check a rerun's claims."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from curgen.report import REPO, compare
from curgen.report.blocks import BLOCKS, render, update
from curgen.results import ResultsError, write_atomic


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):
        self.exit(2, f"curgen.report: error: {message}\n")  # one line, never a usage dump


def main(argv: list[str] | None = None) -> int:
    parser = _Parser(description="Print report blocks, or rewrite them in a markdown file.")
    parser.add_argument("names", nargs="*", help=f"blocks to print (default: all): {', '.join(BLOCKS)}")
    parser.add_argument("--results", type=Path, default=REPO / "results", help="folder of the CSVs")
    parser.add_argument("--write", type=Path, metavar="MARKDOWN", help="rewrite the blocks of this file in place")
    parser.add_argument("--compare", type=Path, metavar="DIR",
                        help="check the claims of the run in DIR against --results' (curgen.report.compare); "
                             "exit 1 if not")
    args = parser.parse_args(argv)
    if args.compare:
        if args.write or args.names:
            parser.error("--compare cannot be combined with --write or block names")
        return compare.main([str(args.compare), "--reference", str(args.results)])
    try:
        if args.write:
            try:
                text = args.write.read_text()
            except (OSError, UnicodeDecodeError) as error:
                raise ValueError(f"--write {str(args.write)!r}: cannot read it as markdown "
                                 f"({getattr(error, 'strerror', None) or error})") from None
            write_atomic(args.write, update(text, args.results).encode())
            print(f"updated {args.write}", file=sys.stderr)
            return 0
        for name in args.names or BLOCKS:
            print(render(name, args.results))
    except (ResultsError, ValueError) as error:
        print(f"curgen.report: error: {error}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
