"""Tests of the teachers from the literature (curgen/teachers/{tscl,bandit,retrieval,dqn_mc}.py), in each of their
forms (`curgen.teachers.FORMS`), and the frame the forms handed the symmetries share (curgen/teachers/frame.py):
hand-checkable updates, seeded determinism, that each form learns on a toy CMDP where one action is plainly best,
and that each reads its hyperparameters from the run's config. What each form may use is tests/test_protocol.py's."""

from __future__ import annotations

import importlib
import math
from collections import deque
from dataclasses import replace

import gymnasium as gym
import numpy as np
import pandas as pd
import pytest

from curgen import catalog, teachers
from curgen.config import BanditConfig, DQNMCConfig, FactoredConfig, RetrievalConfig, RunConfig, TSCLConfig, override
from curgen.teachers import bandit, dqn_mc, frame, retrieval, tscl
from curgen.teachers.base import CurriculumPolicy
from curgen.world import gridworld as gw

TINY = RunConfig(seeds=1, interpolation_episodes=8, extrapolation_train_episodes=4, extrapolation_test_episodes=4,
                 zero_shot_tasks=3)


# --------------------------------------------------------------------------------------------------------
# A toy CMDP with the curriculum MDP's conventions


def _geodesic() -> np.ndarray:
    """Shortest-path lengths between cells with every door open, int (100, 100), by breadth-first search."""
    distances = np.full((gw.N_CELLS, gw.N_CELLS), -1)
    for source in range(gw.N_CELLS):
        distances[source, source], frontier = 0, [source]
        while frontier:
            nxt = sorted({int(n) for c in frontier for n in gw.SUCCESSORS[c] if distances[source, n] < 0})
            distances[source, nxt] = distances[source, frontier[0]] + 1
            frontier = nxt
    return distances


GEODESIC = _geodesic()


class ToyCMDP(gym.Env):
    """The curriculum MDP's interface with made-up costs: obs float32 (404,), Discrete(10), info with
    "target", "n_sources", "action_mask", and after a step "executed", "steps", "task", "forced".

    One target task. One world action, ``good``, is plainly best: played before the target it cuts the
    target's cost from 1000 to 100 student steps, and it costs 50, as does every other source (which does
    nothing). Its effect on the student is visible in the observation as a real student's would be: the
    Q-table (obs[:400]) becomes one whose greedy policy walks the target's shortest path. After 5 sources
    the target is forced."""

    max_sources = 5

    def __init__(self, task: int, good: int) -> None:
        self.task, self.good = task, good
        self.start, self.goal = (int(c) for c in gw.TASKS[task])
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (404,), np.float32)
        self.action_space = gym.spaces.Discrete(10)
        self.path_q = np.zeros((gw.N_CELLS, gw.N_MOVES), dtype=np.float32)
        for c in range(gw.N_CELLS):
            nearer = [GEODESIC[gw.SUCCESSORS[c, a], self.goal] for a in range(gw.N_MOVES)]
            self.path_q[c, int(np.argmin(nearer))] = 1.0

    def _info(self, **extra) -> dict:
        mask = np.ones(10, dtype=bool)
        if self.n_sources >= self.max_sources:
            mask[:9] = False
        return {"target": self.task, "n_sources": self.n_sources, "action_mask": mask, **extra}

    def _obs(self) -> np.ndarray:
        q = self.path_q if self.learned else np.zeros_like(self.path_q)
        (sx, sy), (gx, gy) = gw.coords(self.start), gw.coords(self.goal)
        return np.concatenate([q.reshape(-1), np.array([sx, sy, gx, gy], dtype=np.float32) / 9])

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.n_sources, self.learned = 0, False
        return self._obs(), self._info()

    def step(self, action):
        action = int(action)
        forced = self.n_sources >= self.max_sources and action != 9
        executed = 9 if forced else action
        if executed == 9:
            steps = 100 if self.learned else 1000
            return self._obs(), -steps / 1000, True, False, self._info(executed=9, steps=steps, task="T",
                                                                         forced=forced)
        self.n_sources += 1
        self.learned = self.learned or executed == self.good
        return self._obs(), -0.05, False, False, self._info(executed=executed, steps=50, task=str(executed),
                                                          forced=False)


