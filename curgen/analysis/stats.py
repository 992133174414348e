"""Confidence intervals over seeds, and the one verdict rule of paper.md: statistics on arrays, per-seed values
in and (estimate, interval) out. Which rows of the results the values come from is `curgen.analysis.selection`'s.

One bootstrap serves every interval (a mean, a ratio of means, the crossing episode, the figures' bands): the
percentile bootstrap resampling whole seeds, never pooled episodes. A seed is the unit of replication: episodes
within a seed share one teacher and are not independent. `resample_seeds` draws the resamples, the same ones
for a given number of seeds and resamples, so every interval of a report is reproducible to the last digit.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from typing import NamedTuple

import numpy as np

N_RESAMPLES = 10_000
"""Resamples behind a mean's or a ratio's interval."""
CURVE_RESAMPLES = 2_000
"""Resamples behind a crossing episode's interval and a figure's band: each resample recomputes a whole curve."""
CI_SEED = 20200101
"""Seed of every resampling, so a report's intervals are reproducible to the last digit."""
LEVEL = 0.95
"""Confidence level of every interval."""
SMOOTHING = 50
"""Episodes of the trailing moving average behind the learning curves and every crossing episode."""
LAST = 500
"""The ratio of a curriculum's cost to the paired baseline's is taken over the last this many episodes of a run
that learns."""


class Interval(NamedTuple):
    """An estimate and its percentile bootstrap interval (low, high); both NaN with a single seed."""

    estimate: float
    low: float
    high: float


def resample_seeds(n_seeds: int, n_resamples: int, seed: int = CI_SEED) -> np.ndarray:
    """Indices of ``n_resamples`` bootstrap resamples of ``n_seeds`` seeds, int64 (n_resamples, n_seeds): each
    row draws n_seeds seeds uniformly with replacement."""
    if n_seeds < 1:
        raise ValueError("a bootstrap needs at least one seed")
    return np.random.default_rng(seed).integers(0, n_seeds, size=(n_resamples, n_seeds))


def percentile_interval(resampled, level: float = LEVEL) -> tuple[float, float]:
    """(low, high): the (1 - level)/2 and (1 + level)/2 quantiles of resampled statistics."""
    alpha = (1.0 - level) / 2.0
    low, high = np.quantile(resampled, [alpha, 1.0 - alpha])
    return float(low), float(high)


def bootstrap_ci(values, level: float = LEVEL, n_resamples: int = N_RESAMPLES, seed: int = CI_SEED,
                 statistic=np.mean) -> Interval:
    """``statistic`` of per-seed ``values`` (shape (n_seeds,), or (n_seeds, k) for a statistic over axis 0
    returning one number, e.g. a ratio of two means) and its percentile bootstrap interval over seeds. The
    statistics of column means (`np.mean`, `ratio_of_means`, `ratio_of_ratios`) are computed for all resamples at
    once (`resampled_column_means`), bit for bit what the loop over resamples gives; any other runs that loop."""
    values = np.asarray(values, dtype=np.float64)
    if values.shape[0] < 1:
        raise ValueError("bootstrap_ci needs at least one seed")
    estimate = float(statistic(values))
    if values.shape[0] == 1:
        return Interval(estimate, float("nan"), float("nan"))
    picks = resample_seeds(values.shape[0], n_resamples, seed)
    of_means = _OF_COLUMN_MEANS.get(statistic)
    # np.mean of a 2-D resample is the mean of all its entries, not of its columns: that case takes the loop.
    if of_means is not None and (values.ndim == 2) == (statistic is not np.mean):
        resampled = of_means(resampled_column_means(values, picks))
    else:
        resampled = np.array([statistic(values[p]) for p in picks])
    return Interval(estimate, *percentile_interval(resampled, level))


def resampled_column_means(values: np.ndarray, picks: np.ndarray) -> np.ndarray:
    """Mean over each resample's seeds, float64 (n_resamples,) for values (n_seeds,), (n_resamples, k) for
    (n_seeds, k); picks: `resample_seeds`'s indices. Each resample's column is laid out contiguously before it
    is reduced, so numpy sums it in the order it sums ``values[p][:, j]`` alone (tests/test_stats.py)."""
    if values.ndim == 1:
        return values[picks].mean(axis=1)
    return np.ascontiguousarray(values[picks].transpose(0, 2, 1)).mean(axis=2)


