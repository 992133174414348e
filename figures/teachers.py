"""The teachers study: each learned teacher's smoothed cost over the paired target-only cost on interpolation and on
extrapolation's test phase, beside the natural curriculum, and its frozen zero-shot ratio on the unseen test
tasks, one PNG per reading, from teachers.csv (the study runs the paper's teacher and the natural curriculum on its
own seeds), with the search's rooms-level limit at the cap from search.csv, where it exists, in every panel: over
every task beside interpolation, on the test pair beside the test phase and zero-shot. A teacher's forms share
its colour (`figures.style.COLORS`): the blind form solid, a form handed a prior (``+symmetry``, ``+model``)
dashed, its zero-shot dot open."""

from __future__ import annotations

import sys
from pathlib import Path

import pandas as pd

from curgen.analysis.limits import scope_of
from curgen.analysis.selection import measured, paired_ratio
from curgen.analysis.stats import Interval
from figures.style import (
    READING_TITLES,
    SMOOTHING,
    effective_window,
    legend_below,
    plot_ratio_curves,
    plot_ratio_dots,
    plt,
    read_curricula,
    save_per_reading,
    search_limits,
    seeds_text,
)

READS: tuple[str, ...] = ("teachers", "search")
"""Experiments whose CSVs `main` reads, in run order (search where present)."""


def zero_shot_ratios(df: pd.DataFrame) -> pd.DataFrame:
    """Per curriculum of one reading's zero-shot rows (their frozen episodes, `measured`): teacher, ratio, low,
    high, in the order the teachers first appear."""
    frozen = measured(df[df["experiment"] == "zero-shot"], "zero-shot")
    rows = [{"teacher": name, **paired_ratio(frozen[frozen["teacher"] == name])._asdict()}
            for name in dict.fromkeys(frozen["teacher"])]
    return pd.DataFrame(rows).rename(columns={"estimate": "ratio"})


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING, limits: dict[str, Interval] | None = None):
    """Three panels of one reading's rows: the ratio curves of interpolation and of extrapolation's test phase
    (`plot_ratio_curves`), and each curriculum's zero-shot ratio with its 95% interval (`plot_ratio_dots`);
    ``limits``: experiment -> the search's limit for its targets, drawn in its panel. Returns the axes."""
    if axes is None:
        _, axes = plt.subplots(1, 3, figsize=(17, 4.4), gridspec_kw={"width_ratios": [1, 1, 0.8]})
    limits = limits or {}
    plot_ratio_curves(df[df["experiment"] != "zero-shot"], axes[:2], window, limits_by_experiment=limits,
                      legend=False)
    plot_ratio_dots(axes[2], zero_shot_ratios(df), limits.get("zero-shot"))
    axes[2].set_title("zero-shot: frozen, every unseen test task", fontsize=10)
    legend_below(axes[0].figure, axes, ncol=5)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/teachers_<reading>.png from results_dir/teachers.csv, with the search's limits from
    search.csv where it exists."""
    df = read_curricula(results_dir, "teachers")
    found = search_limits(results_dir)
    used = effective_window(df.loc[df["experiment"] == "interpolation", "episode"].nunique())

    def draw(part: pd.DataFrame, reading: str):
        limits = {e: found[(reading, scope_of(e))] for e in ("interpolation", "extrapolation", "zero-shot")
                  if (reading, scope_of(e)) in found}
        fig = plot(part, limits=limits)[0].figure
        fig.suptitle(f"Teachers study \u2014 {READING_TITLES.get(reading, reading)}; seeds "
                     f"{seeds_text(df['seed'])}; below 1: cheaper than target-only\ncurves: mean over seeds of "
                     f"trailing {used}-episode averages, each y-axis clipped to full {used}-episode windows; dots: 95% "
                     "percentile bootstrap over seeds", fontsize=10.5, y=1.04)
        return fig

    return save_per_reading(df, figures_dir, "teachers", draw)


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
