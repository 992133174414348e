"""A curriculum's share of the attainable saving (`curgen.analysis.limits.judge`) on hand-made rows: a share
known by hand, 'beyond', 'no saving', the population it is taken on, and its bootstrap interval. No student
runs: seconds."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen.analysis import limits
from curgen.analysis.limits import Judgement, judge, matched_per_seed, pair_of, share_interval
from curgen.analysis.stats import Interval
from curgen.report.format import share_text
from curgen.world import gridworld as gw

TEST_TASKS = gw.split()[1][:4].tolist()
"""Four test tasks (top-left to bottom-right): the limit is measured on the first two."""
LIMIT_SEEDS = tuple(range(1000, 1030))
RUN_SEEDS = tuple(range(10))
ROOMS = limits.ROOMS_REFERENCE
"""The limit the synthetic searches below hold (their kind 'rooms-cap')."""


def base(task: int, seed: int) -> int:
    """A paired target-only cost that varies by task and seed, a multiple of 10 so that ratio * base is exact."""
    return 1000 + 100 * (seed % 4) + 10 * (task % 3)


def frame(tasks, seeds, ratio, **columns) -> pd.DataFrame:
    """One row per (task, seed) costing ``ratio`` (a number, or task -> number) times its paired target-only cost."""
    at = ratio if callable(ratio) else (lambda task: ratio)
    rows = [{"task": t, "seed": s, "cost": at(t) * base(t, s), "baseline_cost": base(t, s)}
            for t in tasks for s in seeds]
    df = pd.DataFrame(rows)
    return df.assign(**columns)


def search_of(tasks, ratio, kind="rooms-cap", reading="goal-reward") -> pd.DataFrame:
    """search.csv's stage-2 rows of one limit ``kind`` on ``tasks``, with their pairs and relations."""
    df = frame(tasks, LIMIT_SEEDS, ratio, stage="stage2", kind=kind, reading=reading)
    pairs = pair_of(df["task"])
    relation = {gw.pair_name(p): gw.pair_relation(p) for p in gw.ROOM_PAIRS}
    return df.assign(pair=pairs, relation=[relation[p] for p in pairs])


def test_a_share_known_by_hand():
    search = search_of(TEST_TASKS[:2], 0.6)
    j = judge(frame(TEST_TASKS[:2], RUN_SEEDS, 0.8), search, "goal-reward", "test", ROOMS)
    assert j.status == "share" and j.population == "tasks" and j.tasks == 2
    assert j.ratio.estimate == pytest.approx(0.8) and j.limit.estimate == pytest.approx(0.6)
    # every resample keeps the ratios (cost is ratio * baseline on every seed): the interval is the point
    assert j.share == pytest.approx(Interval(0.5, 0.5, 0.5))
    assert share_text(j) == "50% [50%, 50%]"


def test_a_learned_teacher_is_held_to_the_per_task_limit_by_default():
    # the per-task limit at the cap: per task, the cross-fitted best of its stage-1 top k and the beam's longer ones
    search = pd.concat([search_of(TEST_TASKS[:2], 0.6, kind="top-1"), search_of(TEST_TASKS[:2], 0.4, kind="long-4")])
    j = judge(frame(TEST_TASKS[:2], RUN_SEEDS, 0.7), search, "goal-reward", "test")
    assert limits.YARDSTICK == "per-task-cap" and j.limit.estimate == pytest.approx(0.4)
    assert j.share.estimate == pytest.approx(0.5)


def test_no_share_where_the_limit_saves_under_five_percent():
    j = judge(frame(TEST_TASKS[:2], RUN_SEEDS, 1.1), search_of(TEST_TASKS[:2], 0.97), "goal-reward", "test", ROOMS)
    assert limits.MIN_SAVING == 0.05 and j.status == "little"
    assert share_text(j) == "under 5% to save: limit 0.970"


def test_a_curriculum_cheaper_than_the_limit_is_beyond_it():
    search = search_of(TEST_TASKS[:2], 0.6)
    j = judge(frame(TEST_TASKS[:2], RUN_SEEDS, 0.5), search, "goal-reward", "test", ROOMS)
    assert j.status == "beyond" and j.share.estimate == pytest.approx(1.25)
    assert share_text(j) == "beyond: 0.500 vs limit 0.600"


def test_a_limit_whose_interval_reaches_1_leaves_no_saving():
    run = frame(TEST_TASKS[:2], RUN_SEEDS, 1.1)
    exact = judge(run, search_of(TEST_TASKS[:2], 1.0), "goal-reward", "test", ROOMS)
    assert exact.status == "no saving" and np.isnan(exact.share.estimate)
    assert share_text(exact) == "no saving"
    # a limit just below 1 whose seeds straddle it: its point saves, its interval does not exclude no saving
    rng = np.random.default_rng(3)
    noise = dict(zip(LIMIT_SEEDS, rng.normal(0.0, 0.02, len(LIMIT_SEEDS)), strict=True))
    noisy = search_of(TEST_TASKS[:2], 1.0)
    noisy["cost"] = [c * (0.997 + noise[s]) for c, s in zip(noisy["cost"], noisy["seed"], strict=True)]
    j = judge(run, noisy, "goal-reward", "test", ROOMS)
    assert j.limit.estimate < 1 <= j.limit.high
    assert j.status == "no saving"


