"""paper.md's generated blocks: which table each is and which experiments' results it reads, and the rewriter.

paper.md holds generated blocks between ``<!-- report:NAME -->`` and ``<!-- /report -->``. Regenerate them with

    python -m curgen.report --write paper.md

and tests/test_paper.py checks that every block in paper.md equals what the committed CSVs give, so the
report cannot drift from the results. Each block ends with the command that prints it; where its runs come from
(command, code version, CPU, date) is the runs block's (`curgen.report.tables.runs_table`), once for all blocks.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from curgen.report import REPO, claims, compare, coverage, labels, representation, tables

BLOCK = re.compile(r"(<!-- report:(?P<name>[\w-]+) -->\n)(?P<body>.*?)(<!-- /report -->)", re.DOTALL)


@dataclass(frozen=True)
class Block:
    """One generated block of paper.md."""

    table: Callable[[Path], str]
    """Function of the results folder giving the block's markdown."""
    reads: tuple[str, ...]
    """The experiments whose CSVs it reads, in run order (that of `curgen.studies.experiments.EXPERIMENTS`;
    tests/test_paper.py checks both)."""
    derived: tuple[str, ...] = ()
    """The CSVs it reads that a script computes from committed results rather than an experiment runs
    (``results/<name>.csv.gz``; the script's command stands beside the block in paper.md)."""


BLOCKS: dict[str, Block] = {
    "labels": Block(labels.labels_table, labels.LABELLED),
    "headline": Block(tables.headline_table, ("natural", "interpolation", "extrapolation", "zero-shot", "teachers",
                                              "search", "representation")),
    "versus-natural": Block(tables.versus_natural_table, ("natural", "interpolation", "extrapolation", "zero-shot",
                                                          "teachers", "search", "representation")),
    "runs": Block(tables.runs_table, ()),
    "baseline": Block(tables.baseline_table, ("baseline",)),
    "natural": Block(tables.natural_table, ("natural",)),
    "claims": Block(tables.claims_table, ("interpolation", "extrapolation", "search")),
    "curricula": Block(tables.curricula_table, ("interpolation",)),
    "zero-shot": Block(tables.zero_shot_table, ("zero-shot", "search")),
    "ablation": Block(tables.ablation_table, ("interpolation", "extrapolation", "ablation", "search")),
    "baselines": Block(tables.baselines_table, ("natural", "interpolation", "extrapolation", "random", "ablation",
                                                "search")),
    "long-run": Block(tables.long_run_table, ("ablation", "long-run", "search")),
    "sensitivity": Block(tables.sensitivity_table, ("sensitivity",)),
    "composition": Block(tables.composition_table, ("natural", "interpolation", "ablation", "teachers")),
    "selection": Block(claims.selection_table, ("extrapolation", "zero-shot", "ablation")),
    "repeats": Block(claims.repeats_table, ("interpolation", "ablation")),
    "time-feature": Block(claims.time_feature_table, ("interpolation", "extrapolation", "ablation")),
    "natural-crossing": Block(claims.natural_crossing_table, ("natural",)),
    "drift": Block(claims.drift_table, ("interpolation",)),
    "first-visits": Block(claims.first_visits_table, ("extrapolation", "ablation")),
    "per-task": Block(claims.per_task_table, ("natural",)),
    "search": Block(tables.search_table, ("search",)),
    "shares": Block(tables.shares_table, ("natural", "interpolation", "extrapolation", "search")),
    "teachers": Block(tables.teachers_table, ("teachers", "search")),
    "yardsticks": Block(tables.yardsticks_table, ("teachers", "search")),
    "generalization": Block(tables.generalization_table, ("search", "generalization")),
    "generalization-natural": Block(tables.generalization_natural_table, ("generalization",)),
    "marks": Block(tables.marks_table, ("teachers", "generalization")),
    "representation": Block(representation.representation_table, ("in-distribution", "representation")),
    "representation-natural": Block(representation.representation_natural_table, ("representation",)),
    "representation-hypotheses": Block(representation.hypotheses_table,
                                       ("zero-shot", "teachers", "search", "representation")),
    "search-long": Block(tables.long_table, ("search",)),
    "cross-cpu": Block(compare.cross_cpu_table, ("interpolation", "extrapolation")),
    "coverage": Block(coverage.coverage_table, (), ("interval-coverage",)),
}
"""Block name -> its table and the experiments it reads, in the order `python -m curgen.report` prints them."""

ADDS: dict[str, Callable[[Path, Path], str]] = {"teachers": tables.teachers_table}
"""The blocks that can set a teacher of one's own beside the committed ones (``--add DIR``) -> their table as a
function of (results folder, the added teacher's results folder). Never in paper.md: `update` renders none."""


def render(name: str, results: Path = REPO / "results", added: Path | None = None) -> str:
    """The markdown of block ``name``, ending with the command that prints it; with ``added`` (a block of `ADDS`
    only), with the teachers of that results folder added (`curgen.analysis.added.joined`)."""
    if name not in BLOCKS:
        raise ValueError(f"report block {name!r} is unknown: choose from {sorted(BLOCKS)}")
    if added is None:
        return f"{BLOCKS[name].table(Path(results))}\n\n<sub>`python -m curgen.report {name}`</sub>\n"
    if name not in ADDS:
        raise ValueError(f"report block {name!r} cannot add a teacher: --add applies to {', '.join(ADDS)}")
    return (f"{ADDS[name](Path(results), Path(added))}\n\n"
            f"<sub>`python -m curgen.report {name} --add {added}`</sub>\n")


def update(text: str, results: Path = REPO / "results") -> str:
    """``text`` with every generated block replaced by what ``results`` gives now."""
    return BLOCK.sub(lambda m: m.group(1) + render(m.group("name"), results) + m.group(4), text)


def blocks(text: str) -> dict[str, str]:
    """Name -> body of every generated block in ``text``."""
    return {m.group("name"): m.group("body") for m in BLOCK.finditer(text)}
