"""Figure 1(b): CMDP learning curves of the interpolation experiment, one PNG per reading, from
interpolation.csv.

Every CMDP episode is one new target task drawn from the shuffled 9900; the teacher's curriculum cost is drawn
against the target-only baseline of the same task and student seed (paper: the teacher passes it after about
300 tasks).
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from figures.style import READING_TITLES, SMOOTHING, draw_per_reading, only_reading, plot_learning_curves, plt

READS: tuple[str, ...] = ("natural", "interpolation", "random")
"""Experiments whose CSVs `main` reads, in run order (natural and random where present)."""

TITLE = "Figure 1(b), interpolation"


def plot(df: pd.DataFrame, ax=None, window: int = SMOOTHING, others: dict[str, pd.DataFrame] | None = None):
    """Learning curves of the rows of one reading of interpolation.csv (and of ``others``: the natural and
    random curricula on the same targets, same reading); returns the Axes."""
    reading = only_reading(df)
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4.5))
    plot_learning_curves(ax, df, window, others=others)
    ax.set_title(f"{TITLE} \u2014 {READING_TITLES.get(reading, reading)}", fontsize=11)
    return ax


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/fig1b_<reading>.png for each reading in interpolation.csv, with the natural and random
    curricula from natural.csv and random.csv beside it when those files exist."""
    return draw_per_reading(results_dir, figures_dir, "fig1b", plot, experiment="interpolation")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