def episode(env: gym.Env, policy, learn: bool = True, explore: bool = True) -> tuple[list[int], int]:
    """One episode of ``policy`` on ``env``: (executed actions, cost in student steps)."""
    obs, info = env.reset()
    actions, cost = [], 0
    while True:
        action = policy.act(obs, info, explore=explore)
        next_obs, reward, done, _, next_info = env.step(action)
        if learn:
            policy.observe(obs, info, next_info["executed"], reward, next_obs, next_info, done)
        actions.append(next_info["executed"])
        cost += next_info["steps"]
        if done:
            return actions, cost
        obs, info = next_obs, next_info


ADJACENT_TASK = gw.task_id(gw.cell(1, 7), gw.cell(2, 1))  # BL -> TL
GOOD = frame.to_world(ADJACENT_TASK, 5)
"""The toy's plainly best action: S(BR>TR), a source away from the target's rooms, the 7th of the 9 in the
world's order and the 6th in the target's canonical frame, so no form of a teacher meets it first by the order
in which it tries sources."""


def learned(policy, episodes: int) -> tuple[list[list[int]], list[int]]:
    env = ToyCMDP(ADJACENT_TASK, GOOD)
    runs = [episode(env, policy) for _ in range(episodes)]
    return [a for a, _ in runs], [c for _, c in runs]


# --------------------------------------------------------------------------------------------------------
# The target's frame


def test_every_symmetry_is_an_automorphism_of_the_world():
    for g in range(8):
        cells, moves = frame.CELL_MAP[g], frame.STUDENT_ACTION_MAP[g]
        assert sorted(cells) == list(range(gw.N_CELLS))
        for c in range(gw.N_CELLS):
            for a in range(gw.N_MOVES):
                assert cells[gw.SUCCESSORS[c, a]] == gw.SUCCESSORS[cells[c], moves[a]]
        for a in range(8):  # a static source maps to the source between the image rooms
            room, other = gw.STATIC_SOURCES[a]
            assert gw.STATIC_SOURCES[frame.ACTION_MAP[g, a]] == (frame.ROOM_MAP[g, room], frame.ROOM_MAP[g, other])


def test_canonical_frame_puts_start_in_tl_and_goal_by_relation():
    for task in range(0, len(gw.TASKS), 7):
        start, goal = frame.canonical_cells(task)
        rel = frame.relation_of(task)
        assert gw.RELATIONS[rel] == gw.relation(*(int(c) for c in gw.TASKS[task]))
        assert (gw.ROOM_OF[start], gw.ROOM_OF[goal]) == (0, frame.CANONICAL_GOAL_ROOM[rel])
        for a in range(10):
            assert frame.to_world(task, frame.to_canonical(task, a)) == a
    # The extrapolation test tasks are already canonical up to the diagonal reflection.
    for task in gw.split()[1][:50]:
        assert frame.frame_of(int(task)) in (0, 4)
        assert frame.to_canonical(int(task), 9) == 9 and frame.to_canonical(int(task), 8) == 8


def test_canonical_q_moves_each_entry_to_its_image():
    task = gw.task_id(gw.cell(8, 8), gw.cell(1, 2))  # BR -> TL
    g = frame.frame_of(task)
    q = np.arange(400, dtype=np.float64)
    seen = frame.canonical_q(task, q)
    for c, a in ((0, 0), (37, 2), (88, 3)):
        assert seen[frame.CELL_MAP[g, c] * 4 + frame.STUDENT_ACTION_MAP[g, a]] == q[c * 4 + a]


# --------------------------------------------------------------------------------------------------------
# The contextual bandit


