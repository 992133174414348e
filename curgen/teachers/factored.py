"""A teacher built to generalize to unseen targets: a factored model of what each stage of a curriculum costs,
and a search over every curriculum of up to 5 sources for the one of least predicted cost.

Why factored. A curriculum's cost is the sum of its stages' student steps, and the stages differ in what they
depend on. A static source's steps depend on the Q-table the earlier sources left, not on the target: every
episode, whatever its target, teaches the model of static stages. Only the dynamic source's and the target's
stages depend on where the target lies, and their models see the target through features relative to its cells
and rooms (is a source a step along a shortest room path from the start to the goal? is the goal far from the
door it is entered by?), so what is learned on one room pair carries to a pair never trained on: the test pair
(TL -> BR) shares its features with the three diagonal pairs of the train phase.

The three stage models, each a Bayesian linear regression of log(student steps) with a normal-inverse-gamma
prior (the conjugate model and exact posterior of `curgen.teachers.bandit`, `nig_posterior`), pooled over every
target seen:

- a static stage, source s after a prefix of sources: one-hot(s) x [1, each static source in the prefix (8),
  the dynamic source in the prefix with the goal in s's room, the dynamic source in the prefix elsewhere]
  (8 x 11 weights, `STATIC_DIM`);
- the dynamic stage after a prefix: [1, the goal's distance to the nearer and to the farther door of its room,
  a prefix source entering the goal's room, one leaving it, the dynamic source played before, the other static
  sources / 5] (`DYNAMIC_DIM`);
- the target stage after the whole curriculum (`target_features`): the target's geometry (log ||start - goal||_1,
  its relation, the start's distance to the door it leaves by, the goal's distance to the door it is entered by),
  how the sources relate to it (the share of a shortest room path's moves that are sources, whether in the path's
  order, whether the last static source enters the goal's room, steps off the paths and backwards, the dynamic
  source and whether it is last, repeats and the number of sources), two interactions with the geometry, and each
  world source's presence, held nearer 0 (``presence_precision``): the one part that cannot carry to a new pair.

A curriculum's predicted cost is the sum of its stages' lognormal means, exp(mu + sigma^2 / 2): the teacher
minimises the CMDP's expected cost. The static stages' predictions of all 66,430 curricula share prefixes and are
summed down the tree of prefixes.

Choosing (the bandit's scheme, over curricula of up to ``max_length`` sources). At an episode's start: Thompson
sampling, each stage model's weights drawn from its posterior with the draw's deviation scaled by the Thompson
scale, falling linearly from ``exploration_scale`` to 0 over ``exploration_fraction`` of the planned episodes;
at 0, and whenever it acts without exploration (the frozen zero-shot test), the posterior means, with the
target stage's log cost raised by ``pessimism`` posterior sd of its mean among the cheapest candidates.

What it reads (`curgen.teachers.FORMS`: one form, ``factored+symmetry+map``): the target's cells, which room each
cell lies in, the rooms each static source joins, and of the map the door cells and the room graph's shortest
paths; Manhattan distances; and the student steps of every stage that the CMDP reports. It never reads the
Q-table, the symmetry maps or the transition model. Its target- and dynamic-stage features are invariant under
the square's 8 symmetries by construction (tests/test_protocol.py computes them on a target and its images), so
an unseen room pair lies in its training distribution: by the protocol it is handed the symmetries and the map.
"""

from __future__ import annotations

import itertools
import math
from functools import cache

import numpy as np

from curgen.config import FactoredConfig, RunConfig
from curgen.seeding import TEACHER_KEYS
from curgen.teachers import linalg
from curgen.teachers.bandit import (
    CANDIDATES,
    NIGPosterior,
    NIGStats,
    expected_noise,
    nig_posterior,
    thompson_draw,
    thompson_scale,
)
from curgen.teachers.base import check_max_length, check_planned
from curgen.teachers.roompaths import DOOR_SCALE, door_distances, moves  # noqa: F401  (the map's, read here)
from curgen.world import gridworld as gw
from curgen.world.gridworld import DYNAMIC, N_SOURCES, STATIC_SOURCES, TARGET