def test_on_the_test_pair_only_the_limits_tasks_count():
    search = search_of(TEST_TASKS[:2], 0.6)
    # the run's other two test tasks cost twice target-only: they must not enter
    run = frame(TEST_TASKS, RUN_SEEDS, lambda t: 0.8 if t in TEST_TASKS[:2] else 2.0)
    j = judge(run, search, "goal-reward", "test", ROOMS)
    assert j.tasks == 2 and j.share.estimate == pytest.approx(0.5)
    # taken on every test task instead, the pooled ratio is 1.4 and the share (1 - 1.4) / 0.4
    pooled = judge(run, search, "goal-reward", "test", ROOMS, population="pairs")
    assert pooled.tasks == 4 and pooled.ratio.estimate == pytest.approx(1.4, rel=1e-2)
    assert pooled.share.estimate == pytest.approx((1 - pooled.ratio.estimate) / 0.4)


def test_a_task_met_twice_in_a_seed_counts_once():
    search = search_of(TEST_TASKS[:2], 0.6)
    run = frame(TEST_TASKS[:2], RUN_SEEDS, 0.8)
    repeated = pd.concat([run, frame(TEST_TASKS[:1], RUN_SEEDS, 0.4)], ignore_index=True)
    # task 0 averages 0.6 over its two rows, task 1 stays at 0.8: equal weights, not 2:1
    per_seed, _ = matched_per_seed(repeated, search, "tasks")
    b0, b1 = base(TEST_TASKS[0], 0), base(TEST_TASKS[1], 0)
    assert per_seed[0] == pytest.approx([(0.6 * b0 + 0.8 * b1) / 2, (b0 + b1) / 2])


def test_over_every_task_each_pair_weighs_its_population():
    same, adjacent = gw.pair_tasks((0, 0))[:4].tolist(), gw.pair_tasks((0, 1))[:2].tolist()
    search = pd.concat([search_of(same[:2], 0.5), search_of(adjacent[:1], 0.5)], ignore_index=True)
    # the run meets three same-room targets and one adjacent one per seed; the pairs weigh 600 and 625
    run = pd.concat([frame(same[1:], RUN_SEEDS, 0.5), frame(adjacent[1:], RUN_SEEDS, 1.0)], ignore_index=True)
    j = judge(run, search, "goal-reward", "all", ROOMS)
    assert j.population == "pairs" and j.tasks == 4
    rows = run.assign(pair=pair_of(run["task"]))
    means = rows.groupby(["seed", "pair"])[["cost", "baseline_cost"]].mean().reset_index()
    w = means["pair"].map(limits.POPULATION)
    per_seed = (means.assign(c=w * means["cost"], b=w * means["baseline_cost"], w=w)
                .groupby("seed")[["c", "b", "w"]].sum())
    expected = (per_seed["c"] / per_seed["w"]).mean() / (per_seed["b"] / per_seed["w"]).mean()
    assert j.ratio.estimate == pytest.approx(expected)
    pooled = run["cost"].sum() / run["baseline_cost"].sum()
    assert abs(j.ratio.estimate - pooled) > 0.05  # the reweighting matters here: 3 of 4 rows are same-room
    assert j.share.estimate == pytest.approx((1 - expected) / 0.5)


def test_the_share_interval_covers_the_true_share():
    rng = np.random.default_rng(11)
    true_run, true_limit = 0.8, 0.6
    truth = (1 - true_run) / (1 - true_limit)
    covered, reps = 0, 300
    for _ in range(reps):
        b_run, b_limit = rng.uniform(900, 1100, 10), rng.uniform(900, 1100, 30)
        run = np.column_stack([b_run * rng.normal(true_run, 0.05, 10), b_run])
        limit = np.column_stack([b_limit * rng.normal(true_limit, 0.03, 30), b_limit])
        estimate, low, high = share_interval(run, limit, n_resamples=2000)
        assert low <= estimate <= high
        covered += low <= truth <= high
    assert 0.88 <= covered / reps <= 0.99


def test_the_two_sets_of_seeds_are_resampled_apart():
    rng = np.random.default_rng(5)
    b = rng.uniform(900, 1100, 12)
    seeds = np.column_stack([b * rng.normal(0.7, 0.05, 12), b])
    # with the same indices for both, every resample's share would be exactly 1
    estimate, low, high = share_interval(seeds, seeds)
    assert estimate == pytest.approx(1.0) and low < 0.95 and high > 1.05
    single = share_interval(seeds[:1], seeds)
    assert np.isnan(single.low) and np.isnan(single.high)


