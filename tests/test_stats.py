"""curgen.analysis.stats against cases computed by hand: the bootstrap, the paired ratio, the crossing episode and the
verdict rule; and curgen.analysis.selection, each rule on a tiny frame."""

from __future__ import annotations

import pickle

import numpy as np
import pandas as pd
import pytest

from curgen.analysis import selection, stats
from curgen.analysis.stats import (
    Crossing,
    Interval,
    as_mark,
    bootstrap_ci,
    bootstrap_means,
    both,
    cheaper,
    comparison,
    crossing,
    described,
    expanded_levels,
    first_stays_below,
    interval_levels,
    mark,
    moving_average,
    percentile_interval,
    ratio_interval,
    ratio_intervals,
    ratio_of_means,
    ratio_of_ratios,
    resample_seeds,
    verdict,
)
from curgen.world.gridworld import RELATIONS
from tests.helpers import extrapolation_run, run


def test_a_constant_sample_has_a_zero_width_interval():
    assert bootstrap_ci([4.0, 4.0, 4.0, 4.0]) == Interval(4.0, 4.0, 4.0)


def test_two_seeds_give_exactly_three_distinct_resamples():
    picks = resample_seeds(2, 10_000)
    means = {float(np.mean(np.array([1.0, 3.0])[p])) for p in picks}
    assert means == {1.0, 2.0, 3.0}  # (1, 1), (1, 3) or (3, 1), (3, 3)
    estimate, low, high = bootstrap_ci([1.0, 3.0])
    assert (estimate, low, high) == (2.0, 1.0, 3.0)  # the expanded levels (0 and 1 to 72 digits) fall on the extremes


def test_one_seed_has_no_interval():
    estimate, low, high = bootstrap_ci([5.0])
    assert estimate == 5.0 and np.isnan(low) and np.isnan(high)
    with pytest.raises(ValueError, match="at least one seed"):
        bootstrap_ci([])


def test_resamples_are_reproducible_and_seeded():
    a, b = resample_seeds(5, 100), resample_seeds(5, 100)
    assert a.shape == (100, 5) and np.array_equal(a, b) and a.min() >= 0 and a.max() <= 4
    assert not np.array_equal(a, resample_seeds(5, 100, seed=1))


def test_paired_ratio_is_a_ratio_of_per_seed_means():
    # Seed 0: costs 2, 4 (mean 3) against baselines 1, 3 (mean 2); seed 1: cost 6 against baseline 2.
    df = pd.DataFrame({"seed": [0, 0, 1], "cost": [2, 4, 6], "baseline_cost": [1, 3, 2]})
    ratio = selection.paired_ratio(df)
    assert ratio.estimate == pytest.approx((3 + 6) / 2 / ((2 + 2) / 2))
    # Resamples: both seed 0 (3 / 2), both seed 1 (6 / 2), one of each (4.5 / 2).
    assert (ratio.low, ratio.high) == (1.5, 3.0)
    assert ratio_of_means(np.array([[3.0, 2.0], [6.0, 2.0]])) == 2.25
    # The frame's rule is the per-seed means handed to the array statistic, on the same resamples.
    assert selection.per_seed_means(df).to_numpy().tolist() == [[3.0, 2.0], [6.0, 2.0]]
    assert ratio == ratio_interval(np.array([[3.0, 2.0], [6.0, 2.0]]))
    # The two means beside it, each over the same per-seed means.
    cost, baseline, again = selection.paired_means(df)
    assert again == ratio and cost.estimate == 4.5 and baseline.estimate == 2.0
    assert (cost.low, cost.high) == (3.0, 6.0) and baseline.low == baseline.high == 2.0


def test_per_task_cheaper_is_the_share_of_targets_cheaper_on_average():
    # Task 1: mean cost 3 against 4 (cheaper); task 2: 5 against 4; task 3: 1 against 2 (cheaper).
    df = pd.DataFrame({"task": [1, 1, 2, 3], "cost": [2, 4, 5, 1], "baseline_cost": [4, 4, 4, 2]})
    assert selection.per_task_cheaper(df) == (pytest.approx(2 / 3), 3)


