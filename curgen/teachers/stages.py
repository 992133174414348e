"""The factored teacher's learner shown a target through one representation: its three stage models and its search
over every curriculum of up to 5 sources, the target seen only as the vector ``r`` of
`curgen.teachers.representation` ("coordinates", "rooms", "geometry", "map" or "frame").

Why. `curgen.teachers.factored` carries curricula to the unseen room pair (TL -> BR), but its features are built
from the map and are invariant under the square's symmetries, so it cannot say whether the learner or what it is
shown does the carrying. This teacher keeps the learner and swaps what it is shown: the representation study
crosses it, and the other learners, with every representation. The learner is one for all representations; only
the width of ``r`` changes.

What it reads: ``r`` and what the information protocol (`curgen.teachers`) gives every teacher, which room each
cell lies in (the goal's room), each static source's start and end room (`gw.STATIC_SOURCES`) and the student
steps the CMDP reports. Shown a blind representation (coordinates, rooms, geometry) it reads no map fact (no door,
room adjacency, room distance or path, nor factored's features built from them) and no symmetry (tests/
test_stages.py runs it with those facts failing). Shown the frame (``REPRESENTATIONS[name].in_frame``) it works in
the target's canonical frame (`curgen.teachers.base.InCanonicalFrame`): its sources are canonical, learned with
`to_own` and played with `to_world`, and its goal room is the canonical one, so a target and its 8 images share
everything it learns; otherwise both maps are the identity.

The three stage models, each a Bayesian linear regression of log(student steps) with factored's
normal-inverse-gamma prior (`curgen.teachers.bandit.nig_posterior`), pooled over every target seen:

- a static stage: factored's model as it is (`factored.static_features`): one-hot(source) x [1, each static source
  in the prefix, the dynamic source in the prefix with the goal in the source's start room, elsewhere]. It reads
  rooms only.
- the dynamic stage (`dynamic_rows`, `dynamic_terms` (dim) wide): [1, r, a prefix static source ending in the
  goal's room, one starting in it, the dynamic source before, the other static sources / 5]. Factored's door
  distances of the goal are replaced by r; its "enters" and "leaves" are facts of the protocol (source rooms
  against the goal's).
- the target stage (`target_rows`, `target_terms` (dim) wide): [1, r, each of the 9 sources' presence, r x presence
  (dim x 9, r-major), repeats / 5, sources / 5, the dynamic source last, the last static source ends in the goal's
  room, no source at all]. Factored's relational features (paths, moves, door distances) read the map; here what
  a source does for a target is its presence weight plus a linear function of r (the interaction), so whether it
  carries to an unseen pair is whether that function of r does. The last five are those of factored's
  relational features that need no map, its "enters" without the room path (the source's end room alone).

Priors (`curgen.config.FactoredConfig`, factored's settings; the study tunes nothing per representation): the
intercepts and the weights of r at ``intercept_precision`` (nearly flat, as factored's geometry), the source
presences at ``presence_precision`` (held near 0: they can only say what a source did for the targets seen), every
other weight, the interactions included, at ``prior_precision``.

Choosing is factored's (its posteriors, draws, schedule and episode's plan are `factored.StageModels`', which
`FactoredTeacher` is built on too): a curriculum's cost is the sum of its stages' lognormal means, the static and
dynamic stages summed down the tree of prefixes (`factored.tree`), the target stage computed for all 66,430
curricula at once (`target_log_steps`: presence and interactions folded into one 9-vector of weights,
``holds @ (w_presence + r @ W)``); Thompson sampling at the `thompson_scale` schedule, and, greedy, the posterior
means with ``pessimism`` sd on the target stage among the cheapest candidates.
"""

from __future__ import annotations

import math
from dataclasses import replace
from functools import cache

import numpy as np

