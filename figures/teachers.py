"""The teachers study: each learned teacher's smoothed cost over the paired target-only cost on interpolation and on
extrapolation's test phase, beside the natural curriculum, and its frozen zero-shot ratio on the unseen test
tasks, one PNG per reading, from teachers.csv alone (the study runs the paper's teacher and the natural
curriculum on its own seeds). A teacher's forms share its colour: the blind form solid, a form handed a prior
(``+symmetry``, ``+model``) dashed."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.selection import measured, paired_ratio
from figures.style import (
    READING_TITLES,
    SMOOTHING,
    effective_window,
    line_style,
    plot_ratio_curves,
    plt,
    read_curricula,
    save_per_reading,
)

READS: tuple[str, ...] = ("teachers",)
"""Experiments whose CSVs `main` reads."""


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING):
    """Three panels of one reading's rows: the ratio curves of interpolation and of extrapolation's test phase
    (`plot_ratio_curves`), and bars of each curriculum's zero-shot ratio with its 95% interval; returns the
    axes."""
    if axes is None:
        _, axes = plt.subplots(1, 3, figsize=(17, 4.2), gridspec_kw={"width_ratios": [1, 1, 0.8]})
    styles = line_style(dict.fromkeys(df["teacher"]))
    plot_ratio_curves(df[df["experiment"] != "zero-shot"], axes[:2], window, style=styles.__getitem__)
    frozen = measured(df[df["experiment"] == "zero-shot"], "zero-shot")
    names = list(dict.fromkeys(frozen["teacher"]))
    ratios = [paired_ratio(frozen[frozen["teacher"] == name]) for name in names]
    x = np.arange(len(names))
    err = np.array([[r.estimate - r.low, r.high - r.estimate] for r in ratios]).T if ratios else None
    axes[2].bar(x, [r.estimate for r in ratios], color=[styles[n]["color"] for n in names],
                hatch=["//" if "+" in n else "" for n in names], edgecolor="white",
                yerr=None if err is None or np.isnan(err).any() else err, capsize=4)
    axes[2].axhline(1.0, color="black", linewidth=0.8, linestyle=":")
    axes[2].set_xticks(x, names, rotation=30, ha="right", fontsize=8)
    axes[2].set_title("zero-shot: frozen, every unseen test task", fontsize=10)
    axes[2].grid(axis="y", alpha=0.3)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/teachers_<reading>.png from results_dir/teachers.csv."""
    df = read_curricula(results_dir, "teachers")
    seeds = sorted(set(df["seed"]))
    seeds_text = f"{seeds[0]}..{seeds[-1]}" if len(seeds) > 1 else str(seeds[0])
    used = effective_window(df.loc[df["experiment"] == "interpolation", "episode"].nunique())

    def draw(part: pd.DataFrame, reading: str):
        fig = plot(part)[0].figure
        fig.suptitle(f"Teachers study \u2014 {READING_TITLES.get(reading, reading)}; seeds "
                     f"{seeds_text}; curves: trailing {used}-episode averages; bars: 95% "
                     "percentile bootstrap over seeds (below 1: cheaper than target-only)", fontsize=11, y=1.02)
        return fig

    return save_per_reading(df, figures_dir, "teachers", draw)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