def test_ratios_by_is_the_paired_ratio_of_each_group_in_order_of_first_appearance():
    df = pd.DataFrame({"group": ["b", "b", "a", "b"], "teacher": ["x", "x", "y", "z"], "seed": [0, 1, 0, 0],
                       "cost": [2, 4, 3, 1], "baseline_cost": [1, 2, 3, 2]})
    table = selection.ratios_by(df, ["group", "teacher"])
    assert list(zip(table["group"], table["teacher"], strict=True)) == [("b", "x"), ("a", "y"), ("b", "z")]
    for row, (g, t) in zip(table.itertuples(), [("b", "x"), ("a", "y"), ("b", "z")], strict=True):
        part = df[(df["group"] == g) & (df["teacher"] == t)]
        np.testing.assert_array_equal((row.ratio, row.low, row.high), selection.paired_ratio(part))  # NaN: 1 seed
    assert table["ratio"].tolist() == [2.0, 1.0, 0.5]
    assert selection.ratios_by(df, ["teacher"])["teacher"].tolist() == ["x", "y", "z"]


def test_summed_baseline_steps_pools_every_summed_episode():
    sums = pd.DataFrame({"seed": [0, 1], "episodes": [2, 6], "baseline_cost": [100, 900]})
    assert selection.summed_baseline_steps(sums) == 125.0  # (100 + 900) / 8, not the seeds' 50 and 150 averaged


def test_mean_steps_is_a_mean_of_per_seed_means():
    # Seed 0: steps 10 and 30 (mean 20); seed 1: 50.
    steps, n_seeds = selection.mean_steps(pd.DataFrame({"seed": [0, 0, 1], "steps": [10, 30, 50]}))
    assert n_seeds == 2 and steps.estimate == 35.0 and (steps.low, steps.high) == (20.0, 50.0)


def test_first_stays_below():
    assert first_stays_below([5, 1, 1], [2, 2, 2]) == 1
    assert first_stays_below([1, 3, 1, 1], [2, 2, 2, 2]) == 2  # a later excursion resets the start
    assert first_stays_below([1, 1], [2, 2]) == 0
    assert first_stays_below([1, 3], [2, 2]) is None  # above at the end: it never stays below
    assert first_stays_below([1, 2], [2, 2]) is None  # equal is not below


def test_crossing_of_a_synthetic_curve_at_a_known_episode():
    """Three seeds whose cost steps from 200 down to 50 at episode 40 against a flat baseline of 100: with a
    window of 1 every seed, and so every resample, crosses at episode 40 exactly."""
    episodes = np.arange(10, 110)  # episode numbers as the CSV has them, not column indices
    cost = np.where(episodes >= 40, 50.0, 200.0)[None].repeat(3, axis=0)
    found = crossing(cost, np.full_like(cost, 100.0), episodes, window=1, n_resamples=50)
    assert found.episode == 40 and (found.low, found.high) == (40.0, 40.0) and found.never == 0.0
    # Smoothed over 4 episodes: at 41 the window holds 200, 200, 50, 50 (mean 125); at 42 it holds 200, 50, 50,
    # 50 (87.5), the first mean below 100.
    assert crossing(cost, np.full_like(cost, 100.0), episodes, window=4, n_resamples=50).episode == 42


def test_crossing_that_never_happens_and_one_seed_that_differs():
    episodes = np.arange(20)
    never = crossing(np.full((2, 20), 5.0), np.full((2, 20), 1.0), episodes, window=1, n_resamples=40)
    assert never.episode is None and never.never == 1.0 and np.isnan(never.low)
    # Seed 1 never crosses: the mean curve does (at 10), but resamples of seed 1 alone do not.
    cost = np.stack([np.where(episodes >= 10, 0.0, 3.0), np.full(20, 1.5)])
    mixed = crossing(cost, np.ones((2, 20)), episodes, window=1, n_resamples=400)
    assert mixed.episode == 10 and 0.1 < mixed.never < 0.4  # both picks are seed 1 in a quarter of resamples


