"""The teachers study: each learned teacher's smoothed cost over the paired target-only cost on interpolation and on
extrapolation's test phase, with its 95% bootstrap band over seeds, and its frozen zero-shot ratio on the unseen test
tasks, one PNG per reading, from teachers.csv (the study runs the paper's teacher and the natural curriculum on its
own seeds), with the search's rooms-level limit at the cap from search.csv, where it exists, in every panel: over
every task beside interpolation, on the test pair beside the test phase and zero-shot.

Twelve curves in one panel cannot be told apart, so the curves are small multiples: one row of panels per teacher
(`families`: its blind form solid, its forms handed a prior, ``+symmetry``, ``+model``, ``+map``, dashed, in its
colour, `figures.style.COLORS`), each beside the natural curriculum, on a y-axis shared down each column; the
zero-shot dots of every teacher sit below, a form with a prior an open dot.

A teacher of one's own, run alone on the study's seeds (``python replicate.py --teacher FILE.py:FACTORY --only
teachers --out RUN``), is drawn as one more row beside the committed teachers, its rows checked to pair with the
study's first (`curgen.analysis.added.joined`), in a colour of `figures.style.SPARE_COLORS`:

    python -m figures.teachers --add RUN/results     # RUN/figures/teachers_<reading>.png
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib.lines import Line2D

from curgen.analysis.added import joined
from curgen.analysis.curves import effective_window, full_windows, smoothed_ratio_band
from curgen.analysis.labels import base_name, has_prior
from curgen.analysis.limits import ROOMS_REFERENCE, limit_values, scope_of, search_limits
from curgen.analysis.selection import measured, ratios_by
from curgen.analysis.stats import Interval
from curgen.checks import OneLineParser
from figures.style import (
    COLORS,
    FONT,
    LIMIT_SHORT,
    SMALL_FONT,
    SMOOTHING,
    TARGET_ONLY,
    clip_early,
    color,
    draw_limit,
    legend_below,
    line_style,
    plot_ratio_dots,
    plt,
    save_per_reading,
    target_only_line,
)

READS: tuple[str, ...] = ("teachers", "search")
"""Experiments whose CSVs `main` reads, in run order (search where present)."""

NATURAL = "natural"
"""The curriculum drawn in every row, beside each teacher: what a designed curriculum reaches on the same seeds."""
RUNS = {"interpolation": "interpolation", "extrapolation": "extrapolation: test phase"}
"""The learning runs, one column each, and their column titles."""
WIDTH = 8.0
"""The figure's width in inches: a little wider than paper.md's column (`figures.style.EMBED_WIDTH`), which shows
it at the column's width."""
ROW_HEIGHT = 1.35
"""Inches per row of curve panels."""


def zero_shot_ratios(df: pd.DataFrame) -> pd.DataFrame:
    """Per curriculum of one reading's zero-shot rows (their frozen episodes, `measured`): teacher, ratio, low,
    high, in the order the teachers first appear (`ratios_by`)."""
    return ratios_by(measured(df[df["experiment"] == "zero-shot"], "zero-shot"), ["teacher"])


def families(teachers) -> dict[str, list[str]]:
    """The teachers of one row each: base name (`base_name`) -> its forms, both in order of first appearance, the
    natural curriculum left out (it is drawn in every row)."""
    found: dict[str, list[str]] = {}
    for teacher in dict.fromkeys(teachers):
        if teacher != NATURAL:
            found.setdefault(base_name(teacher), []).append(teacher)
    return found


def family_title(forms: list[str]) -> str:
    """A row's title: each form with how it is drawn where the row has both kinds, 'tscl (solid), tscl+symmetry+
    model (dashed)'; a lone form with a prior says it is dashed."""
    if len(forms) == 1 and not has_prior(forms[0]):
        return forms[0]
    return ", ".join(f"{form} ({'dashed' if has_prior(form) else 'solid'})" for form in forms)


DOTS_HEIGHT = 2.0
"""Inches of the zero-shot panel."""


