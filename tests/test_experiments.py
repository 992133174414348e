"""The experiments: golden per-episode costs and curricula, determinism, phases, pairing, the natural
curriculum."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from curgen import teachers
from curgen.analysis import selection
from curgen.cmdp import ACTION_NAMES, DYNAMIC, TARGET, CurriculumEnv, run_episode
from curgen.config import RunConfig
from curgen.results import SCHEMAS, conform
from curgen.seeding import curriculum_seed, student_seed, task_rng
from curgen.studies import experiments as ex
from curgen.teachers.fixed import RandomCurriculum, natural_actions
from curgen.world import gridworld as gw
from curgen.world.gridworld import room_path
from curgen.world.student import Student

SMALL = replace(RunConfig(), interpolation_episodes=20, extrapolation_train_episodes=10,
                extrapolation_test_episodes=10)

# Produced by this code at the commit that added them; 20 episodes take the teacher past learning_starts (64
# steps), so they pin its updates too. Made with torch's arithmetic, they held unchanged under the fixed-order one
# (`curgen.teachers.fixed_order`, the default), whose bits do not depend on the CPU type: 20 updates moved no
# greedy action.
GOLDEN = {
    ("interpolation", "literal"): [4937, 6829, 8879, 4334, 5328, 11502, 13330, 12122, 3366, 5287, 9990, 4092,
                                   6605, 8418, 5258, 6657, 9095, 6921, 7132, 4988],
    ("extrapolation", "literal"): [7414, 8896, 3700, 5097, 4020, 7333, 4455, 4164, 6093, 3463, 10180, 7909,
                                   8258, 10902, 9668, 8701, 11963, 9610, 9543, 8151],
    ("interpolation", "goal-reward"): [3005, 888, 3555, 4722, 2439, 2988, 3395, 5270, 2657, 1779, 3768, 21622,
                                       1313, 1133, 1313, 751, 4433, 1979, 2474, 1087],
    ("extrapolation", "goal-reward"): [3207, 6725, 2157, 2432, 1220, 2411, 707, 520, 1381, 995, 3222, 2762, 931,
                                       1959, 3796, 1899, 4913, 3591, 4166, 2381],
}
# The last two curricula of each run, after the teacher has learned for a few episodes.
GOLDEN_CURRICULA = {
    ("interpolation", "literal"): ["S(BR>BL) S(TR>TL) S(TL>BL) S(TL>BL) S(TL>BL) T",
                                   "S(BR>BL) S(TR>BR) S(TR>BR) S(TR>BR) S(TR>BR) T"],
    ("extrapolation", "literal"): ["S(BL>BR) S(BL>TL) S(BL>TL) S(BL>TL) S(BL>TL) T",
                                   "S(TR>BR) S(TR>BR) S(TR>BR) S(TR>BR) S(TR>BR) T"],
    ("interpolation", "goal-reward"): ["S(BR>BL) S(BR>BL) S(TL>TR) S(BR>BL) S(BR>BL) T",
                                       "S(BL>TL) S(BL>TL) S(BL>TL) S(BL>TL) S(BL>TL) T"],
    ("extrapolation", "goal-reward"): ["S(BL>BR) S(BL>BR) S(BL>BR) S(BL>BR) S(BL>BR) T",
                                       "S(BL>BR) S(BL>BR) S(BL>BR) S(BL>BR) S(BL>BR) T"],
}


pytestmark = pytest.mark.usefixtures("one_thread")


@pytest.mark.parametrize(("experiment", "reading"), sorted(GOLDEN))
def test_golden_costs_and_curricula(experiment, reading):
    df = ex.EXPERIMENTS[experiment].run(SMALL, reading, 1)
    assert df["cost"].tolist() == GOLDEN[(experiment, reading)]
    assert df["curriculum"].tolist()[-2:] == GOLDEN_CURRICULA[(experiment, reading)]
    assert list(conform(df, SCHEMAS["curriculum"]).columns) == list(SCHEMAS["curriculum"])
    assert (df["cost"] == df["source_steps"] + df["target_steps"]).all()
    assert (df["curriculum"].str.split().str.len() == df["n_sources"] + 1).all()
    assert (df["curriculum"].str.endswith("T")).all() and (df["n_sources"] <= 5).all()


def test_same_seed_identical_other_seed_differs():
    a, b = ex.run_interpolation(SMALL, "literal", 2), ex.run_interpolation(SMALL, "literal", 2)
    pd.testing.assert_frame_equal(a, b)
    c = ex.run_interpolation(SMALL, "literal", 3)
    assert not a["cost"].equals(c["cost"])


def test_baseline_cost_is_paired():
    df = ex.run_interpolation(SMALL, "goal-reward", 0)
    config = SMALL.student_for("goal-reward")
    for row in df.head(4).itertuples():
        start, goal = (int(c) for c in gw.TASKS[row.task])
        expected = Student(config).train(gw.target_task(start, goal), student_seed(0, row.episode, 0)).steps
        assert row.baseline_cost == expected


def test_task_sequence_is_a_shuffle_reshuffled_when_exhausted():
    tasks = ex.task_sequence(np.arange(9900), 9900 + 5, task_rng(0))
    assert len(set(tasks[:9900])) == 9900
    assert not np.array_equal(tasks[:9900], np.arange(9900))
    _, test = gw.split()
    again = ex.task_sequence(test, 630, task_rng(0))
    assert set(again) == set(test) and len(set(again[:625])) == 625


def test_extrapolation_phases_and_split():
    df = ex.run_extrapolation(SMALL, "literal", 0)
    train, _ = gw.split()
    assert set(df.loc[df["phase"] == "train", "task"]) <= set(train)
    assert df["phase"].tolist() == ["train"] * 10 + ["test"] * 10
    test_rows = df[df["phase"] == "test"]
    assert ((test_rows["start_x"] < 5) & (test_rows["start_y"] < 5)).all()
    assert ((test_rows["goal_x"] >= 5) & (test_rows["goal_y"] >= 5)).all()


def test_room_path_and_natural_curriculum():
    assert room_path(0, 0) == [0]
    assert room_path(0, 2) == [0, 2]
    assert room_path(0, 3) == [0, 1, 3]  # horizontally first
    assert room_path(2, 1) == [2, 3, 1]
    diagonal = gw.task_id(gw.cell(1, 1), gw.cell(8, 8))
    assert natural_actions(diagonal) == [gw.STATIC_SOURCES.index((0, 1)), gw.STATIC_SOURCES.index((1, 3)),
                                         DYNAMIC, TARGET]
    assert natural_actions(gw.task_id(gw.cell(1, 1), gw.cell(3, 3))) == [DYNAMIC, TARGET]


def test_natural_and_random_follow_the_main_runs_targets():
    interpolation = ex.run_interpolation(SMALL, "literal", 0)
    extrapolation = ex.run_extrapolation(SMALL, "literal", 0)
    for run, name in ((ex.run_natural, "natural"), (ex.run_random, "random")):
        df = run(SMALL, "literal", 0)
        assert set(df["teacher"]) == {name}
        for experiment, main in (("interpolation", interpolation), ("extrapolation", extrapolation)):
            rows = df[df["experiment"] == experiment]
            assert rows["task"].tolist() == main["task"].tolist()
            assert rows["phase"].tolist() == main["phase"].tolist()
            assert rows["baseline_cost"].tolist() == main["baseline_cost"].tolist()  # same targets, same seeds
    natural = ex.run_natural(SMALL, "literal", 0)
    for row in natural.itertuples():
        assert row.curriculum == " ".join(ACTION_NAMES[a] for a in natural_actions(row.task))
    assert (natural["epsilon"] == 0.0).all()
    random = ex.run_random(SMALL, "literal", 0)
    assert (random["epsilon"] == 1.0).all() and random["curriculum"].nunique() > 1
    assert random.equals(ex.run_random(SMALL, "literal", 0))


ZERO_SHOT = replace(SMALL, zero_shot_tasks=5)


def test_zero_shot_trains_as_extrapolation_then_freezes():
    df = ex.run_zero_shot(ZERO_SHOT, "goal-reward", 1)
    extrapolation = ex.run_extrapolation(ZERO_SHOT, "goal-reward", 1)
    paper = df[df["teacher"] == "paper"]
    train = paper[paper["phase"] == "train"]
    assert train["cost"].tolist() == extrapolation["cost"].tolist()[:10]  # the same train phase
    test = df[df["phase"] == "zero-shot"]
    assert set(test["teacher"]) == {"paper", "mask-forced", "random", "natural"}
    first_five = ex.zero_shot_tasks(ZERO_SHOT).tolist()
    for teacher in ("paper", "mask-forced", "random", "natural"):
        rows = test[test["teacher"] == teacher]
        assert rows["task"].tolist() == first_five
        assert rows["baseline_cost"].tolist() == test[test["teacher"] == "natural"]["baseline_cost"].tolist()
    assert (test.loc[test["teacher"].isin(["paper", "mask-forced"]), "epsilon"] == 0.0).all()
    assert (test.loc[test["teacher"] == "random", "epsilon"] == 1.0).all()
    _, tl = gw.split()
    assert set(first_five) <= set(tl)


def test_frozen_teacher_does_not_learn():
    teacher = teachers.make("paper", SMALL, 20, 0)
    env = CurriculumEnv(seed=0)
    for _ in range(12):
        run_episode(env, teacher)
    state = [p.detach().clone() for p in teacher.online.parameters()]
    t, updates = teacher.t, teacher.n_updates
    teacher.learning = False
    run_episode(env, teacher, explore=False)
    assert teacher.t == t and teacher.n_updates == updates
    assert all(torch_equal(a, b) for a, b in zip(state, teacher.online.parameters(), strict=True))


def torch_equal(a, b) -> bool:
    import torch

    return bool(torch.equal(a, b))


def test_ablation_runs_every_variant_on_the_main_targets():
    config = replace(SMALL, interpolation_episodes=6, extrapolation_train_episodes=3, extrapolation_test_episodes=3)
    df = ex.run_ablation(config, "literal", 0)
    assert list(dict.fromkeys(df["teacher"])) == list(ex.ABLATION)
    assert set(ex.ABLATION) <= set(teachers.REGISTRY)
    main_tasks = ex.run_interpolation(config, "literal", 0)["task"].tolist()
    for variant in ex.ABLATION:
        rows = df[(df["teacher"] == variant) & (df["experiment"] == "interpolation")]
        assert rows["task"].tolist() == main_tasks
        assert len(df[(df["teacher"] == variant) & (df["experiment"] == "extrapolation")]) == 6


def test_a_variant_overrides_the_runs_teacher_config():
    variant = teachers.make("mask-forced+time-aware", SMALL, 20, 0)
    assert variant.config.mask_forced and variant.config.time_aware and not SMALL.teacher.mask_forced
    assert variant.label == "mask-forced+time-aware" and teachers.make("paper", SMALL, 20, 0).config == SMALL.teacher


def test_a_literature_teachers_setting_enters_the_teachers_unit_key_alone():
    """The teachers study and the generalization study run the four teachers from the literature, so their
    settings are part of their units' keys; the representation study's learners read the bandit's and the factored
    teacher's settings, so those key it too; no other experiment runs them, so its keys stay. Setting a default
    back gives the same key (the key is of values, not of how they were set)."""
    from curgen.config import override
    from curgen.run.units import Unit, unit_key

    changed = override(SMALL, "bandit.prior_precision", "2")
    for name, experiment in ex.EXPERIMENTS.items():
        unit = Unit(name, experiment.readings(SMALL)[0], 0)
        assert (unit_key(unit, changed) != unit_key(unit, SMALL)) == (
            name in ("teachers", "representation", "generalization")), name
    factored = override(SMALL, "factored.pessimism", "1")
    keyed = [name for name, e in ex.EXPERIMENTS.items()
             if unit_key(Unit(name, e.readings(SMALL)[0], 0), factored) != unit_key(Unit(name, e.readings(SMALL)[0], 0),
                                                                                     SMALL)]
    assert keyed == ["teachers", "representation", "generalization"]
    unit = Unit("teachers", "literal", 0)
    for key, text in (("tscl.window", "20"), ("retrieval.k", "7"), ("dqn_mc.lr", "0.001")):
        assert unit_key(unit, override(SMALL, key, text)) != unit_key(unit, SMALL), key
    assert unit_key(unit, override(changed, "bandit.prior_precision", "1")) == unit_key(unit, SMALL)
    assert {"bandit", "tscl", "retrieval", "dqn_mc"} <= set(ex.EXPERIMENTS["teachers"].fields)


def test_teachers_study_runs_clean_seeds_with_every_form_and_the_references():
    """Seeds from TEACHERS_FIRST_SEED on, capped by --seeds like every study's; the paper's teacher and its tuned
    variant first, then every form of each teacher from the literature, blind first."""
    study = ex.EXPERIMENTS["teachers"]
    assert study.seeds(RunConfig()) == range(ex.TEACHERS_FIRST_SEED, ex.TEACHERS_FIRST_SEED + 10)
    assert study.seeds(replace(RunConfig(), seeds=3)) == range(ex.TEACHERS_FIRST_SEED, ex.TEACHERS_FIRST_SEED + 3)
    assert ex.TEACHERS_FIRST_SEED >= 10  # seeds 0..9 are the main runs'
    assert ex.STUDY_TEACHERS[:2] == ("paper", "paper-tuned")
    for name in ex.NEW_TEACHERS:
        forms = teachers.FORMS[name]
        assert forms[0] == name and len(forms) > 1 and set(forms) <= set(ex.STUDY_TEACHERS)
        assert teachers.HANDED[name] == () and all(teachers.HANDED[form] for form in forms[1:])


@pytest.mark.parametrize("teacher", ["random", "natural"])
def test_shared_baseline_costs_are_each_runs_own(teacher):
    """The teachers study computes the paired target-only costs once per run's targets: exactly what each run
    computes alone (random trains the target first in some episodes, where the run takes its own steps)."""
    tasks = ex.interpolation_tasks(SMALL, 3)
    costs = ex.baseline_costs(SMALL, "goal-reward", 3, tasks)
    own = ex.run_interpolation(SMALL, "goal-reward", 3, teacher)
    pd.testing.assert_frame_equal(own, ex.run_interpolation(SMALL, "goal-reward", 3, teacher, costs))
    assert (own["baseline_cost"].to_numpy() == costs).all()
    train, test = ex.extrapolation_tasks(SMALL, 3)
    costs = ex.baseline_costs(SMALL, "literal", 3, np.concatenate([train, test]))
    pd.testing.assert_frame_equal(ex.run_extrapolation(SMALL, "literal", 3, teacher),
                                  ex.run_extrapolation(SMALL, "literal", 3, teacher, costs))


def test_long_run_extends_the_variants_interpolation():
    long = ex.run_long(replace(SMALL, long_episodes=60), "literal", 0)
    assert len(long) == 60 and set(long["teacher"]) == {ex.LONG_RUN_TEACHER}
    first = ex.run_interpolation(SMALL, "literal", 0, teacher=ex.LONG_RUN_TEACHER)
    # Same targets and paired baselines for the episodes both runs have; a longer exploration schedule.
    assert long["task"].tolist()[:20] == first["task"].tolist()
    assert long["baseline_cost"].tolist()[:20] == first["baseline_cost"].tolist()
    assert long["epsilon"].iloc[1] > first["epsilon"].iloc[1]


SWEEP = replace(SMALL, baseline_stride=330, sensitivity_rewards=(0, 5), sensitivity_teacher_rewards=(0,))
"""A sweep of 30 tasks at R = 0 (with the teacher's 20 episodes) and R = 5."""


def _alone(config, reading: str, seed: int, name: str) -> pd.DataFrame:
    """The per-episode rows of fixed curriculum ``name`` on the sweep's tasks at ``reading`` and ``seed``, computed
    alone: with its own paired target-only costs."""
    tasks = ex.baseline_tasks(config)
    policy = (RandomCurriculum(curriculum_seed(seed)) if name == "random"
              else teachers.make(name, config, len(tasks), seed))
    return ex.run_curricula("sensitivity", config, reading, seed, tasks, ["sweep"] * len(tasks), policy)


def test_sensitivity_sweeps_the_goal_reward():
    at_zero, at_five = ex.run_sensitivity(SWEEP, "R=0", 0), ex.run_sensitivity(SWEEP, "R=5", 0)
    assert set(at_five["goal_reward"]) == {5.0} and set(at_five["reading"]) == {"R=5"}
    assert list(dict.fromkeys(at_five["teacher"])) == ["natural", "random"]  # no teacher at R = 5
    # One row per fixed curriculum and room relation the sweep's tasks have: at this stride, no diagonal one.
    assert ex.sweep_relations(SWEEP) == ("same", "adjacent")
    for df in (at_zero, at_five):
        assert list(df.columns) == list(SCHEMAS["sensitivity"])
        sums = df[df["phase"] == "sweep"]
        assert sums[["teacher", "relation"]].values.tolist() == [[t, r] for t in ("natural", "random")
                                                                  for r in ("same", "adjacent")]
        assert (sums["episodes"].groupby(sums["teacher"]).sum() == len(ex.baseline_tasks(SWEEP))).all()
    swept = [df.loc[df["phase"] == "sweep", "baseline_cost"].tolist() for df in (at_zero, at_five)]
    assert len(swept[0]) == len(swept[1]) and swept[0] != swept[1]
    # R = 0 is the literal reading: the sweep's teacher rows are the ablation variant's own, one per episode.
    teacher = at_zero[at_zero["teacher"] == ex.LONG_RUN_TEACHER].reset_index(drop=True)
    variant = ex.run_interpolation(SWEEP, "literal", 0, teacher=ex.LONG_RUN_TEACHER)
    columns = [c for c in SCHEMAS["sensitivity"] if c in SCHEMAS["curriculum"] and c != "reading"]
    assert (teacher["episodes"] == 1).all() and (teacher["baseline_capped"] == 0).all()
    pd.testing.assert_frame_equal(teacher[columns], variant[columns].astype({"capped": "int64"}))


def test_the_sweeps_stored_sums_are_its_episodes_summed():
    """What run_sensitivity stores of a fixed curriculum is, per room relation, the sums of its episodes as they are
    computed alone (so the shared paired target-only costs are exactly each curriculum's own), and the readers'
    numbers on those sums equal theirs on the episodes: the paired ratio with its bootstrap interval over two
    seeds to the last bit, the mean target-only cost, the capped counts."""
    seeds = (0, 1)
    df = pd.concat([ex.run_sensitivity(SWEEP, "R=5", seed) for seed in seeds], ignore_index=True)
    cap = SWEEP.student.max_steps
    for name in ("natural", "random"):
        alone = pd.concat([_alone(SWEEP, "R=5", seed, name) for seed in seeds], ignore_index=True)
        full = alone.assign(capped=alone["capped"].astype("int64"),
                            baseline_capped=(alone["baseline_cost"] >= cap).astype("int64"))
        by_hand = full.groupby(["seed", "relation"], sort=False).agg(episodes=("task", "size"), **{
            c: (c, "sum") for c in ("n_sources", "source_steps", "target_steps", "cost", "baseline_cost", "capped",
                                    "baseline_capped")}, epsilon=("epsilon", "mean"))
        stored = df[df["teacher"] == name].set_index(["seed", "relation"])
        pd.testing.assert_frame_equal(stored[list(by_hand.columns)], by_hand.loc[list(stored.index)])
        assert (stored[["episode", "task"]] == -1).all().all() and (stored["curriculum"] == "").all()
        sums = selection.sweep_sums(stored.reset_index())
        assert selection.summed_ratio(sums) == selection.paired_ratio(alone)
        for relation, part in alone.groupby("relation"):
            assert selection.summed_ratio(sums[sums["relation"] == relation]) == selection.paired_ratio(part)
        assert sums["baseline_cost"].sum() / sums["episodes"].sum() == alone["baseline_cost"].mean()
        assert sums["capped"].sum() == alone["capped"].sum()
