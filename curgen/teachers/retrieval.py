"""A retrieval teacher in the spirit of AGAIN (Portelas et al. 2020, "Meta Automatic Curriculum Learning"):
it remembers every curriculum it has itself run, for which target and at what CMDP cost, and for a new target
replays the best curriculum of the most similar remembered targets, exploring around it.

Portelas et al. keep a "classroom" of past learners, find the k nearest to a new learner and replay the
curriculum of the best of them (`get_k_experts` in flowersteam/meta-acl), mixed with exploration. Here a past
learner is one CMDP episode of this teacher's own run: (key of its target, the curriculum it ran, the cost
of that curriculum). Nothing else enters the memory: not another seed's run, not the search table, not the
natural curriculum.

Features it uses. Two forms (`curgen.teachers.FORMS`). Blind (``retrieval``): the key of a target is its
start and goal cells, (x, y, x, y) / 9, and its (start room, goal room); curricula are remembered as world
sources, and neighbours must share the target's room pair. Handed the square's symmetries
(``retrieval+symmetry``): the key is the start and goal cells in the target's canonical frame
(`curgen.teachers.frame`) and its room relation; curricula are remembered as canonical sources and mapped back
to the world for each new target, and neighbours must share the relation, so targets alike up to symmetry are
near. Both search neighbours by Euclidean distance of the keys, learn from the steps the CMDP reports, and
never read the student's Q-table.

Choosing a curriculum for target x (`choose`): take the ``k`` remembered targets nearest to x; group them by
curriculum; score each curriculum by its shrunk mean log cost over its entries among the k,
(sum of log costs + prior_count * mean log cost of all k) / (entries + prior_count), so one lucky episode
does not outrank a curriculum that was cheap several times (plus an optional ``pessimism`` term, off by
default); replay the curriculum of least score (ties: the shorter). While
exploring, with probability epsilon (linear from ``explore_initial`` to ``explore_final`` over
``explore_episodes`` episodes) the replayed curriculum is first mutated once: a source substituted, inserted
or deleted at a random position (uniformly among the edits that keep it within 0..max_length sources), the
new source uniform over the 9. With an empty neighbourhood the curriculum is target-only. Acting without
exploration replays the best curriculum unmutated.
"""

from __future__ import annotations

import math

import numpy as np

from curgen.config import RetrievalConfig, RunConfig
from curgen.seeding import TEACHER_KEYS
from curgen.teachers import frame
from curgen.teachers.base import InCanonicalFrame, check_max_length, check_planned
from curgen.world import gridworld as gw
from curgen.world.gridworld import N_SOURCES, TARGET

SEED_KEY = TEACHER_KEYS["retrieval"]
"""Spawn key of the teacher's generator under the run seed (distinct from curgen.seeding's keys)."""


def shrunk_scores(curricula: list[tuple[int, ...]], log_costs: np.ndarray, prior_count: float,
                  pessimism: float = 0.0) -> dict[tuple[int, ...], float]:
    """Score of each distinct curriculum among neighbours with these curricula and log costs (n,):
    (sum of its log costs + prior_count * mean of all) / (its entries + prior_count), plus
    pessimism * sd of all / sqrt(its entries + prior_count)."""
    overall = float(np.mean(log_costs))
    spread = float(np.std(log_costs))
    sums: dict[tuple[int, ...], list[float]] = {}
    for curriculum, y in zip(curricula, log_costs, strict=True):
        entry = sums.setdefault(curriculum, [0.0, 0.0])
        entry[0] += float(y)
        entry[1] += 1.0
    return {c: (s + prior_count * overall) / (n + prior_count) + pessimism * spread / math.sqrt(n + prior_count)
            for c, (s, n) in sums.items()}


def mutate(curriculum: tuple[int, ...], max_length: int, rng: np.random.Generator) -> tuple[int, ...]:
    """One random edit of ``curriculum`` (sources 0..8): substitute, insert or delete one source, uniformly
    among the edits that keep 0..max_length sources (a position uniform, a new source uniform over 9)."""
    edits = []
    if curriculum:
        edits += ["substitute", "delete"]
    if len(curriculum) < max_length:
        edits.append("insert")
    if not edits:
        return curriculum
    edit = edits[int(rng.integers(len(edits)))]
    c = list(curriculum)
    if edit == "insert":
        c.insert(int(rng.integers(len(c) + 1)), int(rng.integers(N_SOURCES)))
    elif edit == "delete":
        del c[int(rng.integers(len(c)))]
    else:
        c[int(rng.integers(len(c)))] = int(rng.integers(N_SOURCES))
    return tuple(c)