from curgen.config import FactoredConfig, RunConfig
from curgen.seeding import TEACHER_KEYS
from curgen.teachers import frame
from curgen.teachers.base import InCanonicalFrame, check_max_length, check_planned
from curgen.teachers.factored import (
    _SOURCE_ROOMS,
    N_STATIC,
    PREFIX_TERMS,
    STATIC_TERMS,
    StageModels,
    _static_block,
    prefix_terms,
    static_features,
    tree,
)
from curgen.teachers.representation import REPRESENTATIONS, check_name, vector
from curgen.world import gridworld as gw
from curgen.world.gridworld import DYNAMIC, N_SOURCES

SEED_KEY = TEACHER_KEYS["stages"]
"""Spawn key of the teacher's generator under the run seed (distinct from curgen.seeding's and the other
teachers' keys)."""
TAIL = 5
"""Target-stage terms after the interactions (`curriculum_block`): repeats / 5, sources / 5, the dynamic source
last, the last static source ends in the goal's room, no source."""


def dynamic_terms(dim: int) -> int:
    """Width of a dynamic-stage row for a representation of width ``dim``: 1 + dim + PREFIX_TERMS."""
    return 1 + dim + PREFIX_TERMS


def target_terms(dim: int) -> int:
    """Width of a target-stage row for a representation of width ``dim``: 1 + dim + 9 + 9 dim + TAIL."""
    return 1 + dim + N_SOURCES + N_SOURCES * dim + TAIL


def dynamic_rows(prefix_holds: np.ndarray, r: np.ndarray, goal_room: int) -> np.ndarray:
    """Dynamic-stage rows float64 (n, dynamic_terms(dim)) for prefixes given as which sources they hold (bool (n,
    9)), of a target shown as ``r`` (dim,) with its goal in ``goal_room``: [1, r, `prefix_terms`]."""
    n = len(prefix_holds)
    return np.concatenate([np.ones((n, 1)), np.broadcast_to(np.asarray(r, dtype=np.float64), (n, len(r))),
                           prefix_terms(prefix_holds, goal_room)], axis=1)


def dynamic_features(prefix: list[int], r: np.ndarray, goal_room: int) -> np.ndarray:
    """float64 (dynamic_terms(dim),) of the dynamic stage after the sources ``prefix``."""
    holds = np.zeros((1, N_SOURCES), dtype=bool)
    holds[0, list(prefix)] = True
    return dynamic_rows(holds, r, goal_room)[0]


def curriculum_block(arms: np.ndarray, goal_room: int) -> np.ndarray:
    """The target stage's terms that depend on the curricula (rows of ``arms``, int (n, L) padded with -1, L >= 1)
    and the goal's room alone, float64 (n, 9 + TAIL): [each source's presence, repeats / 5, sources / 5, the
    dynamic source last, the last static source ends in the goal's room, no source]."""
    n = len(arms)
    played = arms >= 0
    static = played & (arms < N_STATIC)
    presence = np.stack([(arms == s).any(axis=1) for s in range(N_SOURCES)], axis=1)
    length = played.sum(axis=1)
    dynamic_last = (length > 0) & (arms[np.arange(n), np.maximum(length - 1, 0)] == DYNAMIC)
    last_static = np.where(static, np.arange(arms.shape[1]), -1).max(axis=1)
    last_source = arms[np.arange(n), np.maximum(last_static, 0)] % N_STATIC  # any static index where there is none
    enters = (last_static >= 0) & (_SOURCE_ROOMS[last_source, 1] == goal_room)
    return np.column_stack([presence, (length - presence.sum(axis=1)) / 5, length / 5, dynamic_last, enters,
                            length == 0]).astype(np.float64)


@cache
def _target_block(max_length: int, goal_room: int) -> np.ndarray:
    """`curriculum_block` of every curriculum of `factored.tree`, float64 (n, 9 + TAIL), read-only."""
    block = curriculum_block(tree(max_length).arms, goal_room)
    block.flags.writeable = False
    return block


@cache
def _dynamic_block(max_length: int, goal_room: int) -> tuple[np.ndarray, np.ndarray]:
    """(rows of `factored.tree` whose last source is the dynamic one, int64 (m,); their `prefix_terms`, float64
    (m, PREFIX_TERMS)), read-only."""
    t = tree(max_length)
    rows = np.flatnonzero(t.last == DYNAMIC)
    terms = prefix_terms(t.prefix_holds[rows], goal_room)
    rows.flags.writeable = terms.flags.writeable = False
    return rows, terms


