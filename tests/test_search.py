"""The curriculum search: the empty curriculum is the baseline, the search's stage-1 table equals a
plain loop over curricula, prefix sharing equals training from scratch, the stage-2 seeds never selected, and
the report's arithmetic by hand. Tiny sizes: seconds."""

from __future__ import annotations

import gzip
from dataclasses import replace
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from curgen.analysis.limits import (
    LIMITS,
    ROOMS_REFERENCE,
    attainable,
    cross_fitted_best,
    in_scope,
    judge,
    limit_intervals,
    per_seed,
    ratios,
    rooms_only_limits,
    share_of_saving,
)
from curgen.config import QUICK_SEARCH, RunConfig, SearchConfig, StudentConfig
from curgen.report import tables as report
from curgen.report.tables import long_table, search_table
from curgen.results import SCHEMAS, csv_path, read_csv, write_csv
from curgen.seeding import student_seed
from curgen.studies import search
from curgen.studies.experiments import run_baseline, target_only
from curgen.studies.search import (
    STRATA,
    all_curricula,
    build_trie,
    curriculum_name,
    expected_rows,
    run_reference,
    run_search,
    run_trie,
    sample_tasks,
)
from curgen.teachers.fixed import natural_actions
from curgen.world import gridworld as gw
from curgen.world import symmetry
from curgen.world.gridworld import ROOM_PAIRS, TEST_PAIR
from curgen.world.student import Student

TINY = SearchConfig(tasks_per_relation=8, test_tasks=2, stage1_seeds=(0, 1), stage2_seeds=(1000, 1001, 1002),
                    max_sources=2, top=2, beam_tasks=1, beam_width=2, long_max_sources=3, cap_beam_width=2)
"""Small enough for seconds, big enough for every kind of row: 26 tasks, 91 curricula, beams to 3 sources."""
EXHAUSTIVE = SearchConfig(tasks_per_relation=8, test_tasks=2, stage1_seeds=(0, 1), stage2_seeds=(1000, 1001),
                          max_sources=1, top=1, beam_tasks=0, beam_width=1, long_max_sources=2, cap_beam_width=9)
"""A rooms-level beam as wide as every curriculum of max_sources = 1: its candidates are every curriculum of 2
sources, so the pick at the cap is the cheapest of every curriculum of at most 2."""
CONFIG = RunConfig()
GOAL = CONFIG.student_for("goal-reward")


@pytest.fixture(scope="module")
def tiny() -> pd.DataFrame:
    return run_search(CONFIG, "goal-reward", 0, TINY)


@pytest.fixture(scope="module")
def results_dir(tiny, tmp_path_factory) -> Path:
    """A results folder whose search.csv holds the tiny study under both readings."""
    folder = tmp_path_factory.mktemp("results")
    both = pd.concat([tiny, run_search(CONFIG, "literal", 0, QUICK_SEARCH)], ignore_index=True)
    write_csv(both, csv_path(folder, "search"), SCHEMAS["search"])
    return folder


def rows(df: pd.DataFrame, **where) -> pd.DataFrame:
    for column, value in where.items():
        df = df[df[column] == value]
    return df


# --- the study's guarantees ---

@pytest.mark.parametrize("reading", ["literal", "goal-reward"])
def test_empty_curriculum_costs_the_baseline_task_by_task(reading):
    config = replace(CONFIG, baseline_stride=990)
    student = config.student_for(reading)
    empty = build_trie([()])
    for seed in (0, 1):
        baseline = run_baseline(config, reading, seed)
        costs = [run_trie(student, int(t), seed, empty) for t in baseline["task"]]
        assert [int(c.target_steps[0]) for c in costs] == baseline["steps"].tolist()
        assert all(int(c.source_steps[0]) == 0 for c in costs)


def test_the_study_pairs_every_curriculum_with_the_baseline_on_its_seed(tiny):
    stage2 = rows(tiny, stage="stage2")
    empty = rows(stage2, kind="target-only")
    assert (empty["cost"] == empty["baseline_cost"]).all() and (empty["source_steps"] == 0).all()
    for task, seed, cost in empty[["task", "seed", "cost"]].itertuples(index=False):
        assert cost == target_only(GOAL, int(task), int(seed), int(task)).steps
    # every candidate's paired target-only cost is that of the empty curriculum on the same task and seed
    paired = stage2.merge(empty[["task", "seed", "cost"]], on=["task", "seed"], suffixes=("", "_empty"))
    assert len(paired) == len(stage2) and (paired["baseline_cost"] == paired["cost_empty"]).all()
    stage1 = rows(tiny, stage="stage1", kind="target-only")
    for task, cost in stage1[["task", "cost"]].itertuples(index=False):
        assert cost == sum(target_only(GOAL, int(task), s, int(task)).steps for s in TINY.stage1_seeds)