def test_nig_posterior_after_two_rewards_by_hand():
    # One feature, x = 1 twice, y = 2 and 4; prior mean 0, precision 1, InvGamma(2, 1).
    stats = bandit.NIGStats.empty(1)
    stats.add(np.array([1.0]), 2.0)
    stats.add(np.array([1.0]), 4.0)
    post = bandit.nig_posterior(stats, np.zeros(1), np.ones(1), 2.0, 1.0)
    assert post.precision[0, 0] == pytest.approx(3.0)  # 1 + 2
    assert post.mean[0] == pytest.approx(2.0)  # (2 + 4) / 3
    assert post.shape == pytest.approx(3.0)  # 2 + 2 / 2
    assert post.scale == pytest.approx(1.0 + 0.5 * (20.0 - 2.0 * 3.0 * 2.0))  # b0 + (y'y - m P m) / 2 = 5
    # A prior mean of 1 with precision 2: mean = (2 * 1 + 6) / 4 = 2, scale = 1 + (20 + 2 - 16) / 2 = 4.
    post = bandit.nig_posterior(stats, np.ones(1), np.full(1, 2.0), 2.0, 1.0)
    assert post.mean[0] == pytest.approx(2.0)
    assert post.scale == pytest.approx(4.0)


@pytest.mark.parametrize("symmetry", [False, True])
def test_bandit_learns_its_stats_from_two_episodes_by_hand(symmetry):
    teacher = bandit.make(replace(TINY, bandit=BanditConfig(max_length=2)), 10, seed=0, symmetry=symmetry)
    env = ToyCMDP(ADJACENT_TASK, GOOD)
    xs, ys, kinds = [], [], []
    for _ in range(2):
        actions, _ = episode(env, teacher)
        # Handed the symmetries it learns canonical sources, else the world's.
        sources = [frame.to_canonical(ADJACENT_TASK, a) if symmetry else a for a in actions[:-1]]
        xs.append(np.concatenate([[1.0, math.log(7)], bandit.arm_features(sources)]))  # ||start - goal|| = 7
        ys.append(math.log(100 if GOOD in actions else 1000))  # the target's steps, apart from the sources'
        kinds += bandit.source_kinds(sources, len(sources))
    context = frame.relation_of(ADJACENT_TASK) if symmetry else 4 * 2 + 0  # adjacent, or BL -> TL
    assert list(teacher.stats) == [context]
    stats = teacher.stats[context]
    assert stats.n == 2
    np.testing.assert_allclose(stats.xtx, np.outer(xs[0], xs[0]) + np.outer(xs[1], xs[1]))
    np.testing.assert_allclose(stats.xty, ys[0] * xs[0] + ys[1] * xs[1])
    assert stats.yty == pytest.approx(ys[0] ** 2 + ys[1] ** 2)
    table = teacher.source_steps[context]
    assert table[:, 1].sum() == len(kinds) and table[:, 0].sum() == 50 * len(kinds)
    # Every source step cost 50, so every arm's expected source steps is 50 per source.
    expected = teacher.expected_source_steps(context)
    np.testing.assert_allclose(expected, [50.0 * len(a) for a in teacher.arms])


def test_arm_features_count_pairs_and_repeats():
    x = bandit.arm_features([0, 8, 0])
    assert x[:9].tolist() == [1, 0, 0, 0, 0, 0, 0, 0, 1]
    pairs = dict(zip(bandit.PAIRS, x[9:], strict=True))
    assert pairs[(0, 0)] == 1 and pairs[(0, 8)] == 1 and pairs[(8, 8)] == 0 and sum(pairs.values()) == 2
    assert len(bandit.all_arms(3)) == 1 + 9 + 81 + 729


# --------------------------------------------------------------------------------------------------------
# The retrieval teacher


