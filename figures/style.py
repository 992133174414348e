"""What the figures share: their look, how a PNG is saved reproducibly, and the CMDP learning curves of
Figure 1(b), 1(c) and the studies (smoothing, the per-seed pivot, bootstrap bands).

A curve is drawn in three steps: pivot a column to one row per seed (`seed_matrix`), smooth each seed's row
with a trailing moving average (`moving_average`), then take the mean over seeds with a percentile bootstrap
band that resamples whole seeds (`band`), as `curgen.analysis.stats` does: episodes within a seed share one teacher and
are not independent, so the seed is the unit of replication.

Every figure module has ``plot(df, ax or axes)``, which draws on given or new axes and returns them, and
``main(results_dir, figures_dir) -> list[Path]``, which reads the CSVs it needs from results_dir and writes its
PNGs; none imports another figure module or the report: what they share is here.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # no screen here, and figures must draw identically everywhere

import io  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from curgen.analysis.selection import measured  # noqa: E402
from curgen.analysis.stats import CI_SEED, CURVE_RESAMPLES, LEVEL, SMOOTHING, moving_average, resample_seeds  # noqa: E402
from curgen.results import SCHEMAS, csv_path, load, read_csv, write_atomic  # noqa: E402

RELATION_COLORS = {"same": "#4c72b0", "adjacent": "#dd8452", "diagonal": "#55a868"}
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



TEACHER_COLOR = "#c44e52"
BASELINE_COLOR = "#4c72b0"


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
    n_seeds = matrix.shape[0]
    mean = matrix.mean(axis=0)
    if n_seeds == 1:
        return mean, mean.copy(), mean.copy()
    picks = resample_seeds(n_seeds, n_resamples, seed)
    # A resample's mean is a weighted sum of rows (weight = times drawn / n_seeds): one matrix product
    # instead of materialising an (n_resamples, n_seeds, n_ep) array.
    weights = np.zeros((n_resamples, n_seeds))
    np.add.at(weights, (np.arange(n_resamples)[:, None], picks), 1.0 / n_seeds)
    means = weights @ matrix
    alpha = (1.0 - level) / 2.0
    low, high = np.quantile(means, [alpha, 1.0 - alpha], axis=0)
    return mean, low, high


def smoothed_band(df: pd.DataFrame, column: str, window: int, boundary: int | None = None):
    """(episodes (n_ep,), mean, low, high) of ``column``: each seed's curve smoothed by `moving_average`, then
    `band` over seeds. With a ``boundary`` episode the average restarts there, so no point after it mixes in
    episodes before it (train and test tasks differ in difficulty)."""
    _, episodes, matrix = seed_matrix(df, column)
    split = len(episodes) if boundary is None else int(np.searchsorted(episodes, boundary))
    parts = [part for part in (matrix[:, :split], matrix[:, split:]) if part.shape[1]]
    smooth = np.concatenate([np.array([moving_average(row, window) for row in part]) for part in parts], axis=1)
    return (episodes, *band(smooth))


COMPANION_STYLE = {"natural": ("#55a868", "natural curriculum (same tasks, same student seeds)"),
                   "random": ("#8c8c8c", "random curriculum (same tasks, same student seeds)")}


def companions(results_dir: Path, experiment: str) -> dict[str, pd.DataFrame]:
    """The curricula that are not learned (results_dir/natural.csv, random.csv) on ``experiment``'s targets, for
    the CSVs that exist: name -> rows."""
    found = {}
    for name in COMPANION_STYLE:
        path = csv_path(results_dir, name)
        if path.exists():
            df = read_csv(path, SCHEMAS["curriculum"])
            found[name] = df[df["experiment"] == experiment]
    return found


def plot_learning_curves(ax, df: pd.DataFrame, window: int = SMOOTHING, phase_boundary: int | None = None,
                         others: dict[str, pd.DataFrame] | None = None):
    """Draw the teacher's curve (column ``cost``) and the paired target-only baseline (``baseline_cost``) of
    the rows of one reading: per-seed trailing moving averages over ``window`` episodes (shrunk by
    `effective_window` for short runs), their mean over seeds and a 95% bootstrap band. With a
    ``phase_boundary`` (first test episode) the averages restart there, the train part is drawn lighter and a
    dashed line marks the boundary. ``others``: rows of curricula that are not learned (keys of
    COMPANION_STYLE) on the same episodes (same targets and student seeds), drawn as further curves. Returns
    the Axes."""
    n_seeds = df["seed"].nunique()
    n_episodes = df["episode"].nunique()
    used = effective_window(n_episodes, window)
    curves = [(df, "cost", TEACHER_COLOR, "teacher's curriculum"),
              (df, "baseline_cost", BASELINE_COLOR, "target-only baseline (same task, same student seed)")]
    for name, rows in (others or {}).items():
        if len(rows):
            curves.append((rows, "cost", *COMPANION_STYLE[name]))
    top = 0.0
    for rows, column, color, label in curves:
        episodes, mean, low, high = smoothed_band(rows, column, used, phase_boundary)
        top = max(top, float(high.max()))
        if phase_boundary is None:
            segments = [(slice(None), 1.0, label)]
        else:
            split = int(np.searchsorted(episodes, phase_boundary))
            segments = [(slice(0, split), 0.45, None), (slice(split, None), 1.0, label)]
        for part, alpha, name in segments:
            ax.fill_between(episodes[part], low[part], high[part], color=color, alpha=0.2 * alpha, linewidth=0)
            ax.plot(episodes[part], mean[part], color=color, alpha=alpha, linewidth=1.6, label=name)
    if phase_boundary is not None:
        ax.axvline(phase_boundary, color="black", linestyle="--", linewidth=1)
        # Above the plotting area, so neither label can collide with the curves or the legend.
        ax.annotate("test tasks begin \u2192", xy=(phase_boundary, 1), xycoords=("data", "axes fraction"),
                    xytext=(3, 3), textcoords="offset points", ha="left", va="bottom", fontsize=9)
        ax.annotate("\u2190 train tasks", xy=(phase_boundary, 1), xycoords=("data", "axes fraction"),
                    xytext=(-3, 3), textcoords="offset points", ha="right", va="bottom", fontsize=9, color="0.4")
    ax.set_xlabel("CMDP episode")
    ax.set_ylabel("curriculum cost (student steps)")
    ax.set_ylim(0, 1.3 * top if top > 0 else 1)  # headroom, so the legend sits clear of the curves
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right", fontsize=9, framealpha=0.9)
    restart = "; averages restart at the boundary" if phase_boundary is not None else ""
    counts = f"{n_episodes} CMDP episodes"
    if phase_boundary is not None:
        n_train = df.loc[df["episode"] < phase_boundary, "episode"].nunique()
        counts += f" ({n_train} train, {n_episodes - n_train} test)"
    caption = (f"{n_seeds} seed{'s' if n_seeds != 1 else ''}, {counts}\n"
               f"line: mean over seeds of each seed's trailing {used}-episode moving average{restart}\n"
               f"band: {LEVEL:.0%} percentile bootstrap over seeds ({CURVE_RESAMPLES} resamples)")
    ax.annotate(caption, xy=(0, 0), xycoords="axes fraction", xytext=(0, -34), textcoords="offset points",
                ha="left", va="top", fontsize=8, color="0.25")
    return ax


def draw_per_reading(results_dir: Path, figures_dir: Path, prefix: str, plot, experiment: str):
    """For each reading of results_dir/<experiment>.csv, ``plot(rows of that reading, others=...)`` saved as
    figures_dir/<prefix>_<reading>.png, ``others`` being that reading's `companions`; returns the paths."""
    extra = companions(results_dir, experiment)

    def draw(part: pd.DataFrame, reading: str):
        return plot(part, others={name: rows[rows["reading"] == reading] for name, rows in extra.items()}).figure

    return save_per_reading(read_curricula(results_dir, experiment), figures_dir, prefix, draw)


