"""What the figures share: their look, how a PNG is saved reproducibly, the one colour of each curriculum
(`COLORS`), the search's limit drawn beside a teacher's ratio (`search_limits`, `draw_limit`), and the CMDP
learning curves of Figure 1(b), 1(c) and the studies (smoothing, the per-seed pivot, bootstrap bands, clipping).

A curve is drawn in three steps: pivot a column to one row per seed (`seed_matrix`), smooth each seed's row
with a trailing moving average (`moving_average`), then take the mean over seeds with a percentile bootstrap
band that resamples whole seeds (`band`; `smoothed_ratio_band` for a ratio to target-only), as
`curgen.analysis.stats` does: episodes within a seed share one teacher and are not independent, so the seed is
the unit of replication. A trailing average over a run's first episodes averages fewer of them, and one seed's
first task can swing it far; so a panel's y-axis is set by the averages over full windows (`clip_early`), and the
panel says what that leaves out (`mark_clipped`, `clip_text`).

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

from curgen.analysis import limits  # noqa: E402
from curgen.analysis.selection import measured  # noqa: E402
from curgen.analysis.stats import (  # noqa: E402
    CI_SEED,
    CURVE_RESAMPLES,
    LEVEL,
    SMOOTHING,
    Interval,
    moving_average,
    resample_seeds,
)
from curgen.results import SCHEMAS, csv_path, load, read_csv, write_atomic  # noqa: E402

READING_TITLES = {"literal": "literal reading (goal reward 0)", "goal-reward": "goal-reward reading (+10 at goal)"}


def save(fig: plt.Figure, path) -> list[Path]:
    """Write a figure as PNG with fixed metadata, so redrawing the same CSV gives the same bytes; returns
    [path], what a figure module's main returns."""
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=120, bbox_inches="tight", metadata={"Software": None})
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


def read_curricula(results_dir: Path, experiment: str) -> pd.DataFrame:
    """results_dir/<experiment>.csv, validated against the curriculum schema."""
    return load(results_dir, experiment)




# --- one colour per curriculum, in every figure ---

TARGET_ONLY = "target-only"
COLORS: dict[str, str] = {
    TARGET_ONLY: "#1a1a1a",
    "paper": "#d62728",
    "natural": "#2ca02c",
    "random": "#7f7f7f",
    # The ablation's variants of the paper's DQN.
    "mask-forced": "#ff7f0e",
    "time-aware": "#000075",
    "mask-forced+time-aware": "#469990",
    "slow-exploration": "#f032e6",
    "learning-starts-1000": "#808000",
    "goal-blind": "#9a6324",
    # The teachers study's.
    "paper-tuned": "#8c564b",
    "tscl": "#1f77b4",
    "curriculum-bandit": "#9467bd",
    "retrieval": "#bcbd22",
    "dqn-mc": "#17becf",
    "factored": "#e377c2",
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
PRIORS = ("symmetry", "map", "model", "design")
"""The words a teacher's label carries for what it is handed beyond the protocol (curgen.teachers.PRIORS, which
a figure module may not import)."""


def base_name(teacher: str) -> str:
    """A teacher's name without the priors its label carries: 'tscl+symmetry+model' -> 'tscl'; a combination of
    ablation variants keeps its name: 'mask-forced+time-aware'."""
    first, *rest = teacher.split("+")
    return "+".join([first, *(part for part in rest if part not in PRIORS)])


def has_prior(teacher: str) -> bool:
    """Whether the label says the teacher is handed a prior ('+symmetry', '+map', '+model', '+design')."""
    return any(part in PRIORS for part in teacher.split("+")[1:])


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

LIMIT_LABEL = "search's rooms-level limit at the cap: best curriculum per room pair, \u2264 5 sources"


def search_limits(results_dir: Path, limit: str = limits.ROOMS_REFERENCE,
                  scopes: tuple[str, ...] = ("all", "test")) -> dict[tuple[str, str], Interval]:
    """(reading, scope) -> the search's ``limit`` (a key of `limits.LIMITS`; by default the rooms-level limit at
    the cap, `limits.ROOMS_REFERENCE`) with its 95% interval, for every task ('all', beside interpolation) and the test
    pair ('test', beside extrapolation's test phase and zero-shot), from results_dir/search.csv; empty where that
    file is absent. The values of `limits.limit_intervals`, from the limit's own rows: that function measures
    every kind of the search first, seconds a figure need not spend."""
    if not csv_path(results_dir, "search").exists():
        return {}
    search = limits.load(Path(results_dir))
    return {(reading, scope): limits.paired_ratio(limits.limit_rows(search, reading, scope, limit))
            for reading in dict.fromkeys(search["reading"]) for scope in scopes}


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
                    xytext=(4, 0), textcoords="offset points", ha="left", va="center", fontsize=HALF_PAGE_FONT - 1,
                    color=c, fontweight="bold", linespacing=0.95, annotation_clip=False)
    elif value_label:
        ax.annotate(f"limit {interval.estimate:.2f}", xy=(1, interval.estimate), xycoords=("axes fraction", "data"),
                    xytext=(-3, -3), textcoords="offset points", ha="right", va="top", fontsize=7.5, color=c,
                    zorder=5)


