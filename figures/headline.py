"""The headline figure: what the replication finds, in one PNG, from the CSVs alone.

Left, one panel per reading: Figure 1(b)'s run (interpolation: every CMDP episode a new target task), each
curriculum's smoothed cost over its paired target-only cost (`curgen.analysis.curves.smoothed_ratio_band`), for
the paper's DQN teacher (interpolation.csv) and the natural curriculum on the same targets and student seeds
(natural.csv), with the line at 1 (target-only), the search's rooms-level limit at the cap over every task
(search.csv, where it exists) and the paper's claim, that its teacher passes the baseline after about 300 tasks.
Right, beside each: the zero-shot ratio on the unseen test tasks, with its 95% interval over seeds, of the same two
curricula (zero-shot.csv) and of the teachers study's best frozen teacher (teachers.csv, where it exists; on its own
seeds), with the search's limit on the test pair; and the same three again as the preregistered rerun ran them on
fresh seeds (representation.csv, where it exists: the goal-reward reading), the seeds the headline table's
zero-shot column takes. That best teacher, the study's frozen teacher of lowest zero-shot ratio (`best_teacher`:
`curgen.analysis.headline.best_frozen`, the rule the headline table picks its best teachers by), is drawn in the
interpolation panel too: its own interpolation run from teachers.csv, on the study's seeds.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from curgen.analysis import limits, representation
from curgen.analysis.curves import effective_window, full_windows, smoothed_ratio_band
from curgen.analysis.headline import best_frozen
from curgen.analysis.labels import seeds_text
from curgen.analysis.limits import ROOMS_REFERENCE, limit_values, search_limits
from curgen.analysis.selection import measured, on_seeds, paired_ratio, summed_ratio
from curgen.analysis.stats import SMOOTHING, Interval
from curgen.results import csv_path, load
from figures.style import (
    COLORS,
    CURVE_LABELS,
    FONT,
    READING_TITLES,
    SMALL_FONT,
    clip_early,
    color,
    draw_limit,
    legend_below,
    line_style,
    mark_clipped,
    plot_ratio_dots,
    plt,
    save,
    target_only_line,
)

READS: tuple[str, ...] = ("natural", "interpolation", "zero-shot", "teachers", "search", "representation")
"""Experiments whose CSVs `main` reads, in run order (teachers, search and representation where present)."""
BEST_GROUP = "best of the\nteachers study"
FRESH_GROUP = "rerun on\nfresh seeds"
"""The dot groups beside the main runs', each named above its dots with its seeds."""

PAPER_CROSSING = 300
"""Narvekar & Stone (2020), Figure 1(b): the teacher's curriculum cost passes the target-only baseline "after
having seen 300 tasks"."""
PAPER_CROSSING_LABEL = f"paper: passes the baseline after {PAPER_CROSSING} tasks"
NATURAL = "natural"
MARGIN_CHARS = 12
"""The longest name written on one line in the margin right of the curves (`margin_name`)."""
SHORT_NAMES = {"paper": "paper's DQN"}
"""A curve's or a dot's name on the panel, where it is not the curriculum's."""
BEST_LABEL = "teachers study's best (zero-shot): {name}"
"""The legend's name of the study's best teacher's curve (`best_curve`), before its seeds."""


def figsize(n_readings: int) -> tuple[float, float]:
    """A page's width (`figures.style.PAGE_WIDTH` once its empty margins are trimmed), and a row of panels per
    reading with room for the legend under them."""
    return (12.8, 3.4 * n_readings + 0.9)


GRID = {"width_ratios": (1.9, 1.4), "hspace": 0.95, "wspace": 0.2}


