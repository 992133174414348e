"""TSCL (Matiisen et al. 2017, "Teacher-Student Curriculum Learning") for the curriculum MDP: a bandit over the
9 sources and the target, rewarded by learning progress on the *target* per student step spent.

TSCL picks, step by step, the task on which the student's score is changing fastest. Its Window variant
estimates each task's learning progress from that task's last K measurements; its Sampling variant draws
one of the last K measurements of each task and plays the task whose draw is largest (a Thompson-like rule).
Both are here (``TSCLConfig.variant``). What has to change for the CMDP:

- **Progress on the target, not on the task played.** The CMDP pays for the target's cost, so a source is
  worth playing only for what it does to the target. The target's own cost is observed only once, when it is
  trained, at the end; so the teacher measures the student's competence on the target with a proxy that
  costs no student step: `expected_steps`, the expected length of one episode of the target under the
  student's current epsilon-greedy policy (its Q-table read as the student acts: epsilon = 0.1, ties
  uniform), computed exactly from the Q-table and the world's dynamics by solving the linear system of
  policy evaluation. It is the student's greedy path length on the target, averaged over its exploration.
- **In target steps per source step.** `ProgressScale` turns the proxy into the target's training cost: a
  ridge regression, per room relation, of log(target's cost) on log(expected steps) just before the target
  was trained, fitted online on this teacher's own episodes, its slope shrunk toward ``prior_slope`` (1: the
  target's cost proportional to the expected episode length) with weight ``ridge`` and floored at 0. A
  source's progress is C(before) - C(after), the target steps it is predicted to save, and a pull's reward
  is that divided by the source's student steps (signed: Matiisen's absolute value would reward a source
  that makes the target harder, which the CMDP charges for). Training the target gains its own cost at its
  own cost, a rate of exactly 1: so the target arm's value is 1, and a source is played only if its
  estimated rate exceeds 1.
- **Context.** Matiisen's bandit has one student and no context; here each episode starts a new student for
  a new target, and what a source does depends on what the student already knows, so each arm's last
  measurements are kept per context: the target's room relation and the set of rooms in which the student's
  Q-table is no longer zero (``room_context``; False: the relation only). A repeated source then meets its
  own earlier pulls, which moved the proxy little.

Features it uses: the target's cells and room relation, in the target's canonical frame
(`curgen.teachers.frame`, so arms are canonical sources and targets alike up to symmetry share what is
learned), and the student's Q-table (obs[:400]) through the proxy and the context, with the world's dynamics
(`gridworld.SUCCESSORS`). While exploring, a source never pulled in a context counts as infinitely good
(pulled first), and with probability ``epsilon`` a uniformly random source is played; without exploration
a source never pulled is skipped and the Window estimate is used.
"""

from __future__ import annotations

import math
from collections import deque

import numba
import numpy as np

from curgen.checks import check_number
from curgen.config import RunConfig, TSCLConfig
from curgen.teachers import frame
from curgen.teachers.base import check_planned
from curgen.world import gridworld as gw
from curgen.world.gridworld import N_SOURCES

SEED_KEY = (13, 1)
"""Spawn key of the teacher's generator under the run seed (distinct from curgen.seeding's keys)."""
MAX_EXPECTED_STEPS = 1e5
"""The proxy is clipped to [1, this]: a student trapped by its values can expect millions of steps in one
episode, far outside anything the progress scale is fitted on."""


@numba.njit(cache=True)
def _expected_steps(q, successors, start, goal, epsilon):
    """Kernel of `expected_steps`: q float64 (100, 4), successors int64 (100, 4). Builds I - P with the goal
    absorbing and solves it by Gaussian elimination without pivoting, which is stable here: I - P is a
    nonsingular M-matrix, weakly diagonally dominant by rows. Single-threaded, unlike LAPACK's solve."""
    n, n_actions = q.shape
    system = np.eye(n)
    rhs = np.ones(n)
    rhs[goal] = 0.0
    for c in range(n):
        if c == goal:
            continue
        best = q[c, 0]
        for a in range(1, n_actions):
            best = max(best, q[c, a])
        n_best = 0
        for a in range(n_actions):
            if q[c, a] == best:
                n_best += 1
        for a in range(n_actions):
            p = epsilon / n_actions + ((1.0 - epsilon) / n_best if q[c, a] == best else 0.0)
            nxt = successors[c, a]
            if nxt != goal:
                system[c, nxt] -= p
    for k in range(n):
        pivot = system[k, k]
        for i in range(k + 1, n):
            factor = system[i, k] / pivot
            if factor != 0.0:
                for j in range(k, n):
                    system[i, j] -= factor * system[k, j]
                rhs[i] -= factor * rhs[k]
    times = np.empty(n)
    for i in range(n - 1, -1, -1):
        total = rhs[i]
        for j in range(i + 1, n):
            total -= system[i, j] * times[j]
        times[i] = total / system[i, i]
    return times[start]