SEED_KEY = TEACHER_KEYS["factored"]
"""Spawn key of the teacher's generator under the run seed (distinct from curgen.seeding's and the other
teachers' keys)."""
N_STATIC = len(STATIC_SOURCES)
STATIC_TERMS = 1 + N_STATIC + 2
STATIC_DIM = N_STATIC * STATIC_TERMS
DYNAMIC_DIM = 7
GEOMETRY = 5
"""Target-stage features that depend on the target alone: 1, log distance, adjacent, diagonal, the doors'
distances."""
RELATIONAL = 11
"""Target-stage features of how a curriculum relates to the target's rooms (`pair_features`)."""
TARGET_DIM = GEOMETRY + RELATIONAL + 2 + N_SOURCES

_SOURCE_ROOMS = np.array(STATIC_SOURCES, dtype=np.int64)  # (8, 2): the room a static source starts in, its end


def curricula(max_length: int) -> np.ndarray:
    """Every curriculum of at most ``max_length`` sources (0..8, repeats allowed), shortest first, int64
    (n, max_length) padded with -1: 1 + 9 + ... + 9**max_length rows."""
    rows = [arm + (-1,) * (max_length - len(arm)) for n in range(max_length + 1)
            for arm in itertools.product(range(N_SOURCES), repeat=n)]
    return np.array(rows, dtype=np.int64).reshape(-1, max_length)


class Tree:
    """The curricula of `curricula` as a tree of prefixes: for each row its length, its last source (-1 for the
    empty one), its parent row (the curriculum without the last source), and which sources its prefix (every
    source but the last) and it hold, bool (n, 9)."""

    def __init__(self, max_length: int) -> None:
        self.arms = curricula(max_length)
        n = len(self.arms)
        self.length = (self.arms >= 0).sum(axis=1)
        self.last = np.where(self.length > 0, self.arms[np.arange(n), np.maximum(self.length - 1, 0)], -1)
        index = {tuple(row[row >= 0]): i for i, row in enumerate(self.arms)}
        self.parent = np.array([index[tuple(row[row >= 0][:-1])] if len(row[row >= 0]) else -1
                                for row in self.arms], dtype=np.int64)
        self.holds = np.zeros((n, N_SOURCES), dtype=bool)
        for k in range(max_length):
            played = self.arms[:, k] >= 0
            self.holds[played, self.arms[played, k]] = True
        self.prefix_holds = np.zeros_like(self.holds)
        self.prefix_holds[1:] = self.holds[self.parent[1:]]
        self.by_length = [np.flatnonzero(self.length == k) for k in range(max_length + 1)]

    def summed(self, stage: np.ndarray) -> np.ndarray:
        """Each curriculum's sum of its stages, float64 (n,), given each row's own last stage ``stage`` (n,; the
        root's is not read): summed from the root down the prefixes, shortest first."""
        total = np.zeros(len(self.arms))
        for rows in self.by_length[1:]:
            total[rows] = total[self.parent[rows]] + stage[rows]
        return total


@cache
def tree(max_length: int) -> Tree:
    """The (read-only, shared) `Tree` of curricula of at most ``max_length`` sources."""
    return Tree(max_length)


def static_terms(prefix_holds: np.ndarray, source_room: np.ndarray, goal_room: int) -> np.ndarray:
    """The terms a static stage's weights multiply, float64 (..., STATIC_TERMS): [1, each static source in the
    prefix, the dynamic source in the prefix with the goal in the stage's room, elsewhere]."""
    dynamic = prefix_holds[..., DYNAMIC]
    here = source_room == goal_room
    return np.concatenate([np.ones((*dynamic.shape, 1)), prefix_holds[..., :N_STATIC],
                           (dynamic & here)[..., None], (dynamic & ~here)[..., None]], axis=-1).astype(np.float64)


def static_features(source: int, prefix: list[int], goal_room: int) -> np.ndarray:
    """float64 (STATIC_DIM,) of static source ``source`` after the sources ``prefix``: its terms in its block."""
    holds = np.zeros(N_SOURCES, dtype=bool)
    holds[list(prefix)] = True
    x = np.zeros((N_STATIC, STATIC_TERMS))
    x[source] = static_terms(holds, _SOURCE_ROOMS[source, 0], goal_room)
    return x.reshape(-1)