BY_TIME = Crossing(250, 200.0, 300.0, 0.0, 10)
"""A crossing whose interval lies wholly by episode 600 (10 seeds, as every crossing and interval here)."""
LATE = Crossing(800, 700.0, 900.0, 0.0, 10)
"""A crossing whose interval lies wholly after episode 600."""
NEVER = Crossing(None, float("nan"), float("nan"), 1.0, 10)
"""No resample crosses."""
WIDE = Crossing(250, 200.0, 1400.0, 0.0, 10)
"""A crossing whose interval reaches past episode 600."""
SOMETIMES = Crossing(250, 200.0, 300.0, 0.3, 10)
"""A crossing that 30% of the resamples never make."""
RARELY = Crossing(250, 200.0, 300.0, 0.01, 10)
"""A crossing that 1% of the resamples never make: more than the expanded tail of 10 seeds (0.86%)."""


@pytest.mark.parametrize(("ratio", "cross", "limit", "expected"), [
    (Interval(0.8, 0.7, 0.9), None, None, "holds"),  # wholly below 1, no crossing asked
    (Interval(0.8, 0.7, 0.9), BY_TIME, 600, "holds"),  # below 1 and the crossing's interval in time
    (Interval(0.8, 0.7, 0.9), LATE, 600, "does not hold"),  # below 1 but the crossing's interval too late
    (Interval(0.8, 0.7, 0.9), NEVER, 600, "does not hold"),  # below 1 but never crossing
    (Interval(0.8, 0.7, 0.9), WIDE, 600, "inconclusive"),  # the crossing's interval straddles the limit
    (Interval(0.8, 0.7, 0.9), SOMETIMES, 600, "inconclusive"),  # too many resamples never cross
    (Interval(0.8, 0.7, 0.9), RARELY, 600, "inconclusive"),  # 1% never cross: beyond the expanded tail
    (Interval(0.8, 0.7, 0.9), None, 600, "inconclusive"),  # a limit asked, no crossing known
    (Interval(0.99, 0.9, 1.1), None, None, "inconclusive"),  # straddles 1
    (Interval(0.99, 0.9, 1.1), BY_TIME, 600, "inconclusive"),
    (Interval(1.2, 1.0, 1.3), None, None, "does not hold"),  # at or above 1: low == 1 counts
    (Interval(1.2, 1.1, 1.3), BY_TIME, 600, "does not hold"),
])
def test_every_branch_of_the_verdict_rule(ratio, cross, limit, expected):
    assert verdict(ratio._replace(seeds=10), cross, limit) == expected


@pytest.mark.parametrize(("interval", "cross", "latest", "expected"), [
    (Interval(0.5, 0.45, 0.55), None, None, "met"),  # the upper end at the mark counts as met
    (Interval(0.56, 0.54, 0.57), None, None, "inconclusive"),
    (Interval(0.6, 0.56, 0.65), None, None, "missed"),
    (Interval(0.5, 0.45, 0.52), BY_TIME, 300, "met"),
    (Interval(0.5, 0.45, 0.52), Crossing(350, 310.0, 400.0, 0.0, 10), 300, "missed"),
    (Interval(0.5, 0.45, 0.52), WIDE, 300, "inconclusive"),
    (Interval(0.5, 0.45, 0.52), NEVER, 300, "missed"),
])
def test_a_mark_follows_the_interval_rule(interval, cross, latest, expected):
    assert mark(interval._replace(seeds=10), 0.55, cross, latest) == expected


