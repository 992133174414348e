"""How often each bootstrap interval of a ratio covers, with few seeds: the table of results/interval-coverage.csv.gz
(scripts/interval_coverage.py writes it, from the committed per-seed values taken as populations)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from curgen.results import load

COVERAGE = "interval-coverage"
"""The CSV read: results/interval-coverage.csv.gz, of schema `curgen.results.SCHEMAS["coverage"]`."""
UNDER = 0.90
"""A cell counts as under-covered below this share of draws covered (against a nominal 95%)."""
CELL = ["source", "experiment", "teacher", "reading"]
"""What names one cell: the population of seeds that draws are taken from."""


def coverage_table(results: Path) -> str:
    """Per number of seeds drawn and interval method (percentile, BCa, expanded percentile): how many cells, the
    median and the lowest share of draws whose 95% interval covers the cell's population ratio, the share of
    cells covered less than UNDER, and the median over cells of the method's median width over the percentile
    interval's on the same draws."""
    df = load(results, COVERAGE, kind="coverage")
    width = df.pivot_table(index=[*CELL, "n_seeds"], columns="method", values="median_width", sort=False)
    lines = ["| seeds drawn | interval | cells | median coverage | lowest coverage | "
             f"cells under {UNDER:.0%} | median width / percentile's |",
             "|---|---|---|---|---|---|---|"]
    for n in sorted(df["n_seeds"].unique()):
        at = df[df["n_seeds"] == n]
        for method in dict.fromkeys(at["method"]):
            covered = at.loc[at["method"] == method, "covered"].to_numpy()
            ratio = (width[method] / width["percentile"]).xs(n, level="n_seeds").to_numpy()
            lines.append(f"| {n} | {method} | {len(covered)} | {np.median(covered):.1%} | {covered.min():.1%} | "
                         f"{np.mean(covered < UNDER):.0%} | {np.median(ratio):.2f} |")
    return "\n".join(lines)