def target_rows(r: np.ndarray, block: np.ndarray) -> np.ndarray:
    """Target-stage rows float64 (n, target_terms(dim)) of the curricula of a `curriculum_block` ``block``, for a
    target shown as ``r`` (dim,): [1, r, presence (9), r x presence (dim x 9, r-major), the TAIL terms]."""
    r = np.asarray(r, dtype=np.float64)
    n = len(block)
    presence, tail = block[:, :N_SOURCES], block[:, N_SOURCES:]
    cross = (r[None, :, None] * presence[:, None, :]).reshape(n, -1)
    return np.concatenate([np.ones((n, 1)), np.broadcast_to(r, (n, len(r))), presence, cross, tail], axis=1)


def target_features(r: np.ndarray, sources: list[int], goal_room: int) -> np.ndarray:
    """float64 (target_terms(dim),) of the target stage after the curriculum ``sources``."""
    return target_rows(r, curriculum_block(np.array([[*sources, -1]], dtype=np.int64), goal_room))[0]


def target_log_steps(r: np.ndarray, weights: np.ndarray, block: np.ndarray) -> np.ndarray:
    """``target_rows(r, block) @ weights``, float64 (n,), without building the rows: r's part is one number, and
    the interactions are folded into the presence weights they multiply (w_presence + r @ W, W (dim, 9))."""
    r = np.asarray(r, dtype=np.float64)
    dim = len(r)
    w_presence = weights[1 + dim:1 + dim + N_SOURCES]
    w_cross = weights[1 + dim + N_SOURCES:-TAIL].reshape(dim, N_SOURCES)
    folded = np.concatenate([w_presence + r @ w_cross, weights[-TAIL:]])
    return float(weights[0] + r @ weights[1:1 + dim]) + block @ folded


