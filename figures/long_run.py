"""The ablation's longer run: the best teacher variant's smoothed cost over the paired target-only cost on
interpolation for its long run beside its 2000-episode run, one panel per reading, from long-run.csv and the
ablation.csv beside it."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from curgen.analysis.selection import shorter_run
from curgen.results import csv_path
from figures.style import READING_TITLES, TEACHER_COLOR, effective_window, plt, ratio_curve, read_curricula, save

READS: tuple[str, ...] = ("ablation", "long-run")
"""Experiments whose CSVs `main` reads, in run order (ablation where present)."""

SHORT_COLOR = "#8172b2"


def plot(long: pd.DataFrame, short: pd.DataFrame | None, axes=None):
    """One panel per reading of ``long`` (and of ``short``, the same teacher's ablation run); returns the axes."""
    readings = list(dict.fromkeys(long["reading"]))
    if axes is None:
        _, axes = plt.subplots(1, len(readings), figsize=(6.5 * len(readings), 4.2), sharey=True, squeeze=False)
        axes = axes[0]
    for ax, reading in zip(axes, readings, strict=True):
        runs = [(long[long["reading"] == reading], TEACHER_COLOR)]
        if short is not None:
            runs.append((short[short["reading"] == reading], SHORT_COLOR))
        for part, color in runs:
            if part.empty:
                continue
            n = part["episode"].nunique()
            episodes, ratio = ratio_curve(part, effective_window(n))
            ax.plot(episodes, ratio, color=color, linewidth=1.2,
                    label=f"{n:,}-episode run, seeds {', '.join(map(str, sorted(part['seed'].unique())))}")
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
        ax.set_title(READING_TITLES.get(reading, reading), fontsize=10)
        ax.set_xlabel("CMDP episode")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="upper right", framealpha=0.9)
    axes[0].set_ylabel("teacher cost / target-only cost\n(trailing moving averages, mean over seeds)")
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/long_run.png from results_dir/long-run.csv, with the same teacher's interpolation rows
    of ablation.csv beside it when that file exists."""
    long = read_curricula(results_dir, "long-run")
    short = None
    if csv_path(results_dir, "ablation").exists():
        short = shorter_run(long, read_curricula(results_dir, "ablation"))
    axes = plot(long, short)
    window = effective_window(long["episode"].nunique())
    axes[0].figure.suptitle(f"Longer run of the best ablation variant ({', '.join(dict.fromkeys(long['teacher']))}) "
                            f"on interpolation; trailing {window}-episode averages (below 1: cheaper than "
                            "target-only)", fontsize=11, y=1.03)
    return save(axes[0].figure, Path(figures_dir) / "long_run.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