def layout(n_rows: int):
    """A figure of ``n_rows`` rows of two curve panels (`RUNS`), a y-axis shared down each column, over one panel
    of zero-shot dots; returns (curve axes, an (n_rows, 2) array, dots axis)."""
    fig = plt.figure(figsize=(WIDTH, ROW_HEIGHT * n_rows + DOTS_HEIGHT + 1.2))
    # About an inch between the curves and the dots, for the x-axis label and the dots' title: hspace is a
    # fraction of the mean height of the two parts.
    outer = fig.add_gridspec(2, 1, height_ratios=(ROW_HEIGHT * n_rows, DOTS_HEIGHT),
                             hspace=2.0 / (ROW_HEIGHT * n_rows + DOTS_HEIGHT))
    grid = outer[0].subgridspec(n_rows, 2, hspace=0.5, wspace=0.2)
    curves = np.empty((n_rows, 2), dtype=object)
    for column in range(2):
        for row in range(n_rows):
            curves[row, column] = fig.add_subplot(grid[row, column], sharex=curves[0, column] if row else None,
                                                  sharey=curves[0, column] if row else None)
    return curves, fig.add_subplot(outer[1])


def plot_run(axes, df: pd.DataFrame, experiment: str, groups: dict[str, list[str]], window: int,
             limit: Interval | None) -> int:
    """One column of curve panels (``axes``, one per family of ``groups``) for one learning run: each form's
    smoothed ratio to target-only with its band over seeds (`smoothed_ratio_band`), the natural curriculum's
    beside it, the line at 1 and the search's ``limit`` (its value in the column's title); the shared y-axis
    clipped to the averages over full windows (`clip_early`), the caption saying so: a note in panels this small
    would hide the curves. Returns the window used."""
    rows = measured(df[df["experiment"] == experiment], experiment)
    styles = line_style(dict.fromkeys(rows["teacher"]))
    curves, used = {}, window
    for teacher in dict.fromkeys(rows["teacher"]):
        part = rows[rows["teacher"] == teacher]
        used = effective_window(part["episode"].nunique(), window)
        episodes, ratio, low, high = smoothed_ratio_band(part, used)
        curves[teacher] = (teacher, episodes, ratio, low, high, full_windows(len(episodes), used))
    for ax, forms in zip(axes, groups.values(), strict=True):
        shown = [form for form in forms if form in curves] + ([NATURAL] if NATURAL in curves else [])
        for name in shown:
            _, episodes, ratio, low, high, _ = curves[name]
            reference = name == NATURAL
            ax.fill_between(episodes, low, high, color=color(name), alpha=0.12 if reference else 0.22, linewidth=0)
            ax.plot(episodes, ratio, linewidth=1.0 if reference else 1.4, **styles[name])
        target_only_line(ax, "_target-only")
        if limit is not None:
            draw_limit(ax, limit, value_label=False, label=f"_{LIMIT_SHORT}", on_top=True)
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=SMALL_FONT)
    clip_early(axes[0], list(curves.values()), keep=(1.0, *limit_values(limit)))
    axes[-1].set_xlabel("CMDP episode", fontsize=FONT)
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    return used


def legend_entries() -> dict[str, Line2D]:
    """The legend's entries, label -> handle: what a line's style says, the same in every row."""
    grey = "0.35"
    return {"blind form": Line2D([], [], color=grey, linewidth=1.4),
            "form handed a prior": Line2D([], [], color=grey, linewidth=1.4, linestyle="--"),
            "natural curriculum": Line2D([], [], color=color(NATURAL), linewidth=1.0),
            "target-only": Line2D([], [], color=COLORS[TARGET_ONLY], linewidth=1.0),
            LIMIT_SHORT: Line2D([], [], color=COLORS[ROOMS_REFERENCE], linewidth=2.2, linestyle="-.")}


