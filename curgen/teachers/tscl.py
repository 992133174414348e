"""TSCL (Matiisen et al. 2017, "Teacher-Student Curriculum Learning") for the curriculum MDP: a bandit over the
9 sources and the target, rewarded by learning progress on the *target* per student step spent.

TSCL picks, step by step, the task on which the student's score is changing fastest. Its Window variant
estimates each task's learning progress from that task's last K measurements; its Sampling variant draws
one of the last K measurements of each task and plays the task whose draw is largest (a Thompson-like rule).
Both are here (``TSCLConfig.variant``). It comes in two forms (`curgen.teachers.FORMS`): ``tscl``, blind,
which uses only what the CMDP offers every teacher (the observation, its info and reward, the layout's static
facts), and ``tscl+symmetry+model``, handed the square's symmetries and the world's transition model. What
has to change for the CMDP, in both:

- **Progress on the target, not on the task played.** The CMDP pays for the target's cost, so a source is
  worth playing only for what it does to the target; the forms differ in how they measure that (below).
- **In target steps per source step.** A pull's reward is the target steps it saved divided by its student
  steps (signed: Matiisen's absolute value would reward a source that makes the target harder, which the
  CMDP charges for). Training the target gains its own cost at its own cost, a rate of exactly 1: so the
  target arm's value is 1, and a source is played only if its estimated rate exceeds 1.
- **Context.** Matiisen's bandit has one student and no context; here each episode starts a new student for
  a new target, and what a source does depends on what the student already knows, so each arm's last
  measurements are kept per context: the target's rooms and the set of rooms in which the student's Q-table
  is no longer zero (``room_context``; False: the target's rooms only). A repeated source then meets its own
  earlier pulls.

**Progress with the model** (``model``). The target's own cost is observed only once, when it is trained, at
the end; so the teacher measures the student's competence on the target after every pull with a proxy that
costs no student step: `expected_steps`, the expected length of one episode of the target under the student's
current epsilon-greedy policy (its Q-table read as the student acts: epsilon = 0.1, ties uniform), computed
exactly from the Q-table and the world's dynamics by solving the linear system of policy evaluation. It is
the student's greedy path length on the target, averaged over its exploration. `ProgressScale` turns the
proxy into the target's training cost: a ridge regression, per room relation (per room pair without the
symmetries), of log(target's cost) on log(expected steps) just before the target was trained, fitted online
on this teacher's own episodes, its slope shrunk toward ``prior_slope`` (1: the target's cost proportional to
the expected episode length) with weight ``ridge`` and floored at 0. A source's progress is
C(before) - C(after), the target steps it is predicted to save; a repeated source meets its own earlier
pulls, which moved the proxy little.

**Progress without it** (the blind form). The one measurement of the student's competence on the target that
the CMDP offers is the target's cost itself: its student steps, reported at the episode's end in the last
step's ``info["steps"]`` (and reward). So the teacher learns T(context), the mean cost of training the target
in a context, with `ProgressScale` again: per context, log(target's cost) regressed on log ||start - goal||_1
over the episodes whose target was trained there (the slope's prior ``prior_slope``: a cost proportional to
the distance), read as a mean, exp(a + b p + s^2 / 2) with s^2 the residual variance (a lognormal's mean, not
its median). In the context an episode starts in, T is the cost of the target trained alone. A pull at step
k is credited with what the curriculum from it on saved, T(its context) - C, C the target's measured cost,
per student step the sources from it on spent, S_k: a rate (T - C) / S_k, which exceeds 1, the target's own,
exactly when training the target right away would have cost more than those sources and the target did (the
CMDP's own comparison). The sources from step k on share that credit alike: one measurement at the end cannot
say which of them did the work. Until the target has been trained once in a context T is unknown there and a
pull from it is credited 0 (as the model form's scale before its group's first episode), so once each source
has been tried in a context the teacher trains the target there. A pull's rate is recomputed under the current
T whenever it is used. Its pulls are measured when the episode ends, so within an episode a source already
pulled in a context is not pulled there again as untried. On tuning seeds log ||start - goal||_1 explains 15
to 75% of the variance of the log target-only cost within a room pair, whose sd is 0.2 to 1.4.

Why not the student's own value estimate at the target's start, -max_a Q[start], read from the observation at
no step's cost? With value-function transfer a source's Q-values point at that source's exit, not at the
target's goal: every static source from the start's room raises the value at the start alike, the one that
leads toward the goal and the one that leads away from it, and the dynamic source's values point at the goal
only from within the goal's room. The estimate says how surely the student reaches *some* reward from the
start, which any source from there raises, not how near it is to the target's goal, and TSCL's progress is
there to tell those sources apart. The measured cost is what the CMDP charges; its noise is what the Window
and Sampling estimates average over.

Features it uses. Blind (``tscl``): the context is the target's (start room, goal room) (16, world frame) and
the set of world rooms in which the student's Q-table (obs[:400]) has a nonzero value; arms are world sources;
progress is the measured target cost against T, which reads the target's start-goal distance. The prior form
(``tscl+symmetry+model``) is handed the square's symmetries: the context is the target's room relation and the
rooms seen in the target's canonical frame (`curgen.teachers.frame`), so arms are canonical sources and
targets alike up to symmetry share what is learned; and the transition model: progress is the proxy, computed
from the Q-table with the world's dynamics (`gridworld.SUCCESSORS`), the scale fitted per relation. The two
priors are independent switches of `make` (``symmetry``, ``model``). While exploring, a source never pulled
in a context counts as infinitely good (pulled first), and with probability ``epsilon`` a uniformly random
source is played; without exploration a source never pulled is skipped and the Window estimate is used.
"""

