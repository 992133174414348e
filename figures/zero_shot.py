"""Zero-shot transfer: frozen teachers, random and natural curricula on the test tasks, as cost over the
paired target-only cost with 95% bootstrap intervals over seeds, one panel per reading, from zero-shot.csv."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.selection import measured, paired_ratio
from figures.style import READING_TITLES, plt, read_curricula, save

READS: tuple[str, ...] = ("zero-shot",)
"""Experiments whose CSVs `main` reads, in run order."""


def ratios(df: pd.DataFrame) -> pd.DataFrame:
    """Per curriculum ('teacher' column): ratio of mean cost to mean target-only cost, with its bootstrap CI
    over seeds, of the zero-shot episodes of one reading."""
    rows = []
    for teacher in dict.fromkeys(df["teacher"]):
        estimate, low, high = paired_ratio(df[df["teacher"] == teacher])
        rows.append({"teacher": teacher, "ratio": estimate, "low": low, "high": high})
    return pd.DataFrame(rows)


def plot(df: pd.DataFrame, ax=None):
    """Bars of one reading's zero-shot ratios; returns the Axes."""
    if ax is None:
        _, ax = plt.subplots(figsize=(6, 3.8))
    table = ratios(df)
    x = np.arange(len(table))
    err = np.vstack([table["ratio"] - table["low"], table["high"] - table["ratio"]])
    ax.bar(x, table["ratio"], color=["#c44e52", "#dd8452", "#8c8c8c", "#55a868"][: len(table)],
           yerr=None if np.isnan(err).any() else err, capsize=4)
    ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
    ax.set_xticks(x, table["teacher"])
    ax.set_ylabel("cost / target-only cost")
    ax.grid(axis="y", alpha=0.3)
    return ax


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/zero_shot.png from results_dir/zero-shot.csv: one panel per reading."""
    df = measured(read_curricula(results_dir, "zero-shot"), "zero-shot")
    readings = list(dict.fromkeys(df["reading"]))
    fig, axes = plt.subplots(1, len(readings), figsize=(6 * len(readings), 4), squeeze=False)
    for ax, reading in zip(axes[0], readings, strict=True):
        part = df[df["reading"] == reading]
        plot(part, ax)
        ax.set_title(f"{READING_TITLES.get(reading, reading)}\n{part['task'].nunique()} test tasks x "
                     f"{part['seed'].nunique()} seeds", fontsize=10)
    fig.suptitle("Zero-shot: curricula for the unseen test tasks (teachers frozen after 200 train episodes)",
                 fontsize=11, y=1.04)
    fig.text(0.5, -0.04, "bars: mean cost over mean paired target-only cost; whiskers: 95% percentile bootstrap "
             "over seeds; below 1: cheaper than training on the target alone", ha="center", fontsize=8)
    return save(fig, Path(figures_dir) / "zero_shot.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
