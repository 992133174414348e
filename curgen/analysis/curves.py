"""Learning curves on arrays: a column of a run's rows pivoted to one row per seed (`seed_matrix`), each seed's
row smoothed by a trailing moving average (`smooth_rows`, the window shrunk for short runs: `effective_window`),
and the mean over seeds with a bootstrap band that resamples whole seeds (`band`; `smoothed_ratio_band` for a
ratio to target-only), at the quantiles of every interval of the report (`stats.interval_levels`). Episodes within
a seed share one teacher and are not independent, so the seed is the unit of replication, as in
`curgen.analysis.stats`. A trailing average over a run's first episodes averages fewer of them (`full_windows`
says where it spans a full window). `share_below`: how often a run's smoothed seed-mean
cost lies below target-only's.

Every function takes a run's rows (one reading, one curriculum) or arrays, and returns arrays or numbers: what a figure
draws and a table reads, with no drawing here.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from curgen.analysis.stats import (
    CI_SEED,
    CURVE_RESAMPLES,
    LEVEL,
    SMOOTHING,
    interval_levels,
    moving_average,
    resample_seeds,
)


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
    `stats.resample_seeds` of ``seed`` makes. A resampled mean is then one matrix product, instead of
    materialising an (n_resamples, n_seeds, n_ep) array."""
    picks = resample_seeds(n_seeds, n_resamples, seed)
    weights = np.zeros((n_resamples, n_seeds))
    np.add.at(weights, (np.arange(n_resamples)[:, None], picks), 1.0 / n_seeds)
    return weights


def band(matrix, level: float = LEVEL, n_resamples: int = CURVE_RESAMPLES,
         seed: int = CI_SEED) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(mean, low, high), each float64 (n_ep,), of a (n_seeds, n_ep) matrix: the mean over seeds and its
    bootstrap interval at ``level``. Each of ``n_resamples`` resamples draws n_seeds rows with replacement (one
    draw of seeds shared by every episode, so a resampled curve is a mean of whole seed curves); low and high are
    the quantiles of the resampled means at `stats.interval_levels` for n_seeds, episode by episode, so a band
    is the interval a table gives the same mean. The resamples are `stats.resample_seeds` of ``seed``, so a band,
    and the PNG it is drawn in, are reproducible. With one seed there is nothing to resample: low == high == mean."""
    matrix = np.asarray(matrix, dtype=np.float64)
    if matrix.ndim != 2 or matrix.shape[0] < 1:
        raise ValueError(f"band takes a (n_seeds >= 1, n_ep) matrix, got shape {matrix.shape}")
    mean = matrix.mean(axis=0)
    if matrix.shape[0] == 1:
        return mean, mean.copy(), mean.copy()
    means = _resample_weights(matrix.shape[0], n_resamples, seed) @ matrix
    low, high = np.quantile(means, interval_levels(matrix.shape[0], level), axis=0)
    return mean, low, high


def split_index(episodes: np.ndarray, boundary: int | None) -> int:
    """The index of the first episode at or after ``boundary`` (len(episodes) without one)."""
    return len(episodes) if boundary is None else int(np.searchsorted(episodes, boundary))


def smooth_rows(matrix: np.ndarray, split: int, window: int) -> np.ndarray:
    """Each row's trailing moving average, restarting at column ``split``."""
    parts = [part for part in (matrix[:, :split], matrix[:, split:]) if part.shape[1]]
    return np.concatenate([np.array([moving_average(row, window) for row in part]) for part in parts], axis=1)


def smoothed_band(df: pd.DataFrame, column: str, window: int, boundary: int | None = None):
    """(episodes (n_ep,), mean, low, high) of ``column``: each seed's curve smoothed by `moving_average`, then
    `band` over seeds. With a ``boundary`` episode the average restarts there, so no point after it mixes in
    episodes before it (train and test tasks differ in difficulty)."""
    _, episodes, matrix = seed_matrix(df, column)
    return (episodes, *band(smooth_rows(matrix, split_index(episodes, boundary), window)))


def smoothed_ratio_band(df: pd.DataFrame, window: int, boundary: int | None = None, level: float = LEVEL,
                        n_resamples: int = CURVE_RESAMPLES, seed: int = CI_SEED):
    """(episodes, ratio, low, high), each (n_ep,): the seed-mean smoothed ``cost`` over the seed-mean smoothed
    paired ``baseline_cost`` (each seed's curves smoothed as `smoothed_band` smooths them), and its bootstrap
    band at ``level``: a resample draws whole seeds, a seed's two curves together, one draw for every episode
    (`band`'s resamples and quantiles). 1 is target-only's cost. With one seed, low == high == ratio."""
    _, episodes, cost = seed_matrix(df, "cost")
    _, _, base = seed_matrix(df, "baseline_cost")
    split = split_index(episodes, boundary)
    cost, base = smooth_rows(cost, split, window), smooth_rows(base, split, window)
    ratio = cost.mean(axis=0) / base.mean(axis=0)
    if cost.shape[0] == 1:
        return episodes, ratio, ratio.copy(), ratio.copy()
    weights = _resample_weights(cost.shape[0], n_resamples, seed)
    low, high = np.quantile((weights @ cost) / (weights @ base), interval_levels(cost.shape[0], level), axis=0)
    return episodes, ratio, low, high


def full_windows(n_episodes: int, window: int, split: int | None = None) -> np.ndarray:
    """bool (n_episodes,): where a trailing average over ``window`` episodes spans a full window, the average
    restarting at index ``split`` (none without one). The first window - 1 points of each part average fewer
    episodes, which is why one seed's first tasks can swing them far."""
    index = np.arange(n_episodes)
    start = np.where(index >= split, split, 0) if split is not None else 0
    return index - start >= window - 1


def ratio_curve(part: pd.DataFrame, window: int) -> tuple[np.ndarray, np.ndarray]:
    """(episodes, ratio): the seed-mean trailing moving average of cost over that of baseline_cost."""
    _, episodes, cost = seed_matrix(part, "cost")
    _, _, base = seed_matrix(part, "baseline_cost")
    return episodes, moving_average(cost.mean(0), window) / moving_average(base.mean(0), window)


def share_below(part: pd.DataFrame, window: int = SMOOTHING) -> float:
    """The share of a run's episodes (one reading, one curriculum) at which the trailing moving average over
    ``window`` episodes of the seed-mean ``cost`` lies below that of the seed-mean paired ``baseline_cost``."""
    mean = part.groupby("episode")[["cost", "baseline_cost"]].mean()
    return float((moving_average(mean["cost"].to_numpy(), window)
                  < moving_average(mean["baseline_cost"].to_numpy(), window)).mean())