from __future__ import annotations

import math
from collections import deque

import numba
import numpy as np

from curgen.checks import check_number
from curgen.config import RunConfig, TSCLConfig
from curgen.seeding import TEACHER_KEYS
from curgen.teachers import frame
from curgen.teachers.base import InCanonicalFrame, check_planned
from curgen.world import gridworld as gw
from curgen.world.gridworld import N_SOURCES, TARGET

SEED_KEY = TEACHER_KEYS["tscl"]
"""Spawn key of the teacher's generator under the run seed (distinct from curgen.seeding's keys)."""
N_ROOM_SETS = 1 << len(gw.ROOM_NAMES)
"""Values of a context's room bit mask (any set of the 4 rooms)."""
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
    """A predicted target cost, C(p) = exp(a + b p) for a covariate p, per group: a ridge regression of
    log(target's cost) on p, fitted on this teacher's own episodes (running sums, so exact after any number of
    episodes): it minimises sum (y - a - b p)^2 + ridge (b - prior_slope)^2, with b then floored at 0 (a
    student expected to need fewer steps, or a nearer goal, is never predicted to cost more). With the model
    a group is a context's first part (the relation, or the (start room, goal room)), p the proxy just before
    the target was trained, and `saved` reads the scale; before a group's first episode C is 0, so no source
    looks worth its cost. Blind a group is a whole context (`TSCLTeacher.context_index`), p is
    log ||start - goal||_1 of a target trained there, and `mean` reads it."""

    def __init__(self, ridge: float, prior_slope: float = 1.0, groups: int = len(gw.RELATIONS)) -> None:
        self.ridge, self.prior_slope = ridge, prior_slope
        self.xtx = np.zeros((groups, 2, 2))
        self.xty = np.zeros((groups, 2))
        self.yty = np.zeros(groups)
        self.n = np.zeros(groups, dtype=np.int64)

    def add(self, group: int, p: float, steps: int) -> None:
        x = np.array([1.0, p])
        y = math.log(max(steps, 1))
        self.xtx[group] += np.outer(x, x)
        self.xty[group] += x * y
        self.yty[group] += y * y
        self.n[group] += 1

    def weights(self, group: int) -> tuple[float, float]:
        """(a, b) of ``group``."""
        penalty = np.diag([1e-9, self.ridge])
        a, b = np.linalg.solve(self.xtx[group] + penalty, self.xty[group] + [0.0, self.ridge * self.prior_slope])
        return float(a), max(float(b), 0.0)

    def saved(self, group: int, before: float, after: float) -> float:
        """Target steps predicted saved by a pull that took the proxy from ``before`` to ``after``."""
        if self.n[group] == 0:
            return 0.0
        a, b = self.weights(group)
        return math.exp(a + b * before) - math.exp(a + b * after)

    def mean(self, group: int, p: float) -> float:
        """The mean target cost at covariate ``p``, in steps: exp(a + b p + s^2 / 2), s^2 the residual
        variance of the group's log costs about the fit (sum of squares / (n - 1); 0 after one episode)."""
        a, b = self.weights(group)
        w = np.array([a, b])
        residual = self.yty[group] - 2.0 * float(w @ self.xty[group]) + float(w @ self.xtx[group] @ w)
        s2 = max(residual, 0.0) / max(int(self.n[group]) - 1, 1)
        return math.exp(a + b * p + 0.5 * s2)