def brute_force_sums(student: StudentConfig, task: int, seeds, curricula) -> list[int]:
    """Each curriculum's cost summed over ``seeds``, written as plainly as possible: a fresh student per
    curriculum and seed, the k-th task trained with student_seed(seed, task, k)."""
    start, goal = (int(c) for c in gw.TASKS[task])
    totals = []
    for curriculum in curricula:
        total = 0
        for seed in seeds:
            learner = Student(student)
            for k, action in enumerate(curriculum):
                if action == 8:
                    source = gw.dynamic_source(goal)
                else:
                    source = gw.static_source(action)
                total += learner.train(source, student_seed(seed, task, k)).steps
            total += learner.train(gw.target_task(start, goal), student_seed(seed, task, len(curriculum))).steps
        totals.append(total)
    return totals


def test_stage1_table_equals_a_brute_force_loop_over_curricula(tiny):
    sample = sample_tasks(TINY)
    curricula = all_curricula(TINY.max_sources)
    stage1 = rows(tiny, stage="stage1")
    for stratum in ("same", "adjacent", "test"):
        task = int(sample.loc[sample["stratum"] == stratum, "task"].iloc[0])
        totals = brute_force_sums(GOAL, task, TINY.stage1_seeds, curricula)
        order = sorted(range(len(curricula)), key=lambda i: (totals[i], i))  # cheapest first, ties to the first
        mine = rows(stage1, task=task).set_index("kind")
        for k in range(TINY.top):
            assert mine.loc[f"top-{k + 1}", "curriculum"] == curriculum_name(curricula[order[k]])
            assert mine.loc[f"top-{k + 1}", "cost"] == totals[order[k]]
        assert mine.loc["target-only", "cost"] == totals[0]
        assert (mine["baseline_cost"] == totals[0]).all()
        natural = tuple(natural_actions(task)[:-1])
        assert mine.loc["natural", "curriculum"] == curriculum_name(natural)
        assert mine.loc["natural", "cost"] == brute_force_sums(GOAL, task, TINY.stage1_seeds, [natural])[0]
        assert mine.loc["natural", "runs"] == len(TINY.stage1_seeds)


def test_pair_rows_add_up_a_brute_force_loop_over_the_pairs_tasks(tiny):
    sample = sample_tasks(TINY)
    pair = ROOM_PAIRS.index((1, 1))
    tasks = sample.loc[sample["pair"] == pair, "task"].tolist()
    curricula = all_curricula(TINY.max_sources)
    totals = np.sum([brute_force_sums(GOAL, t, TINY.stage1_seeds, curricula) for t in tasks], axis=0)
    mine = rows(tiny, stage="stage1-pair", pair="TR>TR", kind="pair")
    assert mine["curriculum"].tolist() == [curriculum_name(c) for c in curricula]
    assert mine["cost"].tolist() == totals.tolist()
    assert (mine["baseline_cost"] == totals[0]).all() and (mine["runs"] == len(tasks) * 2).all()
    rooms_only = rows(tiny, stage="stage2", kind="rooms-only", pair="TR>TR")["curriculum"].unique()
    assert rooms_only.tolist() == [curriculum_name(curricula[int(np.argmin(totals))])]


def pair_totals(tasks, seeds, curricula) -> np.ndarray:
    """Each curriculum's cost summed over a pair's ``tasks`` and ``seeds``, every curriculum trained from scratch
    (`run_reference`)."""
    return np.sum([run_reference(GOAL, int(t), s, curricula).cost for t in tasks for s in seeds], axis=0)


