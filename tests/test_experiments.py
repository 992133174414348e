"""The experiments: golden per-episode costs and curricula, determinism, phases, pairing, the natural
curriculum."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

from curgen import experiments as ex
from curgen import gridworld as gw
from curgen.cmdp import ACTION_NAMES, DYNAMIC, TARGET
from curgen.config import RunConfig
from curgen.curricula import natural_actions, room_path
from curgen.results import SCHEMAS, conform
from curgen.seeding import student_seed, task_rng
from curgen.student import Student

SMALL = replace(RunConfig(), interpolation_episodes=8, extrapolation_train_episodes=4,
                extrapolation_test_episodes=4, natural_stride=990)

# Produced by this code (torch 2.13.0 CPU, one thread) at the commit that added them. The teacher's float32
# arithmetic is part of what they pin: a change of torch or of its CPU kernels may move them.
GOLDEN = {
    ("interpolation", "literal"): [4186, 6829, 8879, 4334, 5328, 11502, 13330, 12122],
    ("extrapolation", "literal"): [7347, 8896, 3700, 5097, 10553, 7821, 8960, 9265],
    ("interpolation", "goal-reward"): [2269, 888, 3555, 4722, 2439, 2988, 3395, 5510],
    ("extrapolation", "goal-reward"): [3007, 6725, 2157, 2432, 4294, 4417, 846, 4637],
}
GOLDEN_CURRICULA = {
    ("interpolation", "goal-reward"): ["S(TL>TR) S(BR>BL) S(TR>TL) S(TR>TL) S(TR>TL) T", "S(TL>TR) T"],
    ("extrapolation", "goal-reward"): ["S(TL>TR) S(BR>BL) S(TR>TL) S(TR>TL) S(TR>TL) T",
                                       "S(TL>TR) S(BL>TL) S(TR>BR) S(TR>TL) S(TR>BR) T"],
}


@pytest.fixture(autouse=True)
def one_thread():
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


@pytest.mark.parametrize(("experiment", "reading"), sorted(GOLDEN))
def test_golden_costs_and_curricula(experiment, reading):
    df = ex.RUNNERS[experiment](SMALL, reading, 1)
    assert df["cost"].tolist() == GOLDEN[(experiment, reading)]
    if (experiment, reading) in GOLDEN_CURRICULA:
        assert df["curriculum"].tolist()[:2] == GOLDEN_CURRICULA[(experiment, reading)]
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
    assert df["phase"].tolist() == ["train"] * 4 + ["test"] * 4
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


def test_natural_experiment():
    df = ex.run_natural(SMALL, "literal", 0)
    assert df["task"].tolist() == list(range(0, 9900, 990))
    for row in df.itertuples():
        assert row.curriculum == " ".join(ACTION_NAMES[a] for a in natural_actions(row.task))
    assert (df["epsilon"] == 0.0).all()