class RetrievalTeacher(InCanonicalFrame):
    """See the module docstring. ``seed``: the run seed; the generator is
    `numpy.random.SeedSequence(seed, spawn_key=SEED_KEY)`'s.

    Memory (grown only while ``learning``): ``keys`` float64 (n, 4), ``groups`` int (n,) (relation, or room
    pair), ``curricula`` (n tuples of own-frame sources), ``log_costs`` float64 (n,). ``episodes``: episodes
    learned from (the exploration schedule's clock). ``symmetry``: whether it is handed the square's symmetries
    (canonical keys and sources, groups by relation; else world keys and sources, groups by room pair)."""

    label = "retrieval"

    def __init__(self, config: RetrievalConfig, seed: int, symmetry: bool = False) -> None:
        self.config = config
        self.symmetry = symmetry
        self.rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=SEED_KEY))
        self.keys: list[np.ndarray] = []
        self.groups: list[int] = []
        self.curricula: list[tuple[int, ...]] = []
        self.log_costs: list[float] = []
        self.episodes = 0
        self.learning = True
        self.plan: list[int] = []
        self.sources: list[int] = []
        self.cost = 0

    @property
    def epsilon(self) -> float:
        """Probability that the next episode's retrieved curriculum is mutated."""
        c = self.config
        fraction = min(self.episodes / c.explore_episodes, 1.0)
        return c.explore_initial + fraction * (c.explore_final - c.explore_initial)

    def key(self, task: int) -> tuple[np.ndarray, int]:
        """(key float64 (4,), group) of target ``task``."""
        if self.symmetry:
            cells, group = frame.canonical_cells(task), frame.relation_of(task)
        else:
            start, goal = (int(c) for c in gw.TASKS[task])
            cells, group = (start, goal), int(4 * gw.ROOM_OF[start] + gw.ROOM_OF[goal])
        (sx, sy), (gx, gy) = gw.coords(cells[0]), gw.coords(cells[1])
        return np.array([sx, sy, gx, gy], dtype=np.float64) / (gw.SIZE - 1), group

    def neighbours(self, task: int) -> np.ndarray:
        """Indices into the memory of the (at most) k remembered targets nearest to ``task`` in its group,
        nearest first (ties: earlier episodes first)."""
        if not self.keys:
            return np.zeros(0, dtype=np.int64)
        key, group = self.key(task)
        same = np.flatnonzero(np.asarray(self.groups) == group)
        if same.size == 0:
            return same
        distances = np.linalg.norm(np.asarray(self.keys)[same] - key, axis=1)
        order = np.argsort(distances, kind="stable")[: self.config.k]
        return same[order]

    def best(self, task: int) -> tuple[int, ...]:
        """The retrieved curriculum (own-frame sources) for ``task``: least shrunk score among its k nearest
        remembered targets (ties: the shorter, then the first met); target-only if none is remembered."""
        near = self.neighbours(task)
        if near.size == 0:
            return ()
        scores = shrunk_scores([self.curricula[i] for i in near], np.asarray(self.log_costs)[near],
                               self.config.prior_count, self.config.pessimism)
        return min(scores, key=lambda c: (scores[c], len(c)))

    def choose(self, task: int, explore: bool) -> tuple[int, ...]:
        curriculum = self.best(task)
        if explore and self.rng.random() < self.epsilon:
            curriculum = mutate(curriculum, self.config.max_length, self.rng)
        return curriculum



    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        task, n = int(info["target"]), int(info["n_sources"])
        if n == 0:
            self.plan = [self.to_world(task, a) for a in self.choose(task, explore)] + [TARGET]
            self.sources, self.cost = [], 0
        return self.plan[min(n, len(self.plan) - 1)]

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """Accumulate the step's student steps; at the episode's end remember (key, curriculum executed, log
        cost). Returns the log cost remembered, else None."""
        if not self.learning:
            return None
        task = int(info["target"])
        self.cost += int(next_info["steps"])
        if not done:
            self.sources.append(self.to_own(task, int(action)))
            return None
        key, group = self.key(task)
        y = math.log(max(self.cost, 1))
        self.keys.append(key)
        self.groups.append(group)
        self.curricula.append(tuple(self.sources))
        self.log_costs.append(y)
        self.episodes += 1
        return y


def make(config: RunConfig, planned_episodes: int, seed: int, symmetry: bool = False) -> RetrievalTeacher:
    """A fresh `RetrievalTeacher` with the hyperparameters ``config.retrieval`` and run seed ``seed``, handed the
    square's symmetries if ``symmetry`` (else the blind form, ``retrieval``)."""
    check_max_length(config.retrieval.max_length, config.cmdp.max_sources)
    check_planned(planned_episodes)
    return RetrievalTeacher(config.retrieval, seed, symmetry)
