"""Confidence intervals over seeds: the percentile bootstrap, resampling whole seeds (never pooled episodes).

A seed is the unit of replication: episodes within a seed share one teacher and are not independent, so
every interval here resamples per-seed values.
"""

from __future__ import annotations

import numpy as np

N_RESAMPLES = 10_000
CI_SEED = 20200101  # fixed, so a report's intervals are reproducible to the last digit
WINDOW = 50
"""Episodes of the trailing moving average behind the learning curves and every crossing episode."""
LAST = 500
"""The ratio of a curriculum's cost to the paired baseline's is taken over the last this many episodes of a run
that learns."""


def bootstrap_ci(values, level: float = 0.95, n_resamples: int = N_RESAMPLES, seed: int = CI_SEED,
                 statistic=np.mean) -> tuple[float, float, float]:
    """(estimate, low, high): ``statistic`` of per-seed ``values`` (shape (n_seeds,) or (n_seeds, k) for a
    statistic over axis 0 returning one number per column, e.g. a ratio of two means) and its percentile
    bootstrap interval over seeds."""
    values = np.asarray(values, dtype=np.float64)
    if values.shape[0] < 1:
        raise ValueError("bootstrap_ci needs at least one seed")
    estimate = float(statistic(values))
    if values.shape[0] == 1:
        return estimate, float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    picks = rng.integers(0, values.shape[0], size=(n_resamples, values.shape[0]))
    resampled = np.array([statistic(values[p]) for p in picks])
    alpha = (1.0 - level) / 2.0
    low, high = np.quantile(resampled, [alpha, 1.0 - alpha])
    return estimate, float(low), float(high)


def ratio_of_means(pairs: np.ndarray) -> float:
    """mean(column 0) / mean(column 1) of an (n_seeds, 2) array: a ratio whose interval resamples seeds."""
    return float(pairs[:, 0].mean() / pairs[:, 1].mean())


def paired_ratio(df) -> tuple[float, float, float]:
    """(ratio, low, high): mean ``cost`` over mean paired ``baseline_cost`` of a frame with a ``seed`` column,
    the ratio of per-seed means, and its percentile bootstrap interval resampling seeds."""
    per_seed = df.groupby("seed")[["cost", "baseline_cost"]].mean().to_numpy()
    return bootstrap_ci(per_seed, statistic=ratio_of_means)


def moving_average(values, window: int) -> np.ndarray:
    """Trailing moving average, float64 (n,), of ``values`` (n,): entry i is the mean of
    ``values[max(0, i - window + 1) : i + 1]``, the last ``window`` points up to and including i. The first
    ``window - 1`` entries average what exists so far (entry 0 is values[0] itself), so the output has the
    input's length and never looks ahead."""
    values = np.asarray(values, dtype=np.float64)
    if values.ndim != 1:
        raise ValueError(f"moving_average takes a 1-D array, got shape {values.shape}")
    if window < 1:
        raise ValueError(f"window {window} must be at least 1")
    sums = np.cumsum(np.concatenate(([0.0], values)))
    ends = np.arange(1, len(values) + 1)
    starts = np.maximum(0, ends - window)
    return (sums[ends] - sums[starts]) / (ends - starts)


def first_stays_below(a: np.ndarray, b: np.ndarray) -> int | None:
    """Index of the first point from which a < b holds at every later point; None if a >= b at the end."""
    below = np.asarray(a) < np.asarray(b)
    if not below[-1]:
        return None
    not_below = np.flatnonzero(~below)
    return int(not_below[-1] + 1) if len(not_below) else 0