def geometry(task: int) -> np.ndarray:
    """float64 (GEOMETRY,): [1, log ||start - goal||_1, adjacent, diagonal, (leave + enter door distance) / 2]."""
    start, goal = (int(c) for c in gw.TASKS[task])
    doors = gw.ROOM_DISTANCE[gw.ROOM_OF[start], gw.ROOM_OF[goal]]
    leave, enter, _, _ = door_distances(task)
    return np.array([1.0, math.log(gw.manhattan(start, goal)), doors == 1, doors == 2, (leave + enter) / 2])


def pair_features(arms: np.ndarray, start_room: int, goal_room: int) -> np.ndarray:
    """How each curriculum (rows of arms, int (n, L) padded with -1) relates to a target's rooms, float64
    (n, RELATIONAL): [share of the best-covered shortest path's moves among its sources, whether some shortest
    path's moves appear in order, whether its last static source enters the goal's room from a path, static
    sources off every shortest path / 5, backward moves / 5, the dynamic source played, the dynamic source last,
    the dynamic source with start and goal in one room, repeats / 5, sources / 5, no source at all]."""
    forward, backward, paths = moves(start_room, goal_room)
    played = arms >= 0
    static = played & (arms < N_STATIC)
    safe = np.where(static, arms, 0)
    n = len(arms)
    coverage, in_order = np.zeros(n), np.zeros(n)
    for path in paths:
        present = np.stack([(arms == s).any(axis=1) for s in path], axis=1)
        coverage = np.maximum(coverage, present.mean(axis=1))
        first = np.stack([np.where((arms == s).any(axis=1), (arms == s).argmax(axis=1), -1) for s in path], axis=1)
        ordered = (first >= 0).all(axis=1) & (np.diff(first, axis=1) > 0).all(axis=1)
        in_order = np.maximum(in_order, ordered)
    length = played.sum(axis=1)
    last_static = np.where(static, np.arange(arms.shape[1]), -1).max(axis=1)
    last_source = arms[np.arange(n), np.maximum(last_static, 0)]
    enters = (last_static >= 0) & forward[np.maximum(last_source, 0) % N_STATIC] & (
        _SOURCE_ROOMS[np.maximum(last_source, 0) % N_STATIC, 1] == goal_room)
    off = (static & ~forward[safe] & ~backward[safe]).sum(axis=1)
    back = (static & backward[safe]).sum(axis=1)
    dynamic = (arms == DYNAMIC).any(axis=1)
    dynamic_last = (length > 0) & (arms[np.arange(n), np.maximum(length - 1, 0)] == DYNAMIC)
    distinct = np.stack([(arms == s).any(axis=1) for s in range(N_SOURCES)], axis=1).sum(axis=1)
    same = start_room == goal_room
    return np.column_stack([coverage, in_order, enters, off / 5, back / 5, dynamic, dynamic_last, dynamic & same,
                            (length - distinct) / 5, length / 5, length == 0]).astype(np.float64)


@cache
def _pair_block(max_length: int, start_room: int, goal_room: int) -> np.ndarray:
    """The target stage's columns that depend on a target's rooms alone, for every curriculum of `tree`: [the
    relational features, the world sources' presences], float64 (n, RELATIONAL + N_SOURCES), read-only."""
    t = tree(max_length)
    block = np.concatenate([pair_features(t.arms, start_room, goal_room), t.holds.astype(np.float64)], axis=1)
    block.flags.writeable = False
    return block


@cache
def _static_block(max_length: int, goal_room: int) -> tuple[np.ndarray, np.ndarray]:
    """(rows of `tree` whose last source is static, int64 (m,); their static-stage terms, float64 (m,
    STATIC_TERMS)) for targets whose goal lies in ``goal_room``; read-only."""
    t = tree(max_length)
    rows = np.flatnonzero((t.last >= 0) & (t.last < N_STATIC))
    terms = static_terms(t.prefix_holds[rows], _SOURCE_ROOMS[t.last[rows], 0], goal_room)
    rows.flags.writeable = terms.flags.writeable = False
    return rows, terms