def test_retrieval_on_a_tiny_memory_by_hand():
    teacher = retrieval.make(replace(TINY, retrieval=RetrievalConfig(k=3, prior_count=1.0)), 10, seed=0,
                             symmetry=True)
    task = ADJACENT_TASK
    key, group = teacher.key(task)
    near, far = key + np.array([0.1, 0, 0, 0]), key + np.array([0.5, 0, 0, 0])
    # (key, curriculum, cost): the nearest three are two runs of (0,) and one of (0, 8).
    for k, curriculum, cost in ((key, (0,), 100), (near, (0,), 400), (near, (0, 8), 150), (far, (), 10)):
        teacher.keys.append(k)
        teacher.groups.append(group)
        teacher.curricula.append(curriculum)
        teacher.log_costs.append(math.log(cost))
    assert teacher.neighbours(task).tolist() == [0, 1, 2]
    overall = (math.log(100) + math.log(400) + math.log(150)) / 3
    scores = retrieval.shrunk_scores([(0,), (0,), (0, 8)], np.log([100, 400, 150]), 1.0)
    assert scores[(0,)] == pytest.approx((math.log(100) + math.log(400) + overall) / 3)
    assert scores[(0, 8)] == pytest.approx((math.log(150) + overall) / 2)
    assert teacher.best(task) == (0, 8)  # (0,) averages 200, (0, 8) was 150 once: shrunk, still better
    # Pessimism 1 adds sd(all 3) / sqrt(entries + 1): (0,) gains less than (0, 8), which was run once.
    spread = float(np.std(np.log([100, 400, 150])))
    pessimistic = retrieval.shrunk_scores([(0,), (0,), (0, 8)], np.log([100, 400, 150]), 1.0, pessimism=1.0)
    assert pessimistic[(0,)] == pytest.approx(scores[(0,)] + spread / math.sqrt(3))
    assert pessimistic[(0, 8)] == pytest.approx(scores[(0, 8)] + spread / math.sqrt(2))
    assert teacher.neighbours(gw.task_id(gw.cell(1, 1), gw.cell(2, 2))).size == 0  # other relation: none


def test_retrieval_groups_by_relation_with_the_symmetries_and_by_room_pair_without():
    """An adjacent target's image under a symmetry (TL -> TR and BL -> BR, mirrored in y) is the same key with
    the symmetries, so it is found; blind, it is another room pair, so nothing is."""
    remembered = gw.task_id(gw.cell(1, 2), gw.cell(7, 1))  # TL -> TR
    image = gw.task_id(gw.cell(1, 7), gw.cell(7, 8))  # BL -> BR, its mirror image in y
    for symmetry, found in ((True, [0]), (False, [])):
        teacher = retrieval.make(TINY, 10, seed=0, symmetry=symmetry)
        key, group = teacher.key(remembered)
        teacher.keys.append(key)
        teacher.groups.append(group)
        teacher.curricula.append((0,))
        teacher.log_costs.append(math.log(100))
        assert teacher.neighbours(image).tolist() == found
        assert teacher.neighbours(remembered).tolist() == [0]
    assert np.allclose(teacher.key(remembered)[0], np.array([1, 2, 7, 1]) / 9)  # blind: world coordinates


def test_mutation_makes_one_edit_within_the_length_cap():
    rng = np.random.default_rng(0)
    for _ in range(200):
        c = tuple(int(a) for a in rng.integers(9, size=int(rng.integers(0, 4))))
        m = retrieval.mutate(c, 3, rng)
        assert len(m) <= 3 and abs(len(m) - len(c)) <= 1 and all(0 <= a < 9 for a in m)
        if len(m) == len(c):
            assert sum(x != y for x, y in zip(m, c, strict=True)) <= 1
    assert retrieval.mutate((), 0, rng) == ()


# --------------------------------------------------------------------------------------------------------
# TSCL