def test_a_comparison_counts_the_seeds_on_which_the_first_is_cheaper():
    quads = np.array([[50, 100, 60, 100], [70, 100, 60, 100], [40, 100, 60, 100]], dtype=float)
    found = comparison(quads)
    assert found.cheaper == 2 and found.seeds == 3 == found.ratio.seeds
    assert found.ratio.estimate == pytest.approx((160 / 300) / (180 / 300))
    assert cheaper(Interval(0.9, 0.8, 0.95, 10)) == "cheaper" and cheaper(Interval(1.1, 1.05, 1.2, 10)) == "costlier"
    assert cheaper(Interval(1.0, 0.9, 1.1, 10)) == "inconclusive"
    assert both("met", "inconclusive") == "inconclusive" and both("met", "missed") == "missed"
    assert both("met", as_mark("cheaper")) == "met"


@pytest.mark.parametrize("n", [2, 3, 5, 10, 30])
def test_every_interval_is_the_expanded_percentile_of_its_resamples(n):
    """A ratio's interval (and so a mean's, a comparison's, a crossing's: one `percentile_interval`) is the
    quantiles of its resampled statistics at Hesterberg's expanded levels for its number of seeds, the interval
    Appendix F measures as "expanded", wider than the plain percentile's 2.5% and 97.5%."""
    pairs = np.random.default_rng(n).random((n, 2)) * [90, 100] + [10, 50]
    resampled = np.array([ratio_of_means(pairs[p]) for p in resample_seeds(n, 2_000)])
    found = ratio_interval(pairs, n_resamples=2_000)
    assert interval_levels(n) == expanded_levels(n) and found.seeds == n
    assert (found.low, found.high) == tuple(np.quantile(resampled, expanded_levels(n)))
    plain_low, plain_high = np.quantile(resampled, [0.025, 0.975])
    assert found.low <= plain_low and plain_high <= found.high
    measured = ratio_intervals(pairs[None], n_resamples=2_000)["expanded"][0]
    np.testing.assert_allclose((found.low, found.high), measured, rtol=1e-12)


def test_intervals_and_crossings_unpack_as_their_numbers_and_keep_their_seeds():
    found = bootstrap_ci([1.0, 2.0, 4.0, 8.0, 9.0])
    estimate, low, high = found
    assert found == (estimate, low, high) and found.seeds == 5
    assert pickle.loads(pickle.dumps(found)).seeds == 5 and found._replace(low=0.0).seeds == 5
    assert repr(Interval(1.0, 0.5, 1.5, 3)) == "Interval(estimate=1.0, low=0.5, high=1.5, seeds=3)"
    assert isinstance(found._replace(low=0.0), Interval) and found._replace(seeds=7).seeds == 7
    episode, low, high, never = BY_TIME
    assert BY_TIME.seeds == 10 and pickle.loads(pickle.dumps(BY_TIME)).seeds == 10
    assert isinstance(BY_TIME._replace(never=0.5), Crossing) and BY_TIME._replace(never=0.5).seeds == 10
    assert bootstrap_ci([5.0]).seeds == 1 and selection.paired_ratio(
        pd.DataFrame({"seed": [0, 1, 2], "cost": [1, 2, 3], "baseline_cost": [2, 2, 2]})).seeds == 3


@pytest.mark.parametrize(("seeds", "expected"), [
    (3, "holds (3 seeds: descriptive)"), (5, "holds (5 seeds: descriptive)"), (9, "holds (9 seeds: descriptive)"),
    (stats.MIN_VERDICT_SEEDS, "holds"), (30, "holds"),
])
def test_a_verdict_from_fewer_seeds_than_cover_says_it_is_descriptive(seeds, expected):
    assert verdict(Interval(0.8, 0.7, 0.9, seeds)) == expected
    assert verdict(Interval(0.8, 0.7, 0.9, seeds), BY_TIME._replace(seeds=seeds), 600) == expected