def limit_values(interval: Interval | None) -> tuple[float, ...]:
    """The values a panel's y-range must hold to show ``interval`` (none for None)."""
    return () if interval is None else tuple(v for v in interval if np.isfinite(v))


# --- the smoothed curves ---

def effective_window(n_episodes: int, window: int = SMOOTHING) -> int:
    """The window actually used for a run of ``n_episodes``: ``window`` itself, or max(1, n_episodes // 5) when
    the run is shorter than 5 * window (a quick run), so the smoothing never spans more than a fifth of it."""
    return window if n_episodes >= 5 * window else max(1, n_episodes // 5)


def seed_matrix(df: pd.DataFrame, column: str) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(seeds int64 (n_seeds,), episodes int64 (n_ep,), matrix float64 (n_seeds, n_ep)): ``column`` of the
    rows of ``df`` pivoted to one row per seed and one column per CMDP episode, both ascending. Raises
    ValueError if a (seed, episode) pair appears twice or is missing for some seed."""
    duplicated = df.duplicated(["seed", "episode"])
    if duplicated.any():
        seed, episode = df.loc[duplicated, ["seed", "episode"]].iloc[0]
        raise ValueError(f"seed {seed}, episode {episode} appears more than once: pass one reading at a time")
    table = df.pivot(index="seed", columns="episode", values=column).sort_index().sort_index(axis=1)
    if table.isna().to_numpy().any():
        seed = table.index[table.isna().any(axis=1)][0]
        raise ValueError(f"seed {seed} lacks some episodes the other seeds have: seeds must cover the same episodes")
    return (table.index.to_numpy(dtype=np.int64), table.columns.to_numpy(dtype=np.int64),
            table.to_numpy(dtype=np.float64))


def _resample_weights(n_seeds: int, n_resamples: int, seed: int) -> np.ndarray:
    """(n_resamples, n_seeds) float64: each resample's weight on each seed (times drawn / n_seeds) for the draws
    `curgen.analysis.stats.resample_seeds` of ``seed`` makes. A resampled mean is then one matrix product, instead of
    materialising an (n_resamples, n_seeds, n_ep) array."""
    picks = resample_seeds(n_seeds, n_resamples, seed)
    weights = np.zeros((n_resamples, n_seeds))
    np.add.at(weights, (np.arange(n_resamples)[:, None], picks), 1.0 / n_seeds)
    return weights


def band(matrix, level: float = LEVEL, n_resamples: int = CURVE_RESAMPLES,
         seed: int = CI_SEED) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, low, high), each float64 (n_ep,), of a (n_seeds, n_ep) matrix: the mean over seeds and its
    percentile bootstrap interval at ``level``. Each of ``n_resamples`` resamples draws n_seeds rows with
    replacement (one draw of seeds shared by every episode, so a resampled curve is a mean of whole seed
    curves); low and high are the (1 - level)/2 and (1 + level)/2 quantiles of the resampled means, episode by
    episode. The resamples are `curgen.analysis.stats.resample_seeds` of ``seed``, so a band, and the PNG it is drawn
    in, are reproducible.
    With one seed there is nothing to resample: low == high == mean."""
    matrix = np.asarray(matrix, dtype=np.float64)
    if matrix.ndim != 2 or matrix.shape[0] < 1:
        raise ValueError(f"band takes a (n_seeds >= 1, n_ep) matrix, got shape {matrix.shape}")
    mean = matrix.mean(axis=0)
    if matrix.shape[0] == 1:
        return mean, mean.copy(), mean.copy()
    means = _resample_weights(matrix.shape[0], n_resamples, seed) @ matrix
    alpha = (1.0 - level) / 2.0
    low, high = np.quantile(means, [alpha, 1.0 - alpha], axis=0)
    return mean, low, high


def _split(episodes: np.ndarray, boundary: int | None) -> int:
    """The index of the first episode at or after ``boundary`` (len(episodes) without one)."""
    return len(episodes) if boundary is None else int(np.searchsorted(episodes, boundary))


def _smooth(matrix: np.ndarray, split: int, window: int) -> np.ndarray:
    """Each row's trailing moving average, restarting at column ``split``."""
    parts = [part for part in (matrix[:, :split], matrix[:, split:]) if part.shape[1]]
    return np.concatenate([np.array([moving_average(row, window) for row in part]) for part in parts], axis=1)


def smoothed_band(df: pd.DataFrame, column: str, window: int, boundary: int | None = None):
    """(episodes (n_ep,), mean, low, high) of ``column``: each seed's curve smoothed by `moving_average`, then
    `band` over seeds. With a ``boundary`` episode the average restarts there, so no point after it mixes in
    episodes before it (train and test tasks differ in difficulty)."""
    _, episodes, matrix = seed_matrix(df, column)
    return (episodes, *band(_smooth(matrix, _split(episodes, boundary), window)))


def smoothed_ratio_band(df: pd.DataFrame, window: int, boundary: int | None = None, level: float = LEVEL,
                        n_resamples: int = CURVE_RESAMPLES, seed: int = CI_SEED):
    """(episodes, ratio, low, high), each (n_ep,): the seed-mean smoothed ``cost`` over the seed-mean smoothed
    paired ``baseline_cost`` (each seed's curves smoothed as `smoothed_band` smooths them), and its percentile
    bootstrap band at ``level``: a resample draws whole seeds, a seed's two curves together, one draw for every
    episode (`band`'s resamples). 1 is target-only's cost. With one seed, low == high == ratio."""
    _, episodes, cost = seed_matrix(df, "cost")
    _, _, base = seed_matrix(df, "baseline_cost")
    split = _split(episodes, boundary)
    cost, base = _smooth(cost, split, window), _smooth(base, split, window)
    ratio = cost.mean(axis=0) / base.mean(axis=0)
    if cost.shape[0] == 1:
        return episodes, ratio, ratio.copy(), ratio.copy()
    weights = _resample_weights(cost.shape[0], n_resamples, seed)
    alpha = (1.0 - level) / 2.0
    low, high = np.quantile((weights @ cost) / (weights @ base), [alpha, 1.0 - alpha], axis=0)
    return episodes, ratio, low, high


def full_windows(n_episodes: int, window: int, split: int | None = None) -> np.ndarray:
    """bool (n_episodes,): where a trailing average over ``window`` episodes spans a full window, the average
    restarting at index ``split`` (none without one). The first window - 1 points of each part average fewer
    episodes, which is why one seed's first tasks can swing them far."""
    index = np.arange(n_episodes)
    start = np.where(index >= split, split, 0) if split is not None else 0
    return index - start >= window - 1


def clip_early(ax, curves, bottom: float | None = None, keep=(), pad: float = 0.06) -> list[tuple[str, int, float]]:
    """Set ``ax``'s y-range to what ``curves`` reach where their averages span full windows (and to the values
    ``keep``: 1, a limit), so that the first episodes of a run, averaged over fewer, do not set it; ``bottom``
    fixes the lower end. ``curves``: (label, episodes, mean, low, high, full) with full from `full_windows`
    (low and high may be the mean itself). Returns (label, episode, value) of each curve whose line or band
    leaves that range before its windows fill, at its most extreme point, farthest out first, for the text that
    says so (`mark_clipped`, `clip_text`); when there is one, the range leaves room at its top for that text."""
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


def clip_text(clipped, window: int, fmt: str = "{:,.0f}", most: int = 2) -> str | None:
    """One line saying the y-axis is clipped and which early values it leaves out (the ``most`` farthest out),
    or None if nothing is."""
    if not clipped:
        return None
    shown = ", ".join(f"{label} {fmt.format(value)} at episode {episode}" for label, episode, value in clipped[:most])
    more = f" (and {len(clipped) - most} more)" if len(clipped) > most else ""
    return (f"y-axis clipped to the averages over full {window}-episode windows; of those over fewer (a run's "
            f"first {window - 1} episodes) it leaves out {shown}{more}")


def mark_clipped(ax, clipped, window: int, fmt: str = "{:,.0f}", compact: bool = False):
    """Say on the panel itself, at its top, that its y-axis leaves out early values (`clip_early`'s); ``compact``:
    in one short line, in a larger font, for a panel shown small (its caption then says the rule)."""
    if not clipped:
        return
    label, episode, value = clipped[0]
    text = (f"\u2191 off the axis: {fmt.format(value)} ({CURVE_NAMES.get(label, label)}, episode {episode})"
            if compact else f"\u2191 y-axis clipped: averages over fewer than {window} episodes\n   reach "
            f"{fmt.format(value)} ({label}, episode {episode})")
    ax.text(0.01, 0.985, text, transform=ax.transAxes, ha="left", va="top",
            fontsize=HALF_PAGE_FONT - 1 if compact else 7.5, color="0.2", zorder=5,
            bbox={"facecolor": "white", "edgecolor": "0.7", "alpha": 0.85, "boxstyle": "round,pad=0.2"})


def legend_below(fig, axes, caption: str | None = None, ncol: int = 3, fontsize: float = 8.5,
                 caption_fontsize: float = 8, entries: dict[str, object] | None = None):
    """One legend for ``axes`` (each label once, in order of drawing) under the lowest of them, and ``caption``
    under it: the panels keep their area for the curves. ``entries``: label -> handle, the legend's entries
    instead of the axes' labels (where a line's style, not each curve, is what the legend says)."""
    handles: dict[str, object] = {} if entries is None else dict(entries)
    for ax in axes if entries is None else ():
        for handle, label in zip(*ax.get_legend_handles_labels(), strict=True):
            if not label.startswith("_"):
                handles.setdefault(label, handle)
    renderer = fig.canvas.get_renderer()
    to_figure = fig.transFigure.inverted()
    y = to_figure.transform((0, min(ax.get_tightbbox(renderer).y0 for ax in axes)))[1]
    legend = fig.legend(list(handles.values()), list(handles), loc="upper center", bbox_to_anchor=(0.5, y - 0.005),
                        ncol=ncol, fontsize=fontsize, frameon=False)
    if caption:
        y = to_figure.transform((0, legend.get_window_extent(renderer).y0))[1]
        fig.text(0.5, y - 0.01, caption, ha="center", va="top", fontsize=caption_fontsize, color="0.25",
                 multialignment="left")
    return legend


# --- Figure 1(b) and 1(c): cost and ratio against the paired target-only baseline ---

CURVE_LABELS = {"paper": "paper's DQN teacher", "natural": "natural curriculum", "random": "random curriculum",
                TARGET_ONLY: "target-only"}
"""Legend text of the curves of Figure 1(b) and 1(c) (and the headline's): short, since those figures are shown at
half a page's width; the captions say that every curve runs on the teacher's targets and student seeds."""
CURVE_NAMES = {"paper": "paper's DQN", TARGET_ONLY: "target-only"}
"""A curve's name in a note on a panel of Figure 1(b) or 1(c) (`mark_clipped`), where it is not the curriculum's."""
FIG1_SIZE = (5.8, 7.2)
"""Figure 1(b) and 1(c): the cost panel above the ratio panel, narrow enough that their text reads at half a
page's width (paper.md sets them two to a row, about 430 px each)."""
HALF_PAGE_FONT = 9.5
"""The font size of the titles, axis labels and legends of a figure about 6 inches wide that paper.md shows at half
a page's width (about 430 px: Figure 1(b) and 1(c), the teachers study), there about 9 px high; ticks and notes a
point or two smaller."""
LIMIT_SHORT = "search's limit"
"""The legend's name of the search's limit where the panel is shown small (Figure 1(b), 1(c)); the caption says
which limit: `LIMIT_LABEL`."""
COMPANIONS = ("natural", "random")
"""The curricula that are not learned, drawn beside the teacher on the same targets where their CSVs exist."""


def companions(results_dir: Path, experiment: str) -> dict[str, pd.DataFrame]:
    """The curricula that are not learned (results_dir/natural.csv, random.csv) on ``experiment``'s targets, for
    the CSVs that exist: name -> rows."""
    found = {}
    for name in COMPANIONS:
        path = csv_path(results_dir, name)
        if path.exists():
            df = read_csv(path, SCHEMAS["curriculum"])
            found[name] = df[df["experiment"] == experiment]
    return found


def _segments(episodes: np.ndarray, phase_boundary: int | None, label: str):
    """(slice, line width, label) of each drawn part of a curve: the train part thinner and unlabelled."""
    if phase_boundary is None:
        return [(slice(None), 1.6, label)]
    split = _split(episodes, phase_boundary)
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
                xytext=(3, 3), textcoords="offset points", ha="left", va="bottom", fontsize=HALF_PAGE_FONT)
    ax.annotate("\u2190 train tasks", xy=(phase_boundary, 1), xycoords=("data", "axes fraction"),
                xytext=(-3, 3), textcoords="offset points", ha="right", va="bottom", fontsize=HALF_PAGE_FONT,
                color="0.4")