def test_rooms_cap_is_the_cheapest_curriculum_up_to_the_cap_when_the_beam_is_exhaustive():
    df = run_search(CONFIG, "goal-reward", 0, EXHAUSTIVE)
    sample = sample_tasks(EXHAUSTIVE)
    curricula = all_curricula(2)
    two = [i for i, c in enumerate(curricula) if len(c) == 2]
    for pair in ((1, 1), (0, 1), TEST_PAIR):
        name = gw.pair_name(pair)
        tasks = sorted(sample.loc[sample["pair"] == ROOM_PAIRS.index(pair), "task"])
        totals = pair_totals(tasks, EXHAUSTIVE.stage1_seeds, curricula)
        best = int(np.argmin(totals))  # ties to the first: fewer sources, then lexicographically
        cap = rows(df, stage="stage1-pair", kind="rooms-cap", pair=name)
        assert cap["curriculum"].item() == curriculum_name(curricula[best]) and cap["cost"].item() == totals[best]
        longest = two[int(np.argmin(totals[two]))]
        beam = rows(df, stage="stage1-pair", kind="pair-2", pair=name)
        assert beam["curriculum"].item() == curriculum_name(curricula[longest])
        assert beam["cost"].item() == totals[longest] and beam["baseline_cost"].item() == totals[0]
        # measured as the rooms-only pick is: every sampled task of the pair, every stage-2 seed
        measured = rows(df, stage="stage2", kind="rooms-cap", pair=name).sort_values(["task", "seed"])
        assert measured["cost"].tolist() == [int(run_reference(GOAL, t, s, [curricula[best]]).cost[0])
                                             for t in tasks for s in EXHAUSTIVE.stage2_seeds]
        assert (measured["n_sources"] == len(curricula[best])).all()


def test_rooms_cap_follows_a_plain_beam(tiny):
    """The narrow beam of TINY (width 2, from 2 sources to 3) on one pair, written out by hand."""
    sample = sample_tasks(TINY)
    pair = (2, 0)
    name = gw.pair_name(pair)
    tasks = sorted(sample.loc[sample["pair"] == ROOM_PAIRS.index(pair), "task"])
    curricula = all_curricula(2)
    totals = pair_totals(tasks, TINY.stage1_seeds, curricula)
    exact = sorted((c for c in curricula if len(c) == 2), key=lambda c: (totals[curricula.index(c)], c))
    beam = exact[:TINY.cap_beam_width]
    candidates = sorted({b[:p] + (x,) + b[p:] for b in beam for p in range(len(b) + 1) for x in range(9)})
    cost = pair_totals(tasks, TINY.stage1_seeds, candidates)
    longest = min(range(len(candidates)), key=lambda i: (cost[i], candidates[i]))
    assert rows(tiny, stage="stage1-pair", kind="pair-3", pair=name)["curriculum"].item() == curriculum_name(
        candidates[longest])
    short = int(np.argmin(totals))
    pick = candidates[longest] if cost[longest] < totals[short] else curricula[short]
    cap = rows(tiny, stage="stage1-pair", kind="rooms-cap", pair=name)
    assert cap["curriculum"].item() == curriculum_name(pick)
    assert cap["cost"].item() == min(cost[longest], totals[short])
    assert set(rows(tiny, stage="stage2", kind="rooms-cap", pair=name)["curriculum"]) == {curriculum_name(pick)}


@pytest.mark.parametrize("reading", ["literal", "goal-reward"])
def test_prefix_sharing_equals_training_from_scratch(reading):
    student = CONFIG.student_for(reading)
    rng = np.random.default_rng(0)
    longer = [tuple(int(a) for a in rng.integers(0, 9, size=n)) for n in (3, 4, 4, 5, 5, 5)]
    curricula = all_curricula(2) + longer + [longer[3][:4]]  # a repeat and a prefix of another
    trie = build_trie(curricula)
    for task, seed in ((4321, 0), (9876, 7)):
        shared, scratch = run_trie(student, task, seed, trie), run_reference(student, task, seed, curricula)
        np.testing.assert_array_equal(shared.source_steps, scratch.source_steps)
        np.testing.assert_array_equal(shared.target_steps, scratch.target_steps)
        np.testing.assert_array_equal(shared.capped, scratch.capped)
        assert shared.trained_steps < scratch.trained_steps