def bootstrap_means(values, level: float = LEVEL, n_resamples: int = N_RESAMPLES, seed: int = CI_SEED) -> Interval:
    """`bootstrap_ci` of the mean of per-seed ``values`` (n_seeds,), or of the ratio of the two columns' means
    (`ratio_of_means`) for (n_seeds, 2)."""
    values = np.asarray(values, dtype=np.float64)
    return bootstrap_ci(values, level, n_resamples, seed, ratio_of_means if values.ndim == 2 else np.mean)


def ratio_of_means(pairs: np.ndarray) -> float:
    """mean(column 0) / mean(column 1) of an (n_seeds, 2) array: a ratio whose interval resamples seeds."""
    return float(pairs[:, 0].mean() / pairs[:, 1].mean())


def ratio_interval(pairs, level: float = LEVEL, n_resamples: int = N_RESAMPLES, seed: int = CI_SEED) -> Interval:
    """`bootstrap_ci` of `ratio_of_means` of per-seed (cost, baseline) pairs (n_seeds, 2): mean cost over mean
    baseline and its percentile bootstrap interval resampling seeds, the pair of a seed kept together."""
    return bootstrap_ci(pairs, level, n_resamples, seed, statistic=ratio_of_means)


def ratio_of_ratios(quads: np.ndarray) -> float:
    """(mean column 0 / mean column 1) / (mean column 2 / mean column 3) of an (n_seeds, 4) array: one ratio of
    means over another, measured on the same seeds."""
    return float((quads[:, 0].mean() / quads[:, 1].mean()) / (quads[:, 2].mean() / quads[:, 3].mean()))


_OF_COLUMN_MEANS = {
    np.mean: lambda means: means,
    ratio_of_means: lambda means: means[:, 0] / means[:, 1],
    ratio_of_ratios: lambda means: (means[:, 0] / means[:, 1]) / (means[:, 2] / means[:, 3]),
}
"""Statistics that are a function of the column means -> that function applied to resampled means (R, k)."""


def moving_average(values, window: int) -> np.ndarray:
    """Trailing moving average, float64 (..., n), of ``values`` (..., n) along its last axis: entry i is the mean
    of ``values[..., max(0, i - window + 1) : i + 1]``, the last ``window`` points up to and including i. The
    first ``window - 1`` entries average what exists so far (entry 0 is values[..., 0] itself), so the output
    has the input's length and never looks ahead. Each row is computed as it would be alone."""
    values = np.asarray(values, dtype=np.float64)
    if values.ndim < 1:
        raise ValueError("moving_average takes an array of at least one axis, got a scalar")
    if window < 1:
        raise ValueError(f"window {window} must be at least 1")
    zeros = np.zeros((*values.shape[:-1], 1))
    sums = np.cumsum(np.concatenate((zeros, values), axis=-1), axis=-1)
    ends = np.arange(1, values.shape[-1] + 1)
    starts = np.maximum(0, ends - window)
    return (sums[..., ends] - sums[..., starts]) / (ends - starts)


def first_stays_below(a: np.ndarray, b: np.ndarray) -> int | None:
    """Index of the first point from which a < b holds at every later point; None if a >= b at the end."""
    index = stays_below_from(np.asarray(a)[None], np.asarray(b)[None])[0]
    return None if index < 0 else int(index)


