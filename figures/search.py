"""The curriculum search: stage-2 cost over paired target-only cost by room relation, 95% bootstrap intervals over
seeds, one column of panels per reading, from search.csv. The top row holds the curricula measured on every
sampled task (the natural curriculum, the rooms-level best of at most 3 sources and of at most 5, the CMDP's cap,
and the per-task best); the bottom row those the beam ran on a subsample of the tasks (its 4- and 5-source
curricula and the per-task best at the cap) beside the stage-1 best curriculum on the same subsample, so that
every bar is set only beside bars of the same tasks. Each scope's tick names its number of tasks, a column's two
panels share their y-axis, and each row one legend under it."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.limits import LONG, SCOPES, load, ratios
from figures.style import FONT, READING_TITLES, SMALL_FONT, color, legend_below, plt, save, target_only_line

READS: tuple[str, ...] = ("search",)
"""Experiments whose CSVs `main` reads, in run order."""

SAMPLED = {"natural": "natural", "rooms-only": "rooms-only best, \u2264 3 sources",
           "rooms-cap": "rooms-only best, \u2264 5 sources (the limit beside the teachers)", "best": "per-task best"}
"""Kinds measured on every sampled task -> their label."""
BEAM = {"beam-top-1": "stage-1 best (\u2264 3 sources) on the beam's tasks"}
"""Kinds on the beam's tasks besides its long-L ones -> their label; the long-L kinds and the per-task best at
the cap ('long-best') follow."""


def _rows(part: pd.DataFrame) -> dict[str, dict[str, str]]:
    """The kinds of each row of panels -> their labels, for one reading's rows of `ratios`."""
    longs = sorted((k for k in dict.fromkeys(part["kind"]) if re.fullmatch(LONG, k)),
                   key=lambda k: int(k.removeprefix("long-")))
    beam = {**BEAM, **{k: f"best {k.removeprefix('long-')} sources (beam)" for k in longs}}
    if "long-best" in set(part["kind"]):
        beam["long-best"] = "per-task best at the cap (beam)"
    return {"sampled": SAMPLED, "beam": beam if longs else {}}


def _bars(ax, part: pd.DataFrame, series: dict[str, str]) -> list[str]:
    """Grouped bars of ``series`` (kind -> label) by scope on ``ax``; returns each scope's tick label with its
    number of tasks (`_tick`)."""
    x = np.arange(len(SCOPES))
    width = 0.8 / max(len(series), 1)
    tasks = {}
    for i, (kind, label) in enumerate(series.items()):
        rows = part[part["kind"] == kind].set_index("scope").reindex(list(SCOPES))
        tasks.update({s: int(n) for s, n in rows["tasks"].dropna().items()})
        err = np.vstack([rows["ratio"] - rows["low"], rows["high"] - rows["ratio"]])
        ax.bar(x + (i - (len(series) - 1) / 2) * width, rows["ratio"], width, color=color(kind), label=label,
               yerr=np.nan_to_num(err), capsize=2, edgecolor="white", linewidth=0.5)
    return [_tick(label, tasks.get(s)) for s, label in SCOPES.items()]


def _tick(label: str, sampled: int | None) -> str:
    """A scope's tick, narrow enough that five fit side by side under a panel: its name over its sampled tasks of
    all it holds ('adjacent rooms (5000)', 48 -> 'adjacent', '48 tasks', 'of 5000', a line each)."""
    name, _, population = label.rpartition(" ")
    name, population = name.removesuffix(" rooms").replace(",", ""), population.strip("()")
    return f"{name}\n{population} tasks" if sampled is None else f"{name}\n{sampled} tasks\nof {population}"


def plot(df: pd.DataFrame, axes) -> list:
    """Panels of ``df`` (search.csv rows) on ``axes``, an (2, n_readings) array: one column per reading, the top
    row the kinds measured on every sampled task, the bottom row those on the beam's tasks, each row with one
    legend under it; grouped bars of ratio to target-only by scope. Returns the Axes drawn on, row by row."""
    table = ratios(df)
    readings = list(dict.fromkeys(df["reading"]))
    axes = np.asarray(axes, dtype=object).reshape(2, -1)
    if axes.shape[1] != len(readings):
        raise ValueError(f"{axes.shape[1]} columns of axes for {len(readings)} readings: give one column per reading")
    for column, reading in enumerate(readings):
        part = table[table["reading"] == reading]
        for row, (sample, series) in enumerate(_rows(part).items()):
            ax = axes[row, column]
            if not series:
                ax.set_visible(False)
                continue
            ticks = _bars(ax, part, series)
            target_only_line(ax, "target-only (ratio 1)")
            ax.set_xticks(np.arange(len(SCOPES)), ticks, fontsize=SMALL_FONT)
            ax.tick_params(axis="y", labelsize=SMALL_FONT)
            ax.set_ylabel("stage-2 cost / target-only cost")
            n = part.loc[(part["scope"] == "all") & part["kind"].isin(series), "tasks"].max()
            where = "every sampled task" if sample == "sampled" else "the beam's tasks only"
            ax.set_title(f"{READING_TITLES.get(reading, reading)}\non {where} ({n} in all)", fontsize=FONT)
            ax.grid(axis="y", alpha=0.3)
    drawn = [[ax for ax in row if ax.get_visible()] for row in axes]
    fig = axes[0, 0].figure
    for row in drawn:
        if row:  # the columns' kinds and labels are the same: one legend under the row
            legend_below(fig, row, ncol=3)
    return [ax for row in drawn for ax in row]


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/search.png from results_dir/search.csv: one column of panels per reading."""
    df = load(results_dir)
    readings = list(dict.fromkeys(df["reading"]))
    fig, axes = plt.subplots(2, len(readings), figsize=(5.6 * len(readings), 8.8), squeeze=False, sharey="col")
    # Room between the rows for the top row's legend, which `plot` sets under it.
    fig.subplots_adjust(hspace=0.75, wspace=0.22)
    plot(df, axes)
    return save(fig, Path(figures_dir) / "search.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