def expected_steps(q: np.ndarray, start: int, goal: int, epsilon: float) -> float:
    """Expected length, in steps, of one episode from ``start`` to ``goal`` (every door open) under the
    epsilon-greedy policy of Q-table ``q`` ((400,) or (100, 4), cell-major, any positive scale) without
    learning: each step a uniform action with probability epsilon, else one of the best actions uniformly.
    Exact: t solves (I - P) t = 1 off the goal, t(goal) = 0, P the policy's transitions. Finite for
    epsilon > 0 (every cell then reaches the goal)."""
    check_number("epsilon", epsilon, 0.0, 1.0, low_open=True)
    values = np.ascontiguousarray(np.asarray(q, dtype=np.float64).reshape(gw.N_CELLS, gw.N_MOVES))
    return float(_expected_steps(values, gw.SUCCESSORS, int(start), int(goal), float(epsilon)))


def proxy(q: np.ndarray, start: int, goal: int, epsilon: float) -> float:
    """log of `expected_steps`, clipped to [0, log MAX_EXPECTED_STEPS]: the student's incompetence on the
    target, in log steps."""
    return math.log(min(max(expected_steps(q, start, goal, epsilon), 1.0), MAX_EXPECTED_STEPS))


class ProgressScale:
    """The predicted cost of training the target now, C(p) = exp(a + b p) for proxy p, per relation: a ridge
    regression of log(target's cost) on the p just before the target was trained, fitted on this teacher's
    own episodes (running sums, so exact after any number of episodes): it minimises
    sum (y - a - b p)^2 + ridge (b - prior_slope)^2, with b then floored at 0 (a student expected to need
    fewer steps is never predicted to cost more). Before a relation's first episode C is 0, so no source
    looks worth its cost."""

    def __init__(self, ridge: float, prior_slope: float = 1.0) -> None:
        self.ridge, self.prior_slope = ridge, prior_slope
        self.xtx = np.zeros((3, 2, 2))
        self.xty = np.zeros((3, 2))
        self.n = np.zeros(3, dtype=np.int64)

    def add(self, relation: int, p: float, steps: int) -> None:
        x = np.array([1.0, p])
        self.xtx[relation] += np.outer(x, x)
        self.xty[relation] += x * math.log(max(steps, 1))
        self.n[relation] += 1

    def weights(self, relation: int) -> tuple[float, float]:
        """(a, b) of ``relation``."""
        penalty = np.diag([1e-9, self.ridge])
        a, b = np.linalg.solve(self.xtx[relation] + penalty, self.xty[relation] + [0.0, self.ridge * self.prior_slope])
        return float(a), max(float(b), 0.0)

    def saved(self, relation: int, before: float, after: float) -> float:
        """Target steps predicted saved by a pull that took the proxy from ``before`` to ``after``."""
        if self.n[relation] == 0:
            return 0.0
        a, b = self.weights(relation)
        return math.exp(a + b * before) - math.exp(a + b * after)


