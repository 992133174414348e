"""The curriculum search: stage-2 cost over paired target-only cost by room relation for the natural
curriculum, the rooms-level best of at most 3 sources and of at most 5 (the CMDP's cap), the per-task best and
the beam's longer curricula, 95% bootstrap intervals over seeds, one panel per reading, from search.csv."""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis.limits import LONG, SCOPES, load, ratios
from figures.style import READING_TITLES, plt, save

READS: tuple[str, ...] = ("search",)
"""Experiments whose CSVs `main` reads, in run order."""

SERIES = {"natural": ("natural", "#55a868"), "rooms-only": ("rooms-only best, \u2264 3 sources", "#dd8452"),
          "rooms-cap": ("rooms-only best, \u2264 5 sources", "#c44e52"), "best": ("per-task best", "#4c72b0")}
"""Kinds drawn for every task -> (label, colour); the beam's long-L kinds follow in greys."""
LONG_COLORS = ("#8c8c8c", "#4d4d4d", "#262626")


def plot(df: pd.DataFrame, axes) -> list:
    """One panel per reading of ``df`` (search.csv rows) on ``axes`` (a sequence, one Axes per reading): grouped
    bars of ratio to target-only by scope; returns the Axes."""
    table = ratios(df)
    readings = list(dict.fromkeys(df["reading"]))
    if len(axes) != len(readings):
        raise ValueError(f"{len(axes)} axes for {len(readings)} readings: give one Axes per reading")
    for ax, reading in zip(axes, readings, strict=True):
        part = table[table["reading"] == reading]
        longs = sorted((k for k in dict.fromkeys(part["kind"]) if re.fullmatch(LONG, k)),
                       key=lambda k: int(k.removeprefix("long-")))
        series = {**SERIES, **{k: (f"best {k.removeprefix('long-')} sources, beam tasks", c)
                               for k, c in zip(longs, LONG_COLORS, strict=False)}}
        x = np.arange(len(SCOPES))
        width = 0.8 / len(series)
        for i, (kind, (label, color)) in enumerate(series.items()):
            rows = part[part["kind"] == kind].set_index("scope").reindex(list(SCOPES))
            err = np.vstack([rows["ratio"] - rows["low"], rows["high"] - rows["ratio"]])
            ax.bar(x + (i - (len(series) - 1) / 2) * width, rows["ratio"], width, color=color, label=label,
                   yerr=np.nan_to_num(err), capsize=2)
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
        ax.set_xticks(x, [label.replace(" (", "\n(") for label in SCOPES.values()], fontsize=8)
        ax.set_ylabel("stage-2 cost / target-only cost")
        ax.set_title(READING_TITLES.get(reading, reading), fontsize=10)
        ax.grid(axis="y", alpha=0.3)
        ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=3, frameon=False)
    return list(axes)


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/search.png from results_dir/search.csv: one panel per reading."""
    df = load(results_dir)
    readings = list(dict.fromkeys(df["reading"]))
    fig, axes = plt.subplots(1, len(readings), figsize=(7 * len(readings), 4.2), squeeze=False)
    plot(df, list(axes[0]))
    stage2 = df[df["stage"] == "stage2"]
    fig.suptitle(f"Curriculum search: the best short curricula on {stage2['task'].nunique()} sampled tasks, "
                 f"measured on {stage2['seed'].nunique()} fresh seeds", fontsize=11, y=1.03)
    fig.text(0.5, -0.2, "bars: mean cost over mean paired target-only cost on seeds that did not select the "
             "curricula, tasks weighted by their room pair's share of the 9900;\nper-task best: the best of each "
             "task's stage-1 top 3, chosen on the other half of the seeds; whiskers: 95% percentile bootstrap over "
             "seeds; below 1: cheaper than the target alone", ha="center", fontsize=8)
    return save(fig, Path(figures_dir) / "search.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