def _curricula(df: pd.DataFrame, others: dict[str, pd.DataFrame] | None) -> list[tuple[str, pd.DataFrame]]:
    """(name, rows) of the teacher of ``df`` (one teacher's rows) and of each non-empty companion."""
    teacher = str(df["teacher"].iloc[0])
    return [(teacher, df), *((name, rows) for name, rows in (others or {}).items() if len(rows))]


def plot_learning_curves(axes, df: pd.DataFrame, window: int = SMOOTHING, phase_boundary: int | None = None,
                         others: dict[str, pd.DataFrame] | None = None, limit: Interval | None = None):
    """Two panels of the rows of one reading on ``axes`` (cost, ratio): the paper's view, the teacher's
    curriculum cost (column ``cost``) and the paired target-only baseline's (``baseline_cost``); then each
    curriculum's smoothed cost over its paired target-only cost (`smoothed_ratio_band`; 1 is target-only), with
    the search's ``limit`` where given (over the test phase where there is one: the limit is the test pair's),
    drawn above the line at 1, which it can sit on. Lines are per-seed trailing moving averages over ``window``
    episodes (shrunk by `effective_window` for short runs) averaged over seeds, bands 95% bootstrap over seeds.
    With a ``phase_boundary`` (first test episode) the averages restart there, the train part is drawn lighter
    and a dashed line marks the boundary. ``others``: rows of curricula that are not learned (COMPANIONS) on the
    same episodes (same targets and student seeds). Each y-axis is clipped to the averages over full windows
    (`clip_early`), and the panel says so where that leaves values out. The text is sized (`HALF_PAGE_FONT`) for a
    figure of `FIG1_SIZE` shown at half a page's width; what it leaves to the caption is the smoothing, the
    bands and the clipping rule. Returns the axes."""
    cost_ax, ratio_ax = axes
    n_seeds, n_episodes = df["seed"].nunique(), df["episode"].nunique()
    used = effective_window(n_episodes, window)
    curricula = _curricula(df, others)
    cost_curves, ratio_curves = [], []
    for name, rows, column in [(curricula[0][0], df, "cost"), (TARGET_ONLY, df, "baseline_cost"),
                               *((name, rows, "cost") for name, rows in curricula[1:])]:
        episodes, mean, low, high = smoothed_band(rows, column, used, phase_boundary)
        cost_curves.append((name, episodes, mean, low, high, full_windows(len(episodes), used,
                                                                          _split(episodes, phase_boundary))))
    for name, rows in curricula:
        episodes, ratio, low, high = smoothed_ratio_band(rows, used, phase_boundary)
        ratio_curves.append((name, episodes, ratio, low, high, full_windows(len(episodes), used,
                                                                            _split(episodes, phase_boundary))))
    for ax, curves in ((cost_ax, cost_curves), (ratio_ax, ratio_curves)):
        for name, episodes, mean, low, high, _ in curves:
            for part, width, label in _segments(episodes, phase_boundary, CURVE_LABELS.get(name, name)):
                ax.fill_between(episodes[part], low[part], high[part], color=color(name), alpha=0.2, linewidth=0)
                ax.plot(episodes[part], mean[part], color=color(name), linewidth=width, label=label)
        _mark_boundary(ax, phase_boundary)
        ax.set_xlabel("CMDP episode", fontsize=HALF_PAGE_FONT)
        ax.tick_params(labelsize=HALF_PAGE_FONT - 1)
        ax.grid(alpha=0.3)
    target_only_line(ratio_ax, CURVE_LABELS[TARGET_ONLY])  # one legend entry with the cost panel's curve
    if limit is not None:
        last = int(ratio_curves[0][1][-1])
        draw_limit(ratio_ax, limit, None if phase_boundary is None else (phase_boundary, last), label=LIMIT_SHORT,
                   on_top=True)
    cost_ax.set_ylabel("cost (student steps)", fontsize=HALF_PAGE_FONT)
    ratio_ax.set_ylabel("cost / paired target-only cost", fontsize=HALF_PAGE_FONT)
    pad = 6 if phase_boundary is None else 17  # clear of the boundary's labels above the panel
    cost_ax.set_title("cost, as the paper draws it", fontsize=HALF_PAGE_FONT + 0.5, pad=pad)
    ratio_ax.set_title("ratio to target-only (below 1: cheaper)", fontsize=HALF_PAGE_FONT + 0.5, pad=pad)
    mark_clipped(cost_ax, clip_early(cost_ax, cost_curves, bottom=0.0), used, compact=True)
    mark_clipped(ratio_ax, clip_early(ratio_ax, ratio_curves, keep=(1.0, *limit_values(limit))), used, "{:.2f}",
                 compact=True)
    counts = f"{n_seeds} seed{'s' if n_seeds != 1 else ''}, {n_episodes} CMDP episodes"
    if phase_boundary is not None:
        n_train = df.loc[df["episode"] < phase_boundary, "episode"].nunique()
        counts += f" ({n_train} train, {n_episodes - n_train} test)"
    caption = f"{counts}\ntrailing {used}-episode averages; bands: {LEVEL:.0%} bootstrap over seeds"
    legend_below(cost_ax.figure, axes, caption, ncol=3, fontsize=HALF_PAGE_FONT - 0.5,
                 caption_fontsize=HALF_PAGE_FONT - 1)
    return axes


