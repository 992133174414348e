"""curgen/teachers/factored.py: the tree of curricula, the features on cases worked by hand, the vectorised
predictions against the row-by-row features they stand for, and what the teacher learns from an episode."""

from __future__ import annotations

import numpy as np
import pytest

from curgen.config import RunConfig
from curgen.teachers import factored
from curgen.teachers.factored import (
    DYNAMIC_DIM,
    N_STATIC,
    RELATIONAL,
    STATIC_DIM,
    TARGET_DIM,
    door_distances,
    dynamic_features,
    pair_features,
    static_features,
    target_features,
    target_log_steps,
    target_rows,
)
from curgen.world import gridworld as gw

D = gw.DYNAMIC
TL, TR, BL, BR = range(4)


def source(a: int, b: int) -> int:
    return gw.STATIC_SOURCES.index((a, b))


def test_the_tree_holds_every_curriculum_once_with_its_parent():
    t = factored.tree(3)
    assert len(t.arms) == 1 + 9 + 81 + 729
    assert len({tuple(row) for row in t.arms}) == len(t.arms)
    for row in (1, 17, 300, 819):
        arm = t.arms[row][t.arms[row] >= 0]
        parent = t.arms[t.parent[row]][t.arms[t.parent[row]] >= 0]
        assert parent.tolist() == arm[:-1].tolist() and t.last[row] == arm[-1] and t.length[row] == len(arm)
        assert np.flatnonzero(t.holds[row]).tolist() == sorted(set(arm.tolist()))
        assert np.flatnonzero(t.prefix_holds[row]).tolist() == sorted(set(arm[:-1].tolist()))
    assert len(factored.tree(5).arms) == 66_430


def test_the_relational_features_of_a_diagonal_target_worked_by_hand():
    """TL -> BR: both shortest room paths (via TR, via BL) have two moves."""
    along = [source(TL, TR), source(TR, BR), D]
    backwards = [source(BR, TR), source(TL, TR)]
    half = [source(BL, BR)]
    rows = pair_features(np.array([along + [-1, -1], backwards + [-1] * 3, half + [-1] * 4, [-1] * 5]), TL, BR)
    names = ["coverage", "in_order", "enters", "off", "back", "dynamic", "dynamic_last", "dynamic_same", "repeats",
             "sources", "none"]
    assert rows.shape == (4, RELATIONAL)
    assert dict(zip(names, rows[0], strict=True)) == dict(
        coverage=1, in_order=1, enters=1, off=0, back=0, dynamic=1, dynamic_last=1, dynamic_same=0, repeats=0,
        sources=0.6, none=0)
    assert dict(zip(names, rows[1], strict=True)) == dict(
        coverage=0.5, in_order=0, enters=0, off=0, back=0.2, dynamic=0, dynamic_last=0, dynamic_same=0, repeats=0,
        sources=0.4, none=0)
    assert rows[2, :3].tolist() == [0.5, 0.0, 1.0]  # BL > BR enters the goal's room, a half path
    assert rows[3].tolist() == [0.0] * 10 + [1.0]


def test_within_a_room_every_static_source_is_off_the_path():
    rows = pair_features(np.array([[source(TL, TR), D, -1]]), TL, TL)
    assert rows[0, :5].tolist() == [0.0, 0.0, 0.0, 0.2, 0.0] and rows[0, 7] == 1.0  # the dynamic source, one room


def test_door_distances_worked_by_hand():
    """From (0, 0) in TL to (9, 9) in BR: the doors TL leaves by are (4, 2) and (2, 4), 6 steps away; the doors BR
    is entered by, on its side, are (7, 5) and (5, 7), 6 steps from (9, 9)."""
    task = gw.task_id(gw.cell(0, 0), gw.cell(9, 9))
    assert door_distances(task) == (6 / 8, 6 / 8, 6 / 8, 6 / 8)
    near = gw.task_id(gw.cell(0, 0), gw.cell(5, 7))
    assert door_distances(near)[1:] == (0.0, 0.0, 4 / 8)  # the goal on a door cell: the other door is 4 away
    assert door_distances(gw.task_id(gw.cell(0, 0), gw.cell(1, 1)))[:2] == (0.0, 0.0)


