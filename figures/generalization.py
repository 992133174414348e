"""The generalization curve: each learned teacher's zero-shot ratio (its frozen curricula's cost over the paired
target-only cost on the unseen test tasks) against the length of the train phase it was frozen after, with 95%
bootstrap intervals over seeds; the natural curriculum, which does not learn, and the search's limits on the test
pair as horizontal lines. One PNG per reading, from generalization.csv and search.csv. Every curriculum keeps its
colour of every figure (`figures.style.COLORS`): a teacher's forms share it, the blind form solid with filled
dots, a form handed a prior dashed with open squares (`MARKERS`), so that no two series look alike, in the legend
either; each limit is drawn in the colour of the search's curriculum that measures it."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis import limits
from curgen.analysis.labels import has_prior
from curgen.analysis.limits import search_limits
from curgen.analysis.selection import summed_ratio
from curgen.results import load
from figures.style import (
    FONT,
    READING_TITLES,
    SMALL_FONT,
    color,
    legend_below,
    line_style,
    plt,
    save_per_reading,
    target_only_line,
)

READS: tuple[str, ...] = ("search", "generalization")
"""Experiments whose CSVs `main` reads."""
LIMITS = {"rooms-cap": "limit: one curriculum per room pair, up to 5 sources",
          "per-task-cap": "limit: one curriculum per task, up to 5 sources"}
"""The search's limits drawn, each on the test pair, and their legend text."""
MARKERS = {False: {"marker": "o", "markersize": 5},
           True: {"marker": "s", "markersize": 5, "markerfacecolor": "white", "markeredgewidth": 1.3}}
"""A teacher's points by whether its form is handed a prior: filled dots, or open squares."""
DODGE = 0.025
"""How far apart, as a factor on the log axis, neighbouring teachers' points at one train phase length sit."""


def curve(df: pd.DataFrame) -> pd.DataFrame:
    """Per (teacher, train_episodes) of one reading's rows: the paired ratio of the episodes they sum and its
    interval over seeds, in the order the teachers first appear."""
    rows = []
    for (teacher, n), part in df.groupby(["teacher", "train_episodes"], sort=False):
        r = summed_ratio(part)
        rows.append({"teacher": teacher, "train_episodes": int(n), "ratio": r.estimate, "low": r.low, "high": r.high})
    return pd.DataFrame(rows)


def plot(df: pd.DataFrame, search: dict | None = None, ax=None):
    """One reading's rows of generalization.csv on ``ax``; ``search``: limit name -> Interval on the test pair, the
    lines drawn (none if empty). Returns the axes."""
    if ax is None:
        _, ax = plt.subplots(figsize=(10, 5))
    table = curve(df)
    learned = table[table["train_episodes"] > 0]
    styles = line_style(dict.fromkeys(learned["teacher"]))
    names = list(styles)
    for teacher, part in learned.groupby("teacher", sort=False):
        # Each teacher's points a little apart on the log axis, so that the intervals at one length do not hide
        # each other; the ticks stay at the lengths.
        dodge = 1.0 + DODGE * (names.index(teacher) - (len(names) - 1) / 2)
        x = part["train_episodes"].to_numpy() * dodge
        ax.errorbar(x, part["ratio"], yerr=np.vstack([part["ratio"] - part["low"], part["high"] - part["ratio"]]),
                    capsize=3, label=teacher, **styles[teacher], **MARKERS[has_prior(teacher)])
    for _, row in table[table["train_episodes"] == 0].iterrows():
        ax.axhline(row["ratio"], color=color(row["teacher"]), linewidth=2.0,
                   label=f"{row['teacher']} curriculum (not learned)")
        ax.axhspan(row["low"], row["high"], color=color(row["teacher"]), alpha=0.12)
    for (name, text), style in zip(LIMITS.items(), ("-.", ":"), strict=True):
        if search and name in search:
            ax.axhline(search[name].estimate, color=color(limits.LIMITS[name]), linewidth=1.3, linestyle=style,
                       label=text)
    target_only_line(ax, "target only")
    ax.set_xscale("log")
    lengths = sorted(set(learned["train_episodes"]))
    ax.set_xticks(lengths, [str(n) for n in lengths])
    ax.minorticks_off()  # a log axis's minor labels (4 x 10^2, ...) would crowd the lengths
    ax.set_xlabel("train episodes before the teacher is frozen")
    ax.set_ylabel("zero-shot cost / paired target-only cost")
    ax.tick_params(labelsize=SMALL_FONT)
    ax.grid(alpha=0.3)
    # Long handles, so that a dashed line reads as dashed beside its marker.
    legend_below(ax.figure, [ax], ncol=3, fontsize=SMALL_FONT, handlelength=3.2)
    return ax


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/generalization_<reading>.png from results_dir/generalization.csv and search.csv."""
    df = load(results_dir, "generalization")
    found = {name: search_limits(results_dir, name, ("test",)) for name in LIMITS}

    def draw(part: pd.DataFrame, reading: str):
        ax = plot(part, {name: by[(reading, "test")] for name, by in found.items() if (reading, "test") in by})
        ax.set_title(f"zero-shot on the unseen test pair \u2014 {READING_TITLES.get(reading, reading)}", fontsize=FONT)
        return ax.figure

    return save_per_reading(df, figures_dir, "generalization", draw)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
