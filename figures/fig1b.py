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

from curgen.results import SCHEMAS, read_csv
from figures.curves import WINDOW, draw_per_reading, plot_learning_curves
from figures.style import READING_TITLES, plt

TITLE = "Figure 1(b), interpolation"


def only_reading(df: pd.DataFrame) -> str:
    """The one reading of ``df``; raises ValueError if it holds none or several."""
    readings = list(dict.fromkeys(df["reading"]))
    if len(readings) != 1:
        raise ValueError(f"expected the rows of one reading, got {readings}: select one with df[df.reading == ...]")
    return readings[0]


def plot(df: pd.DataFrame, ax=None, window: int = WINDOW, natural: pd.DataFrame | None = None):
    """Learning curves of the rows of one reading of interpolation.csv (and, if given, of natural.csv's rows
    of the same reading: the natural curriculum on the same targets); returns the Axes."""
    reading = only_reading(df)
    if ax is None:
        _, ax = plt.subplots(figsize=(8, 4.5))
    plot_learning_curves(ax, df, window, natural=natural)
    ax.set_title(f"{TITLE} \u2014 {READING_TITLES.get(reading, reading)}", fontsize=11)
    return ax


def main(csv_path: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/fig1b_<reading>.png for each reading in interpolation.csv, with the natural curriculum
    from natural.csv beside it when that file exists."""
    natural_path = Path(csv_path).with_name("natural.csv")
    natural = read_csv(natural_path, SCHEMAS["curriculum"]) if natural_path.exists() else None

    def draw(rows: pd.DataFrame):
        reading = only_reading(rows)
        same = None if natural is None else natural[natural["reading"] == reading]
        return plot(rows, natural=same if same is not None and len(same) else None)

    return draw_per_reading(csv_path, figures_dir, "fig1b", draw)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