def test_expected_steps_by_hand_and_against_a_dense_solve():
    start, goal = gw.cell(0, 0), gw.cell(3, 0)
    q = np.zeros((100, 4))
    q[[gw.cell(x, 0) for x in range(3)], 3] = 1.0  # 'right' along the top row
    assert tscl.expected_steps(q, start, goal, 1e-12) == pytest.approx(3.0)
    rng = np.random.default_rng(1)
    for _ in range(5):
        q = rng.normal(size=(100, 4)) * (rng.random((100, 4)) < 0.6)
        s, g = (int(c) for c in rng.choice(100, 2, replace=False))
        best = q == q.max(axis=1, keepdims=True)
        policy = 0.1 / 4 + 0.9 * best / best.sum(axis=1, keepdims=True)
        p = np.zeros((100, 100))
        for c in range(100):
            for a in range(4):
                p[c, gw.SUCCESSORS[c, a]] += policy[c, a]
        keep = np.arange(100) != g
        t = np.linalg.solve(np.eye(99) - p[np.ix_(keep, keep)], np.ones(99))
        assert tscl.expected_steps(q, s, g, 0.1) == pytest.approx(t[s - (s > g)], rel=1e-9)


def test_progress_scale_after_two_targets_by_hand():
    scale = tscl.ProgressScale(ridge=1.0, prior_slope=1.0)
    assert scale.saved(1, 5.0, 3.0) == 0.0  # nothing learned yet: no source is worth anything
    scale.add(1, 2.0, int(round(math.exp(3.0))))
    scale.add(1, 4.0, int(round(math.exp(6.0))))
    # Minimise (y1 - a - 2b)^2 + (y2 - a - 4b)^2 + (b - 1)^2 with y = log of the rounded steps.
    y1, y2 = math.log(round(math.exp(3.0))), math.log(round(math.exp(6.0)))
    a, b = np.linalg.solve([[2, 6], [6, 21]], [y1 + y2, 2 * y1 + 4 * y2 + 1])
    assert scale.weights(1) == pytest.approx((a, b), rel=1e-6)
    assert scale.saved(1, 5.0, 3.0) == pytest.approx(math.exp(a + 5 * b) - math.exp(a + 3 * b), rel=1e-6)


def test_tscl_rates_after_two_pulls_by_hand():
    teacher = tscl.make(replace(TINY, tscl=TSCLConfig(variant="window")), 10, seed=0, symmetry=True, model=True)
    teacher.scale.add(1, 2.0, 100)
    teacher.scale.add(1, 4.0, 300)
    context = (1, 1)
    teacher.pulls[(context, 0)] = deque([(4.0, 2.0, 50), (4.0, 3.0, 25)], maxlen=10)
    saved = teacher.scale.saved(1, 4.0, 2.0) + teacher.scale.saved(1, 4.0, 3.0)
    rates = teacher.rates(context, explore=True)
    assert rates[0] == pytest.approx(saved / 75)
    assert np.isinf(rates[1:]).all() and (rates[1:] > 0).all()  # never pulled: first while exploring
    assert (teacher.rates(context, explore=False)[1:] == -np.inf).all()


def test_target_cost_is_a_lognormal_mean_by_hand():
    # Two targets at distance e^0 = 1, costs e^1 and e^3: with a slope prior of weight 1 at 1 the fit minimises
    # (1 - a)^2 + (3 - a)^2 + (b - 1)^2 (p = 0 for both), so a = 2, b = 1, residual variance (1 + 1) / 1.
    scale = tscl.ProgressScale(ridge=1.0, prior_slope=1.0, groups=1)
    scale.add(0, 0.0, int(round(math.exp(1.0))))
    scale.add(0, 0.0, int(round(math.exp(3.0))))
    y = np.log([round(math.exp(1.0)), round(math.exp(3.0))])
    a, s2 = y.mean(), float(((y - y.mean()) ** 2).sum())
    assert scale.mean(0, 0.5) == pytest.approx(math.exp(a + 0.5 + s2 / 2), rel=1e-6)


