"""The teachers from the literature: each one's smoothed cost over the paired target-only cost on
interpolation and on extrapolation's test phase, beside the paper's teacher and the natural curriculum, and its
frozen zero-shot ratio on the unseen test tasks, one PNG per reading, from teachers.csv (and interpolation.csv,
extrapolation.csv, natural.csv, zero-shot.csv for the references, where they exist)."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.selection import measured, on_seeds, paired_ratio
from curgen.results import csv_path
from figures.style import (
    CURVE_COLORS,
    READING_TITLES,
    SMOOTHING,
    effective_window,
    plot_ratio_curves,
    plt,
    read_curricula,
    save_per_reading,
)

READS: tuple[str, ...] = ("natural", "interpolation", "extrapolation", "zero-shot", "teachers")
"""Experiments whose CSVs `main` reads, in run order (all but teachers where present)."""

REFERENCES = ("paper", "natural")
"""Curricula drawn beside the new teachers, from the main runs' CSVs."""


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING):
    """Three panels of one reading's rows: the ratio curves of interpolation and of extrapolation's test phase
    (`plot_ratio_curves`), and bars of each curriculum's zero-shot ratio with its 95% interval; returns the
    axes."""
    if axes is None:
        _, axes = plt.subplots(1, 3, figsize=(17, 4.2), gridspec_kw={"width_ratios": [1, 1, 0.8]})
    plot_ratio_curves(df[df["experiment"] != "zero-shot"], axes[:2], window)
    frozen = measured(df[df["experiment"] == "zero-shot"], "zero-shot")
    names = list(dict.fromkeys(frozen["teacher"]))
    colors = dict(zip(dict.fromkeys(df.loc[df["experiment"] != "zero-shot", "teacher"]), CURVE_COLORS, strict=False))
    ratios = [paired_ratio(frozen[frozen["teacher"] == name]) for name in names]
    x = np.arange(len(names))
    err = np.array([[r.estimate - r.low, r.high - r.estimate] for r in ratios]).T if ratios else None
    axes[2].bar(x, [r.estimate for r in ratios], color=[colors.get(n, "#8c8c8c") for n in names],
                yerr=None if err is None or np.isnan(err).any() else err, capsize=4)
    axes[2].axhline(1.0, color="black", linewidth=0.8, linestyle=":")
    axes[2].set_xticks(x, names, rotation=30, ha="right", fontsize=8)
    axes[2].set_title("zero-shot: frozen, every unseen test task", fontsize=10)
    axes[2].grid(axis="y", alpha=0.3)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/teachers_<reading>.png from results_dir/teachers.csv and the references beside it."""
    new = read_curricula(results_dir, "teachers")
    seeds = set(new["seed"])
    frames = []
    for experiment, teacher in (("interpolation", "paper"), ("extrapolation", "paper"), ("natural", "natural"),
                                ("zero-shot", "paper"), ("zero-shot", "natural")):
        if csv_path(results_dir, experiment).exists():
            rows = read_curricula(results_dir, experiment)
            frames.append(on_seeds(rows[rows["teacher"] == teacher], new))
    df = pd.concat([*frames, new], ignore_index=True)
    used = effective_window(df.loc[df["experiment"] == "interpolation", "episode"].nunique())

    def draw(part: pd.DataFrame, reading: str):
        fig = plot(part)[0].figure
        fig.suptitle(f"Teachers from the literature \u2014 {READING_TITLES.get(reading, reading)}; seeds "
                     f"{', '.join(map(str, sorted(seeds)))}; curves: trailing {used}-episode averages; bars: 95% "
                     "percentile bootstrap over seeds (below 1: cheaper than target-only)", fontsize=11, y=1.02)
        return fig

    return save_per_reading(df, figures_dir, "teachers", draw)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