def test_stage2_seeds_are_disjoint_from_stage1_seeds(tiny):
    for config in (SearchConfig(), QUICK_SEARCH, TINY):
        assert not set(config.stage1_seeds) & set(config.stage2_seeds)
    with pytest.raises(ValueError, match=r"stage2_seeds \[2\] are also stage1_seeds"):
        SearchConfig(stage1_seeds=(0, 1, 2), stage2_seeds=(2, 3))
    assert set(rows(tiny, stage="stage2")["seed"]) == set(TINY.stage2_seeds)
    assert set(tiny.loc[tiny["stage"] != "stage2", "seed"]) == {-1}
    # and so are the student seeds they derive, for every task and curriculum position of the study
    tasks, depth = sample_tasks(TINY)["task"], TINY.long_max_sources + 1
    drawn = {s: {student_seed(seed, int(t), k) for seed in getattr(TINY, s) for t in tasks for k in range(depth)}
             for s in ("stage1_seeds", "stage2_seeds")}
    assert not drawn["stage1_seeds"] & drawn["stage2_seeds"]


def test_the_study_is_seeded(tiny):
    again = run_search(CONFIG, "goal-reward", 0, TINY)
    pd.testing.assert_frame_equal(again, tiny)
    other = run_search(CONFIG, "goal-reward", 0, replace(TINY, stage2_seeds=(2000, 2001, 2002)))
    assert not np.array_equal(rows(other, stage="stage2")["cost"], rows(tiny, stage="stage2")["cost"])
    pd.testing.assert_frame_equal(rows(other, stage="stage1").reset_index(drop=True),
                                  rows(tiny, stage="stage1").reset_index(drop=True))


def test_rows_and_schema(tiny, results_dir):
    assert len(tiny) == expected_rows(CONFIG, "goal-reward", TINY)
    assert list(tiny.columns) == list(search.SEARCH_SCHEMA)
    assert len(read_csv(csv_path(results_dir, "search"), SCHEMAS["search"])) == (
        expected_rows(CONFIG, "goal-reward", TINY) + expected_rows(CONFIG, "literal", QUICK_SEARCH))
    assert (tiny["cost"] == tiny["source_steps"] + tiny["target_steps"]).all()
    assert (tiny["n_sources"] == tiny["curriculum"].str.count(" ")).all()
    stage2 = rows(tiny, stage="stage2")
    assert set(stage2["kind"]) == {"target-only", "natural", "top-1", "top-2", "rooms-only", "rooms-cap", "transfer",
                                   "long-3"}
    assert set(rows(tiny, stage="stage1-pair")["kind"]) == {"pair", "pair-3", "rooms-cap"}
    assert (rows(tiny, stage="stage1-pair", kind="pair-3")["n_sources"] == 3).all()
    assert rows(stage2, kind="rooms-cap")["task"].nunique() == stage2["task"].nunique()
    assert set(rows(stage2, kind="transfer")["pair"]) == {"TL>BR"}
    assert stage2.groupby("kind")["task"].nunique()["long-3"] == 4  # one beam task per stratum
    assert (rows(stage2, kind="long-3")["n_sources"] == 3).all()
    no_beam = replace(TINY, beam_tasks=0)
    assert expected_rows(CONFIG, "literal", no_beam) == expected_rows(CONFIG, "literal", TINY) - 4 - 4 * 3
    assert expected_rows(CONFIG, "literal") == 192 * 5 + 64 * 2 + 16 * (820 + 3) + 30 * (192 * 7 + 48 + 64 * 2)


def test_run_search_wants_seed_zero():
    with pytest.raises(ValueError, match="seed 1 is not allowed"):
        run_search(CONFIG, "literal", 1, QUICK_SEARCH)


# --- the task sample ---

def test_sample_is_stratified_by_room_pair_and_nested():
    sample = sample_tasks(SearchConfig())
    counts = sample.groupby("stratum")["pair"].value_counts()
    assert set(counts["same"]) == {12} and set(counts["adjacent"]) == {6} and set(counts["diagonal"]) == {16}
    assert counts["test"].tolist() == [48]
    train, test = gw.split()
    assert set(sample.loc[sample["stratum"] == "test", "task"]) <= set(test.tolist())
    assert set(sample.loc[sample["stratum"] != "test", "task"]) <= set(train.tolist())
    rooms = gw.ROOM_OF[gw.TASKS[sample["task"]]]
    assert [tuple(r) for r in rooms] == [ROOM_PAIRS[p] for p in sample["pair"]]
    assert sample["task"].is_unique
    assert sample.groupby("stratum")["beam"].sum().to_dict() == {"adjacent": 16, "diagonal": 16, "same": 16,
                                                                 "test": 16}
    small = sample_tasks(TINY)
    assert set(small["task"]) <= set(sample["task"])  # a smaller sample is the start of a larger one
    assert set(small.loc[small["beam"], "task"]) <= set(sample.loc[sample["beam"], "task"])
    pd.testing.assert_frame_equal(sample_tasks(SearchConfig()), sample)