def target_features(task: int, sources: list[int]) -> np.ndarray:
    """float64 (TARGET_DIM,) of target ``task`` after the curriculum ``sources``: [geometry (GEOMETRY), the
    relational features (RELATIONAL), path coverage x log distance, the dynamic source x the goal's entry-door
    distance, each world source's presence (9)]."""
    start, goal = (int(c) for c in gw.TASKS[task])
    relational = pair_features(np.array([list(sources) + [-1]], dtype=np.int64), int(gw.ROOM_OF[start]),
                               int(gw.ROOM_OF[goal]))
    holds = np.zeros((1, N_SOURCES))
    holds[0, list(sources)] = 1.0
    return target_rows(task, np.concatenate([relational, holds], axis=1))[0]


def target_log_steps(task: int, weights: np.ndarray, block: np.ndarray) -> np.ndarray:
    """``target_features(task, curriculum) @ weights`` for every row of a `_pair_block` of the target's rooms,
    float64 (n,), without building the rows: the geometry is one number per target, and the interactions are
    folded into the weights of the relational features they multiply."""
    geo = geometry(task)
    w_geo, w_rel = weights[:GEOMETRY], weights[GEOMETRY:GEOMETRY + RELATIONAL].copy()
    w_int, w_holds = weights[GEOMETRY + RELATIONAL:GEOMETRY + RELATIONAL + 2], weights[-N_SOURCES:]
    w_rel[0] += w_int[0] * geo[1]
    w_rel[5] += w_int[1] * door_distances(task)[1]
    return float(geo @ w_geo) + block @ np.concatenate([w_rel, w_holds])


def target_rows(task: int, block: np.ndarray) -> np.ndarray:
    """The rows `target_features` gives, float64 (n, TARGET_DIM), of the curricula of a `_pair_block` ``block``."""
    geo = geometry(task)
    relational, holds = block[:, :RELATIONAL], block[:, RELATIONAL:]
    interactions = np.column_stack([relational[:, 0] * geo[1], relational[:, 5] * door_distances(task)[1]])
    return np.concatenate([np.broadcast_to(geo, (len(block), GEOMETRY)), relational, interactions, holds], axis=1)


def dynamic_features(prefix: list[int], task: int) -> np.ndarray:
    """float64 (DYNAMIC_DIM,) of the dynamic stage of target ``task`` after the sources ``prefix``."""
    holds = np.zeros((1, N_SOURCES), dtype=bool)
    holds[0, list(prefix)] = True
    return dynamic_rows(holds, task)[0]


PREFIX_TERMS = 4
"""Dynamic-stage terms of its prefix (`prefix_terms`)."""


def prefix_terms(prefix_holds: np.ndarray, goal_room: int) -> np.ndarray:
    """The dynamic stage's terms of its prefix, given as which sources it holds (bool (n, 9)), for a goal in
    ``goal_room``, float64 (n, PREFIX_TERMS): [a static source ending in the goal's room, one starting in it, the
    dynamic source, the other static sources / 5]. Rooms only: what the protocol gives every teacher."""
    static = prefix_holds[:, :N_STATIC]
    enters = static & (_SOURCE_ROOMS[:, 1] == goal_room)
    leaves = static & (_SOURCE_ROOMS[:, 0] == goal_room)
    other = static.sum(axis=1) - enters.sum(axis=1) - leaves.sum(axis=1)
    return np.column_stack([enters.any(axis=1), leaves.any(axis=1), prefix_holds[:, DYNAMIC], other / 5]
                           ).astype(np.float64)


def dynamic_rows(prefix_holds: np.ndarray, task: int) -> np.ndarray:
    """Dynamic-stage rows float64 (n, DYNAMIC_DIM) for prefixes given as which sources they hold (n, 9): [1, the
    goal's nearer and farther door distance, `prefix_terms`]."""
    goal_room = int(gw.ROOM_OF[int(gw.TASKS[task][1])])
    _, _, near, far = door_distances(task)
    n = len(prefix_holds)
    return np.column_stack([np.ones(n), np.full(n, near), np.full(n, far), prefix_terms(prefix_holds, goal_room)])