def stays_below_from(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """`first_stays_below` of every row of a, b (m, n): int64 (m,), -1 where a row never stays below."""
    below = a < b
    last_not_below = below.shape[1] - 1 - np.argmax(~below[:, ::-1], axis=1)
    index = np.where(below.all(axis=1), 0, last_not_below + 1)
    return np.where(below[:, -1], index, -1)


class Crossing(NamedTuple):
    """When a curriculum's smoothed cost drops below target-only's for good."""

    episode: int | None
    """First episode from which the seed-mean curve stays below to the end of the run; None if it never does."""
    low: float
    high: float
    """Percentile bootstrap interval of the episode over the resamples in which it crosses (NaN if none do)."""
    never: float
    """Share of resamples in which it never stays below."""


_CROSSINGS: OrderedDict[bytes, Crossing] = OrderedDict()
"""Digest of a crossing's inputs -> the crossing, most recently used last: the report asks for one run's crossing
from several tables, and each costs a 2,000-resample bootstrap of whole curves."""
_CROSSINGS_KEPT = 512


def _digest(*parts) -> bytes:
    """A digest of arrays (their dtype, shape and bytes) and scalars, equal exactly when the inputs are."""
    h = hashlib.blake2b(digest_size=20)
    for part in parts:
        if isinstance(part, np.ndarray):
            h.update(f"{part.dtype.str}{part.shape}".encode())
            h.update(np.ascontiguousarray(part).tobytes())
        else:
            h.update(repr(part).encode())
        h.update(b"|")
    return h.digest()


def crossing(cost: np.ndarray, baseline: np.ndarray, episodes: np.ndarray, window: int = SMOOTHING,
             n_resamples: int = CURVE_RESAMPLES, level: float = LEVEL) -> Crossing:
    """The episode from which the seed-mean trailing moving average (``window``) of ``cost`` stays below that of
    ``baseline`` to the end, with its bootstrap over seeds. cost, baseline: float (n_seeds, n_episodes), one row
    per seed; episodes: (n_episodes,), the episode numbers the columns stand for. A pure function of its inputs,
    so one computed before for equal inputs is returned again (`_CROSSINGS`)."""
    cost, baseline, episodes = np.asarray(cost), np.asarray(baseline), np.asarray(episodes)
    key = _digest(cost, baseline, episodes, window, n_resamples, level)
    if key not in _CROSSINGS:
        _CROSSINGS[key] = _crossing(cost, baseline, episodes, window, n_resamples, level)
        while len(_CROSSINGS) > _CROSSINGS_KEPT:
            _CROSSINGS.popitem(last=False)
    _CROSSINGS.move_to_end(key)
    return _CROSSINGS[key]


def _crossing(cost: np.ndarray, baseline: np.ndarray, episodes: np.ndarray, window: int, n_resamples: int,
              level: float) -> Crossing:
    """`crossing`, computed."""
    def at(c: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Crossing episode of every row of seed-mean curves c, b (m, n_episodes); -1 where none."""
        i = stays_below_from(moving_average(c, window), moving_average(b, window))
        return np.where(i < 0, -1, episodes[np.maximum(i, 0)])

    point = int(at(cost.mean(0)[None], baseline.mean(0)[None])[0])
    found = np.concatenate([at(cost[p].mean(1), baseline[p].mean(1))  # (chunk, n_seeds, n) -> seed means
                            for p in np.array_split(resample_seeds(len(cost), n_resamples),
                                                    max(1, n_resamples // _CHUNK))])
    crossed = found[found >= 0].astype(np.float64)
    low, high = percentile_interval(crossed, level) if len(crossed) else (np.nan, np.nan)
    return Crossing(None if point < 0 else point, low, high, 1.0 - len(crossed) / len(found))


_CHUNK = 100
"""Resamples of a crossing's bootstrap resampled at once (100 x 10 seeds x 1000 episodes: 8 MB)."""


def verdict(ratio: Interval, cross: int | None = None, limit: int | None = None) -> str:
    """The one verdict rule of paper.md, for a curriculum's cost against target-only. 'holds': the ratio's
    interval lies wholly below 1 (and, where the claim has a crossing limit, the curve crosses by it); 'does
    not hold': the interval lies at or above 1; 'partly': anything between (an interval that straddles 1, or a
    cheaper curriculum that crosses too late)."""
    if ratio.high < 1 and (limit is None or (cross is not None and cross <= limit)):
        return "holds"
    if ratio.low >= 1:
        return "does not hold"
    return "partly"
