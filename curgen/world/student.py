"""The tabular Sarsa(lambda) student: a private numba kernel that trains on one task until convergence
(Eq. 2), and a public wrapper that validates input and owns the Q-table.

The Q-table carries from task to task (value-function transfer): `Student.train` never resets it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numba
import numpy as np

from curgen.checks import check_int
from curgen.world.gridworld import N_CELLS, N_MOVES, Task
from curgen.world.rng import MAX_SEED


class StudentSettings(Protocol):
    """The settings the student reads, by field: what `curgen.config.StudentConfig` holds, documented there with
    the paper's values. The world names them here so that it imports nothing above itself."""

    alpha: float
    """Learning rate."""
    lam: float
    """Eligibility-trace decay."""
    epsilon: float
    """Exploration rate of the epsilon-greedy behaviour policy."""
    gamma: float
    """Discount factor."""
    goal_reward: float
    """Reward on reaching the goal, on top of -1 a step (the reading)."""
    trace_horizon: int
    """Steps after which a trace is dropped."""
    max_steps: int
    """Student steps after which a task's training stops, capped."""
    convergence_episodes: int
    """Episodes Eq. 2's average is taken over."""


@numba.njit(cache=True, inline="always")
def _choose(q, s, epsilon):
    """Epsilon-greedy action in cell s; greedy ties broken uniformly at random. Draws one uniform for the
    epsilon test, then one more either for the random action or when several actions tie."""
    base = s * 4
    if np.random.random() < epsilon:
        return min(int(np.random.random() * 4), 3)
    best = q[base]
    for a in range(1, 4):
        if q[base + a] > best:
            best = q[base + a]
    n_best = 0
    for a in range(4):
        if q[base + a] == best:
            n_best += 1
    if n_best == 1:
        for a in range(4):
            if q[base + a] == best:
                return a
    k = min(int(np.random.random() * n_best), n_best - 1)
    for a in range(4):
        if q[base + a] == best:
            if k == 0:
                return a
            k -= 1
    return 3  # unreachable: some action always ties with the max


# nogil: the kernel touches only its arguments, so other threads may run meanwhile (replicate.py imports the
# plotting modules during a run; units side by side in curgen.teachers.lockstep interleave without waiting on it).
@numba.njit(cache=True, nogil=True)
def _train_kernel(q, successors, terminal, starts, reference, delta, goal_reward, epsilon, alpha, gamma, lam,
                  convergence_episodes, max_steps, trace_horizon, seed):
    """Sarsa(lambda) with replacing traces on one task until Eq. 2 holds or ``max_steps`` steps are taken.

    q: float64 (400,), the Q-table flattened cell-major, updated in place. successors: int64 (400,), next cell
    of each (cell, action). terminal: bool (100,). starts: int64 (n,). reference: int64 (100,), steps.
    Returns (steps, episodes, capped).

    Traces are kept as the last ``trace_horizon`` visits in a ring; a visit counts only if its (cell, action)
    was not visited again since (replacing traces), and its trace is (gamma * lam) ** age.
    """
    np.random.seed(seed)
    decay = np.empty(trace_horizon)
    decay[0] = 1.0
    for k in range(1, trace_horizon):
        decay[k] = decay[k - 1] * (gamma * lam)
    # Each visit is written twice, at i and i + horizon, so the last ``horizon`` visits are always one
    # contiguous descending slice ending at i + horizon: no modulo in the inner loop. When a pair is visited
    # again, its earlier slot is pointed at a scratch entry (index n_pairs of ``work``), so the update loop
    # needs no test for stale visits: replacing traces, branch-free.
    n_pairs = q.shape[0]
    work = np.empty(n_pairs + 1)
    work[:n_pairs] = q
    ring = np.full(2 * trace_horizon, n_pairs, dtype=np.int64)
    last_visit = np.full(n_pairs, -trace_horizon - 1, dtype=np.int64)
    gaps = np.zeros(convergence_episodes, dtype=np.int64)
    n_starts = starts.shape[0]
    steps = 0
    episodes = 0
    head = 0
    while True:
        if n_starts > 1:
            s = starts[min(int(np.random.random() * n_starts), n_starts - 1)]
        else:
            s = starts[0]
        start = s
        a = _choose(work, s, epsilon)
        episode_start = steps
        while True:
            s2 = successors[s * 4 + a]
            done = terminal[s2]
            r = -1.0 + goal_reward if done else -1.0
            sa = s * 4 + a
            if done:
                td = r - work[sa]
            else:
                a2 = _choose(work, s2, epsilon)
                td = r + gamma * work[s2 * 4 + a2] - work[sa]
            t = steps
            age = t - last_visit[sa]
            if age < trace_horizon:
                old = head - age
                if old < 0:
                    old += trace_horizon
                ring[old] = n_pairs
                ring[old + trace_horizon] = n_pairs
            last_visit[sa] = t
            ring[head] = sa
            ring[head + trace_horizon] = sa
            step = alpha * td
            reach = min(t - episode_start + 1, trace_horizon)
            top = head + trace_horizon
            for age in range(reach):
                work[ring[top - age]] += step * decay[age]
            head += 1
            if head == trace_horizon:
                head = 0
            steps += 1
            if done:
                break
            if steps >= max_steps:
                q[:] = work[:n_pairs]
                return steps, episodes, True
            s = s2
            a = a2
        gaps[episodes % convergence_episodes] = (steps - episode_start) - reference[start]
        episodes += 1
        # Eq. 2 read with "<=": mean gap <= delta, compared as integer sums so it is exact.
        if episodes >= convergence_episodes and gaps.sum() <= convergence_episodes * delta:
            q[:] = work[:n_pairs]
            return steps, episodes, False
        if steps >= max_steps:
            q[:] = work[:n_pairs]
            return steps, episodes, True


@dataclass(frozen=True)
class TrainResult:
    """Outcome of training on one task: student steps taken (the cost), episodes, and whether the safety
    cap stopped it before Eq. 2 held."""

    steps: int
    episodes: int
    capped: bool


class Student:
    """A Sarsa(lambda) student whose Q-table (float64 (100, 4), cell-major) carries across tasks."""

    def __init__(self, config: StudentSettings):
        self.config = config
        self.q = np.zeros((N_CELLS, N_MOVES), dtype=np.float64)

    def train(self, task: Task, seed: int) -> TrainResult:
        """Train on ``task`` until convergence (Eq. 2) or the safety cap; numba's generator is seeded with
        ``seed`` (0..2**32-1) inside the kernel."""
        check_int("student seed", seed, 0, MAX_SEED)
        c = self.config
        steps, episodes, capped = _train_kernel(
            self.q.reshape(-1), task.successors.reshape(-1), task.terminal, task.starts, task.reference,
            task.delta, float(c.goal_reward), float(c.epsilon), float(c.alpha), float(c.gamma), float(c.lam),
            c.convergence_episodes, c.max_steps, c.trace_horizon, int(seed))
        return TrainResult(int(steps), int(episodes), bool(capped))