def test_blind_tscl_credits_each_pull_with_what_the_curriculum_from_it_on_saved_by_hand():
    """Blind, an episode's pulls are measured at its end: each by T(its context) - (the target's steps), per
    student step of the sources from it on."""
    teacher = tscl.make(replace(TINY, tscl=TSCLConfig(variant="window", epsilon=0.0)), 10, seed=0)
    env = ToyCMDP(ADJACENT_TASK, GOOD)
    pair = teacher.context(env.reset()[0], ADJACENT_TASK)[0]
    assert pair == gw.ROOM_PAIRS.index((2, 0))  # BL -> TL, in the world's frame
    start, goal = (pair, 0), (pair, 15)  # fresh student; then GOOD's values fill every room
    # Episode 1: sources 0..4, none of them GOOD (5 of the 9 untried, then the target forced); its target is
    # trained in the start context, so T(start) is now that cost; source i's steps from it on are 50 (5 - i).
    assert GOOD == 6
    actions, cost = episode(env, teacher)
    assert actions == [0, 1, 2, 3, 4, 9] and cost == 5 * 50 + 1000
    p = math.log(gw.manhattan(*(int(c) for c in gw.TASKS[ADJACENT_TASK])))
    for i in range(5):
        assert list(teacher.pulls[(start, i)]) == [(p, 1000, 50, 50 * (5 - i))]
    assert teacher.target_cost.mean(teacher.context_index(start), p) == pytest.approx(1000)
    assert (teacher.rates(start, explore=False)[:5] == pytest.approx(0.0, abs=1e-6))
    # Episode 2 tries sources 5.. in the start context: GOOD moves the student to `goal`, where every source is
    # untried, so the sources after it are pulled there until the target is forced; each pull from the start
    # context is credited T(start) - 100 per step of the sources from it on.
    actions, cost = episode(env, teacher)
    k = actions.index(GOOD)
    assert actions[:k + 1] == list(range(5, GOOD + 1)) and len(actions) == 6 and cost == 5 * 50 + 100
    rates = teacher.rates(start, explore=False)
    for i in range(5, GOOD + 1):
        assert rates[i] == pytest.approx((1000 - 100) / (50 * (10 - i)), rel=1e-6)
    # In `goal` the target's cost was then 100 too: the sources pulled after GOOD saved nothing.
    assert teacher.target_cost.mean(teacher.context_index(goal), p) == pytest.approx(100)
    assert all(rate == pytest.approx(0.0, abs=1e-6) for rate in teacher.rates(goal, explore=False)[actions[k + 1:5]])


# --------------------------------------------------------------------------------------------------------
# DQN with Monte-Carlo returns


def test_monte_carlo_returns_by_hand():
    assert dqn_mc.monte_carlo_returns([-0.1, -0.2, -1.0]).tolist() == pytest.approx([-1.3, -1.2, -1.0])


def test_dqn_mc_masks_the_forced_step_and_regresses_on_returns(one_thread):
    teacher = dqn_mc.make(TINY, 10, seed=0)
    env = ToyCMDP(ADJACENT_TASK, GOOD)
    obs, info = env.reset()
    info = dict(info, n_sources=5, action_mask=np.eye(10, dtype=bool)[9])
    assert all(teacher.act(obs, info, explore=True) == 9 for _ in range(20))
    assert teacher.act(obs, info, explore=False) == 9
    task = np.tile(dqn_mc.task_features(ADJACENT_TASK, 0, symmetry=False), (64, 1))
    q = np.zeros((64, 400), dtype=np.float32)
    action, ret = np.full(64, 2), np.full(64, -1.5, dtype=np.float32)
    losses = [teacher.learn_step(q, task, action, ret) for _ in range(300)]
    assert losses[-1] < 0.01 * losses[0]
    assert teacher.q_values(obs, dict(info, n_sources=0))[2] == pytest.approx(-1.5, abs=0.05)


