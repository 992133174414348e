"""The intervals the report chose among and their coverage (curgen.analysis.stats), against scipy and against what
is known of the percentile interval with few seeds; scripts/interval_coverage.py on a tiny results folder (same
bytes twice, one-line errors); the table of its CSV (curgen.report.coverage), and the fewest seeds from which a
verdict stands, held to the committed table. Seconds."""

from __future__ import annotations

import importlib.util
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest
import scipy.stats

from curgen.analysis import stats
from curgen.analysis.stats import (
    INTERVAL_METHODS,
    bca_interval,
    expanded_levels,
    interval_coverage,
    ratio_interval,
    ratio_intervals,
    ratio_of_means,
    resample_seeds,
    resampled_column_means,
)
from curgen.report.coverage import coverage_table
from curgen.results import SCHEMAS, csv_path, load, write_csv
from tests.helpers import rows, run, write

REPO = Path(__file__).resolve().parents[1]


def _script():
    spec = importlib.util.spec_from_file_location("interval_coverage", REPO / "scripts" / "interval_coverage.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def _scipy_bca(data: tuple[np.ndarray, ...], statistic, distribution: np.ndarray) -> tuple[float, float]:
    """scipy.stats.bootstrap's BCa interval of paired ``data`` given the bootstrap ``distribution``: scipy's
    z0, acceleration and quantiles on exactly our resamples."""
    found = scipy.stats.bootstrap(data, statistic, paired=True, vectorized=True, n_resamples=0, method="BCa",
                                  bootstrap_result=SimpleNamespace(bootstrap_distribution=distribution))
    return float(found.confidence_interval.low), float(found.confidence_interval.high)


def test_expanded_levels_are_hesterbergs():
    """Phi(-+ sqrt(n / (n - 1)) t_{0.975, n - 1}): with five seeds the 0.1% and 99.9% quantiles."""
    z = math.sqrt(5 / 4) * scipy.stats.t.ppf(0.975, 4)
    assert expanded_levels(5) == pytest.approx((scipy.stats.norm.cdf(-z), scipy.stats.norm.cdf(z)), rel=1e-12)
    assert expanded_levels(5)[0] == pytest.approx(0.000954, abs=1e-6)
    with pytest.raises(ValueError, match="two seeds"):
        expanded_levels(1)


def test_bca_of_a_ratio_is_scipys_on_the_same_resamples():
    """Integer costs, so that a resample holding each seed once sums exactly to the sample's sum in either
    arithmetic: a tie is a tie for both, and the intervals agree to rounding."""
    pairs = np.array([[310, 402], [505, 420], [280, 390], [900, 455], [415, 401], [330, 470], [610, 433]], float)
    picks = resample_seeds(len(pairs), stats.N_RESAMPLES)
    means = resampled_column_means(pairs, picks)
    expected = _scipy_bca((pairs[:, 0], pairs[:, 1]), lambda c, b, axis=-1: c.mean(axis) / b.mean(axis),
                          means[:, 0] / means[:, 1])
    found = bca_interval(pairs)
    assert found.estimate == ratio_of_means(pairs)
    assert (found.low, found.high) == pytest.approx(expected, rel=1e-12)
    assert (found.low, found.high) != pytest.approx(ratio_interval(pairs)[1:], rel=1e-3)  # it does correct


def test_bca_of_a_mean_is_scipys_and_near_scipys_own_resampling():
    values = np.array([3, 1, 4, 1, 5, 9, 2, 6, 5, 35], dtype=float)  # one long tail: BCa moves the interval up
    picks = resample_seeds(len(values), stats.N_RESAMPLES)
    found = bca_interval(values)
    assert (found.low, found.high) == pytest.approx(_scipy_bca((values,), np.mean, values[picks].mean(axis=1)),
                                                    rel=1e-12)
    theirs = scipy.stats.bootstrap((values,), np.mean, n_resamples=stats.N_RESAMPLES, method="BCa",
                                   rng=np.random.default_rng(1)).confidence_interval
    assert (found.low, found.high) == pytest.approx((theirs.low, theirs.high), rel=0.05)
    expanded = ratio_interval(np.column_stack([values, np.ones_like(values)]))
    assert found.low > expanded.low and found.high > expanded.high


def test_bca_of_one_seed_or_a_flat_sample():
    one = bca_interval([5.0])
    assert one.estimate == 5.0 and np.isnan(one.low) and np.isnan(one.high)
    assert tuple(bca_interval([[2.0, 1.0]] * 4)) == (2.0, 2.0, 2.0)
    with pytest.raises(ValueError, match="at least one seed"):
        bca_interval(np.empty((0, 2)))


@pytest.mark.parametrize("n", [3, 7, 12])  # 10 and 1,443 distinct resamples counted once each; 12 seeds, each apart
def test_ratio_intervals_are_the_scalar_intervals(n):
    rng = np.random.default_rng(n)
    samples = np.stack([rng.gamma(4.0, 250.0, (n, 2)) for _ in range(3)])
    found = ratio_intervals(samples)
    assert set(found) == set(INTERVAL_METHODS)
    for i, sample in enumerate(samples):
        assert found["expanded"][i] == pytest.approx(ratio_interval(sample)[1:], rel=1e-12)  # the report's
        assert found["bca"][i] == pytest.approx(bca_interval(sample)[1:], rel=1e-12)
        assert found["expanded"][i][0] <= found["percentile"][i][0] < found["percentile"][i][1]
        assert found["percentile"][i][1] <= found["expanded"][i][1]


def test_a_verdict_stands_from_the_fewest_seeds_the_committed_table_shows_covering():
    """stats.MIN_VERDICT_SEEDS is where results/interval-coverage.csv.gz (Appendix F) has the report's interval,
    the expanded percentile, reach stats.COVERAGE_REQUIRED in the median over cells, and every count measured
    below it fall short: rerunning scripts/interval_coverage.py to other numbers fails here until it is moved."""
    df = load(REPO / "results", "interval-coverage", kind="coverage")
    median = df[df["method"] == "expanded"].groupby("n_seeds")["covered"].median()
    covering = [int(n) for n, covered in median.items() if covered >= stats.COVERAGE_REQUIRED]
    assert covering and min(covering) == stats.MIN_VERDICT_SEEDS
    assert all(covered >= stats.COVERAGE_REQUIRED for n, covered in median.items() if n >= stats.MIN_VERDICT_SEEDS)
    assert not stats.covering(int(median.index[median.index < stats.MIN_VERDICT_SEEDS].max()))


def _normal_population(size: int = 2_000) -> np.ndarray:
    """Per-seed (cost, baseline) pairs, both normal: a population whose ratio is known and barely skewed."""
    rng = np.random.default_rng(7)
    return np.column_stack([rng.normal(900.0, 90.0, size), rng.normal(1000.0, 50.0, size)])


def test_percentile_coverage_with_few_normal_seeds_is_well_below_95():
    """Five normal seeds: a percentile interval is about as wide as z sqrt((n - 1) / n) standard errors, where a
    95% interval needs t_{0.975, 4} = 2.78; it covers about 83%. Three seeds: the resamples of a single seed hold
    3.7% of the mass at each end, so the interval is the range of the three seeds' ratios, which holds the
    population's middle 1 - 2 (1/2)^3 = 75% of the time. The expanded percentile widens to the t's width."""
    population = _normal_population()
    five = interval_coverage(population, 5, 400, np.random.default_rng(1), n_resamples=2_000)
    assert 0.76 < five["percentile"].covered < 0.90
    assert five["expanded"].covered > 0.88 and five["expanded"].covered - five["percentile"].covered > 0.05
    assert five["expanded"].median_width > 1.3 * five["percentile"].median_width
    three = interval_coverage(population, 3, 400, np.random.default_rng(2), n_resamples=2_000)
    assert 0.68 < three["percentile"].covered < 0.82
    for found in (*five.values(), *three.values()):
        assert found.covered + found.truth_below + found.truth_above + found.undefined == pytest.approx(1.0)
        assert found.undefined == 0.0


def test_coverage_draws_are_seeded():
    population = _normal_population(50)
    a, b, c = (interval_coverage(population, 4, 50, np.random.default_rng(s), n_resamples=500) for s in (1, 1, 2))
    assert a == b and a != c


def _tiny_results(folder: Path, seeds: int = 4) -> None:
    """interpolation.csv of two readings, each seed 600 episodes of its own costs (the last 500 count), and a
    curriculum that costs what target-only costs on every seed: one ratio, nothing to cover."""
    frames = [run("interpolation", "paper", reading, seed, 80 + (seed * 37 + np.arange(600) * (seed + 3)) % 41,
                  baseline=100 + seed % 3)
              for reading in ("literal", "goal-reward") for seed in range(seeds)]
    frames += [run("interpolation", "natural", "literal", seed, 90 + seed, baseline=90 + seed) for seed in range(seeds)]
    write(folder, "interpolation", *frames)


def test_the_script_writes_the_same_bytes_twice(tmp_path, capsys):
    script = _script()
    for name in ("a", "b"):
        _tiny_results(tmp_path / name)
        args = ["--results", str(tmp_path / name), "--sources", "interpolation", "--seeds", "3", "5", "--draws", "40"]
        assert script.main(args) == 0
    err = capsys.readouterr().err
    assert "3 cells" in err and "1 flat cells left out" in err and "interpolation natural literal" in err
    a, b = (csv_path(tmp_path / name, "interval-coverage").read_bytes() for name in ("a", "b"))
    assert a == b
    df = load(tmp_path / "a", "interval-coverage", kind="coverage")
    assert len(df) == 2 * 2 * len(INTERVAL_METHODS)
    assert set(df["method"]) == set(INTERVAL_METHODS) and set(df["n_seeds"]) == {3, 5}
    assert (df["population_seeds"] == 4).all() and (df["draws"] == 40).all()
    assert df[["covered", "truth_below", "truth_above", "undefined"]].sum(axis=1).to_numpy() == pytest.approx(1.0)


def test_the_script_fails_in_one_line_on_bad_input(tmp_path, capsys):
    script = _script()
    assert script.main(["--results", str(tmp_path), "--sources", "interpolation"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("interval_coverage: error: ") and "file not found" in err and "\n" not in err
    _tiny_results(tmp_path, seeds=1)
    assert script.main(["--results", str(tmp_path), "--sources", "interpolation", "--draws", "5"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("interval_coverage: error: ") and "1 seed" in err and "\n" not in err
    assert not csv_path(tmp_path, "interval-coverage").exists()


def test_the_table_summarises_each_method_and_number_of_seeds(tmp_path):
    """Two cells at 5 seeds: percentile covers 80% and 92%, BCa 84% and 94% with widths 1.1 and 1.3 times."""
    base = {"experiment": "interpolation", "teacher": "paper", "population_seeds": 10, "population_ratio": 0.9,
            "n_seeds": 5, "draws": 100, "truth_below": 0.0, "undefined": 0.0, "mean_width": 0.1}
    cells = [("literal", "percentile", 0.80, 0.10), ("goal-reward", "percentile", 0.92, 0.20),
             ("literal", "bca", 0.84, 0.11), ("goal-reward", "bca", 0.94, 0.26)]
    df = pd.DataFrame([{**base, "source": "interpolation", "reading": reading, "method": method, "covered": covered,
                        "truth_above": 1 - covered, "median_width": width}
                       for reading, method, covered, width in cells])
    write_csv(df, csv_path(tmp_path, "interval-coverage"), SCHEMAS["coverage"])
    assert rows(coverage_table(tmp_path)) == [["5", "percentile", "2", "86.0%", "80.0%", "50%", "1.00"],
                                              ["5", "bca", "2", "89.0%", "84.0%", "50%", "1.20"]]
