"""Figure 1(b): CMDP learning curves of the interpolation experiment, one PNG per reading, from
interpolation.csv.

Every CMDP episode is one new target task drawn from the shuffled 9900; the teacher's curriculum cost is drawn
against the target-only baseline of the same task and student seed (paper: the teacher passes it after about
300 tasks). Beside the paper's cost panel, a ratio panel divides each curriculum's smoothed cost by its paired
target-only cost, so that a gap of a few percent on a cost axis of thousands of steps can be read; it draws the
search's limit over every task where search.csv exists.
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

READS: tuple[str, ...] = ("natural", "interpolation", "random", "search")
"""Experiments whose CSVs `main` reads, in run order (natural, random and search where present)."""


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING, others: dict[str, pd.DataFrame] | None = None,
         limit: Interval | None = None):
    """Learning curves of the rows of one reading of interpolation.csv (and of ``others``: the natural and
    random curricula on the same targets, same reading), cost and ratio to target-only
    (`figures.style.plot_learning_curves`), with the search's ``limit`` over every task where given; returns the
    two axes."""
    only_reading(df)
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=FIG1_SIZE, gridspec_kw={"wspace": 0.25})
    plot_learning_curves(axes, df, window, others=others, limit=limit)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/fig1b_<reading>.png for each reading in interpolation.csv, with the natural and random
    curricula from natural.csv and random.csv beside it and the search's limit from search.csv, where those files
    exist."""
    return draw_per_reading(results_dir, figures_dir, "fig1b", plot, experiment="interpolation")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