class StageModels:
    """The learner of `FactoredTeacher`, shared with the teachers built on it (`curgen.teachers.stages`): three stage
    models ("static", "dynamic", "target") and a curriculum planned at an episode's first step, with Thompson
    sampling at the `thompson_scale` schedule. A subclass gives the models' prior precisions (``priors``: stage ->
    float64 (d,)) and its generator's spawn key, and what it scores (``choose``) and learns (``observe``).

    State, learned only while ``learning``: the three stage models' sufficient statistics (``stats``, `NIGStats`
    keyed "static", "dynamic", "target") and ``episodes`` learned from. Per episode: the curriculum chosen at its
    first step (``plan``, world actions) and each source stage so far as (model, source, features, steps)."""

    def __init__(self, config: FactoredConfig, planned_episodes: int, seed: int, seed_key: tuple[int, int],
                 priors: dict[str, np.ndarray]) -> None:
        self.config = config
        self.planned_episodes = planned_episodes
        self.rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=seed_key))
        self.tree = tree(config.max_length)
        self.priors = priors
        self.stats = {stage: NIGStats.empty(len(prior)) for stage, prior in self.priors.items()}
        self._posteriors: dict[str, tuple[int, NIGPosterior]] = {}
        self.episodes = 0
        self.learning = True
        self.plan: list[int] = []
        self.stages: list[tuple[str, int, np.ndarray, int]] = []

    @property
    def epsilon(self) -> float:
        """0.0: Thompson sampling explores by drawing from its posterior, never by a uniform action."""
        return 0.0

    @property
    def thompson_scale(self) -> float:
        """The scale of the next episode's Thompson draw (`curgen.teachers.bandit.thompson_scale`)."""
        return thompson_scale(self.config, self.episodes, self.planned_episodes)

    def posterior(self, stage: str) -> NIGPosterior:
        """The posterior of stage model ``stage`` ('static', 'dynamic', 'target'); the prior before any data.
        Kept until the model learns from another row: a frozen teacher factorises each model once, not once per
        target."""
        stats = self.stats[stage]
        cached = self._posteriors.get(stage)
        if cached is None or cached[0] != stats.n:
            post = nig_posterior(stats, np.zeros(len(self.priors[stage])), self.priors[stage], self.config.noise_shape,
                                 self.config.noise_scale)
            cached = self._posteriors[stage] = (stats.n, post)
        return cached[1]

    def _draw(self, post: NIGPosterior, scale: float) -> tuple[np.ndarray, float]:
        """(weights, sigma^2): a Thompson draw at ``scale``, or the posterior mean and E[sigma^2] at 0."""
        if scale <= 0:
            return post.mean, expected_noise(post)
        return thompson_draw(post, self.rng, scale)

    def pessimistic(self, cost: np.ndarray, sources: np.ndarray, log_target: np.ndarray, sigma2: float,
                    rows_of) -> int:
        """The row of least cost among the CANDIDATES cheapest by ``cost`` (float64 (n,), each curriculum's
        ``sources`` plus its target stage's lognormal mean of ``log_target``), with each one's mean log target steps
        raised by ``pessimism`` posterior sd of it; ``rows_of(rows)``: the target stage's feature rows of those
        curricula, float64 (len(rows), d)."""
        candidates = np.sort(np.argsort(cost, kind="stable")[:CANDIDATES])
        v = linalg.solve_lower(self.posterior("target").chol, np.ascontiguousarray(rows_of(candidates).T))
        sd = np.sqrt(sigma2 * np.einsum("ij,ij->j", v, v))
        penalised = sources[candidates] + np.exp(log_target[candidates] + self.config.pessimism * sd + 0.5 * sigma2)
        return int(candidates[np.argmin(penalised)])

    def _arm(self, row: int) -> tuple[int, ...]:
        arm = self.tree.arms[row]
        return tuple(int(a) for a in arm[arm >= 0])

    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        task, k = int(info["target"]), int(info["n_sources"])
        if k == 0:
            self.plan = [*self.choose(task, explore), TARGET]
            self.stages = []
        return self.plan[min(k, len(self.plan) - 1)]