class StagesTeacher(InCanonicalFrame, StageModels):
    """See the module docstring. ``representation_name``: what it is shown (a name of `REPRESENTATIONS`);
    ``planned_episodes`` and ``seed`` as `FactoredTeacher`'s, the generator being
    `numpy.random.SeedSequence(seed, spawn_key=SEED_KEY)`'s.

    State, learned only while ``learning``: `factored.StageModels`' (``stats`` of the three stage models,
    ``episodes``), with the stage models of this module; the curriculum ``plan`` is in the world's frame, the
    ``stages`` kept during an episode in the teacher's own (canonical when ``symmetry``)."""

    label = "stages"

    def __init__(self, config: FactoredConfig, planned_episodes: int, seed: int,
                 representation_name: str = "coordinates") -> None:
        shown = REPRESENTATIONS[representation_name]
        c, dim = config, shown.dim
        super().__init__(config, planned_episodes, seed, SEED_KEY, {
            "static": np.tile(np.r_[c.intercept_precision, np.full(STATIC_TERMS - 1, c.prior_precision)], N_STATIC),
            "dynamic": np.r_[np.full(1 + dim, c.intercept_precision), np.full(PREFIX_TERMS, c.prior_precision)],
            "target": np.r_[np.full(1 + dim, c.intercept_precision), np.full(N_SOURCES, c.presence_precision),
                            np.full(N_SOURCES * dim + TAIL, c.prior_precision)],
        })
        self.representation = shown.name
        self.symmetry = shown.in_frame

    def shown(self, task: int) -> np.ndarray:
        """Target ``task`` as the teacher sees it: its representation vector, float64 (dim,)."""
        return vector(self.representation, task).astype(np.float64)

    def goal_room(self, task: int) -> int:
        """The room of target ``task``'s goal in the teacher's frame (the canonical one when ``symmetry``)."""
        goal = frame.canonical_cells(task)[1] if self.symmetry else int(gw.TASKS[task][1])
        return int(gw.ROOM_OF[goal])

    def source_costs(self, task: int, static: tuple[np.ndarray, float], dynamic: tuple[np.ndarray, float]
                     ) -> np.ndarray:
        """Predicted source steps of every curriculum of the tree (its own sources) for target ``task``, float64
        (n,), given each source model's (weights, sigma^2): each stage's lognormal mean, summed down the tree."""
        t, goal_room, r = self.tree, self.goal_room(task), self.shown(task)
        log_stage = np.full(len(t.arms), -np.inf)  # the root: no stage
        rows, terms = _static_block(self.config.max_length, goal_room)
        per_source = static[0].reshape(N_STATIC, STATIC_TERMS)
        log_stage[rows] = np.einsum("ij,ij->i", terms, per_source[t.last[rows]]) + 0.5 * static[1]
        rows, terms = _dynamic_block(self.config.max_length, goal_room)
        w = dynamic[0]
        log_stage[rows] = w[0] + r @ w[1:1 + len(r)] + terms @ w[1 + len(r):] + 0.5 * dynamic[1]
        return t.summed(np.exp(log_stage))

    def choose(self, task: int, explore: bool) -> tuple[int, ...]:
        """The curriculum (world sources) for target ``task``: least predicted cost under a Thompson draw, or,
        without exploration or at a Thompson scale of 0, under the posterior means with ``pessimism`` on the
        target stage (ties: the first, the shortest), searched among the teacher's own curricula."""
        scale = self.thompson_scale if explore else 0.0
        posts = {stage: self.posterior(stage) for stage in self.stats}
        static, dynamic, (w, sigma2) = (self._draw(posts[s], scale) for s in ("static", "dynamic", "target"))
        r, block = self.shown(task), _target_block(self.config.max_length, self.goal_room(task))
        sources = self.source_costs(task, static, dynamic)
        log_target = target_log_steps(r, w, block)
        cost = sources + np.exp(log_target + 0.5 * sigma2)
        row = int(np.argmin(cost))
        if scale <= 0 and self.config.pessimism > 0:
            row = self.pessimistic(cost, sources, log_target, sigma2, lambda rows: target_rows(r, block[rows]))
        return tuple(self.to_world(task, a) for a in self._arm(row))

    def stage_features(self, task: int, source: int, prefix: list[int]) -> tuple[str, np.ndarray]:
        """(stage model, features) of own source ``source`` after own sources ``prefix`` on target ``task``."""
        if source < N_STATIC:
            return "static", static_features(source, prefix, self.goal_room(task))
        return "dynamic", dynamic_features(prefix, self.shown(task), self.goal_room(task))

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """Keep each source stage's features and steps (the source in the teacher's frame); at the target's stage,
        add every stage of the episode to its model. Returns the log target steps learned from at the end, else
        None."""
        if not self.learning:
            return None
        task, steps = int(info["target"]), int(next_info["steps"])
        played = [source for _, source, _, _ in self.stages]
        if not done:
            own = self.to_own(task, int(action))
            model, x = self.stage_features(task, own, played)
            self.stages.append((model, own, x, steps))
            return None
        for model, _, x, stage_steps in self.stages:
            self.stats[model].add(x, math.log(max(stage_steps, 1)))
        y = math.log(max(steps, 1))
        self.stats["target"].add(target_features(self.shown(task), played, self.goal_room(task)), y)
        self.stages = []
        self.episodes += 1
        return y


def make(config: RunConfig, planned_episodes: int, seed: int, representation: str = "coordinates",
         **settings) -> StagesTeacher:
    """A fresh `StagesTeacher` shown ``representation`` (a name of `curgen.teachers.representation.REPRESENTATIONS`)
    with factored's hyperparameters ``config.factored`` and these field overrides (a representation-study
    teacher's kept settings, `curgen.catalog.TEACHERS`), for a run of ``planned_episodes`` episodes with run seed
    ``seed``."""
    check_name(representation)
    factored_config = replace(config.factored, **settings)
    check_max_length(factored_config.max_length, config.cmdp.max_sources)
    check_planned(planned_episodes)
    return StagesTeacher(factored_config, planned_episodes, seed, representation)