class TSCLTeacher:
    """See the module docstring. ``seed``: the run seed; the generator is
    `numpy.random.SeedSequence(seed, spawn_key=SEED_KEY)`'s; ``student_epsilon``: the student's exploration
    rate, which the proxy evaluates its policy with.

    State: ``pulls[(context, arm)]``, a deque of the last ``window`` pulls of that canonical source in that
    context, each (proxy before, proxy after, student steps); ``scale`` (`ProgressScale`); both learned only
    while ``learning``. A pull's rate is recomputed under the current scale whenever it is used."""

    label = "tscl"

    def __init__(self, config: TSCLConfig, seed: int, student_epsilon: float = 0.1) -> None:
        self.config = config
        self.student_epsilon = student_epsilon
        self.rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=SEED_KEY))
        self.pulls: dict[tuple[tuple[int, int], int], deque] = {}
        self.scale = ProgressScale(config.ridge, config.prior_slope)
        self.learning = True
        self._cache: tuple[bytes, float] | None = None

    @property
    def epsilon(self) -> float:
        """Probability of a uniformly random source instead of the bandit's choice."""
        return self.config.epsilon

    def proxy(self, obs: np.ndarray, task: int) -> float:
        """The proxy of the student whose observation is ``obs`` on target ``task`` (the last one is cached:
        a step's next observation is the next step's observation)."""
        key = task.to_bytes(2, "little") + obs.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        start, goal = (int(c) for c in gw.TASKS[task])
        value = proxy(obs[: gw.N_CELLS * gw.N_MOVES], start, goal, self.student_epsilon)
        self._cache = (key, value)
        return value

    def context(self, obs: np.ndarray, task: int) -> tuple[int, int]:
        """(relation, bit mask of the canonical rooms with a nonzero Q-value) of the student on ``task``."""
        relation = frame.relation_of(task)
        if not self.config.room_context:
            return relation, 0
        learned = np.asarray(obs[: gw.N_CELLS * gw.N_MOVES]).reshape(gw.N_CELLS, gw.N_MOVES).any(axis=1)
        rooms = np.unique(frame.ROOM_MAP[frame.frame_of(task), gw.ROOM_OF[learned]])
        return relation, int(np.sum(1 << rooms))

    def rate(self, relation: int, pull: tuple[float, float, int]) -> float:
        """Target steps predicted saved per student step by one pull (proxy before, proxy after, steps)."""
        before, after, steps = pull
        return self.scale.saved(relation, before, after) / max(steps, 1)

    def rates(self, context: tuple[int, int], explore: bool) -> np.ndarray:
        """Estimated rate of each canonical source in ``context``, float64 (9,): one of its last pulls drawn
        (sampling, while exploring) or the rate of their sums (window, or without exploration); inf for a
        source never pulled there while exploring, -inf without exploration."""
        rates = np.empty(N_SOURCES)
        relation = context[0]
        for arm in range(N_SOURCES):
            pulls = self.pulls.get((context, arm))
            if not pulls:
                rates[arm] = np.inf if explore else -np.inf
            elif explore and self.config.variant == "sampling":
                rates[arm] = self.rate(relation, pulls[int(self.rng.integers(len(pulls)))])
            else:
                saved = sum(self.scale.saved(relation, before, after) for before, after, _ in pulls)
                rates[arm] = saved / max(sum(steps for _, _, steps in pulls), 1)
        return rates

    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        """The source of highest estimated rate if that exceeds 1 (the target's own rate), else the target;
        while exploring, with probability epsilon a uniformly random source instead."""
        task = int(info["target"])
        if not np.asarray(info["action_mask"])[: frame.TARGET].any():
            return frame.TARGET
        if explore and self.rng.random() < self.config.epsilon:
            return frame.to_world(task, int(self.rng.integers(N_SOURCES)))
        rates = self.rates(self.context(obs, task), explore)
        arm = int(np.argmax(rates))
        return frame.to_world(task, arm) if rates[arm] > 1.0 else frame.TARGET

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """A source step: store (proxy before, proxy after, its student steps) for its arm and context. The
        target step: add (proxy before, the target's steps) to the progress scale. Returns the source's rate
        under the current scale, or None for the target."""
        if not self.learning:
            return None
        task = int(info["target"])
        before = self.proxy(obs, task)
        steps = int(next_info["steps"])
        context = self.context(obs, task)
        if done:
            self.scale.add(context[0], before, steps)
            return None
        pull = (before, self.proxy(next_obs, task), steps)
        arm = frame.to_canonical(task, int(action))
        self.pulls.setdefault((context, arm), deque(maxlen=self.config.window)).append(pull)
        return self.rate(context[0], pull)


def make(config: RunConfig, planned_episodes: int, seed: int) -> TSCLTeacher:
    """A fresh `TSCLTeacher` with the hyperparameters ``config.tscl`` and run seed ``seed``; its proxy reads
    the student's exploration rate ``config.student.epsilon``."""
    check_planned(planned_episodes)
    return TSCLTeacher(config.tscl, seed, config.student.epsilon)