class FactoredTeacher(StageModels):
    """See the module docstring. ``planned_episodes``: the episodes the run plans (the Thompson scale's
    schedule); ``seed``: the run seed, the generator being `numpy.random.SeedSequence(seed, spawn_key=SEED_KEY)`'s.
    Its state is `StageModels`'s."""

    label = "factored"
    symmetry = False

    def __init__(self, config: FactoredConfig, planned_episodes: int, seed: int) -> None:
        c = config
        super().__init__(config, planned_episodes, seed, SEED_KEY, {
            "static": np.tile(np.r_[c.intercept_precision, np.full(STATIC_TERMS - 1, c.prior_precision)], N_STATIC),
            "dynamic": np.r_[np.full(3, c.intercept_precision), np.full(DYNAMIC_DIM - 3, c.prior_precision)],
            "target": np.r_[np.full(GEOMETRY, c.intercept_precision),
                            np.full(TARGET_DIM - GEOMETRY - N_SOURCES, c.prior_precision),
                            np.full(N_SOURCES, c.presence_precision)],
        })

    def source_costs(self, task: int, static: tuple[np.ndarray, float], dynamic: tuple[np.ndarray, float]
                     ) -> np.ndarray:
        """Predicted source steps of every curriculum of the tree for target ``task``, float64 (n,), given each
        source model's (weights, sigma^2): each stage's lognormal mean, summed down the tree of prefixes."""
        t = self.tree
        goal_room = int(gw.ROOM_OF[int(gw.TASKS[task][1])])
        stage = np.zeros(len(t.arms))
        rows, terms = _static_block(self.config.max_length, goal_room)
        weights = static[0].reshape(N_STATIC, STATIC_TERMS)
        stage[rows] = np.exp(np.einsum("ij,ij->i", terms, weights[t.last[rows]]) + 0.5 * static[1])
        rows = np.flatnonzero(t.last == DYNAMIC)
        stage[rows] = np.exp(dynamic_rows(t.prefix_holds[rows], task) @ dynamic[0] + 0.5 * dynamic[1])
        return t.summed(stage)

    def choose(self, task: int, explore: bool) -> tuple[int, ...]:
        """The curriculum (world sources) for target ``task``: least predicted cost under a Thompson draw, or,
        without exploration or at a Thompson scale of 0, under the posterior means with ``pessimism`` on the
        target stage (ties: the first, the shortest)."""
        scale = self.thompson_scale if explore else 0.0
        posts = {stage: self.posterior(stage) for stage in self.stats}
        static, dynamic, (w, sigma2) = (self._draw(posts[s], scale) for s in ("static", "dynamic", "target"))
        start, goal = (int(c) for c in gw.TASKS[task])
        block = _pair_block(self.config.max_length, int(gw.ROOM_OF[start]), int(gw.ROOM_OF[goal]))
        sources = self.source_costs(task, static, dynamic)
        log_target = target_log_steps(task, w, block)
        cost = sources + np.exp(log_target + 0.5 * sigma2)
        if scale > 0 or self.config.pessimism == 0:
            return self._arm(int(np.argmin(cost)))
        return self._arm(self.pessimistic(cost, sources, log_target, sigma2,
                                          lambda rows: target_rows(task, block[rows])))

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """Keep each source stage's features and steps; at the target's stage, add every stage of the episode
        to its model. Returns the log target steps learned from at the end, else None."""
        if not self.learning:
            return None
        task, action, steps = int(info["target"]), int(action), int(next_info["steps"])
        prefix = [source for _, source, _, _ in self.stages]
        if not done:
            goal_room = int(gw.ROOM_OF[int(gw.TASKS[task][1])])
            if action < N_STATIC:
                self.stages.append(("static", action, static_features(action, prefix, goal_room), steps))
            else:
                self.stages.append(("dynamic", action, dynamic_features(prefix, task), steps))
            return None
        for stage, _, x, stage_steps in self.stages:
            self.stats[stage].add(x, math.log(max(stage_steps, 1)))
        y = math.log(max(steps, 1))
        self.stats["target"].add(target_features(task, prefix), y)
        self.stages = []
        self.episodes += 1
        return y


def make(config: RunConfig, planned_episodes: int, seed: int) -> FactoredTeacher:
    """A fresh `FactoredTeacher` with the hyperparameters ``config.factored``, for a run of ``planned_episodes``
    episodes with run seed ``seed``."""
    check_max_length(config.factored.max_length, config.cmdp.max_sources)
    check_planned(planned_episodes)
    return FactoredTeacher(config.factored, planned_episodes, seed)
