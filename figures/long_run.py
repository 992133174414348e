"""The ablation's longer run: the best teacher variant's smoothed cost over the paired target-only cost on
interpolation for its long run beside its 2000-episode run, one panel per reading, from long-run.csv and the
ablation.csv beside it, with the search's rooms-level limit at the cap over every task from search.csv. The two
runs are one curriculum, so they share its colour (`figures.style.COLORS`); the shorter is drawn lighter and
dashed, so that the two read apart in the legend too."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from curgen.analysis.curves import effective_window, full_windows, ratio_curve
from curgen.analysis.limits import ROOMS_REFERENCE, limit_values, search_limits
from curgen.analysis.selection import shorter_run
from curgen.results import csv_path, load
from figures.style import (
    FONT,
    READING_TITLES,
    SMALL_FONT,
    clip_early,
    color,
    draw_limit,
    legend_below,
    mark_clipped,
    plt,
    save,
    target_only_line,
)

READS: tuple[str, ...] = ("ablation", "long-run", "search")
"""Experiments whose CSVs `main` reads, in run order (ablation and search where present)."""


def plot(long: pd.DataFrame, short: pd.DataFrame | None, axes=None, limits: dict | None = None):
    """One panel per reading of ``long`` (and of ``short``, the same teacher's ablation run), with ``limits``
    (reading -> the search's limit over every task) where given; each y-axis clipped to full windows
    (`figures.style.clip_early`). Returns the axes."""
    readings = list(dict.fromkeys(long["reading"]))
    if axes is None:
        _, axes = plt.subplots(1, len(readings), figsize=(5.25 * len(readings), 4.2), squeeze=False)
        axes = axes[0]
    for ax, reading in zip(axes, readings, strict=True):
        runs = [(long[long["reading"] == reading], 1.0, "-")]
        if short is not None:
            runs.append((short[short["reading"] == reading], 0.6, "--"))
        curves, window = [], 1
        for part, alpha, linestyle in runs:
            if part.empty:
                continue
            n = part["episode"].nunique()
            window = max(window, effective_window(n))
            episodes, ratio = ratio_curve(part, effective_window(n))
            teacher = str(part["teacher"].iloc[0])
            ax.plot(episodes, ratio, color=color(teacher), alpha=alpha, linestyle=linestyle, linewidth=1.2,
                    label=f"{teacher}, {n:,}-episode run, seeds {', '.join(map(str, sorted(part['seed'].unique())))}")
            curves.append((f"{n:,}-episode run", episodes, ratio, ratio, ratio,
                           full_windows(len(episodes), effective_window(n))))
        target_only_line(ax)
        limit = (limits or {}).get(reading)
        if limit is not None:
            draw_limit(ax, limit)
        mark_clipped(ax, clip_early(ax, curves, keep=(1.0, *limit_values(limit))), window, "{:.2f}")
        ax.set_title(READING_TITLES.get(reading, reading), fontsize=FONT)
        ax.set_xlabel("CMDP episode")
        ax.tick_params(labelsize=SMALL_FONT)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("teacher cost / target-only cost\n(trailing moving averages, mean over seeds)")
    legend_below(axes[0].figure, list(axes), ncol=2, fontsize=FONT)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/long_run.png from results_dir/long-run.csv, with the same teacher's interpolation rows
    of ablation.csv beside it and the search's limit from search.csv, where those files exist."""
    long = load(results_dir, "long-run")
    short = None
    if csv_path(results_dir, "ablation").exists():
        short = shorter_run(long, load(results_dir, "ablation"))
    limits = {reading: interval for (reading, scope), interval in search_limits(results_dir, ROOMS_REFERENCE).items()
              if scope == "all"}
    axes = plot(long, short, limits=limits)
    return save(axes[0].figure, Path(figures_dir) / "long_run.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
