"""Teacher ablation: each variant's smoothed curriculum cost over the paired target-only cost, interpolation
and extrapolation, one PNG per reading, from ablation.csv (the variants) and interpolation.csv /
extrapolation.csv (the paper's teacher, on the ablation's seeds)."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from curgen.analysis.selection import on_seeds
from figures.style import (
    READING_TITLES,
    SMOOTHING,
    effective_window,
    plot_ratio_curves,
    read_curricula,
    save_per_reading,
)

READS: tuple[str, ...] = ("interpolation", "extrapolation", "ablation")
"""Experiments whose CSVs `main` reads, in run order."""


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING):
    """Two panels (interpolation, extrapolation test phase) of one reading's rows; returns the axes."""
    return plot_ratio_curves(df, axes, window)


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/ablation_<reading>.png from results_dir/ablation.csv and the main runs beside it."""
    ablation = read_curricula(results_dir, "ablation")
    seeds = set(ablation["seed"])
    main_runs = [read_curricula(results_dir, e) for e in ("interpolation", "extrapolation")]
    df = pd.concat([*(on_seeds(m, ablation) for m in main_runs), ablation], ignore_index=True)
    used = effective_window(df["episode"].nunique())

    def draw(part: pd.DataFrame, reading: str):
        fig = plot(part)[0].figure
        fig.suptitle(f"Teacher ablation \u2014 {READING_TITLES.get(reading, reading)}; seeds "
                     f"{', '.join(map(str, sorted(seeds)))}; trailing {used}-episode averages "
                     "(below 1: cheaper than target-only)", fontsize=11, y=1.02)
        return fig

    return save_per_reading(df, figures_dir, "ablation", draw)

if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