def test_every_decisive_word_from_too_few_seeds_is_marked_and_inconclusive_never_is():
    five = dict(seeds=5)
    assert verdict(Interval(1.2, 1.1, 1.3, **five)) == "does not hold (5 seeds: descriptive)"
    assert verdict(Interval(1.0, 0.9, 1.1, **five)) == "inconclusive"  # no wider interval would decide it
    assert cheaper(Interval(0.9, 0.8, 0.95, **five)) == "cheaper (5 seeds: descriptive)"
    assert cheaper(Interval(1.1, 1.05, 1.2, **five)) == "costlier (5 seeds: descriptive)"
    assert mark(Interval(0.5, 0.45, 0.52, **five), 0.55) == "met (5 seeds: descriptive)"
    assert mark(Interval(0.6, 0.58, 0.62, **five), 0.55) == "missed (5 seeds: descriptive)"
    assert as_mark("holds (5 seeds: descriptive)") == "met (5 seeds: descriptive)" and as_mark("holds") == "met"
    assert as_mark("inconclusive") == "inconclusive" and stats.plain("costlier (5 seeds: descriptive)") == "costlier"
    assert both("met (5 seeds: descriptive)", "met") == "met (5 seeds: descriptive)"
    assert both("missed (5 seeds: descriptive)", "missed") == "missed"  # a covering part decides it alone
    assert both("met (5 seeds: descriptive)", "inconclusive") == "inconclusive"
    assert described("holds", 10) == "holds" and described("inconclusive", 2) == "inconclusive"
    # From seeds: five seeds wholly below 1 hold, descriptively.
    pairs = np.column_stack([np.array([50.0, 60.0, 55.0, 58.0, 52.0]), np.full(5, 100.0)])
    assert verdict(ratio_interval(pairs)) == "holds (5 seeds: descriptive)"
    assert verdict(ratio_interval(np.tile(pairs, (2, 1)))) == "holds"


def test_a_verdict_refuses_an_interval_whose_seeds_are_unknown():
    with pytest.raises(ValueError, match="number of seeds is not known"):
        verdict(Interval(0.8, 0.7, 0.9))
    with pytest.raises(ValueError, match="number of seeds is not known"):
        verdict(Interval(0.8, 0.7, 0.9, 10), BY_TIME._replace(seeds=None), 600)


def test_a_crossing_is_judged_at_the_expanded_tail_of_its_seeds():
    assert stats.tails(RARELY) == pytest.approx(expanded_levels(10)[0]) and 0.008 < stats.tails(RARELY) < 0.01
    assert not stats.crossed_by(RARELY, 600) and stats.crossed_by(RARELY._replace(never=0.005), 600)
    assert stats.crossed_late(NEVER._replace(never=0.995), 600)  # past 1 - 0.86% of resamples never cross
    assert not stats.crossed_late(NEVER._replace(never=0.99), 600)
    # A crossing computed from seeds carries their number, and with one seed has no interval.
    episodes = np.arange(20)
    cost = np.where(episodes >= 10, 0.0, 3.0)[None].repeat(3, axis=0)
    assert crossing(cost, np.ones((3, 20)), episodes, window=1, n_resamples=40).seeds == 3
    one = crossing(cost[:1], np.ones((1, 20)), episodes, window=1, n_resamples=40)
    assert one.episode == 10 and np.isnan(one.low) and one.seeds == 1


def test_last_episodes_of_a_run_and_of_a_test_phase():
    df = pd.DataFrame({"episode": range(1000), "phase": ["train"] * 600 + ["test"] * 400})
    assert selection.last_episodes(df, "interpolation")["episode"].tolist() == list(range(500, 1000))
    assert selection.last_episodes(df, "extrapolation")["episode"].tolist() == list(range(600, 1000))
    assert selection.first_episodes(df.iloc[100:])["episode"].tolist() == list(range(100, 600))


def _loop(values, statistic, n_resamples: int = 2_000):
    """The bootstrap as the definition reads: the statistic of every resample, one at a time."""
    values = np.asarray(values, dtype=np.float64)
    resampled = np.array([statistic(values[p]) for p in resample_seeds(len(values), n_resamples)])
    return Interval(float(statistic(values)), *percentile_interval(resampled, len(values)))