def draw_per_reading(results_dir: Path, figures_dir: Path, prefix: str, plot, experiment: str):
    """For each reading of results_dir/<experiment>.csv, ``plot(rows of that reading, others=..., limit=...)`` (its
    axes) saved as figures_dir/<prefix>_<reading>.png, ``others`` being that reading's `companions` and ``limit``
    the search's limit for the experiment's targets (`search_limits`; None without search.csv); returns the
    paths."""
    extra = companions(results_dir, experiment)
    found = search_limits(results_dir)
    scope = limits.scope_of(experiment)

    def draw(part: pd.DataFrame, reading: str):
        axes = plot(part, others={name: rows[rows["reading"] == reading] for name, rows in extra.items()},
                    limit=found.get((reading, scope)))
        return (axes[0] if isinstance(axes, (list, tuple, np.ndarray)) else axes).figure

    return save_per_reading(read_curricula(results_dir, experiment), figures_dir, prefix, draw)


# --- the studies: many teachers' ratios ---

def ratio_curve(part: pd.DataFrame, window: int) -> tuple[np.ndarray, np.ndarray]:
    """(episodes, ratio): the seed-mean trailing moving average of cost over that of baseline_cost."""
    _, episodes, cost = seed_matrix(part, "cost")
    _, _, base = seed_matrix(part, "baseline_cost")
    return episodes, moving_average(cost.mean(0), window) / moving_average(base.mean(0), window)