def test_strata_cover_the_9900_tasks():
    pairs = [p for stratum in STRATA.values() for p in stratum]
    assert sorted(pairs) == sorted(ROOM_PAIRS)
    assert sum(len(gw.pair_tasks(p)) for p in ROOM_PAIRS) == 9900


def test_transfer_picks_the_image_of_what_the_other_pairs_favour():
    curricula = all_curricula(2)
    index = {c: i for i, c in enumerate(curricula)}
    favourite = (gw.STATIC_SOURCES.index((0, 1)), 8)  # S(TL>TR) D, for the test pair
    pair_cost = {}
    for pair in STRATA["diagonal"]:
        cost = np.full(len(curricula), 100, dtype=np.int64)
        for h in symmetry.between(TEST_PAIR, pair):
            cost[index[symmetry.map_curriculum(h, favourite)]] = 10
        pair_cost[pair] = cost
    pair_cost[TEST_PAIR] = np.zeros(len(curricula), dtype=np.int64)  # the test pair's own data must be ignored
    assert search.transfer(pair_cost, curricula) == favourite
    with pytest.raises(ValueError, match="nothing to transfer"):
        search.transfer({TEST_PAIR: pair_cost[TEST_PAIR]}, curricula)


# --- configuration ---

@pytest.mark.parametrize("overrides, match", [
    ({"tasks_per_relation": 7}, "tasks_per_relation = 7"),
    ({"tasks_per_relation": 2000}, "tasks_per_relation = 2000"),
    ({"tasks_per_relation": 8.0}, "tasks_per_relation = 8.0"),
    ({"test_tasks": 0}, "test_tasks = 0"),
    ({"test_tasks": 626}, "test_tasks = 626"),
    ({"stage1_seeds": ()}, r"stage1_seeds = \(\)"),
    ({"stage1_seeds": [0, 1]}, r"stage1_seeds = \[0, 1\]"),
    ({"stage1_seeds": (0, 0)}, r"stage1_seeds = \(0, 0\)"),
    ({"stage2_seeds": (5,)}, r"stage2_seeds = \(5,\)"),
    ({"stage2_seeds": (5, -1)}, r"stage2_seeds = \(5, -1\)"),
    ({"max_sources": 0}, "max_sources = 0"),
    ({"max_sources": 5}, "max_sources = 5"),
    ({"top": 0}, "top = 0"),
    ({"beam_tasks": 49}, "beam_tasks = 49"),
    ({"beam_tasks": True}, "beam_tasks = True"),
    ({"beam_width": 0}, "beam_width = 0"),
    ({"long_max_sources": 2}, "long_max_sources = 2"),
    ({"cap_beam_width": 0}, "cap_beam_width = 0"),
    ({"max_sources": 1, "cap_beam_width": 10}, "cap_beam_width = 10"),
])
def test_search_config_rejects_bad_values(overrides, match):
    with pytest.raises(ValueError, match=match) as error:
        SearchConfig(**overrides)
    assert "\n" not in str(error.value) and "allowed" in str(error.value)


def test_search_config_defaults_are_the_specified_minimums():
    c = SearchConfig()
    assert (c.tasks_per_relation, c.test_tasks, len(c.stage1_seeds), len(c.stage2_seeds)) == (48, 48, 3, 30)
    assert (c.max_sources, c.top, c.long_lengths, c.cap_lengths, c.cap_beam_width) == (3, 3, (4, 5), (4, 5), 3)
    assert replace(c, beam_tasks=0).long_lengths == () and replace(c, beam_tasks=0).cap_lengths == (4, 5)
    assert search.n_curricula(3) == len(all_curricula(3)) == 820
    assert search.search_of(CONFIG) == c and search.search_of(CONFIG, QUICK_SEARCH) == QUICK_SEARCH