def ratio_curve(part: pd.DataFrame, window: int) -> tuple[np.ndarray, np.ndarray]:
    """(episodes, ratio): the seed-mean trailing moving average of cost over that of baseline_cost."""
    _, episodes, cost = seed_matrix(part, "cost")
    _, _, base = seed_matrix(part, "baseline_cost")
    return episodes, moving_average(cost.mean(0), window) / moving_average(base.mean(0), window)


CURVE_COLORS = ("#c44e52", "#4c72b0", "#55a868", "#8172b2", "#ccb974", "#64b5cd", "#937860")


def base_name(teacher: str) -> str:
    """A teacher's name without the priors its label carries: 'tscl+symmetry+model' -> 'tscl'."""
    return teacher.split("+")[0]


def line_style(names) -> dict:
    """Teacher name -> its line's keyword arguments: one colour per base name (in order of first appearance),
    dashed where the label carries a prior."""
    colors = {}
    for name in names:
        colors.setdefault(base_name(name), CURVE_COLORS[len(colors) % len(CURVE_COLORS)])
    return {name: {"color": colors[base_name(name)], "linestyle": "--" if "+" in name else "-"} for name in names}


def plot_ratio_curves(df: pd.DataFrame, axes=None, window: int = SMOOTHING, style=None):
    """Two panels (interpolation, extrapolation test phase) of one reading's rows: each teacher's smoothed cost over
    the paired target-only cost (`ratio_curve`), the paper's teacher drawn thicker; returns the axes. ``style``:
    teacher name -> keyword arguments of its line (colour, line style); default one colour of CURVE_COLORS per
    teacher in order, which allows at most that many teachers."""
    if axes is None:
        _, axes = plt.subplots(1, 2, figsize=(12, 4.2), sharey=True)
    if style is None:
        names = list(dict.fromkeys(df["teacher"]))
        if len(names) > len(CURVE_COLORS):
            raise ValueError(f"{len(names)} teachers to draw and {len(CURVE_COLORS)} colours: pass a style")
        colors = dict(zip(names, CURVE_COLORS, strict=False))
        style = lambda teacher: {"color": colors[teacher]}  # noqa: E731
    for ax, experiment in zip(axes, ("interpolation", "extrapolation"), strict=True):
        rows = measured(df[df["experiment"] == experiment], experiment)
        for teacher in dict.fromkeys(rows["teacher"]):
            part = rows[rows["teacher"] == teacher]
            used = effective_window(part["episode"].nunique(), window)
            episodes, ratio = ratio_curve(part, used)
            ax.plot(episodes, ratio, linewidth=1.5 if teacher == "paper" else 1.1, label=teacher, **style(teacher))
        ax.axhline(1.0, color="black", linewidth=0.8, linestyle=":")
        ax.set_title(f"{experiment}{' (test phase)' if experiment == 'extrapolation' else ''}", fontsize=10)
        ax.set_xlabel("CMDP episode")
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("teacher cost / target-only cost\n(trailing moving averages, mean over seeds)")
    axes[0].legend(fontsize=8, loc="upper right", framealpha=0.9)
    return axes
