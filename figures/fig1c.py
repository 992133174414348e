"""Figure 1(c): CMDP learning curves of the extrapolation experiment, one PNG per reading, from
extrapolation.csv.

The teacher trains on the train tasks (every start/goal pair except top-left -> bottom-right) for the first
CMDP episodes, then meets the unseen test tasks (top-left -> bottom-right). As in the paper, the test curve is
offset by the train episodes: the x axis counts CMDP episodes from the first train episode, and a dashed line
marks the first test episode.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from figures.style import READING_TITLES, SMOOTHING, draw_per_reading, only_reading, plot_learning_curves, plt

READS: tuple[str, ...] = ("natural", "extrapolation", "random")
"""Experiments whose CSVs `main` reads, in run order (natural and random where present)."""

TITLE = "Figure 1(c), extrapolation"


def phase_boundary(df: pd.DataFrame) -> int | None:
    """The first CMDP episode whose phase is 'test', or None if the rows hold no test episode."""
    test = df.loc[df["phase"] == "test", "episode"]
    return None if test.empty else int(test.min())


def plot(df: pd.DataFrame, ax=None, window: int = SMOOTHING, others: dict[str, pd.DataFrame] | None = None):
    """Learning curves of the rows of one reading of extrapolation.csv, train and test phases; returns the
    Axes."""
    reading = only_reading(df)
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4.5))
    plot_learning_curves(ax, df, window, phase_boundary(df), others=others)
    ax.set_title(f"{TITLE} \u2014 {READING_TITLES.get(reading, reading)}", fontsize=11, pad=16)
    return ax


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/fig1c_<reading>.png for each reading in extrapolation.csv."""
    return draw_per_reading(results_dir, figures_dir, "fig1c", plot, experiment="extrapolation")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
