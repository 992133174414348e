"""Teacher ablation: each variant's smoothed curriculum cost over the paired target-only cost, interpolation
and extrapolation, one PNG per reading, from ablation.csv (the variants) and interpolation.csv /
extrapolation.csv (the paper's teacher, on the ablation's seeds), with the search's rooms-level limit at the cap
from search.csv where it exists (over every task beside interpolation, on the test pair beside the test
phase)."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from curgen.analysis.limits import ROOMS_REFERENCE, scope_of, search_limits
from curgen.analysis.selection import on_seeds
from curgen.analysis.stats import Interval
from curgen.results import load
from figures.style import SMOOTHING, plot_ratio_curves, save_per_reading

READS: tuple[str, ...] = ("interpolation", "extrapolation", "ablation", "search")
"""Experiments whose CSVs `main` reads, in run order (search where present)."""


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING, limits: dict[str, Interval] | None = None):
    """Two panels (interpolation, extrapolation test phase) of one reading's rows, with ``limits`` (experiment ->
    the search's limit for its targets) where given; returns the axes."""
    return plot_ratio_curves(df, axes, window, limits_by_experiment=limits)


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/ablation_<reading>.png from results_dir/ablation.csv and the main runs beside it."""
    ablation = load(results_dir, "ablation")
    main_runs = [load(results_dir, e) for e in ("interpolation", "extrapolation")]
    df = pd.concat([*(on_seeds(m, ablation) for m in main_runs), ablation], ignore_index=True)
    found = search_limits(results_dir, ROOMS_REFERENCE)

    def draw(part: pd.DataFrame, reading: str):
        limits = {e: found[(reading, scope_of(e))] for e in ("interpolation", "extrapolation")
                  if (reading, scope_of(e)) in found}
        return plot(part, limits=limits)[0].figure

    return save_per_reading(df, figures_dir, "ablation", draw)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