def plot_ratio_curves(df: pd.DataFrame, axes=None, window: int = SMOOTHING, style=None,
                      limits_by_experiment: dict[str, Interval] | None = None, legend: bool = True):
    """Two panels (interpolation, extrapolation test phase) of one reading's rows: each teacher's smoothed cost over
    the paired target-only cost (`ratio_curve`), the paper's teacher drawn thicker, the line at 1 and, from
    ``limits_by_experiment`` (experiment -> Interval), the search's limit for that run's targets; returns the axes.
    Each y-axis is clipped to the averages over full windows (`clip_early`), the panel saying so where that
    leaves values out. ``style``: teacher name -> keyword arguments of its line; default `line_style`.
    ``legend``: one legend under the panels (`legend_below`)."""
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(12, 4.2))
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
        ax.set_title(f"{experiment}{' (test phase)' if experiment == 'extrapolation' else ''}", fontsize=10)
        ax.set_xlabel("CMDP episode")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("teacher cost / target-only cost\n(trailing moving averages, mean over seeds)")
    if legend:
        legend_below(axes[0].figure, axes, ncol=5)
    return axes


def seeds_text(seeds) -> str:
    """'10..19' for several seeds, '3' for one."""
    seeds = sorted(int(s) for s in seeds)
    return f"{seeds[0]}..{seeds[-1]}" if len(seeds) > 1 else str(seeds[0])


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
                        xytext=(0, 4), textcoords="offset points", ha="center", va="bottom", fontsize=8.5)
    target_only_line(ax)
    if limit is not None:
        draw_limit(ax, limit)
    values = np.concatenate([table[["ratio", "low", "high"]].to_numpy(dtype=np.float64).ravel(),
                             np.asarray(limit_values(limit))])
    values = values[np.isfinite(values)]
    reach = max(float(np.abs(values - 1.0).max()) if len(values) else 0.0, 0.01)
    ax.set_ylim(1.0 - 1.15 * reach, 1.0 + 1.15 * reach)
    ax.set_xlim(-0.7, shift - 1.3)
    ax.set_xticks(ticks, names, rotation=30, ha="right", fontsize=8)
    ax.grid(axis="y", alpha=0.3)
    return ax
