"""Speed of a crossing's bootstrap (2,000 resamples of ten seeds' 1,000-episode curves, the report's commonest
interval): the compiled kernel against its NumPy statement, which is also its oracle.

    pytest tests/benchmarks/test_bench_stats.py --benchmark-enable
"""

from __future__ import annotations

import numpy as np

from curgen.analysis import stats

RNG = np.random.default_rng(0)
COST = RNG.random((10, 1000)) * 100 * np.linspace(1.2, 0.8, 1000)
BASELINE = RNG.random((10, 1000)) * 100
PICKS = stats.resample_seeds(10, stats.CURVE_RESAMPLES)


def test_crossing_kernel(benchmark):
    expected = stats.resampled_crossings_reference(COST, BASELINE, PICKS, stats.SMOOTHING)
    stats._resampled_crossings(COST, BASELINE, PICKS, stats.SMOOTHING)  # compiled (or loaded) outside the timing
    found = benchmark.pedantic(stats._resampled_crossings, args=(COST, BASELINE, PICKS, stats.SMOOTHING), rounds=5)
    assert np.array_equal(found, expected)


def test_crossing_reference(benchmark):
    found = benchmark.pedantic(stats.resampled_crossings_reference, args=(COST, BASELINE, PICKS, stats.SMOOTHING),
                               rounds=2)
    assert found.shape == (len(PICKS),)
