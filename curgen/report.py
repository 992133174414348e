"""The numbers of paper.md, computed from the CSVs in results/ alone.

paper.md holds generated blocks between ``<!-- report:NAME -->`` and ``<!-- /report -->``. Regenerate them with

    python -m curgen.report --write paper.md

and tests/test_paper.py checks that every block in paper.md equals what the committed CSVs give, so the
report cannot drift from the results.
"""

from __future__ import annotations

import argparse
import re
import sys
from collections.abc import Callable
from pathlib import Path

from curgen.results import SCHEMAS, ResultsError, read_csv, write_atomic
from curgen.stats import bootstrap_ci

REPO = Path(__file__).resolve().parents[1]
RELATIONS = ("same", "adjacent", "diagonal")
BLOCK = re.compile(r"(<!-- report:(?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /report -->)", re.DOTALL)


def _ci(estimate: float, low: float, high: float, digits: int = 0) -> str:
    return f"{estimate:,.{digits}f} [{low:,.{digits}f}, {high:,.{digits}f}]"


def baseline_table(results: Path) -> str:
    """Mean target-only cost by reading and room relation, 95% CI over seeds."""
    df = read_csv(results / "baseline.csv", SCHEMAS["baseline"])
    lines = ["| reading | relation | tasks | seeds | mean steps [95% CI] | capped |", "|---|---|---|---|---|---|"]
    for reading in dict.fromkeys(df["reading"]):
        part = df[df["reading"] == reading]
        for rel in RELATIONS:
            sub = part[part["relation"] == rel]
            per_seed = sub.groupby("seed")["steps"].mean().to_numpy()
            lines.append(f"| {reading} | {rel} | {sub['task'].nunique()} | {len(per_seed)} | "
                         f"{_ci(*bootstrap_ci(per_seed))} | {int(sub['capped'].sum())} |")
    return "\n".join(lines)


BLOCKS: dict[str, Callable[[Path], str]] = {"baseline": baseline_table}
"""Block name -> function of the results folder giving the block's markdown."""


def render(name: str, results: Path = REPO / "results") -> str:
    """The markdown of block ``name``, with the command that regenerates it."""
    if name not in BLOCKS:
        raise ValueError(f"report block {name!r} is unknown: choose from {sorted(BLOCKS)}")
    return f"{BLOCKS[name](Path(results))}\n\n<sub>`python -m curgen.report {name}`</sub>\n"


def update(text: str, results: Path = REPO / "results") -> str:
    """``text`` with every generated block replaced by what ``results`` gives now."""
    return BLOCK.sub(lambda m: m.group(1) + render(m.group("name"), results) + m.group(4), text)


def blocks(text: str) -> dict[str, str]:
    """Name -> body of every generated block in ``text``."""
    return {m.group("name"): m.group("body") for m in BLOCK.finditer(text)}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description="Print report blocks, or rewrite them in a markdown file.")
    parser.add_argument("names", nargs="*", help=f"blocks to print (default: all): {', '.join(BLOCKS)}")
    parser.add_argument("--results", type=Path, default=REPO / "results", help="folder of the CSVs")
    parser.add_argument("--write", type=Path, metavar="MARKDOWN", help="rewrite the blocks of this file in place")
    args = parser.parse_args(argv)
    try:
        if args.write:
            write_atomic(args.write, update(args.write.read_text(), args.results).encode())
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
