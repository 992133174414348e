"""What the figures share, the look alone: how a PNG is saved reproducibly, the one colour and line style of each
curriculum (`COLORS`, `line_style`), the search's limit drawn beside a teacher's ratio (`draw_limit`), and the
drawing of the CMDP learning curves of Figure 1(b), 1(c) and the studies, their bands, legends and clipping.

What is drawn comes from `curgen.analysis`: the smoothed curves and their bootstrap bands over seeds
(`curgen.analysis.curves`), the search's limits (`curgen.analysis.limits.search_limits`), the curricula beside a
teacher (`curgen.analysis.selection.companions`), the priors a label names (`curgen.analysis.labels`). A trailing
average over a run's first episodes averages fewer of them, and one seed's first task can swing it far; so a
panel's y-axis is set by the averages over full windows (`clip_early`), and the panel says what that leaves out
(`mark_clipped`).

paper.md shows every figure on a line of its own, at most `EMBED_WIDTH` pixels wide: a figure is drawn at most
`PAGE_WIDTH` wide with no text under `SMALL_FONT`, so that its text stays `MIN_TEXT_PX` high there, and what a
caption says (seeds, smoothing, what a band or bar is) is paper.md's, not the PNG's.

Every figure module has ``plot(df, ax or axes)``, which draws on given or new axes and returns them, and
``main(results_dir, figures_dir) -> list[Path]``, which reads the CSVs it needs from results_dir and writes its
PNGs; none imports another figure module or the report: what they share is here.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # no screen here, and figures must draw identically everywhere

import io  # noqa: E402
import zlib  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from curgen import catalog  # noqa: E402
from curgen.analysis import limits  # noqa: E402
from curgen.analysis.curves import (  # noqa: E402
    effective_window,
    full_windows,
    ratio_curve,
    smoothed_band,
    smoothed_ratio_band,
    split_index,
)
from curgen.analysis.labels import base_name, has_prior  # noqa: E402
from curgen.analysis.limits import limit_values, search_limits  # noqa: E402
from curgen.analysis.selection import companions, measured  # noqa: E402
from curgen.analysis.stats import SMOOTHING, Interval  # noqa: E402
from curgen.results import load, write_atomic  # noqa: E402

READING_TITLES = {"literal": "literal reading (goal reward 0)", "goal-reward": "goal-reward reading (+10 at goal)"}

# --- where the figures are read: paper.md, on GitHub ---

EMBED_WIDTH = 830
"""Pixels: GitHub shows a markdown image on a line of its own at most as wide as its content column, about 830 px;
paper.md embeds every figure so, one per row, and a narrower PNG at its own width."""
MIN_TEXT_PX = 9.0
"""The smallest text a figure may hold, in pixels high as paper.md shows it (`embedded_px`)."""
DPI = 120
"""Pixels per inch of every PNG (`save`)."""
PAGE_WIDTH = 11.0
"""Inches: the widest a figure may be, the tight box of what it draws (`save`), and at least EMBED_WIDTH / DPI
(about 7 inches), so that GitHub shows it at the column's full width; shown so, its text is shrunk by EMBED_WIDTH
/ (PAGE_WIDTH * DPI) at most, SMALL_FONT to about 9.4 px."""
SMALL_FONT = 9.0
"""Points: the smallest text of a figure (ticks, notes, a limit's value, a legend of many entries)."""
FONT = 10.0
"""Points: axis labels, legends and panel titles (matplotlib's default size)."""


def embedded_px(fontsize: float, png_width: int, dpi: float = DPI) -> float:
    """The height in pixels of text of ``fontsize`` points in a PNG ``png_width`` pixels wide drawn at ``dpi``,
    as paper.md shows it: shrunk to EMBED_WIDTH when wider, at its own size when not."""
    return fontsize * dpi / 72 * min(1.0, EMBED_WIDTH / png_width)


def save(fig: plt.Figure, path) -> list[Path]:
    """Write a figure as PNG with fixed metadata, so redrawing the same CSV gives the same bytes; returns
    [path], what a figure module's main returns."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=DPI, bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    write_atomic(path, buffer.getvalue())
    return [Path(path)]


def save_per_reading(df, figures_dir, prefix: str, draw) -> list[Path]:
    """For each reading of ``df`` (in order of first appearance), save ``draw(rows of that reading, reading)``,
    a Figure, as figures_dir/<prefix>_<reading>.png; returns the paths."""
    paths = []
    for reading in dict.fromkeys(df["reading"]):
        path = Path(figures_dir) / f"{prefix}_{reading}.png"
        save(draw(df[df["reading"] == reading], reading), path)
        paths.append(path)
    return paths


def only_reading(df: pd.DataFrame) -> str:
    """The one reading of ``df``; raises ValueError if it holds none or several."""
    readings = list(dict.fromkeys(df["reading"]))
    if len(readings) != 1:
        raise ValueError(f"expected the rows of one reading, got {readings}: select one with df[df.reading == ...]")
    return readings[0]


# --- one colour per curriculum, in every figure ---

TARGET_ONLY = "target-only"
COLORS: dict[str, str] = {
    TARGET_ONLY: "#1a1a1a",
    **catalog.COLORS,  # every built-in teacher's, by its plain name
    # The search's curricula, by search.csv's kinds: slate for those measured on every sampled task (rooms-cap is
    # the limit drawn beside the teachers), brown for those on the beam's tasks alone.
    "rooms-only": "#9db4cc",
    "rooms-cap": "#4f7396",
    "best": "#23384f",
    "beam-top-1": "#dcc7a0",
    "long-4": "#b08a52",
    "long-5": "#80602e",
    "long-best": "#4d3512",
}
"""Curriculum (teacher, the target-only baseline, the search's kinds) -> its colour, the same in every figure. A
teacher's forms with a prior share their blind form's colour (`color`). Colours repeat only between curricula
that no figure draws together."""
SPARE_COLORS = ("#800000", "#911eb4", "#42d4f4", "#3cb44b", "#f58231", "#4363d8")
"""Colours of a curriculum COLORS does not name (a teacher given as FILE.py:FACTORY), picked by its name's
checksum, so that it too keeps one colour from figure to figure."""
def color(name: str) -> str:
    """The colour of a curriculum: COLORS of its `base_name`, else one of SPARE_COLORS."""
    base = base_name(name)
    return COLORS.get(base) or SPARE_COLORS[zlib.crc32(base.encode()) % len(SPARE_COLORS)]


def line_style(names) -> dict:
    """Teacher name -> its line's keyword arguments: its `color`, dashed where the label carries a prior."""
    return {name: {"color": color(name), "linestyle": "--" if has_prior(name) else "-"} for name in names}


def target_only_line(ax, label: str = "target-only baseline (ratio 1)"):
    """The line at ratio 1 of a ratio panel, in the target-only baseline's colour."""
    ax.axhline(1.0, color=COLORS[TARGET_ONLY], linewidth=1.0, zorder=1.5, label=label)


# --- the search's limit, drawn wherever a teacher's ratio is ---

LIMIT_LABEL = "search's limit: best curriculum per room pair, \u2264 5 sources"
"""The legend's name of the search's rooms-level limit at the cap (paper.md's name for it, which its captions
give)."""


def draw_limit(ax, interval: Interval, span: tuple[float, float] | None = None, value_label: bool = True,
               label: str = LIMIT_LABEL, on_top: bool = False):
    """The search's limit on ``ax``: a dash-dot line at its estimate over its interval's band, across the panel
    or over the x range ``span``, its value written at its right end (it can sit on the line at 1) unless
    ``value_label`` is False (a panel that names its lines in a margin of its own); ``label``: its legend entry.
    ``on_top``: for a panel shown small, the line drawn thicker and above the curves and the line at 1 (which it
    can sit on), its value larger and right of the panel."""
    c = COLORS[limits.ROOMS_REFERENCE]
    width, z = (2.2, 2.6) if on_top else (1.3, 1.6)
    if span is None:
        ax.axhspan(interval.low, interval.high, color=c, alpha=0.18, linewidth=0, zorder=1)
        ax.axhline(interval.estimate, color=c, linestyle="-.", linewidth=width, zorder=z, label=label)
    else:
        ax.fill_between(span, interval.low, interval.high, color=c, alpha=0.18, linewidth=0, zorder=1)
        ax.plot(span, [interval.estimate] * 2, color=c, linestyle="-.", linewidth=width, zorder=z, label=label)
    if value_label and on_top:  # right of the panel, where no curve, line or tick can sit on it
        ax.annotate(f"limit\n{interval.estimate:.2f}", xy=(1, interval.estimate), xycoords=("axes fraction", "data"),
                    xytext=(4, 0), textcoords="offset points", ha="left", va="center", fontsize=SMALL_FONT,
                    color=c, fontweight="bold", linespacing=0.95, annotation_clip=False)
    elif value_label:
        ax.annotate(f"limit {interval.estimate:.2f}", xy=(1, interval.estimate), xycoords=("axes fraction", "data"),
                    xytext=(-3, -3), textcoords="offset points", ha="right", va="top", fontsize=SMALL_FONT, color=c,
                    zorder=5)


# --- the smoothed curves ---

def clip_early(ax, curves, bottom: float | None = None, keep=(), pad: float = 0.06) -> list[tuple[str, int, float]]:
    """Set ``ax``'s y-range to what ``curves`` reach where their averages span full windows (and to the values
    ``keep``: 1, a limit), so that the first episodes of a run, averaged over fewer, do not set it; ``bottom``
    fixes the lower end. ``curves``: (label, episodes, mean, low, high, full) with full from `full_windows`
    (low and high may be the mean itself). Returns (label, episode, value) of each curve whose line or band
    leaves that range before its windows fill, at its most extreme point, farthest out first, for the text that
    says so (`mark_clipped`); when there is one, the range leaves room at its top for that text."""
    settled = [np.concatenate([low[full], high[full]]) for _, _, _, low, high, full in curves if full.any()]
    values = np.concatenate([*settled, np.asarray(keep, dtype=np.float64)])
    values = values[np.isfinite(values)]
    lo, hi = (float(values.min()), float(values.max())) if len(values) else (0.0, 1.0)
    span = (hi - (lo if bottom is None else bottom)) or abs(hi) or 1.0
    top = hi + pad * span
    floor = lo - pad * span if bottom is None else bottom
    if any(((high > top) | (low < floor)).any() for _, _, _, low, high, _ in curves):
        top += 0.14 * span  # room for the note, above the curves it speaks of
    ax.set_ylim(floor, top)
    clipped = []
    for label, episodes, mean, low, high, _ in curves:
        out_mean = np.maximum(mean - top, floor - mean)
        out_band = np.maximum(high - top, floor - low)
        out = out_mean if (out_mean > 0).any() else out_band
        if (out > 0).any():
            at = int(np.argmax(out))
            side = mean if out is out_mean else (high if high[at] > top else low)
            clipped.append((float(out[at]) / span, label, int(episodes[at]), float(side[at])))
    return [(label, episode, value) for _, label, episode, value in sorted(clipped, key=lambda c: -c[0])]


def mark_clipped(ax, clipped, window: int, fmt: str = "{:,.0f}", compact: bool = False):
    """Say on the panel itself, at its top, that its y-axis leaves out early values (`clip_early`'s), the farthest
    out; ``compact``: in one short line, for a panel with little room above its curves (the caption then says the
    rule)."""
    if not clipped:
        return
    label, episode, value = clipped[0]
    text = (f"\u2191 off the axis: {fmt.format(value)} ({CURVE_NAMES.get(label, label)}, episode {episode})"
            if compact else f"\u2191 y-axis clipped: averages over fewer than {window} episodes\n   reach "
            f"{fmt.format(value)} ({label}, episode {episode})")
    ax.text(0.01, 0.985, text, transform=ax.transAxes, ha="left", va="top",
            fontsize=SMALL_FONT, color="0.2", zorder=5,
            bbox={"facecolor": "white", "edgecolor": "0.7", "alpha": 0.85, "boxstyle": "round,pad=0.2"})


def legend_below(fig, axes, ncol: int = 3, fontsize: float = SMALL_FONT, entries: dict[str, object] | None = None,
                 **options):
    """One legend for ``axes`` (each label once, in order of drawing) under the lowest of them: the panels keep
    their area for the curves. ``entries``: label -> handle, the legend's entries instead of the axes' labels
    (where a line's style, not each curve, is what the legend says); ``options``: more of `Figure.legend`'s."""
    handles: dict[str, object] = {} if entries is None else dict(entries)
    for ax in axes if entries is None else ():
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if not label.startswith("_"):
                handles.setdefault(label, handle)
    renderer = fig.canvas.get_renderer()
    to_figure = fig.transFigure.inverted()
    y = to_figure.transform((0, min(ax.get_tightbbox(renderer).y0 for ax in axes)))[1]
    return fig.legend(list(handles.values()), list(handles), loc="upper center", bbox_to_anchor=(0.5, y - 0.005),
                      ncol=ncol, fontsize=fontsize, frameon=False, **options)


# --- Figure 1(b) and 1(c): cost and ratio against the paired target-only baseline ---

CURVE_LABELS = {"paper": "paper's DQN teacher", "natural": "natural curriculum", "random": "random curriculum",
                TARGET_ONLY: "target-only"}
"""Legend text of the curves of Figure 1(b) and 1(c) (and the headline's), short: the captions say that every curve
runs on the teacher's targets and student seeds."""
CURVE_NAMES = {"paper": "paper's DQN", TARGET_ONLY: "target-only"}
"""A curve's name in a note on a panel of Figure 1(b) or 1(c) (`mark_clipped`), where it is not the curriculum's."""
FIG1_SIZE = (10.5, 4.3)
"""Figure 1(b) and 1(c): the cost panel beside the ratio panel, one row at a page's width (`PAGE_WIDTH`)."""
LIMIT_SHORT = "search's limit"
"""The legend's name of the search's limit where a legend has little room (Figure 1(b), 1(c), the teachers
study); the caption says which limit: `LIMIT_LABEL`."""


def _segments(episodes: np.ndarray, phase_boundary: int | None, label: str):
    """(slice, line width, label) of each drawn part of a curve: the train part thinner and unlabelled."""
    if phase_boundary is None:
        return [(slice(None), 1.6, label)]
    split = split_index(episodes, phase_boundary)
    return [(slice(0, split), 1.0, None), (slice(split, None), 1.6, label)]


def _mark_boundary(ax, phase_boundary: int | None):
    """The dashed line where the test tasks begin, labelled above the panel, clear of curves and legend."""
    if phase_boundary is None:
        return
    # The train phase is shaded rather than its curves lightened: a lightened black (target-only) would read as
    # the random curriculum's grey.
    ax.axvspan(ax.get_xlim()[0], phase_boundary, color="0.93", zorder=0, linewidth=0)
    ax.axvline(phase_boundary, color="black", linestyle="--", linewidth=1)
    ax.annotate("test tasks \u2192", xy=(phase_boundary, 1), xycoords=("data", "axes fraction"),
                xytext=(3, 3), textcoords="offset points", ha="left", va="bottom", fontsize=SMALL_FONT)
    ax.annotate("\u2190 train tasks", xy=(phase_boundary, 1), xycoords=("data", "axes fraction"),
                xytext=(-3, 3), textcoords="offset points", ha="right", va="bottom", fontsize=SMALL_FONT,
                color="0.4")


def _curricula(df: pd.DataFrame, others: dict[str, pd.DataFrame] | None) -> list[tuple[str, pd.DataFrame]]:
    """(name, rows) of the teacher of ``df`` (one teacher's rows) and of each non-empty companion."""
    teacher = str(df["teacher"].iloc[0])
    return [(teacher, df), *((name, rows) for name, rows in (others or {}).items() if len(rows))]


def plot_learning_curves(axes, df: pd.DataFrame, window: int = SMOOTHING, phase_boundary: int | None = None,
                         others: dict[str, pd.DataFrame] | None = None, limit: Interval | None = None):
    """Two panels of the rows of one reading on ``axes`` (cost, ratio), each titled with the reading: the paper's
    view, the teacher's curriculum cost (column ``cost``) and the paired target-only baseline's (``baseline_cost``);
    then each
    curriculum's smoothed cost over its paired target-only cost (`smoothed_ratio_band`; 1 is target-only), with
    the search's ``limit`` where given (over the test phase where there is one: the limit is the test pair's),
    drawn above the line at 1, which it can sit on. Lines are per-seed trailing moving averages over ``window``
    episodes (shrunk by `effective_window` for short runs) averaged over seeds, bands 95% bootstrap over seeds.
    With a ``phase_boundary`` (first test episode) the averages restart there, the train part is drawn lighter
    and a dashed line marks the boundary. ``others``: rows of curricula that are not learned
    (`curgen.analysis.selection.companions`) on the same episodes (same targets and student seeds). Each y-axis is
    clipped to the averages over full windows (`clip_early`), and the panel says so where that leaves values out.
    What it leaves to the caption: the seeds and episodes, the smoothing, the bands and the clipping rule. Returns
    the axes."""
    cost_ax, ratio_ax = axes
    reading = str(df["reading"].iloc[0])
    used = effective_window(df["episode"].nunique(), window)
    curricula = _curricula(df, others)
    cost_curves, ratio_curves = [], []
    for name, rows, column in [(curricula[0][0], df, "cost"), (TARGET_ONLY, df, "baseline_cost"),
                               *((name, rows, "cost") for name, rows in curricula[1:])]:
        episodes, mean, low, high = smoothed_band(rows, column, used, phase_boundary)
        cost_curves.append((name, episodes, mean, low, high, full_windows(len(episodes), used,
                                                                          split_index(episodes, phase_boundary))))
    for name, rows in curricula:
        episodes, ratio, low, high = smoothed_ratio_band(rows, used, phase_boundary)
        ratio_curves.append((name, episodes, ratio, low, high, full_windows(len(episodes), used,
                                                                            split_index(episodes, phase_boundary))))
    for ax, curves in ((cost_ax, cost_curves), (ratio_ax, ratio_curves)):
        for name, episodes, mean, low, high, _ in curves:
            for part, width, label in _segments(episodes, phase_boundary, CURVE_LABELS.get(name, name)):
                ax.fill_between(episodes[part], low[part], high[part], color=color(name), alpha=0.2, linewidth=0)
                ax.plot(episodes[part], mean[part], color=color(name), linewidth=width, label=label)
        _mark_boundary(ax, phase_boundary)
        ax.set_xlabel("CMDP episode", fontsize=FONT)
        ax.tick_params(labelsize=SMALL_FONT)
        ax.grid(alpha=0.3)
    target_only_line(ratio_ax, CURVE_LABELS[TARGET_ONLY])  # one legend entry with the cost panel's curve
    if limit is not None:
        last = int(ratio_curves[0][1][-1])
        draw_limit(ratio_ax, limit, None if phase_boundary is None else (phase_boundary, last), label=LIMIT_SHORT,
                   on_top=True)
    cost_ax.set_ylabel("cost (student steps)", fontsize=FONT)
    ratio_ax.set_ylabel("cost / paired target-only cost", fontsize=FONT)
    pad = 6 if phase_boundary is None else 17  # clear of the boundary's labels above the panel
    cost_ax.set_title(f"{reading} reading: cost, as the paper draws it", fontsize=FONT, pad=pad)
    ratio_ax.set_title(f"{reading} reading: ratio to target-only (below 1: cheaper)", fontsize=FONT, pad=pad)
    mark_clipped(cost_ax, clip_early(cost_ax, cost_curves, bottom=0.0), used, compact=True)
    mark_clipped(ratio_ax, clip_early(ratio_ax, ratio_curves, keep=(1.0, *limit_values(limit))), used, "{:.2f}",
                 compact=True)
    legend_below(cost_ax.figure, axes, ncol=5, fontsize=FONT)
    return axes


def draw_per_reading(results_dir: Path, figures_dir: Path, prefix: str, plot, experiment: str):
    """For each reading of results_dir/<experiment>.csv, ``plot(rows of that reading, others=..., limit=...)`` (its
    axes) saved as figures_dir/<prefix>_<reading>.png, ``others`` being that reading's `companions` and ``limit``
    the search's limit for the experiment's targets (`search_limits`; None without search.csv); returns the
    paths."""
    extra = companions(results_dir, experiment)
    found = search_limits(results_dir, limits.ROOMS_REFERENCE)
    scope = limits.scope_of(experiment)

    def draw(part: pd.DataFrame, reading: str):
        axes = plot(part, others={name: rows[rows["reading"] == reading] for name, rows in extra.items()},
                    limit=found.get((reading, scope)))
        return (axes[0] if isinstance(axes, (list, tuple, np.ndarray)) else axes).figure

    return save_per_reading(load(results_dir, experiment), figures_dir, prefix, draw)


# --- the studies: many teachers' ratios ---

def plot_ratio_curves(df: pd.DataFrame, axes=None, window: int = SMOOTHING, style=None,
                      limits_by_experiment: dict[str, Interval] | None = None, legend: bool = True):
    """Two panels (interpolation, extrapolation test phase) of one reading's rows, each titled with it: each teacher's
    smoothed cost over the paired target-only cost (`ratio_curve`), the paper's teacher drawn thicker, the line
    at 1 and, from ``limits_by_experiment`` (experiment -> Interval), the search's limit for that run's targets;
    returns the axes. Each y-axis is clipped to the averages over full windows (`clip_early`), the panel saying
    so where that leaves values out. ``style``: teacher name -> keyword arguments of its line; default
    `line_style`. ``legend``: one legend under the panels (`legend_below`)."""
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(10.5, 4.2))
    reading = str(df["reading"].iloc[0])
    styles = line_style(dict.fromkeys(df["teacher"]))
    style = style or styles.__getitem__
    for ax, experiment in zip(axes, ("interpolation", "extrapolation"), strict=True):
        rows = measured(df[df["experiment"] == experiment], experiment)
        curves, used = [], window
        for teacher in dict.fromkeys(rows["teacher"]):
            part = rows[rows["teacher"] == teacher]
            used = effective_window(part["episode"].nunique(), window)
            episodes, ratio = ratio_curve(part, used)
            ax.plot(episodes, ratio, linewidth=1.6 if teacher == "paper" else 1.1, label=teacher, **style(teacher))
            curves.append((teacher, episodes, ratio, ratio, ratio, full_windows(len(episodes), used)))
        target_only_line(ax)
        limit = (limits_by_experiment or {}).get(experiment)
        if limit is not None:
            draw_limit(ax, limit)
        mark_clipped(ax, clip_early(ax, curves, keep=(1.0, *limit_values(limit))), used, "{:.2f}")
        phase = ", test phase" if experiment == "extrapolation" else ""
        ax.set_title(f"{experiment}{phase} \u2014 {READING_TITLES.get(reading, reading)}", fontsize=FONT)
        ax.set_xlabel("CMDP episode")
        ax.tick_params(labelsize=SMALL_FONT)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("teacher cost / target-only cost\n(trailing moving averages, mean over seeds)")
    if legend:
        legend_below(axes[0].figure, axes, ncol=4)
    return axes


def plot_ratio_dots(ax, table: pd.DataFrame, limit: Interval | None = None):
    """Dots of each curriculum's ratio to target-only (``table``: teacher, ratio, low, high, and optionally group)
    with their 95% intervals, on a y-axis centred on 1 (the target-only line) so that 1.00 and 1.05 read apart,
    with the search's ``limit`` where given. A form with a prior is an open dot on a dashed bar; groups (in
    order) are set apart by a gap and a line and named above. Returns the Axes."""
    groups = list(dict.fromkeys(table["group"])) if "group" in table else [None]
    x, ticks, names, shift = [], [], [], 0
    for g, group in enumerate(groups):
        rows = table if group is None else table[table["group"] == group]
        positions = np.arange(len(rows)) + shift
        x.append((group, positions, rows))
        ticks += list(positions)
        names += list(rows["teacher"])
        shift += len(rows) + 1
        if g:
            ax.axvline(positions[0] - 1, color="0.6", linewidth=0.8)
    for group, positions, rows in x:
        for position, row in zip(positions, rows.itertuples(), strict=True):
            prior = has_prior(row.teacher)
            yerr = [[row.ratio - row.low], [row.high - row.ratio]] if np.isfinite([row.low, row.high]).all() else None
            bars = ax.errorbar([position], [row.ratio], yerr=yerr, color=color(row.teacher), marker="o",
                               markersize=6, markerfacecolor="white" if prior else color(row.teacher),
                               markeredgewidth=1.5, capsize=4, linestyle="none", elinewidth=1.5, zorder=3)
            if prior and bars.lines[2]:
                bars.lines[2][0].set_linestyle("--")
        if group is not None:
            ax.annotate(group, xy=((positions[0] + positions[-1]) / 2, 1), xycoords=("data", "axes fraction"),
                        xytext=(0, 4), textcoords="offset points", ha="center", va="bottom", fontsize=SMALL_FONT)
    target_only_line(ax)
    if limit is not None:
        draw_limit(ax, limit)
    values = np.concatenate([table[["ratio", "low", "high"]].to_numpy(dtype=np.float64).ravel(),
                             np.asarray(limit_values(limit))])
    values = values[np.isfinite(values)]
    reach = max(float(np.abs(values - 1.0).max()) if len(values) else 0.0, 0.01)
    ax.set_ylim(1.0 - 1.15 * reach, 1.0 + 1.15 * reach)
    ax.set_xlim(-0.7, shift - 1.3)
    ax.set_xticks(ticks, names, rotation=30, ha="right", fontsize=SMALL_FONT)
    ax.grid(axis="y", alpha=0.3)
    return ax