@pytest.mark.parametrize("n", [2, 3, 7, 8, 9, 10, 30, 129])
def test_the_vectorised_bootstraps_are_the_loop_over_resamples_bit_for_bit(n):
    """Means, ratios of means and ratios of ratios, for seed counts on both sides of numpy's 8-way pairwise sum."""
    rng = np.random.default_rng(n)
    quads = rng.random((n, 4)) * [3000, 4000, 2000, 2500]
    assert bootstrap_ci(quads[:, 0], n_resamples=2_000) == _loop(quads[:, 0], np.mean)
    assert bootstrap_means(quads[:, :2], n_resamples=2_000) == _loop(quads[:, :2], ratio_of_means)
    assert bootstrap_ci(quads, n_resamples=2_000, statistic=ratio_of_ratios) == _loop(quads, ratio_of_ratios)


def _crossing_loop(cost, baseline, episodes, window, n_resamples):
    """`crossing` as the definition reads: one resample at a time, one curve at a time."""
    def at(c, b):
        i = first_stays_below(moving_average(c, window), moving_average(b, window))
        return None if i is None else int(episodes[i])

    found = [at(cost[p].mean(0), baseline[p].mean(0)) for p in resample_seeds(len(cost), n_resamples)]
    crossed = np.array([f for f in found if f is not None], dtype=np.float64)
    low, high = percentile_interval(crossed, len(cost)) if len(crossed) else (np.nan, np.nan)
    return at(cost.mean(0), baseline.mean(0)), low, high, 1.0 - len(crossed) / len(found)


def _falling_curves(rng, least_seeds: int, least_episodes: int) -> tuple[np.ndarray, np.ndarray]:
    """(cost, baseline), float (n_seeds, n_episodes) of random sizes: a cost falling through a flat baseline."""
    n_seeds, n_episodes = int(rng.integers(least_seeds, 12)), int(rng.integers(least_episodes, 400))
    cost = rng.random((n_seeds, n_episodes)) * 100 * np.linspace(1.2, 0.8, n_episodes)
    return cost, rng.random((n_seeds, n_episodes)) * 100


@pytest.mark.parametrize("seed", range(6))
def test_the_vectorised_crossing_is_the_loop_over_resamples_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    cost, baseline = _falling_curves(rng, 2, 5)
    n_seeds, n_episodes = cost.shape
    episodes = np.arange(n_episodes) + int(rng.integers(0, 300))
    window = int(rng.integers(1, 60))
    got = crossing(cost, baseline, episodes, window, n_resamples=250)
    assert got.seeds == n_seeds
    np.testing.assert_array_equal(np.array(got, dtype=float),
                                  np.array(_crossing_loop(cost, baseline, episodes, window, 250), dtype=float))


@pytest.mark.parametrize("seed", range(4))
def test_the_crossing_kernel_is_its_numpy_statement_bit_for_bit(seed):
    rng = np.random.default_rng(seed)
    cost, baseline = _falling_curves(rng, 1, 1)
    picks = resample_seeds(len(cost), 300)
    for window in (1, int(rng.integers(2, 60)), cost.shape[1] + 5):
        assert np.array_equal(stats._resampled_crossings(cost, baseline, picks, window),
                              stats.resampled_crossings_reference(cost, baseline, picks, window))


def test_moving_average_of_rows_is_each_rows_own():
    rows = np.random.default_rng(0).random((3, 40))
    assert np.array_equal(moving_average(rows, 7), np.array([moving_average(row, 7) for row in rows]))


# --- curgen.analysis.selection ---


def test_measured_takes_the_test_phase_of_extrapolation_and_the_frozen_episodes_of_zero_shot():
    extrapolation = extrapolation_run("extrapolation", "paper", "literal", 0, 50, n_train=3, n_test=2)
    assert selection.measured(extrapolation, "extrapolation")["episode"].tolist() == [3, 4]
    zero_shot = pd.concat([run("zero-shot", "paper", "literal", 0, [100] * 2, phase="train"),
                           run("zero-shot", "paper", "literal", 0, [50] * 3, phase="zero-shot", first_episode=2)])
    assert selection.measured(zero_shot, "zero-shot")["episode"].tolist() == [2, 3, 4]
    interpolation = run("interpolation", "paper", "literal", 0, [1] * 4)
    assert selection.measured(interpolation, "interpolation") is interpolation
    # The ratio of extrapolation counts its test phase alone: 50 over 100, the 100s of the train phase left out.
    assert selection.paired_ratio(selection.last_episodes(extrapolation, "extrapolation")).estimate == 0.5


