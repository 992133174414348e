"""How often does each bootstrap interval of a ratio cover, with 3, 5 or 10 seeds?

Every ratio of the report is a curriculum's mean cost over the mean paired target-only cost, with a 95% bootstrap
over whole seeds; with 5 or 10 seeds a plain percentile bootstrap runs narrow. This script measures by how much, on
the committed results, and so which interval the report takes (the expanded percentile,
`curgen.analysis.stats.interval_levels`) and from how many seeds a verdict stands (`stats.MIN_VERDICT_SEEDS`). Each
cell (source CSV, run, curriculum, reading) of the main runs (interpolation, extrapolation, zero-shot, natural) and
of the teachers study gives its per-seed (mean cost, mean target-only cost) pairs, over the episodes the report
takes its ratio on (interpolation's last 500, extrapolation's last 500 test episodes, every zero-shot task). Those
seeds are taken as a population whose true ratio is the ratio of its means; samples of n seeds are drawn from it
with replacement, and each method of `curgen.analysis.stats.INTERVAL_METHODS` (percentile, BCa, expanded percentile)
is computed on each draw from the report's 10,000 resamples. A cell whose seeds all have one ratio (a frozen teacher
that hands every target alone costs exactly target-only on every seed) has no spread to cover and is left out. A
population of 10 seeds is a smoothed stand-in for the unknown distribution of seeds: a draw can repeat a seed, which
a real run of n seeds never does, and it cannot produce a seed unlike the 10.

    python scripts/interval_coverage.py                  # results/interval-coverage.csv.gz (a few minutes)
    python scripts/interval_coverage.py --draws 200      # quicker and noisier

The output is the same bytes on every rerun: the draws come from one root seed (`curgen.analysis.stats.CI_SEED`),
spawned per cell and number of seeds in the order the cells are read. Nothing in curgen imports this script.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.selection import per_seed_means, ratio_rows
from curgen.analysis.stats import CI_SEED, INTERVAL_METHODS, interval_coverage, ratio_of_means
from curgen.results import SCHEMAS, ResultsError, csv_path, load, write_csv

SOURCES = ("interpolation", "extrapolation", "zero-shot", "natural", "teachers")
"""The results read: the paper's main runs and the teachers study, each a CSV of the curriculum schema."""
N_SEEDS = (3, 5, 10)
"""Seeds per draw: the tuning runs' 3 and 5, the reported runs' 10."""
DRAWS = 2_000
"""Draws per cell and number of seeds: a coverage of 0.9 is then known to about +-0.013 (95%)."""
OUTPUT = "interval-coverage"
"""results/<OUTPUT>.csv.gz, of schema `curgen.results.SCHEMAS["coverage"]`."""


def cells(results: Path, sources: tuple[str, ...]) -> Iterator[tuple[tuple[str, str, str, str], np.ndarray]]:
    """((source, experiment, teacher, reading), per-seed pairs float64 (n_seeds, 2)) of every cell of
    ``sources``, each source's cells in the order its CSV first holds them."""
    for source in sources:
        df = load(results, source)
        keys = dict.fromkeys(zip(df["experiment"], df["teacher"], df["reading"], strict=True))
        for experiment, teacher, reading in keys:
            part = df[(df["experiment"] == experiment) & (df["teacher"] == teacher) & (df["reading"] == reading)]
            rows = ratio_rows(part, experiment)
            name = f"{csv_path(results, source)}: {experiment} {teacher} {reading}"
            if rows.empty:
                raise ResultsError(f"{name}: no rows to take a ratio on")
            pairs = per_seed_means(rows).to_numpy(dtype=np.float64)
            if len(pairs) < 2:
                raise ResultsError(f"{name}: {len(pairs)} seed; a population needs at least 2")
            if not (pairs[:, 1] > 0).all():
                raise ResultsError(f"{name}: a seed's mean target-only cost is not positive")
            yield (source, experiment, teacher, reading), pairs


def flat(pairs: np.ndarray) -> bool:
    """Whether every seed of a cell has the same ratio, to rounding: then every interval is that ratio."""
    ratios = pairs[:, 0] / pairs[:, 1]
    return bool(np.ptp(ratios) <= 1e-12 * abs(ratios.mean()))


def coverage_frame(results: Path, sources: tuple[str, ...] = SOURCES, n_seeds: tuple[int, ...] = N_SEEDS,
                   draws: int = DRAWS, progress=None) -> tuple[pd.DataFrame, list[tuple[str, ...]]]:
    """The rows of results/interval-coverage.csv.gz: per cell, number of seeds and method, `interval_coverage` of
    the cell's seeds; and the cells left out as `flat`. ``progress(done, key)`` is called after each cell."""
    root = np.random.SeedSequence(CI_SEED)
    rows, left_out = [], []
    for done, (key, pairs) in enumerate(cells(results, sources), start=1):
        cell_seed = root.spawn(1)[0]  # the root's next child: its own children give each number of seeds' draws
        if flat(pairs):
            left_out.append(key)
        else:
            for n, child in zip(n_seeds, cell_seed.spawn(len(n_seeds)), strict=True):
                found = interval_coverage(pairs, n, draws, np.random.default_rng(child))
                for method in INTERVAL_METHODS:
                    rows.append((*key, len(pairs), ratio_of_means(pairs), method, n, draws, *found[method]))
        if progress is not None:
            progress(done, key)
    return pd.DataFrame(rows, columns=list(SCHEMAS["coverage"])), left_out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--results", type=Path, default=Path(__file__).resolve().parent.parent / "results",
                        help="the results folder read, and written to (default: the repository's)")
    parser.add_argument("--sources", nargs="+", choices=SOURCES, default=list(SOURCES), help="the CSVs read")
    parser.add_argument("--seeds", nargs="+", type=int, default=list(N_SEEDS), help="seeds per draw, each >= 2")
    parser.add_argument("--draws", type=int, default=DRAWS, help="draws per cell and number of seeds")
    args = parser.parse_args(argv)
    if min(args.seeds) < 2 or args.draws < 1:
        parser.error("--seeds must each be at least 2 and --draws at least 1")
    start, shown = time.perf_counter(), []

    def progress(done: int, key: tuple[str, ...]) -> None:
        """One line on stderr, rewritten after each cell."""
        print(f"\r{done} cells, {time.perf_counter() - start:.0f} s: {' '.join(key)}\033[K", end="",
              file=sys.stderr, flush=True)
        shown[:] = ["\n"]

    try:
        df, left_out = coverage_frame(args.results, tuple(dict.fromkeys(args.sources)), tuple(args.seeds),
                                      args.draws, progress)
    except (ResultsError, ValueError) as error:
        print(f"{''.join(shown)}interval_coverage: error: {error}", file=sys.stderr)
        return 2
    if df.empty:
        print(f"{''.join(shown)}interval_coverage: error: every cell has one ratio on every seed", file=sys.stderr)
        return 2
    path = csv_path(args.results, OUTPUT)
    write_csv(df, path, SCHEMAS["coverage"])
    print(f"{''.join(shown)}wrote {path}: {len(df)} rows in {time.perf_counter() - start:.0f} s; "
          f"{len(left_out)} flat cells left out", file=sys.stderr)
    for key in left_out:
        print(f"  left out, one ratio on every seed: {' '.join(key)}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