def test_curriculum_names_match_the_other_csvs():
    assert curriculum_name(()) == "T"
    assert curriculum_name((0, 8)) == "S(TL>TR) D T"
    tries = build_trie([(1, 2), (1,), (1, 2), ()])
    assert tries.parent.tolist() == [-1, 0, 1] and tries.node.tolist() == [2, 1, 2, 0]
    with pytest.raises(ValueError, match="curriculum"):
        build_trie([(9,)])


# --- the report and the figure ---

def test_share_of_saving_by_hand():
    assert share_of_saving(0.8, 0.6) == pytest.approx(0.5)
    assert share_of_saving(0.6, 0.6) == pytest.approx(1.0)
    assert share_of_saving(1.0, 0.6) == 0.0
    assert share_of_saving(1.2, 0.6) == pytest.approx(-0.5)
    assert np.isnan(share_of_saving(0.9, 1.0))


def test_weighting_and_cross_fitting_by_hand():
    # Two same-room tasks of one pair and one adjacent task: weights 300, 300, 625.
    frame = pd.DataFrame({"task": [1, 2, 3], "pair": ["TL>TL", "TL>TL", "TL>TR"], "seed": 0,
                          "cost": [10, 20, 40], "baseline_cost": [20, 20, 50]})
    w = np.array([300, 300, 625])
    np.testing.assert_allclose(per_seed(frame), [[(w * [10, 20, 40]).sum() / w.sum(), (w * [20, 20, 50]).sum()
                                                  / w.sum()]])
    # Seeds 0, 2 form one half, 1, 3 the other; top-2 is cheaper on half 0 and top-1 on half 1.
    costs = {("top-1", 0): 9, ("top-1", 2): 9, ("top-1", 1): 1, ("top-1", 3): 1,
             ("top-2", 0): 1, ("top-2", 2): 1, ("top-2", 1): 9, ("top-2", 3): 9}
    stage2 = pd.DataFrame([{"task": 5, "pair": "TL>TL", "kind": kind, "seed": seed, "cost": cost,
                            "baseline_cost": 10} for (kind, seed), cost in costs.items()])
    best = cross_fitted_best(stage2).sort_values("seed")
    assert best["cost"].tolist() == [9, 9, 9, 9]  # each half gets what the other half liked: no winner's curse
    assert best["kind"].unique().tolist() == ["best"]
    tie = stage2.assign(cost=5, curriculum=stage2["kind"])
    picked = cross_fitted_best(tie, ["top-2", "top-1"], "x")
    assert sorted(picked["seed"]) == [0, 1, 2, 3]
    assert set(picked["curriculum"]) == {"top-2"} and set(picked["kind"]) == {"x"}  # ties go to the first listed


def test_report_tables_and_limits(results_dir):
    table = search_table(results_dir)
    # per reading: 5 scopes of ratios, 6 paired comparisons (the transfer on the test pair, the cap on 5 scopes),
    # 3 relations of best curricula, 3 of the rooms-level curricula at the cap
    assert table.count("| goal-reward |") == 5 + 6 + 3 + 3 and table.count("| literal |") == 5 + 6 + 3 + 3
    assert "| goal-reward | test, TL>BR (625) | transfer | rooms-only |" in table
    assert "`" in table and "nan" not in table
    long = long_table(results_dir)
    assert "3 sources / at most 2" in long and "per-task best, at most 3 / at most 2" in long
    assert long.count("| goal-reward |") == 5
    limits = attainable(results_dir, "goal-reward", "all")
    assert set(limits) == {"natural", "rooms-only", "rooms-cap", "per-task", "per-task-cap"}
    assert set(attainable(results_dir, "literal", "test")) == set(LIMITS)
    table = ratios(read_csv(csv_path(results_dir, "search"), SCHEMAS["search"]))
    row = table[(table["reading"] == "goal-reward") & (table["scope"] == "all") & (table["kind"] == "rooms-only")]
    assert row["ratio"].item() == limits["rooms-only"] and row["low"].item() <= row["ratio"].item()
    with pytest.raises(ValueError, match="scope"):
        attainable(results_dir, "goal-reward", "everything")
    with pytest.raises(ValueError, match="reading"):
        attainable(results_dir, "R=5", "all")