def test_on_seeds_and_ablation_runs_pair_the_main_runs_with_the_ablation():
    main = pd.concat([run("interpolation", "paper", "literal", s, [100]) for s in (0, 1, 2)], ignore_index=True)
    ablation = pd.concat([run("interpolation", "mask-forced", "literal", s, [80]) for s in (0, 2)]
                         + [extrapolation_run("extrapolation", "mask-forced", "literal", 0, 90)], ignore_index=True)
    assert selection.on_seeds(main, ablation)["seed"].tolist() == [0, 2]
    both = selection.ablation_runs(main, ablation, "interpolation")
    assert list(zip(both["teacher"], both["seed"], strict=True)) == [("paper", 0), ("paper", 2), ("mask-forced", 0),
                                                                     ("mask-forced", 2)]
    long = run("interpolation", "mask-forced", "literal", 0, [70] * 3)
    assert len(selection.shorter_run(long, ablation)) == 2  # its interpolation rows, not its extrapolation run


def test_paired_ratio_of_ratios_pairs_seeds():
    num = pd.concat([run("x", "a", "r", 0, [2], baseline=1), run("x", "a", "r", 1, [4], baseline=2)])
    den = pd.concat([run("x", "b", "r", 0, [1], baseline=1), run("x", "b", "r", 1, [3], baseline=3)])
    assert selection.paired_ratio_of_ratios(num, den) == pytest.approx((2.0, 2.0, 2.0))
    assert ratio_of_ratios(np.array([[3.0, 1.5, 2.0, 2.0]])) == 2.0
    with pytest.raises(ValueError, match="same seeds"):
        selection.paired_ratio_of_ratios(num, den[den["seed"] == 0])


def test_crossing_of_a_run_uses_the_csv_episode_numbers_and_the_limit_of_its_claim():
    # Cost 200 for the first 40 episodes, 50 after, against 100: a 50-episode window holding k of the 200s
    # averages 50 + 3k, below 100 for k <= 16, so from the run's 74th episode (index 73) on. Its number is the
    # CSV's: the run starts at episode 1000.
    rows = pd.concat([run("extrapolation", "paper", "literal", s, np.where(np.arange(300) < 40, 200, 50),
                          phase="test", first_episode=1000) for s in (0, 1)], ignore_index=True)
    found = selection.crossing(rows)
    assert found.episode == 1073 and (found.low, found.high, found.never) == (1073.0, 1073.0, 0.0)
    assert selection.crossing_limit("interpolation") == selection.CROSSING_LIMIT == 600
    assert selection.crossing_limit("extrapolation") is None


def test_a_verdict_asks_a_crossing_only_of_a_curriculum_that_learns():
    def rows(teacher):
        return run("interpolation", teacher, "literal", 0, [1, 2])

    assert selection.verdict_limit(rows("paper"), "interpolation") == selection.CROSSING_LIMIT
    assert selection.verdict_limit(rows("my-own-teacher"), "interpolation") == selection.CROSSING_LIMIT
    assert selection.verdict_limit(rows("natural"), "interpolation") is None
    assert selection.verdict_limit(rows("random"), "interpolation") is None
    assert selection.verdict_limit(rows("paper"), "extrapolation") is None
    assert selection.learns(rows("paper")) and not selection.learns(rows("natural"))