def test_dqn_mc_task_features_tell_rooms_apart():
    a = dqn_mc.task_features(gw.task_id(gw.cell(1, 1), gw.cell(2, 2)), 0, symmetry=False)
    b = dqn_mc.task_features(gw.task_id(gw.cell(6, 1), gw.cell(7, 2)), 0, symmetry=False)
    assert a[4:12].tolist() == [1, 0, 0, 0, 1, 0, 0, 0] and b[4:12].tolist() == [0, 1, 0, 0, 0, 1, 0, 0]
    assert len(a) == dqn_mc.task_dim(False) == 13
    c = dqn_mc.task_features(gw.task_id(gw.cell(1, 1), gw.cell(8, 8)), 3, symmetry=True)
    assert c[4:7].tolist() == [0, 0, 1] and c[7] == pytest.approx(0.6) and len(c) == dqn_mc.task_dim(True)
    # The symmetry form sees an image of the target as the target: BR -> TL is TL -> BR rotated.
    d = dqn_mc.task_features(gw.task_id(gw.cell(8, 8), gw.cell(1, 1)), 3, symmetry=True)
    assert d.tolist() == c.tolist()


# --------------------------------------------------------------------------------------------------------
# Every teacher: interface, validation, determinism, learning on the toy CMDP


FACTORIES = {
    entry.name: (lambda seed, entry=entry: importlib.import_module(entry.module).make(TINY, 300, seed, **entry.kwargs))
    for entry in catalog.TEACHERS if entry.form_of is not None
}
"""Every form's label -> a factory of it from its module's `make`, called with its catalog entry's keywords (so
the registry is not what is tested)."""
CONFIGS = {"tscl": (TSCLConfig, {"window": 0}), "curriculum-bandit": (BanditConfig, {"max_length": 6}),
           "retrieval": (RetrievalConfig, {"explore_final": 1.5}), "dqn-mc": (DQNMCConfig, {"exploration_episodes": 0}),
           "factored": (FactoredConfig, {"presence_precision": 0.0})}


def plain_name(label: str) -> str:
    return next(plain for plain, labels in teachers.FORMS.items() if label in labels)


def test_the_registry_builds_each_form_as_its_module_does():
    for label, factory in FACTORIES.items():
        built, direct = teachers.make(label, TINY, 300, 0), factory(0)
        assert type(built) is type(direct) and built.label == label
        assert (built.symmetry, getattr(built, "model", None)) == (direct.symmetry, getattr(direct, "model", None))


@pytest.mark.parametrize("name", FACTORIES)
def test_teacher_implements_the_interface_and_validates_its_config(name):
    teacher = FACTORIES[name](0)
    assert isinstance(teacher, CurriculumPolicy)
    assert teacher.label == plain_name(name) and teacher.learning is True and 0.0 <= teacher.epsilon <= 1.0
    cls, bad = CONFIGS[plain_name(name)]
    with pytest.raises(ValueError, match=next(iter(bad))):
        cls(**bad)


SETTINGS = {"tscl": ("tscl.window", "20", "window", 20),
            "curriculum-bandit": ("bandit.prior_precision", "2", "prior_precision", 2.0),
            "retrieval": ("retrieval.k", "7", "k", 7),
            "dqn-mc": ("dqn_mc.updates_per_episode", "2", "updates_per_episode", 2),
            "factored": ("factored.pessimism", "2", "pessimism", 2.0)}
"""Per teacher: a --set key, its text, and the field and value each of its forms must then be built with."""


@pytest.mark.parametrize("name", FACTORIES)
def test_a_setting_of_the_run_config_reaches_the_teacher(name):
    """`override` (what `replicate.py --set` calls) changes the run's config, and the registry's factory builds
    the teacher from that config: the teacher holds the new value and nothing else changed. Both forms of a
    teacher read the same field."""
    key, text, field, value = SETTINGS[plain_name(name)]
    assert teachers.SETTINGS[name] == key.split(".")[0]
    config = override(TINY, key, text)
    teacher = teachers.make(name, config, 10, 0)
    assert getattr(teacher.config, field) == value != getattr(teachers.make(name, TINY, 10, 0).config, field)
    assert teacher.config == replace(getattr(TINY, key.split(".")[0]), **{field: value})