def test_judge_names_what_it_cannot_take():
    search = search_of(TEST_TASKS[:2], 0.6)
    run = frame(TEST_TASKS[:2], RUN_SEEDS, 0.8)
    with pytest.raises(ValueError, match="limit 'rooms-everything' is unknown"):
        judge(run, search, "goal-reward", "test", "rooms-everything")
    with pytest.raises(ValueError, match="scope 'everywhere' is unknown"):
        judge(run, search, "goal-reward", "everywhere")
    with pytest.raises(ValueError, match="reading 'literal' is not in search.csv"):
        judge(run, search, "literal", "test")
    with pytest.raises(ValueError, match="population 'rooms' is unknown"):
        judge(run, search, "goal-reward", "test", ROOMS, population="rooms")
    with pytest.raises(ValueError, match="limit 'rooms-only' has no rows"):
        judge(run, search, "goal-reward", "test", "rooms-only")
    with pytest.raises(ValueError, match="no row of the curriculum lies on the limit's tasks"):
        judge(frame(TEST_TASKS[2:], RUN_SEEDS, 0.8), search, "goal-reward", "test", ROOMS)


def test_cost_may_come_as_its_two_parts():
    search = search_of(TEST_TASKS[:2], 0.6)
    run = frame(TEST_TASKS[:2], RUN_SEEDS, 0.8)
    parts = run.drop(columns="cost").assign(source_steps=run["cost"] * 0.25, target_steps=run["cost"] * 0.75)
    assert judge(parts, search, "goal-reward", "test", ROOMS) == judge(run, search, "goal-reward", "test", ROOMS)


def test_share_text_without_an_interval():
    one = Judgement("share", Interval(0.62, float("nan"), float("nan")), Interval(0.8, 0.7, 0.9),
                    Interval(0.6, 0.5, 0.7), 2, "tasks")
    assert share_text(one) == "62%"
    assert share_text(one._replace(share=Interval(-1.444, -2.0, -1.0))) == "-144% [-200%, -100%]"


def test_search_limits_are_the_search_tables_ratios_of_the_limits_kind(repo, tmp_path):
    """`limits.search_limits`, measured on each limit's own rows, gives the ratio and interval the search's table
    (`limits.ratios`, every kind at once) gives that limit's kind, for the rooms-level reference and the
    per-task limit; it hands out a copy of what it keeps, and nothing without a search.csv."""
    table = limits.ratios(limits.load(repo / "results"))
    for name in (limits.ROOMS_REFERENCE, limits.YARDSTICK):
        found = limits.search_limits(repo / "results", name)
        rows = table[(table["kind"] == limits.LIMITS[name]) & table["scope"].isin(["all", "test"])]
        assert set(found) == set(zip(rows["reading"], rows["scope"], strict=True)) and found
        for row in rows.itertuples():
            np.testing.assert_allclose(found[(row.reading, row.scope)], (row.ratio, row.low, row.high), rtol=1e-12)
        found.clear()
        assert limits.search_limits(repo / "results", name)  # the kept answer is not the caller's to change
    assert limits.search_limits(repo / "results", limits.ROOMS_REFERENCE, ("test",)).keys() == {
        (reading, "test") for reading in dict.fromkeys(table["reading"])}
    assert limits.search_limits(tmp_path) == {}  # no search.csv: no limit
    with pytest.raises(ValueError, match="unknown"):
        limits.search_limits(repo / "results", "rooms")


def test_cap_picks_divide_the_caps_stage1_cost_by_the_cheapest_short_curriculum():
    rows = [("rooms-cap", "TL>TR", "adjacent", "S(TL>TR) D D D T", 90), ("pair", "TL>TR", "adjacent", "D T", 120),
            ("pair", "TL>TR", "adjacent", "S(TL>TR) T", 100), ("rooms-cap", "TL>TL", "same", "T", 50),
            ("pair", "TL>TL", "same", "T", 50), ("rooms-cap", "TL>TL", "same", "T", 40)]
    df = pd.DataFrame([{"reading": "literal", "stage": "stage1-pair", "kind": k, "pair": p, "relation": r,
                        "curriculum": c, "cost": cost} for k, p, r, c, cost in rows])
    df = pd.concat([df, df.assign(reading="goal-reward", cost=1)], ignore_index=True)
    picks = limits.cap_picks(df, "literal")
    assert picks.columns.tolist() == ["relation", "pair", "curriculum", "ratio"]
    assert picks["pair"].tolist() == ["TL>TR", "TL>TL", "TL>TL"] and picks["relation"].tolist()[0] == "adjacent"
    np.testing.assert_allclose(picks["ratio"], [0.9, 1.0, 0.8])  # against the cheapest of each pair's short ones


def test_a_limits_rows_are_taken_once_per_frame(repo):
    """The report judges hundreds of curricula against a few limits: `limit_rows` takes a limit's rows once per
    search frame, and the same rows again for an equal frame that is another object."""
    search = limits.load(repo / "results")
    rows = limits.limit_rows(search, "goal-reward", "test")
    assert limits.limit_rows(search, "goal-reward", "test") is rows
    again = limits.limit_rows(search.copy(), "goal-reward", "test")
    assert again is not rows and again.equals(rows)
    assert not limits.limit_rows(search, "literal", "test").equals(rows)