def test_the_limits_at_the_cap(results_dir):
    df = read_csv(csv_path(results_dir, "search"), SCHEMAS["search"])
    table = ratios(df)
    cap = limit_intervals(df, ROOMS_REFERENCE)  # the rooms-level reference: rooms-cap
    assert set(cap) == {(r, s) for r in ("goal-reward", "literal") for s in ("all", "test")}
    for (reading, scope), interval in cap.items():
        row = table[(table["reading"] == reading) & (table["scope"] == scope) & (table["kind"] == "rooms-cap")]
        assert interval == (row["ratio"].item(), row["low"].item(), row["high"].item())
    assert rooms_only_limits(df) == limit_intervals(df, "rooms-only")
    # the per-task limit at the cap lives on the beam's tasks: one per stratum in TINY
    long_best = table[(table["kind"] == "long-best") & (table["reading"] == "goal-reward")].set_index("scope")
    assert long_best.loc["all", "tasks"] == 4 and long_best.loc["test", "tasks"] == 1
    with pytest.raises(ValueError, match="limit 'rooms' is unknown"):
        limit_intervals(df, "rooms")


@pytest.mark.parametrize("scope", ["test", "same", "adjacent", "diagonal", "all"])
def test_a_curriculum_judged_against_itself_takes_all_of_its_saving(results_dir, scope):
    """The natural curriculum's own stage-2 rows against the natural limit: the same rows on the same
    population, under either way of matching it, give the limit's ratio and, where the limit saves, a share of
    exactly 1 (in TINY, with 3 stage-2 seeds, on the test pair and the diagonal targets of the goal-reward
    reading)."""
    df = read_csv(csv_path(results_dir, "search"), SCHEMAS["search"])
    natural = df[(df["reading"] == "goal-reward") & (df["stage"] == "stage2") & (df["kind"] == "natural")]
    for population in ("tasks", "pairs"):
        j = judge(natural, df, "goal-reward", scope, "natural", population)
        assert j.ratio.estimate == pytest.approx(j.limit.estimate)
        assert j.tasks == in_scope(natural, scope)["task"].nunique()
        assert j.share.estimate == pytest.approx(1.0)
        if scope in ("test", "diagonal"):
            assert j.status == "share"
            assert j.share.low < 1 < j.share.high  # the two sets of seeds are resampled apart


def test_share_of_attainable_saving_in_the_teacher_tables(results_dir, tmp_path):
    """A teacher table's share cell is the curriculum judged against the per-task limit at the cap on the limit's own
    targets (`limits.judge`, `format.share_text`): the limit's own rows are at 100%, rows that cost what
    target-only costs at 0%; '-' where there is no search study."""
    from curgen.analysis import limits
    from curgen.report.format import share_text

    search_rows = limits.load(results_dir)
    at_limit = limits.limit_rows(search_rows, "goal-reward", "test")
    judged = limits.judge(at_limit, search_rows, "goal-reward", "test")
    assert report._share(results_dir, "goal-reward", "zero-shot", at_limit) == share_text(judged)
    if judged.status == "share":
        assert judged.share.estimate == pytest.approx(1.0)
        alone = at_limit.drop(columns="cost").assign(source_steps=0, target_steps=at_limit["baseline_cost"])
        assert report._share(results_dir, "goal-reward", "zero-shot", alone).startswith("0% ")
    else:
        assert judged.status == "no saving"
    assert report._share(tmp_path, "goal-reward", "interpolation", at_limit) == "-"  # no search.csv.gz there


def test_figure_draws_one_png_and_redraws_identical_bytes(results_dir, tmp_path):
    from figures import search as figure

    first = figure.main(results_dir, tmp_path / "a")
    second = figure.main(results_dir, tmp_path / "b")
    assert [p.name for p in first] == ["search.png"]
    assert first[0].read_bytes() == second[0].read_bytes()


def test_figure_reports_a_damaged_csv(results_dir, tmp_path):
    from curgen.results import ResultsError
    from figures import search as figure

    lines = gzip.decompress(csv_path(results_dir, "search").read_bytes()).decode().splitlines()
    damaged = [lines[0], lines[1].replace(",False", ",maybe"), *lines[2:5]]
    csv_path(tmp_path, "search").write_bytes(gzip.compress(("\n".join(damaged) + "\n").encode()))
    with pytest.raises(ResultsError, match="column 'capped'"):
        figure.main(tmp_path, tmp_path / "figures")
    with pytest.raises(ResultsError, match="file not found"):
        figure.main(tmp_path / "nowhere", tmp_path / "figures")
