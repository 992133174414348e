"""The numba student against the plain-Python oracle, hand-computable cases and Eq. 2's edge cases."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from curgen.config import StudentConfig
from curgen.world import gridworld as gw
from curgen.world import reference
from curgen.world.student import Student

CASES = [(0, 99, 0), (0, 1, 1), (23, 77, 2), (44, 55, 3), (90, 9, 5)]


def one_cell_task(reference_length: int, delta: int) -> gw.Task:
    """Every action from cell 0 reaches the goal, cell 1: each episode takes exactly one step."""
    successors = np.tile(np.arange(100, dtype=np.int64)[:, None], (1, 4))
    successors[0] = 1
    terminal = np.zeros(100, dtype=bool)
    terminal[1] = True
    ref = np.zeros(100, dtype=np.int64)
    ref[0] = reference_length
    return gw.Task(successors, terminal, np.array([0]), ref, delta, "one-step")


@pytest.mark.parametrize("goal_reward", [0.0, 10.0])
@pytest.mark.parametrize(("start", "goal", "seed"), CASES)
def test_kernel_equals_reference_bit_for_bit(start, goal, seed, goal_reward):
    config = StudentConfig(goal_reward=goal_reward)
    student = Student(config)
    fast = student.train(gw.target_task(start, goal), seed)
    q = np.zeros((100, 4))
    slow = reference.train(q, gw.target_task(start, goal), config, seed)
    assert fast == slow
    assert np.array_equal(student.q, q)
    assert fast.steps > 0 and not fast.capped


def test_kernel_equals_reference_across_a_curriculum():
    """Value-function transfer: the Q-table carries through sources and target in both."""
    config = StudentConfig()
    tasks = [gw.static_source(0), gw.static_source(3), gw.dynamic_source(gw.cell(8, 8)),
             gw.target_task(gw.cell(1, 1), gw.cell(8, 8))]
    student, q = Student(config), np.zeros((100, 4))
    for seed, task in enumerate(tasks):
        assert student.train(task, seed) == reference.train(q, task, config, seed)
        assert np.array_equal(student.q, q)
    assert (student.q != 0).any()


def test_short_trace_horizon_matches_reference():
    config = StudentConfig(trace_horizon=3, goal_reward=10.0)
    student, q = Student(config), np.zeros((100, 4))
    task = gw.target_task(5, 94)
    assert student.train(task, 7) == reference.train(q, task, config, 7)
    assert np.array_equal(student.q, q)


def one_step_sarsa(q, task, config, seed):
    """Textbook one-step Sarsa, written out: what Sarsa(lambda) must reduce to at lambda = 0."""
    rng = np.random.RandomState(seed)
    steps = episodes = 0
    gaps = []
    while True:
        s = int(task.starts[0])
        a = reference.epsilon_greedy(q, s, config.epsilon, rng)
        length = 0
        while True:
            s2 = int(task.successors[s, a])
            length += 1
            if task.terminal[s2]:
                q[s, a] += config.alpha * (-1.0 + config.goal_reward - q[s, a])
                break
            a2 = reference.epsilon_greedy(q, s2, config.epsilon, rng)
            q[s, a] += config.alpha * (-1.0 + config.gamma * q[s2, a2] - q[s, a])
            s, a = s2, a2
        steps += length
        gaps.append(length - int(task.reference[int(task.starts[0])]))
        episodes += 1
        if episodes >= 5 and sum(gaps[-5:]) <= 5 * task.delta:
            return steps, episodes


def test_lambda_zero_is_one_step_sarsa():
    config = StudentConfig(lam=0.0)
    for start, goal, seed in CASES[:3]:
        student, q = Student(config), np.zeros((100, 4))
        task = gw.target_task(start, goal)
        result = student.train(task, seed)
        assert (result.steps, result.episodes) == one_step_sarsa(q, task, config, seed)
        assert np.array_equal(student.q, q)


def test_one_step_task_by_hand():
    """Each episode is one step with reward -1: Q of an action taken k times is -(1 - 0.9**k)."""
    student = Student(StudentConfig())
    result = student.train(one_cell_task(reference_length=1, delta=0), seed=3)
    assert (result.steps, result.episodes, result.capped) == (5, 5, False)
    visits = np.round(np.log1p(student.q[0]) / np.log(0.9)).astype(int)
    assert visits.sum() == 5
    assert np.allclose(student.q[0], -(1 - 0.9 ** visits))
    assert (student.q[1:] == 0).all()


def test_start_next_to_goal_learns_the_direct_move():
    """With a goal reward the one-step move ends up greedy. (Under the literal reading, R = 0, it need not:
    untried actions keep their optimistic 0 longer than the tried move keeps its -1.)"""
    start, goal = gw.cell(3, 3), gw.cell(4, 3)
    student = Student(StudentConfig(goal_reward=10.0))
    result = student.train(gw.target_task(start, goal), seed=11)
    assert not result.capped and result.episodes >= 5 and result.steps >= result.episodes
    assert int(np.argmax(student.q[start])) == gw.MOVE_NAMES.index("right")


def test_eq2_equality_counts_as_converged():
    """Gap = 1 - 1 = 0 each episode with delta 0: '<=' converges after exactly 5 episodes."""
    assert Student(StudentConfig()).train(one_cell_task(1, 0), 0).episodes == 5


def test_eq2_gap_above_delta_never_converges():
    """Gap 1 > delta 0 forever: only the safety cap stops it, and it says so."""
    result = Student(StudentConfig(max_steps=40)).train(one_cell_task(0, 0), 0)
    assert (result.steps, result.episodes, result.capped) == (40, 40, True)


def test_eq2_gap_equal_to_delta_converges():
    assert Student(StudentConfig()).train(one_cell_task(0, 1), 0).episodes == 5


def test_eq2_averages_the_last_convergence_episodes():
    assert Student(StudentConfig(convergence_episodes=3)).train(one_cell_task(1, 0), 0).episodes == 3


def test_cap_mid_episode():
    result = Student(StudentConfig(max_steps=10)).train(gw.target_task(0, 99), 0)
    assert result.capped and result.steps == 10


def test_same_seed_same_result_other_seed_differs():
    task = gw.target_task(12, 87)
    a, b, c = Student(StudentConfig()), Student(StudentConfig()), Student(StudentConfig())
    a_result = a.train(task, 5)
    assert a_result == b.train(task, 5)
    assert np.array_equal(a.q, b.q)
    # Another seed, from the same fresh start, takes other steps and ends with another Q-table.
    other = c.train(task, 6)
    assert other.steps != a_result.steps and not np.array_equal(a.q, c.q)


def test_trace_horizon_does_not_change_costs():
    """Dropping traces older than 64 steps (weight 0.7**64 ~ 1e-10) leaves the costs where a horizon of
    2048 (traces below 1e-300) puts them."""
    tasks = gw.TASKS[::50]
    means = {}
    for horizon in (64, 2048):
        config = StudentConfig(trace_horizon=horizon)
        means[horizon] = np.mean([Student(config).train(gw.target_task(int(s), int(g)), i).steps
                                  for i, (s, g) in enumerate(tasks)])
    assert abs(means[64] - means[2048]) / means[2048] < 0.02


@pytest.mark.parametrize(("field", "value", "message"), [
    ("epsilon", 1.5, "epsilon"), ("epsilon", -0.1, "epsilon"), ("lam", 1.01, "lam"), ("lam", -1.0, "lam"),
    ("alpha", 0.0, "alpha"), ("alpha", -0.5, "alpha"), ("gamma", 2.0, "gamma"), ("max_steps", 0, "max_steps"),
    ("convergence_episodes", 0, "convergence_episodes"), ("goal_reward", float("nan"), "goal_reward"),
    ("trace_horizon", 0, "trace_horizon"),
])
def test_bad_config(field, value, message):
    with pytest.raises(ValueError, match=message):
        replace(StudentConfig(), **{field: value})


@pytest.mark.parametrize("seed", [-1, 2**32, 1.5])
def test_bad_seed(seed):
    with pytest.raises(ValueError, match="student seed"):
        Student(StudentConfig()).train(gw.target_task(0, 1), seed)