def curves(interpolation: pd.DataFrame, natural: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """(curriculum, rows) of the interpolation run: its learned teacher's rows, then the natural curriculum's on
    the teacher's seeds (same targets, same student seeds), where there are any."""
    teacher = str(interpolation["teacher"].iloc[0])
    natural = on_seeds(measured(natural[natural["experiment"] == "interpolation"], "interpolation"), interpolation)
    return [(teacher, measured(interpolation, "interpolation")), *([(NATURAL, natural)] if len(natural) else [])]


def best_curve(study: pd.DataFrame, best: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """(curriculum, rows) of the interpolation run of the study's best teacher: the interpolation rows of
    teachers.csv's rows ``study`` (one reading) whose teacher is that of ``best`` (`best_teacher`'s zero-shot rows),
    on the study's own seeds; [] when there is no best teacher or it has no interpolation run."""
    if best.empty:
        return []
    name = str(best["teacher"].iloc[0])
    rows = measured(study[(study["experiment"] == "interpolation") & (study["teacher"] == name)], "interpolation")
    return [(name, rows)] if len(rows) else []


def best_teacher(study: pd.DataFrame) -> tuple[pd.DataFrame, list[str]]:
    """The zero-shot episodes of the teachers study's best frozen teacher (`curgen.analysis.headline.best_frozen`:
    the lowest ratio, the first in the CSV's order among equals), from the rows of one reading of teachers.csv,
    and the teachers whose ratio ties with it (a teacher that always picks target-only has exactly 1); (empty
    rows, []) if it has none."""
    best = best_frozen(study)
    if best is None:
        return study.iloc[:0], []
    rows = study[(study["experiment"] == "zero-shot") & (study["teacher"] == best.teacher)]
    return measured(rows, "zero-shot"), best.tied


def zero_shot_table(main_runs: pd.DataFrame, best: pd.DataFrame, teacher: str,
                    fresh: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per dot (group, teacher, ratio, low, high) of one reading: ``teacher`` and the natural curriculum
    from zero-shot.csv's frozen episodes (``main_runs``), then the study's ``best``, then those three as the rerun
    ran them (``fresh``, representation.csv's rows of the reading; None or none of theirs: no such group), each
    group named by its seeds, since a comparison across groups is across seeds."""
    frozen = measured(main_runs, "zero-shot")
    parts = [("main runs", frozen[frozen["teacher"] == name], paired_ratio) for name in (teacher, NATURAL)]
    parts += [(BEST_GROUP, best, paired_ratio)]
    if fresh is not None and len(fresh):  # the rerun's rows each sum a frozen run's test tasks
        rerun = representation.taken_rows(fresh, "zero-shot")
        names = [teacher, NATURAL, *([str(best["teacher"].iloc[0])] if len(best) else [])]
        parts += [(FRESH_GROUP, rerun[(rerun["teacher"] == name).to_numpy()], summed_ratio) for name in names]
    rows = []
    for group, part, ratio_of in parts:
        if part.empty:
            continue
        estimate, low, high = ratio_of(part)
        rows.append({"group": f"{group}\nseeds {seeds_text(part['seed'])}", "teacher": str(part["teacher"].iloc[0]),
                     "ratio": estimate, "low": low, "high": high})
    return pd.DataFrame(rows, columns=["group", "teacher", "ratio", "low", "high"])


def name_curves(ax, drawn, limit: Interval | None = None, gap: float = 0.065):
    """Name each curve in a margin right of its end, at its last value, and the search's ``limit`` beside its line,
    the names pushed at least ``gap`` of the y-range apart per line of text: the panel then reads without the
    legend, and no name sits on a curve or on another."""
    low, high = ax.get_ylim()
    margin = 0.04 * (high - low)
    # A short run's last value may be one the y-axis leaves out: its name stays in the panel.
    names = [(float(ratio[-1]), margin_name(name), color(name), "bold") for name, _, ratio, *_ in drawn]
    if limit is not None:
        names.append((limit.estimate, f"limit {limit.estimate:.2f}", COLORS[limits.ROOMS_REFERENCE], "normal"))
    ends = sorted((min(max(value, low + margin), high - margin), *rest) for value, *rest in names)
    placed: list[float] = []
    for i, (value, text, *_) in enumerate(ends):
        lines = (ends[i - 1][1].count("\n") + text.count("\n")) / 2 + 1 if i else 1
        placed.append(max(value, placed[-1] + lines * gap * (high - low)) if placed else value)
    shift = max(0.0, placed[-1] - (high - margin)) if placed else 0.0
    first = min(float(episodes[0]) for _, episodes, *_ in drawn)
    last = max(float(episodes[-1]) for _, episodes, *_ in drawn)
    ax.set_xlim(right=last + 0.19 * max(last - first, 1.0))
    for (_, text, shade, weight), y in zip(ends, placed, strict=True):
        ax.annotate(text, xy=(last, y - shift), xytext=(6, 0), textcoords="offset points", ha="left",
                    va="center", fontsize=SMALL_FONT, fontweight=weight, color=shade)


def margin_name(name: str) -> str:
    """A curve's name in the margin right of it: `SHORT_NAMES`, and a long name broken after its first '+'
    ('factored+symmetry+map' -> 'factored+' over 'symmetry+map'), so that it stays in the margin."""
    name = SHORT_NAMES.get(name, name)
    return name.replace("+", "+\n", 1) if len(name) > MARGIN_CHARS else name


def plot_curves(ax, runs: list[tuple[str, pd.DataFrame]], limit: Interval | None = None, window: int = SMOOTHING):
    """The ratio panel of one reading: each run's (`curves`, then `best_curve`) smoothed ratio to target-only with
    its band over seeds, the line at 1, the search's ``limit`` and the paper's crossing; the y-axis clipped to the
    averages over full windows, and the panel saying what that leaves out. A curriculum CURVE_LABELS does not name
    is the study's best (`BEST_LABEL`), dashed where it is handed a prior."""
    drawn, used = [], window
    styles = line_style(name for name, _ in runs)
    for name, rows in runs:
        used = effective_window(rows["episode"].nunique(), window)
        episodes, ratio, low, high = smoothed_ratio_band(rows, used)
        label = f"{CURVE_LABELS.get(name) or BEST_LABEL.format(name=name)}, seeds {seeds_text(rows['seed'])}"
        ax.fill_between(episodes, low, high, color=color(name), alpha=0.2, linewidth=0)
        ax.plot(episodes, ratio, linewidth=1.6, label=label, **styles[name])
        drawn.append((name, episodes, ratio, low, high, full_windows(len(episodes), used)))
    target_only_line(ax)
    first = min(int(episodes[0]) for _, episodes, *_ in drawn)
    last = max(int(episodes[-1]) for _, episodes, *_ in drawn)
    if limit is not None:
        # Over the episodes only, and named in the margin beyond with the curves (`name_curves`).
        draw_limit(ax, limit, (first, last), value_label=False)
    if PAPER_CROSSING <= last:  # a short (quick) run does not reach it: the mark would only stretch the x-axis
        ax.axvline(PAPER_CROSSING, color=COLORS["paper"], linestyle=":", linewidth=1.5, zorder=1.7)
        # Above the panel, as Figure 1(c)'s boundary is labelled: inside, it would sit on the curves or the limit.
        ax.annotate(f"\u2193 {PAPER_CROSSING_LABEL}", xy=(PAPER_CROSSING, 1), xycoords=("data", "axes fraction"),
                    xytext=(-4, 2), textcoords="offset points", ha="left", va="bottom", fontsize=SMALL_FONT,
                    color=COLORS["paper"])
    clipped = clip_early(ax, drawn, keep=(1.0, *limit_values(limit)))
    name_curves(ax, drawn, limit)
    mark_clipped(ax, clipped, used, "{:.2f}")
    ax.set_ylabel("cost / paired target-only cost")
    ax.tick_params(labelsize=SMALL_FONT)
    ax.grid(alpha=0.3)


def plot_zero_shot(ax, reading: str, main_runs: pd.DataFrame, teacher: str, best: pd.DataFrame,
                   tied: list[str], limit: Interval | None = None, fresh: pd.DataFrame | None = None):
    """The zero-shot panel of one reading: ``teacher`` and the natural curriculum (zero-shot.csv's rows
    ``main_runs``), the best of the teachers study (`best_teacher`'s ``best`` and ``tied``; empty: not drawn) and
    the three rerun on fresh seeds (``fresh``, `zero_shot_table`) as dots with their intervals on an axis centred
    on 1, with the search's ``limit`` on the test pair."""
    table = zero_shot_table(main_runs, best, teacher, fresh)
    if len(table):
        plot_ratio_dots(ax, table, limit)
        names = [SHORT_NAMES.get(name, name) for name in table["teacher"]]  # slanted: the slots are narrow
        if tied:  # the pick among equals is the CSV's order: say so rather than let one name stand for them all
            at = [i for i, group in enumerate(table["group"]) if group.startswith(BEST_GROUP)][0]
            names[at] += f"\n(tied with {len(tied)} other{'s' if len(tied) > 1 else ''})"
        ax.set_xticks(ax.get_xticks(), names, rotation=30, ha="right", rotation_mode="anchor", fontsize=SMALL_FONT)
    ax.tick_params(axis="y", labelsize=SMALL_FONT)
    ax.set_ylabel("zero-shot cost / target-only cost")
    tasks = sorted({measured(rows, "zero-shot")["task"].nunique() for rows in (main_runs, best) if len(rows)})
    ax.set_title(f"{reading} reading: zero-shot, {' or '.join(map(str, tasks))} unseen test tasks", fontsize=FONT,
                 pad=44)


def plot(df: pd.DataFrame, axes=None, natural: pd.DataFrame | None = None, zero_shot: pd.DataFrame | None = None,
         study: pd.DataFrame | None = None, found: dict[tuple[str, str], Interval] | None = None,
         fresh: pd.DataFrame | None = None):
    """The headline's panels, (curves, dots) for each reading of ``df`` (interpolation.csv's rows), on ``axes`` of
    shape (n_readings, 2), with one legend under them: ``natural``, ``zero_shot``, ``study`` and
    ``fresh`` are natural.csv's, zero-shot.csv's, teachers.csv's and representation.csv's rows (None: not drawn),
    ``found`` the search's limits (`search_limits`). Returns the axes."""
    readings = list(dict.fromkeys(df["reading"]))
    if axes is None:
        _, axes = plt.subplots(len(readings), 2, figsize=figsize(len(readings)), squeeze=False, gridspec_kw=GRID)
    empty = df.iloc[:0]
    natural, zero_shot = (empty if rows is None else rows for rows in (natural, zero_shot))
    found = found or {}
    for (curve_ax, dot_ax), reading in zip(axes, readings, strict=True):
        part = df[df["reading"] == reading]
        teacher = str(part["teacher"].iloc[0])
        # The study's best is picked once, on its frozen episodes, and drawn in both panels.
        in_study = None if study is None else study[study["reading"] == reading]
        best, tied = (empty, []) if in_study is None else best_teacher(in_study)
        runs = curves(part, natural[natural["reading"] == reading])
        if in_study is not None:
            runs += best_curve(in_study, best)
        plot_curves(curve_ax, runs, found.get((reading, "all")))
        curve_ax.set_title(f"{READING_TITLES.get(reading, reading)}: interpolation", fontsize=FONT, pad=16)
        plot_zero_shot(dot_ax, reading, zero_shot[zero_shot["reading"] == reading], teacher, best, tied,
                       found.get((reading, "test")), None if fresh is None else fresh[fresh["reading"] == reading])
    axes[-1][0].set_xlabel("CMDP episode (target tasks seen)")
    legend_below(axes[0][0].figure, list(np.ravel(axes)), ncol=2)
    return axes


def main(results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw figures_dir/headline.png from results_dir's natural.csv, interpolation.csv and zero-shot.csv, and
    teachers.csv, search.csv and representation.csv where they exist."""
    results_dir = Path(results_dir)
    natural = load(results_dir, "natural")
    df = load(results_dir, "interpolation")
    zero_shot = load(results_dir, "zero-shot")
    study = load(results_dir, "teachers") if csv_path(results_dir, "teachers").exists() else None
    fresh = load(results_dir, "representation") if csv_path(results_dir, "representation").exists() else None
    found = search_limits(results_dir, ROOMS_REFERENCE)
    n_readings = df["reading"].nunique()
    fig, axes = plt.subplots(n_readings, 2, figsize=figsize(n_readings), squeeze=False, gridspec_kw=GRID)
    plot(df, axes, natural, zero_shot, study, found, fresh)
    return save(fig, Path(figures_dir) / "headline.png")


if __name__ == "__main__":
    main(Path(sys.argv[1]), Path(sys.argv[2]))
