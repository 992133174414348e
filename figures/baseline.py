"""Cost of the target-only baseline by room relation: one box per (reading, relation), from baseline.csv, every box
in the target-only baseline's colour (`figures.style.COLORS`): the relation is the x-axis already."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from curgen.results import load
from curgen.world.gridworld import RELATIONS
from figures.style import COLORS, FONT, READING_TITLES, TARGET_ONLY, plt, save

READS: tuple[str, ...] = ("baseline",)
"""Experiments whose CSVs `main` reads, in run order."""

BOX_HALF = 0.25
"""Half a box's width, in x units (matplotlib's default box width is 0.5)."""
MEAN_OFFSET = 0.38
"""How far right of its box's centre a relation's mean is drawn, in x units: clear of the box and its whiskers."""


def plot(df: pd.DataFrame, ax=None):
    """Box plot of student steps to convergence by relation, one panel per reading, each relation's mean a diamond
    right of its box; returns the Axes."""
    readings = list(dict.fromkeys(df["reading"]))
    if ax is None:
        _, axes = plt.subplots(1, len(readings), figsize=(5 * len(readings), 4), sharey=True, squeeze=False)
        axes = axes[0]
    else:
        axes = [ax] * len(readings)
    for axis, reading in zip(axes, readings, strict=True):
        part = df[df["reading"] == reading]
        data = [part.loc[part["relation"] == r, "steps"].to_numpy() for r in RELATIONS]
        labels = [f"{r}\nmean {v.mean():.0f}" for r, v in zip(RELATIONS, data, strict=True)]
        boxes = axis.boxplot(data, tick_labels=labels, patch_artist=True, showfliers=False,
                             medianprops={"color": "white", "linewidth": 1.5})
        for patch in boxes["boxes"]:
            patch.set_facecolor(COLORS[TARGET_ONLY])
            patch.set_alpha(0.75)
        # The mean beside its box, not on it: a skewed relation's mean can sit on a whisker's cap (goal-reward,
        # same room), where a marker on the box's axis is lost.
        for x, values in enumerate(data, start=1):
            mean = values.mean()
            axis.plot([x + BOX_HALF, x + MEAN_OFFSET], [mean, mean], color="black", linewidth=0.8, zorder=3)
            axis.plot([x + MEAN_OFFSET], [mean], marker="D", markersize=7, markerfacecolor="white",
                      markeredgecolor="black", markeredgewidth=1.3, linestyle="none", zorder=4)
        axis.set_xlim(0.5, len(data) + 0.6)
        n_seeds, n_tasks = part["seed"].nunique(), part["task"].nunique()
        axis.set_title(f"{READING_TITLES.get(reading, reading)}\n{n_tasks} tasks x {n_seeds} seeds", fontsize=FONT)
        axis.set_xlabel("room relation of start and goal")
        axis.set_yscale("log")
    axes[0].set_ylabel("student steps to convergence (Eq. 2)")
    return axes[0]


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/baseline.png from results_dir/baseline.csv."""
    df = load(results_dir, "baseline", "baseline")
    ax = plot(df)
    return save(ax.figure, Path(figures_dir) / "baseline.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