@pytest.mark.parametrize("task", [gw.task_id(gw.cell(0, 0), gw.cell(9, 9)), gw.task_id(gw.cell(6, 1), gw.cell(2, 3)),
                                  gw.task_id(gw.cell(3, 3), gw.cell(1, 0))])
def test_the_target_stage_of_every_curriculum_is_its_rows_times_the_weights(task):
    """`target_log_steps` folds the geometry and the interactions into the weights: equal to the rows it stands
    for, and the rows equal `target_features` of each curriculum."""
    t = factored.tree(3)
    start, goal = (int(c) for c in gw.TASKS[task])
    block = factored._pair_block(3, int(gw.ROOM_OF[start]), int(gw.ROOM_OF[goal]))
    weights = np.random.default_rng(task).standard_normal(TARGET_DIM)
    rows = target_rows(task, block)
    np.testing.assert_allclose(target_log_steps(task, weights, block), rows @ weights, rtol=1e-12, atol=1e-12)
    for row in (0, 5, 97, 500):
        arm = t.arms[row][t.arms[row] >= 0].tolist()
        np.testing.assert_array_equal(rows[row], target_features(task, arm))


def test_the_source_costs_are_each_stage_predicted_and_summed_along_the_curriculum():
    config = RunConfig()
    teacher = factored.make(config, 100, 0)
    rng = np.random.default_rng(1)
    static = (rng.standard_normal(STATIC_DIM) * 0.1 + 5, 0.3)
    dynamic = (rng.standard_normal(DYNAMIC_DIM) * 0.1 + 4, 0.2)
    task = gw.task_id(gw.cell(1, 2), gw.cell(8, 6))
    goal_room = int(gw.ROOM_OF[gw.cell(8, 6)])
    costs = teacher.source_costs(task, static, dynamic)
    for row in (0, 3, 50, 1234, 66_429):
        arm = teacher.tree.arms[row][teacher.tree.arms[row] >= 0].tolist()
        expected = 0.0
        for k, s in enumerate(arm):
            if s < N_STATIC:
                expected += np.exp(static_features(s, arm[:k], goal_room) @ static[0] + 0.5 * static[1])
            else:
                expected += np.exp(dynamic_features(arm[:k], task) @ dynamic[0] + 0.5 * dynamic[1])
        assert costs[row] == pytest.approx(expected, rel=1e-12)


def test_an_episode_teaches_each_stage_model_once():
    """The curriculum S(TL>TR), D, T: one static stage, one dynamic stage, one target stage learned, each with its
    features and log steps."""
    teacher = factored.make(RunConfig(), 100, 0)
    task = gw.task_id(gw.cell(0, 0), gw.cell(7, 2))
    obs = np.zeros(404, dtype=np.float32)
    info = {"target": task, "n_sources": 0}
    teacher.observe(obs, info, source(TL, TR), -1.0, obs, {"steps": 120}, False)
    teacher.observe(obs, {**info, "n_sources": 1}, D, -1.0, obs, {"steps": 30}, False)
    assert teacher.observe(obs, {**info, "n_sources": 2}, gw.TARGET, -1.0, obs, {"steps": 55}, True) == np.log(55)
    assert [teacher.stats[s].n for s in ("static", "dynamic", "target")] == [1, 1, 1]
    np.testing.assert_array_equal(teacher.stats["static"].xty, static_features(source(TL, TR), [], TR) * np.log(120))
    np.testing.assert_array_equal(teacher.stats["dynamic"].xty, dynamic_features([source(TL, TR)], task) * np.log(30))
    np.testing.assert_array_equal(teacher.stats["target"].xty,
                                  target_features(task, [source(TL, TR), D]) * np.log(55))
    assert teacher.episodes == 1 and teacher.stages == []


def test_a_frozen_teacher_is_greedy_and_the_same_every_time():
    teacher = factored.make(RunConfig(), 100, 0)
    teacher.learning = False
    task = gw.task_id(gw.cell(0, 0), gw.cell(9, 9))
    assert len({teacher.choose(task, explore=False) for _ in range(3)}) == 1
    assert teacher.thompson_scale == 1.0  # nothing learned: the episode clock did not move