@pytest.mark.parametrize("module", [bandit, retrieval])
@pytest.mark.parametrize("symmetry", [False, True])
def test_a_curriculum_longer_than_the_cmdp_allows_is_refused(module, symmetry):
    config = override(TINY, "cmdp.max_sources", "2")
    with pytest.raises(ValueError, match=r"max_length = 3 is not allowed: it must be an integer in 0\.\.2 \(the CMDP "
                                         r"caps curricula at 2 sources\)"):
        module.make(config, 10, 0, symmetry=symmetry)
    with pytest.raises(ValueError, match="planned_episodes = 0 is not allowed: it must be a positive integer"):
        module.make(TINY, 0, 0, symmetry=symmetry)


@pytest.mark.parametrize("name", FACTORIES)
def test_teacher_is_deterministic_given_its_seed(name, one_thread):
    first, second, other = (learned(FACTORIES[name](seed), 40)[0] for seed in (3, 3, 4))
    assert first == second
    assert first != other


@pytest.mark.parametrize("name", FACTORIES)
def test_teacher_learns_the_plainly_best_action(name, one_thread):
    teacher = FACTORIES[name](0)
    _, costs = learned(teacher, 300)
    teacher.learning = False
    actions, cost = episode(ToyCMDP(ADJACENT_TASK, GOOD), teacher, learn=False, explore=False)
    assert GOOD in actions and cost <= 100 + 50 * 3  # the good source, and at most two useless ones
    assert np.mean(costs[-50:]) < min(300, np.mean(costs[:20]))  # target-only costs 1000, random ~1100


@pytest.mark.parametrize("name", FACTORIES)
def test_frozen_teacher_learns_nothing(name, one_thread):
    teacher = FACTORIES[name](0)
    teacher.learning = False
    env = ToyCMDP(ADJACENT_TASK, GOOD)
    before = [episode(env, teacher, learn=True, explore=False)[0] for _ in range(5)]
    assert all(a == before[0] for a in before)  # observe changed nothing


def run_teacher(name: str, config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """The three tests of `curgen.studies.experiments.run_teachers`, for one teacher."""
    from curgen.studies import experiments as ex

    return pd.concat([ex.run_interpolation(config, reading, seed, name),
                      ex.run_extrapolation(config, reading, seed, name), ex.run_frozen(config, reading, seed, name)],
                     ignore_index=True)


def test_run_teacher_rows_and_determinism(one_thread):
    """The three runs through the real harness and student, on a tiny budget."""
    from curgen.studies import experiments as ex

    df = run_teacher("curriculum-bandit", TINY, "goal-reward", 100)
    counts = df.groupby("experiment").size().to_dict()
    assert counts == {"interpolation": 8, "extrapolation": 8, "zero-shot": 4 + 3}
    assert set(df["teacher"]) == {"curriculum-bandit"}
    assert (df[df["phase"] == "zero-shot"]["epsilon"] == 0.0).all()
    again = run_teacher("curriculum-bandit", TINY, "goal-reward", 100)
    assert df.equals(again)
    with pytest.raises(ValueError, match="unknown"):
        run_teacher("nope", TINY, "goal-reward", 100)
    whole = ex.run_teachers(TINY, "goal-reward", 100)
    assert list(dict.fromkeys(whole["teacher"])) == [*ex.STUDY_TEACHERS, "natural"]
    assert len(whole) == ex.EXPERIMENTS["teachers"].rows(TINY, "goal-reward")
    # The study stores a frozen run's test phase only: its train phase is the extrapolation run's first episodes.
    frozen_train = df[(df["experiment"] == "zero-shot") & (df["phase"] == "train")].drop(columns="experiment")
    extrapolation = df[df["experiment"] == "extrapolation"].drop(columns="experiment")
    pd.testing.assert_frame_equal(frozen_train.reset_index(drop=True),
                                  extrapolation.iloc[: len(frozen_train)].reset_index(drop=True))
    pd.testing.assert_frame_equal(whole[whole["teacher"] == "curriculum-bandit"].reset_index(drop=True),
                                  df.drop(index=frozen_train.index).reset_index(drop=True))
