"""CMDP learning curves shared by Figure 1(b) and 1(c): smoothing, the per-seed pivot, bootstrap bands.

A curve is drawn in three steps: pivot a column to one row per seed (`seed_matrix`), smooth each seed's row
with a trailing moving average (`moving_average`), then take the mean over seeds with a percentile bootstrap
band that resamples whole seeds (`band`), as `curgen.stats` does: episodes within a seed share one teacher and
are not independent, so the seed is the unit of replication.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from curgen.stats import CI_SEED, WINDOW, moving_average

N_RESAMPLES = 2000
"""Bootstrap resamples of the seeds behind each band."""
LEVEL = 0.95
"""Confidence level of the bands."""

TEACHER_COLOR = "#c44e52"
BASELINE_COLOR = "#4c72b0"


def effective_window(n_episodes: int, window: int = WINDOW) -> int:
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


def band(matrix, level: float = LEVEL, n_resamples: int = N_RESAMPLES,
         seed: int = CI_SEED) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, low, high), each float64 (n_ep,), of a (n_seeds, n_ep) matrix: the mean over seeds and its
    percentile bootstrap interval at ``level``. Each of ``n_resamples`` resamples draws n_seeds rows with
    replacement (one draw of seeds shared by every episode, so a resampled curve is a mean of whole seed
    curves); low and high are the (1 - level)/2 and (1 + level)/2 quantiles of the resampled means, episode by
    episode. The generator is seeded with ``seed``, so a band, and the PNG it is drawn in, are reproducible.
    With one seed there is nothing to resample: low == high == mean."""
    matrix = np.asarray(matrix, dtype=np.float64)
    if matrix.ndim != 2 or matrix.shape[0] < 1:
        raise ValueError(f"band takes a (n_seeds >= 1, n_ep) matrix, got shape {matrix.shape}")
    n_seeds = matrix.shape[0]
    mean = matrix.mean(axis=0)
    if n_seeds == 1:
        return mean, mean.copy(), mean.copy()
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, n_seeds, size=(n_resamples, n_seeds))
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


def companions(csv_path: Path, experiment: str) -> dict[str, pd.DataFrame]:
    """The curricula that are not learned (natural.csv, random.csv beside ``csv_path``) on ``experiment``'s
    targets, for the CSVs that exist: name -> rows."""
    from curgen.results import SCHEMAS, read_csv

    found = {}
    for name in COMPANION_STYLE:
        path = Path(csv_path).with_name(f"{name}.csv")
        if path.exists():
            df = read_csv(path, SCHEMAS["curriculum"])
            found[name] = df[df["experiment"] == experiment]
    return found


def plot_learning_curves(ax, df: pd.DataFrame, window: int = WINDOW, phase_boundary: int | None = None,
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
               f"band: {LEVEL:.0%} percentile bootstrap over seeds ({N_RESAMPLES} resamples)")
    ax.annotate(caption, xy=(0, 0), xycoords="axes fraction", xytext=(0, -34), textcoords="offset points",
                ha="left", va="top", fontsize=8, color="0.25")
    return ax


def draw_per_reading(csv_path: Path, figures_dir: Path, prefix: str, plot, experiment: str | None = None):
    """For each reading in a curriculum CSV, ``plot(rows of that reading, others=...)`` saved as
    figures_dir/<prefix>_<reading>.png, ``others`` being that reading's `companions` of ``experiment`` (when
    given); returns the paths."""
    from curgen.results import SCHEMAS, read_csv
    from figures.style import save_per_reading

    extra = companions(csv_path, experiment) if experiment else {}

    def draw(part: pd.DataFrame, reading: str):
        if not experiment:
            return plot(part).figure
        return plot(part, others={name: rows[rows["reading"] == reading] for name, rows in extra.items()}).figure

    return save_per_reading(read_csv(csv_path, SCHEMAS["curriculum"]), figures_dir, prefix, draw)