def test_natural_by_relation_takes_interpolation_per_relation_then_all():
    natural = pd.concat([run("interpolation", "natural", "literal", 0, [1, 2], relation=rel) for rel in RELATIONS]
                        + [extrapolation_run("extrapolation", "natural", "literal", 0, 5)], ignore_index=True)
    got = [(reading, rel, len(part)) for reading, rel, part in selection.natural_by_relation(natural)]
    assert got == [("literal", "same", 2), ("literal", "adjacent", 2), ("literal", "diagonal", 2),
                   ("literal", "all", 6)]


def _sums(teacher: str, reading: str, goal_reward: float, seed: int, relation: str, episodes: int, cost: int,
          baseline: int) -> dict:
    """A stored row of the sensitivity schema that sums ``episodes`` episodes of a fixed curriculum."""
    return {"experiment": "sensitivity", "teacher": teacher, "reading": reading, "goal_reward": goal_reward,
            "seed": seed, "phase": "sweep", "relation": relation, "episodes": episodes, "episode": -1, "task": -1,
            "curriculum": "", "n_sources": episodes, "source_steps": 0, "target_steps": cost, "cost": cost,
            "baseline_cost": baseline, "capped": 0, "baseline_capped": 0, "epsilon": 0.0}


def test_sweep_parts_take_a_learning_teacher_late_and_a_fixed_curriculum_whole():
    fixed = pd.DataFrame([_sums("natural", "R=5", 5.0, 0, rel, 100, 50, 100) for rel in RELATIONS])
    learning = run("interpolation", "best", "R=0", 0, [1] * 200 + [3] * 500).assign(
        goal_reward=0.0, episodes=1, capped=0, baseline_capped=0)
    got = [(teacher, reward, sums) for teacher, reward, sums in selection.sweep_parts(
        pd.concat([fixed, learning], ignore_index=True))]
    assert [(teacher, reward) for teacher, reward, _ in got] == [("best", 0.0), ("natural", 5.0)]  # R ascending
    best, natural = got[0][2], got[1][2]
    # The teacher's last 500 episodes (cost 3 each, baseline 100), summed; the stored sums as they are.
    assert best[["seed", "relation", "episodes", "cost", "baseline_cost"]].values.tolist() == [
        [0, "adjacent", 500, 1500, 50_000]]
    assert sorted(natural["relation"]) == sorted(RELATIONS) and natural["episodes"].tolist() == [100] * 3


def test_sweep_ratio_by_hand():
    """Seed 0 sums 100 episodes over two relations (mean cost 3, mean baseline 2), seed 1 sums 100 in one (4 and
    1): the per-seed means divide each seed's sums by its episodes, and the ratio is 3.5 / 1.5."""
    sums = selection.sweep_sums(pd.DataFrame([_sums("natural", "R=5", 5.0, 0, "same", 40, 60, 20),
                                              _sums("natural", "R=5", 5.0, 0, "adjacent", 60, 240, 180),
                                              _sums("natural", "R=5", 5.0, 1, "same", 100, 400, 100)]))
    assert selection.summed_means(sums).values.tolist() == [[3.0, 2.0], [4.0, 1.0]]
    assert selection.summed_ratio(sums) == ratio_interval([[3.0, 2.0], [4.0, 1.0]])
    assert selection.summed_ratio(sums).estimate == pytest.approx(3.5 / 1.5)


def test_a_crossing_asked_again_is_the_one_computed_for_equal_inputs_only():
    rng = np.random.default_rng(3)
    cost = 100.0 - np.arange(60) + rng.normal(0, 5, size=(4, 60))
    baseline, episodes = np.full_like(cost, 70.0), np.arange(60)
    first = crossing(cost, baseline, episodes, window=5, n_resamples=200)
    assert crossing(cost.copy(), baseline, episodes, window=5, n_resamples=200) is first
    assert first == stats._crossing(cost, baseline, episodes, 5, 200, stats.LEVEL)
    nudged = cost.copy()
    nudged[0, -1] += 1e-9
    assert stats._digest(nudged) != stats._digest(cost)
    assert crossing(cost, baseline, episodes, window=5, n_resamples=201) is not first
    assert stats._digest(cost.astype(np.float32)) != stats._digest(cost)