def plot(df: pd.DataFrame, axes=None, window: int = SMOOTHING, limits: dict[str, Interval] | None = None):
    """The panels of one reading's rows: a row per teacher (`families`), its ratio curves on interpolation and on
    extrapolation's test phase (`plot_run`), and below, each curriculum's zero-shot ratio with its 95% interval
    (`plot_ratio_dots`), with one legend of the line styles (`legend_entries`) under them; each column's header
    names its run, the reading and the search's limit; ``limits``: experiment -> the search's limit for its
    targets, drawn in its panels. ``axes``: (curve axes
    (n_families, 2), dots axis), as `layout` makes them. Returns (curve axes, dots axis)."""
    reading = str(df["reading"].iloc[0])
    groups = families(df.loc[df["experiment"] != "zero-shot", "teacher"])
    curve_axes, dot_ax = layout(len(groups)) if axes is None else axes
    limits = limits or {}
    for column, (experiment, title) in enumerate(RUNS.items()):
        limit = limits.get(experiment)
        plot_run(curve_axes[:, column], df, experiment, groups, window, limit)
        below = f"{reading} reading" + ("" if limit is None else f", {LIMIT_SHORT} {limit.estimate:.2f}")
        header = curve_axes[0, column].annotate(below, xy=(0.5, 1), xycoords="axes fraction", xytext=(0, 17),
                                                textcoords="offset points", ha="center", va="bottom",
                                                fontsize=SMALL_FONT)
        curve_axes[0, column].annotate(title, xy=(0.5, 1), xycoords=header, xytext=(0, 2),
                                       textcoords="offset points", ha="center", va="bottom", fontsize=FONT + 0.5,
                                       fontweight="bold")
    for ax, forms in zip(curve_axes[:, 0], groups.values(), strict=True):
        ax.set_title(family_title(forms), loc="left", fontsize=FONT, color=color(forms[0]), pad=3)
    curve_axes[len(groups) // 2, 0].set_ylabel("cost / paired target-only cost", fontsize=FONT)
    plot_ratio_dots(dot_ax, zero_shot_ratios(df), limits.get("zero-shot"))
    dot_ax.set_xticks(dot_ax.get_xticks(), dot_ax.get_xticklabels(), rotation=35, ha="right", fontsize=SMALL_FONT)
    dot_ax.tick_params(axis="y", labelsize=SMALL_FONT)
    dot_ax.set_ylabel("zero-shot cost /\ntarget-only cost", fontsize=FONT)
    dot_ax.set_title("zero-shot: frozen, on every unseen test task (open dot: a form handed a prior)",
                     fontsize=FONT, pad=4)
    legend_below(dot_ax.figure, [*curve_axes.ravel(), dot_ax], ncol=3, fontsize=FONT, entries=legend_entries())
    return curve_axes, dot_ax


def main(results_dir: Path, figures_dir: Path, *, added: Path | None = None) -> list[Path]:
    """Draw figures_dir/teachers_<reading>.png from results_dir/teachers.csv, with the search's limits from
    search.csv where it exists; ``added``: a results folder whose teachers.csv holds teachers of one's own run
    alone on the study's seeds, drawn beside the study's (`curgen.analysis.added.joined`: ValueError where their
    rows do not pair with the study's)."""
    study = joined(results_dir, added)
    found = search_limits(results_dir, ROOMS_REFERENCE)

    def draw(part: pd.DataFrame, reading: str):
        limits = {e: found[(reading, scope_of(e))] for e in (*RUNS, "zero-shot") if (reading, scope_of(e)) in found}
        return plot(part, limits=limits)[1].figure

    return save_per_reading(study.rows, figures_dir, "teachers", draw)


RESULTS = Path(__file__).resolve().parents[1] / "results"
"""The committed results, beside the figures package."""


def cli(argv: list[str] | None = None) -> int:
    """``python -m figures.teachers [RESULTS [FIGURES]] [--add DIR]``: draw the figure from RESULTS (default: the
    committed results/) into FIGURES (default: DIR/../figures with --add); a problem is one line, exit 2."""
    parser = OneLineParser(label="figures.teachers", prog="python -m figures.teachers",
                           description="Draw the teachers study's figure, teachers_<reading>.png, with a teacher of "
                                       "your own beside the study's.")
    parser.add_argument("results", type=Path, nargs="?", default=RESULTS, help="folder of the study's CSVs "
                        "(default: the committed results/, only read)")
    parser.add_argument("figures", type=Path, nargs="?", help="folder of the PNGs (default with --add: "
                        "DIR/../figures, e.g. my-run/figures)")
    parser.add_argument("--add", type=Path, metavar="DIR",
                        help="a results folder of a teacher of your own run alone on the teachers study's seeds "
                             "(python replicate.py --teacher FILE.py:FACTORY --only teachers --out RUN: "
                             "RUN/results), drawn as one more row beside the study's teachers; its table: "
                             "python -m curgen.report teachers --add DIR")
    args = parser.parse_args(argv)
    if args.figures is None and args.add is None:
        parser.error("give FIGURES, or --add DIR to draw into DIR/../figures")
    figures_dir = args.figures if args.figures is not None else args.add.parent / "figures"
    try:
        paths = main(args.results, figures_dir, added=args.add)
    except ValueError as error:  # ResultsError included: a file missing or damaged, or rows that do not pair
        parser.error(str(error))
    for path in paths:
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(cli())