class TSCLTeacher(InCanonicalFrame):
    """See the module docstring. ``seed``: the run seed; the generator is
    `numpy.random.SeedSequence(seed, spawn_key=SEED_KEY)`'s; ``student_epsilon``: the student's exploration
    rate, which the proxy evaluates its policy with; ``symmetry``, ``model``: the priors it is handed (both
    False: the blind form).

    State: ``pulls[(context, arm)]``, a deque of the last ``window`` pulls of that own-frame source (canonical
    with ``symmetry``, else world) in that context; with ``model`` each pull is (proxy before, proxy after,
    student steps) and ``scale`` the proxy's `ProgressScale`, per group; blind, each is (log distance, the
    episode's target steps, the pull's student steps, the student steps of the sources from it on),
    ``target_cost`` the `ProgressScale` of T, per context (`context_index`), and ``episode_pulls`` this
    episode's (context, arm, steps) until its target is trained. All learned only while ``learning``. A pull's
    rate is recomputed under the current scale or T whenever it is used."""

    label = "tscl"

    def __init__(self, config: TSCLConfig, seed: int, student_epsilon: float = 0.1, symmetry: bool = False,
                 model: bool = False) -> None:
        self.config = config
        self.student_epsilon = student_epsilon
        self.symmetry, self.model = symmetry, model
        self.rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=SEED_KEY))
        self.pulls: dict[tuple[tuple[int, int], int], deque] = {}
        groups = len(gw.RELATIONS) if symmetry else len(gw.ROOM_PAIRS)
        self.scale = ProgressScale(config.ridge, config.prior_slope, groups)
        self.target_cost = ProgressScale(config.ridge, config.prior_slope, groups * N_ROOM_SETS)
        self.episode_pulls: list[tuple[tuple[int, int], int, int]] = []
        self.learning = True
        self._cache: tuple[bytes, float] | None = None

    @property
    def epsilon(self) -> float:
        """Probability of a uniformly random source instead of the bandit's choice."""
        return self.config.epsilon

    def proxy(self, obs: np.ndarray, task: int) -> float:
        """The proxy of the student whose observation is ``obs`` on target ``task`` (the last one is cached:
        a step's next observation is the next step's observation). With ``model`` only."""
        key = task.to_bytes(2, "little") + obs.tobytes()
        if self._cache is not None and self._cache[0] == key:
            return self._cache[1]
        start, goal = (int(c) for c in gw.TASKS[task])
        value = proxy(obs[: gw.N_CELLS * gw.N_MOVES], start, goal, self.student_epsilon)
        self._cache = (key, value)
        return value

    def context(self, obs: np.ndarray, task: int) -> tuple[int, int]:
        """(group, bit mask of the rooms with a nonzero Q-value) of the student on ``task``: with ``symmetry``
        the target's relation and canonical rooms, else its (start room, goal room) index in gw.ROOM_PAIRS
        and world rooms."""
        if self.symmetry:
            group = frame.relation_of(task)
        else:
            start, goal = gw.TASKS[task]
            group = gw.ROOM_PAIRS.index((int(gw.ROOM_OF[start]), int(gw.ROOM_OF[goal])))
        if not self.config.room_context:
            return group, 0
        learned = np.asarray(obs[: gw.N_CELLS * gw.N_MOVES]).reshape(gw.N_CELLS, gw.N_MOVES).any(axis=1)
        rooms = gw.ROOM_OF[learned]
        if self.symmetry:
            rooms = frame.ROOM_MAP[frame.frame_of(task), rooms]
        return group, int(np.sum(1 << np.unique(rooms)))

    @staticmethod
    def context_index(context: tuple[int, int]) -> int:
        """Index of a context (group, room bit mask) among group x N_ROOM_SETS."""
        return context[0] * N_ROOM_SETS + context[1]

    def credit(self, context: tuple[int, int], pull: tuple) -> tuple[float, int]:
        """(target steps credited, student steps) of one pull in ``context`` under the current scale or T."""
        if self.model:
            before, after, steps = pull
            return self.scale.saved(context[0], before, after), steps
        p, target_steps, steps, steps_on = pull
        index = self.context_index(context)
        if self.target_cost.n[index] == 0:
            return 0.0, steps
        return (self.target_cost.mean(index, p) - target_steps) * steps / max(steps_on, 1), steps

    def rate(self, context: tuple[int, int], pull: tuple) -> float:
        """Target steps credited per student step to one pull in ``context``."""
        saved, steps = self.credit(context, pull)
        return saved / max(steps, 1)

    def rates(self, context: tuple[int, int], explore: bool) -> np.ndarray:
        """Estimated rate of each own-frame source in ``context``, float64 (9,): one of its last pulls drawn
        (sampling, while exploring) or the rate of their sums (window, or without exploration); inf for a
        source never pulled there while exploring (unless pulled there this episode and not yet measured),
        -inf otherwise without a pull."""
        rates = np.empty(N_SOURCES)
        pending = {arm for pull_context, arm, _ in self.episode_pulls if pull_context == context}
        for arm in range(N_SOURCES):
            pulls = self.pulls.get((context, arm))
            if not pulls:
                rates[arm] = np.inf if explore and arm not in pending else -np.inf
            elif explore and self.config.variant == "sampling":
                rates[arm] = self.rate(context, pulls[int(self.rng.integers(len(pulls)))])
            else:
                credits = [self.credit(context, pull) for pull in pulls]
                rates[arm] = sum(saved for saved, _ in credits) / max(sum(steps for _, steps in credits), 1)
        return rates



    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        """The source of highest estimated rate if that exceeds 1 (the target's own rate), else the target;
        while exploring, with probability epsilon a uniformly random source instead."""
        task = int(info["target"])
        if not np.asarray(info["action_mask"])[:TARGET].any():
            return TARGET
        if explore and self.rng.random() < self.config.epsilon:
            return self.to_world(task, int(self.rng.integers(N_SOURCES)))
        rates = self.rates(self.context(obs, task), explore)
        arm = int(np.argmax(rates))
        return self.to_world(task, arm) if rates[arm] > 1.0 else TARGET

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """With the model: a source step stores (proxy before, proxy after, its student steps) for its arm and
        context, the target step adds (proxy before, the target's steps) to the scale; returns the source's
        rate under the current scale, or None for the target. Blind: a source step is kept until the target
        is trained; then the target's steps join T of the context it was trained in, and each pull of the
        episode is stored with them and the steps of the sources from it on; returns the rate of the
        episode's first pull under the current T, or None for a source step or a target-only episode."""
        if not self.learning:
            return None
        if self.model:
            return self._observe_proxy(obs, info, action, next_obs, next_info, done)
        task = int(info["target"])
        if int(info["n_sources"]) == 0:
            self.episode_pulls = []  # a new episode (a truncated one never trained its target)
        steps = int(next_info["steps"])
        context = self.context(obs, task)
        if not done:
            self.episode_pulls.append((context, self.to_own(task, int(action)), steps))
            return None
        start, goal = (int(c) for c in gw.TASKS[task])
        p = math.log(gw.manhattan(start, goal))
        self.target_cost.add(self.context_index(context), p, steps)
        pulls, self.episode_pulls = self.episode_pulls, []
        steps_on = np.cumsum([pull_steps for _, _, pull_steps in pulls][::-1])[::-1]
        for (pull_context, arm, pull_steps), on in zip(pulls, steps_on, strict=True):
            self.pulls.setdefault((pull_context, arm), deque(maxlen=self.config.window)).append(
                (p, steps, pull_steps, int(on)))
        if not pulls:
            return None
        return self.rate(pulls[0][0], (p, steps, int(steps_on[0]), int(steps_on[0])))

    def _observe_proxy(self, obs, info, action, next_obs, next_info, done) -> float | None:
        task = int(info["target"])
        before = self.proxy(obs, task)
        steps = int(next_info["steps"])
        context = self.context(obs, task)
        if done:
            self.scale.add(context[0], before, steps)
            return None
        pull = (before, self.proxy(next_obs, task), steps)
        arm = self.to_own(task, int(action))
        self.pulls.setdefault((context, arm), deque(maxlen=self.config.window)).append(pull)
        return self.rate(context, pull)


def make(config: RunConfig, planned_episodes: int, seed: int, symmetry: bool = False,
         model: bool = False) -> TSCLTeacher:
    """A fresh `TSCLTeacher` with the hyperparameters ``config.tscl`` and run seed ``seed``, handed the square's
    symmetries if ``symmetry`` and the transition model if ``model`` (neither: the blind form, ``tscl``); its
    proxy reads the student's exploration rate ``config.student.epsilon``."""
    check_planned(planned_episodes)
    return TSCLTeacher(config.tscl, seed, config.student.epsilon, symmetry, model)
