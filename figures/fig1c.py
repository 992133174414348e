"""Figure 1(c): CMDP learning curves of the extrapolation experiment, one PNG per reading, from
extrapolation.csv.

The teacher trains on the train tasks (every start/goal pair except top-left -> bottom-right) for the first
CMDP episodes, then meets the unseen test tasks (top-left -> bottom-right). As in the paper, the test curve is
offset by the train episodes: the x axis counts CMDP episodes from the first train episode, and a dashed line
marks the first test episode. Beside the paper's cost panel, a ratio panel divides each curriculum's smoothed
cost by its paired target-only cost, so that a gap of a few percent can be read; it draws the search's limit on
the test pair over the test phase where search.csv exists.
"""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from curgen.analysis.stats import Interval
from figures.style import (
    FIG1_SIZE,
    SMOOTHING,
    draw_per_reading,
    only_reading,
    plot_learning_curves,
    plt,
)

READS: tuple[str, ...] = ("natural", "extrapolation", "random", "search")
"""Experiments whose CSVs `main` reads, in run order (natural, random and search where present)."""


def phase_boundary(df: pd.DataFrame) -> int | None:
    """The first CMDP episode whose phase is 'test', or None if the rows hold no test episode."""
    test = df.loc[df["phase"] == "test", "episode"]
    return None if test.empty else int(test.min())


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING, others: dict[str, pd.DataFrame] | None = None,
         limit: Interval | None = None):
    """Learning curves of the rows of one reading of extrapolation.csv, train and test phases, cost and ratio to
    target-only (`figures.style.plot_learning_curves`), with the search's ``limit`` on the test pair over the
    test phase where given; returns the two axes."""
    only_reading(df)
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=FIG1_SIZE, gridspec_kw={"wspace": 0.25})
    plot_learning_curves(axes, df, window, phase_boundary(df), others=others, limit=limit)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/fig1c_<reading>.png for each reading in extrapolation.csv, with the natural and random
    curricula and the search's limit beside it where their CSVs exist."""
    return draw_per_reading(results_dir, figures_dir, "fig1c", plot, experiment="extrapolation")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
