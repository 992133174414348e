"""The learning curves of `curgen.analysis.curves` by hand: the per-seed pivot, the smoothing window, the
bootstrap bands over seeds and the ratio curves the figures draw."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen.analysis.curves import (
    band,
    effective_window,
    full_windows,
    ratio_curve,
    seed_matrix,
    share_below,
    smoothed_band,
    smoothed_ratio_band,
)
from curgen.analysis.stats import SMOOTHING, bootstrap_ci, interval_levels, moving_average


def test_moving_average_by_hand():
    np.testing.assert_allclose(moving_average([1, 2, 3, 4], 2), [1, 1.5, 2.5, 3.5])
    np.testing.assert_allclose(moving_average([3, 6, 9, 0, 6], 3), [3, 4.5, 6, 5, 5])
    np.testing.assert_allclose(moving_average([5, 7], 1), [5, 7])
    np.testing.assert_allclose(moving_average([2, 4, 6], 10), [2, 3, 4])  # window longer than the data
    with pytest.raises(ValueError, match="at least 1"):
        moving_average([1, 2], 0)


def test_effective_window_shrinks_only_for_short_runs():
    assert effective_window(2000) == SMOOTHING == 50
    assert effective_window(5 * SMOOTHING) == SMOOTHING
    assert effective_window(5 * SMOOTHING - 1) == (5 * SMOOTHING - 1) // 5
    assert effective_window(12) == 2 and effective_window(3) == 1


def test_seed_matrix_pivots_and_sorts():
    df = pd.DataFrame({"seed": [1, 0, 1, 0], "episode": [1, 1, 0, 0], "cost": [4, 2, 3, 1]})
    seeds, episodes, matrix = seed_matrix(df, "cost")
    assert seeds.tolist() == [0, 1] and episodes.tolist() == [0, 1]
    np.testing.assert_array_equal(matrix, [[1, 2], [3, 4]])
    with pytest.raises(ValueError, match="lacks some episodes"):
        seed_matrix(df.iloc[:3], "cost")
    with pytest.raises(ValueError, match="more than once"):
        seed_matrix(pd.concat([df, df]), "cost")


def test_band_mean_bounds_single_seed_and_reproducible():
    matrix = np.random.default_rng(1).normal(100, 20, size=(5, 40))
    mean, low, high = band(matrix)
    np.testing.assert_allclose(mean, matrix.mean(axis=0))
    assert (low <= mean + 1e-9).all() and (mean <= high + 1e-9).all() and (low < high).all()
    again = band(matrix)
    for a, b in zip((mean, low, high), again, strict=True):
        np.testing.assert_array_equal(a, b)
    other_seed = band(matrix, seed=7)
    assert not np.array_equal(low, other_seed[1])
    narrower = band(matrix, level=0.5)
    assert (narrower[1] >= low - 1e-9).all() and (narrower[2] <= high + 1e-9).all()
    one = band(matrix[:1])
    np.testing.assert_array_equal(one[0], matrix[0])
    np.testing.assert_array_equal(one[1], matrix[0])
    np.testing.assert_array_equal(one[2], matrix[0])


def test_band_matches_a_loop_over_resamples():
    """Each episode's band is the interval a table gives the same mean: the expanded percentile levels of its
    number of seeds (`stats.interval_levels`), not the plain 2.5% and 97.5%."""
    matrix = np.arange(40.0).reshape(10, 4) ** 1.5
    rng = np.random.default_rng(3)
    picks = rng.integers(0, 10, size=(2_000, 10))
    means = np.array([matrix[p].mean(axis=0) for p in picks])
    _, low, high = band(matrix, n_resamples=2_000, seed=3)
    levels = interval_levels(10)
    np.testing.assert_allclose(low, np.quantile(means, levels[0], axis=0))
    np.testing.assert_allclose(high, np.quantile(means, levels[1], axis=0))
    assert (low < np.quantile(means, 0.025, axis=0)).all() and (high > np.quantile(means, 0.975, axis=0)).all()
    # The same resamples and levels as a table's interval of one episode's mean.
    np.testing.assert_allclose((low[2], high[2]), bootstrap_ci(matrix[:, 2], n_resamples=2_000, seed=3)[1:])


def test_smoothing_restarts_at_the_boundary():
    df = pd.DataFrame({"seed": 0, "episode": range(6), "cost": [10, 10, 10, 100, 100, 100]})
    _, mean, _, _ = smoothed_band(df, "cost", window=3, boundary=3)
    np.testing.assert_allclose(mean, [10, 10, 10, 100, 100, 100])
    _, across, _, _ = smoothed_band(df, "cost", window=3)
    np.testing.assert_allclose(across, [10, 10, 10, 40, 70, 100])


def test_full_windows_restart_at_the_split():
    assert full_windows(6, 3).tolist() == [False, False, True, True, True, True]
    assert full_windows(8, 3, split=4).tolist() == [False, False, True, True, False, False, True, True]


def test_smoothed_ratio_band_by_hand():
    df = pd.DataFrame({"seed": [0] * 4 + [1] * 4, "episode": list(range(4)) * 2,
                       "cost": [4.0, 2, 6, 6, 8, 4, 2, 2], "baseline_cost": [2.0, 2, 2, 4, 4, 4, 2, 2]})
    episodes, ratio, low, high = smoothed_ratio_band(df, window=2)
    cost = np.array([moving_average([4, 2, 6, 6], 2), moving_average([8, 4, 2, 2], 2)])
    base = np.array([moving_average([2, 2, 2, 4], 2), moving_average([4, 4, 2, 2], 2)])
    assert episodes.tolist() == [0, 1, 2, 3]
    np.testing.assert_allclose(ratio, cost.mean(0) / base.mean(0))
    assert (low <= ratio + 1e-12).all() and (ratio <= high + 1e-12).all()
    # The curve of the studies' panels (mean cost averaged, over mean baseline averaged) is the same line.
    np.testing.assert_allclose(ratio_curve(df, 2)[1], ratio)
    one = smoothed_ratio_band(df[df["seed"] == 0], window=2)
    np.testing.assert_array_equal(one[2], one[1])
    np.testing.assert_array_equal(one[3], one[1])
    restarted = smoothed_ratio_band(df, window=2, boundary=2)[1]
    assert restarted[2] == pytest.approx((6 + 2) / (2 + 2))  # the average restarts at episode 2


def test_share_below_compares_the_smoothed_seed_means():
    # Seed means by episode: cost 4, 1, 1, 1 against baselines 2 throughout; window 2 averages 4, 2.5, 1, 1.
    df = pd.DataFrame({"seed": [0] * 4 + [1] * 4, "episode": list(range(4)) * 2,
                       "cost": [6.0, 1, 1, 1, 2, 1, 1, 1], "baseline_cost": [2.0] * 8})
    assert share_below(df, window=2) == 0.5
    assert share_below(df, window=1) == 0.75
