"""The `search` study (issue 12): what could any short curriculum save over training on the target alone, for a
teacher that knew the target exactly, or knew only its rooms? An exhaustive search over short curricula on a
stratified sample of targets, re-measured on fresh seeds so the numbers carry no winner's curse.

Stage 1, selection. For every sampled target, every curriculum of at most ``max_sources`` sources (CMDP actions
0..8) followed by the target, 1 + 9 + 81 + 729 = 820 at 3 sources, runs on each stage-1 seed, and so does the
natural curriculum. It selects, per task, its ``top`` cheapest curricula; per (start room, goal room) pair, the
one curriculum cheapest over the pair's sampled tasks and seeds (the rooms-only curriculum); and, for the test
pair (top-left to bottom-right), the curriculum the other diagonal pairs' stage-1 data favour once mapped onto
it by the square's symmetries (the transferred curriculum).

Longer curricula. For a smaller sample (``beam_tasks`` per relation and of the test pair), a beam search grows
the ``beam_width`` cheapest curricula of exactly ``max_sources`` sources by inserting one source at any position,
keeps the ``beam_width`` cheapest on the stage-1 seeds, and repeats up to ``long_max_sources`` sources: the best
of each length is kept (in the spirit of Foglino et al.'s HTS-CR, which grows long curricula from good heads
and tails).

Stage 2, measurement. Each task's candidates (target-only, natural, top-1..top-k, rooms-only of its pair, for
test tasks the transferred curriculum, for the beam sample the best longer ones) run again on the stage-2 seeds,
which never took part in a selection. Only stage-2 numbers measure a curriculum.

Seeds. The k-th task of a curriculum (k = 0 its first source, or the target if it has none) for target task id
t under study seed s trains with ``student_seed(s, t, k)``: the CMDP's rule with the task id as the episode. So
the empty curriculum on seed s costs exactly what `curgen.studies.experiments.run_baseline` records for task t and seed
s, every curriculum is paired with target-only on the same student seed, and a prefix's trainings do not depend
on what follows it, which makes prefix sharing exact: the numba driver `_trie_kernel` trains each distinct
prefix once and copies the student's Q-table (400 float64) before each continuation.

One unit of work is one reading, because stage 2 needs stage 1's selection across seeds: the runner calls
``run_search(config, reading, 0)``; the study's own seeds are SearchConfig.stage1_seeds and stage2_seeds, and
the task sample is drawn from the fixed SAMPLE_ENTROPY, the same for both readings.
"""

from __future__ import annotations

import argparse
import itertools
import sys
import time
from dataclasses import dataclass
from functools import cache, lru_cache
from pathlib import Path

import numba
import numpy as np
import pandas as pd

from curgen.cmdp import ACTION_NAMES, DYNAMIC, TARGET
from curgen.config import QUICK_SEARCH, RunConfig, SearchConfig, StudentConfig
from curgen.results import SCHEMAS, conform, to_csv_bytes, write_atomic
from curgen.seeding import student_seed
from curgen.teachers.fixed import natural_actions
from curgen.world import gridworld as gw
from curgen.world.student import Student, _train_kernel

SEARCH_SCHEMA: dict[str, str] = SCHEMAS["search"]
"""Columns of search.csv, one row per

- stage ``stage1`` (selection; ``seed`` -1, sums over the stage-1 seeds): a sampled task's candidate, ``kind``
  one of target-only, natural, top-1..top-k, long-4.. (beam sample only);
- stage ``stage1-pair`` (``task`` -1, ``kind`` pair, ``seed`` -1, sums over the pair's sampled tasks and the
  stage-1 seeds): a (start room, goal room) pair and one curriculum of at most ``max_sources`` sources;
- stage ``stage2`` (measurement, one row per stage-2 seed): a sampled task's candidate, ``kind`` one of
  target-only, natural, top-1..top-k, rooms-only, transfer (test tasks only), long-4.. (beam sample only).

``runs`` is the number of (task, seed) trainings a row adds up (1 in stage 2), so a stage-1 row's ratio to
target-only is ``cost / baseline_cost`` and its mean cost ``cost / runs``. ``pair`` names the rooms, e.g.
'TL>BR'; ``curriculum`` the CMDP actions as the other CSVs do, e.g. 'S(TL>TR) D T'; ``cost`` = ``source_steps``
+ ``target_steps`` in student steps; ``baseline_cost`` the paired target-only cost; ``capped`` whether any
training stopped at the student's step cap."""

N_SOURCES = TARGET
"""Source actions a curriculum draws from: the 8 static sources and the dynamic source (CMDP actions 0..8)."""
SAMPLE_ENTROPY = 12
"""Root of the task sample's SeedSequence (issue 12): fixed, so both readings search the same targets."""

ROOM_PAIRS: tuple[tuple[int, int], ...] = tuple((a, b) for a in range(4) for b in range(4))
"""Every (start room, goal room), start-major: 4 same-room, 8 adjacent and 4 diagonal pairs."""
TEST_PAIR = (0, 3)
"""Top-left to bottom-right: the rooms of the extrapolation test set (`gridworld.split`)."""


def pair_name(pair: tuple[int, int]) -> str:
    """'TL>BR' for (0, 3)."""
    return f"{gw.ROOM_NAMES[pair[0]]}>{gw.ROOM_NAMES[pair[1]]}"


def pair_relation(pair: tuple[int, int]) -> str:
    """Room relation of a (start room, goal room) pair: 'same', 'adjacent' or 'diagonal'."""
    return gw.RELATIONS[gw.room_distance(*pair)]


STRATA: dict[str, tuple[tuple[int, int], ...]] = {
    "same": tuple(p for p in ROOM_PAIRS if pair_relation(p) == "same"),
    "adjacent": tuple(p for p in ROOM_PAIRS if pair_relation(p) == "adjacent"),
    "diagonal": tuple(p for p in ROOM_PAIRS if pair_relation(p) == "diagonal" and p != TEST_PAIR),
    "test": (TEST_PAIR,),
}
"""The sample's strata and their room pairs: the three relations over the 9275 train tasks, and the test pair."""


@cache
def pair_tasks(pair: tuple[int, int]) -> np.ndarray:
    """Ids of every target task from room pair[0] to room pair[1], ascending: int64 (600,) for a same-room pair
    (a start never equals its goal), (625,) otherwise."""
    rooms = gw.ROOM_OF[gw.TASKS]
    ids = np.flatnonzero((rooms[:, 0] == pair[0]) & (rooms[:, 1] == pair[1]))
    ids.flags.writeable = False
    return ids


def all_curricula(max_sources: int) -> list[tuple[int, ...]]:
    """Every curriculum of at most ``max_sources`` sources (the target is implied), by length, then
    lexicographically: (), (0,), ..., (8,), (0, 0), ... Ties between equally cheap curricula go to the first."""
    out: list[tuple[int, ...]] = [()]
    for length in range(1, max_sources + 1):
        out += itertools.product(range(N_SOURCES), repeat=length)
    return out


def n_curricula(max_sources: int) -> int:
    """len(all_curricula(max_sources)): 820 at 3."""
    return sum(N_SOURCES ** k for k in range(max_sources + 1))


def curriculum_name(actions: tuple[int, ...]) -> str:
    """A curriculum as the CSVs write it, the target included: 'S(TL>TR) D T'; 'T' for the empty one."""
    return " ".join(ACTION_NAMES[a] for a in (*actions, TARGET))


def search_of(config: RunConfig, search: SearchConfig | None = None) -> SearchConfig:
    """The study's sizes: ``search`` if given, else ``config.search``."""
    return search if search is not None else config.search


# --- the square's symmetries ---

SYMMETRIES: dict[str, tuple[tuple[int, int], tuple[int, int]]] = {
    "identity": ((1, 0), (0, 1)), "rotate-90": ((0, -1), (1, 0)), "rotate-180": ((-1, 0), (0, -1)),
    "rotate-270": ((0, 1), (-1, 0)), "mirror-x": ((-1, 0), (0, 1)), "mirror-y": ((1, 0), (0, -1)),
    "transpose": ((0, 1), (1, 0)), "anti-transpose": ((0, -1), (-1, 0)),
}
"""The 8 symmetries of the square (the dihedral group D4) as 2x2 integer matrices acting on a cell's centred
coordinates (2x - 9, 2y - 9). The world is symmetric under each of them: the doors sit in the middle of the
rooms' shared edges, and the student's exploration treats the four moves alike (tests/test_search.py checks
that every task's dynamics map onto its image's)."""


def _apply(g: str, u: int, v: int) -> tuple[int, int]:
    (a, b), (c, d) = SYMMETRIES[g]
    return a * u + b * v, c * u + d * v


def inverse(g: str) -> str:
    """The symmetry that undoes ``g`` (the transposed matrix)."""
    (a, b), (c, d) = SYMMETRIES[g]
    return next(name for name, m in SYMMETRIES.items() if m == ((a, c), (b, d)))


def map_cell(g: str, c: int) -> int:
    """Image of cell ``c`` under symmetry ``g``."""
    x, y = gw.coords(c)
    u, v = _apply(g, 2 * x - (gw.SIZE - 1), 2 * y - (gw.SIZE - 1))
    return gw.cell((u + gw.SIZE - 1) // 2, (v + gw.SIZE - 1) // 2)


def map_move(g: str, a: int) -> int:
    """Image of the student's move ``a`` (index into `gridworld.MOVES`) under symmetry ``g``."""
    return gw.MOVES.index(_apply(g, *gw.MOVES[a]))


def map_room(g: str, room: int) -> int:
    """Image of a room (0 TL, 1 TR, 2 BL, 3 BR) under symmetry ``g``."""
    centre = gw.cell(gw.DOOR_OFFSET + gw.ROOM * (room & 1), gw.DOOR_OFFSET + gw.ROOM * (room >> 1))
    return int(gw.ROOM_OF[map_cell(g, centre)])


def map_action(g: str, action: int) -> int:
    """Image of a CMDP action under symmetry ``g``: the static source between the image rooms; the dynamic
    source and the target follow the target task and map to themselves."""
    if action >= DYNAMIC:
        return action
    room, other = gw.STATIC_SOURCES[action]
    return gw.STATIC_SOURCES.index((map_room(g, room), map_room(g, other)))


def map_curriculum(g: str, actions: tuple[int, ...]) -> tuple[int, ...]:
    """Image of a curriculum (CMDP actions) under symmetry ``g``."""
    return tuple(map_action(g, a) for a in actions)


def symmetries_between(source: tuple[int, int], image: tuple[int, int]) -> list[str]:
    """The symmetries that take room pair ``source`` to room pair ``image`` (two for diagonal pairs)."""
    return [g for g in SYMMETRIES if (map_room(g, source[0]), map_room(g, source[1])) == image]


# --- curricula and the task sample ---

def natural_sources(task_id: int) -> tuple[int, ...]:
    """The natural curriculum's sources (`curgen.curricula.natural_actions` without the target)."""
    return tuple(natural_actions(task_id)[:-1])


def _allocate(n: int, k: int) -> list[int]:
    """n split over k parts as evenly as possible, the first parts taking the remainder."""
    return [n // k + (i < n % k) for i in range(k)]


def sample_tasks(search: SearchConfig) -> pd.DataFrame:
    """The study's targets, one row each: ``task`` id, ``pair`` (index into ROOM_PAIRS), ``stratum`` (a key of
    STRATA), ``beam`` (in the beam search's subset). Ordered by stratum, pair, then task id.

    Each pair's tasks are shuffled by a generator of their own (SAMPLE_ENTROPY, spawn key = the pair's index), so
    a pair's sample does not depend on the other pairs' sizes and a smaller sample is the start of a larger one;
    the beam subset is the start of each pair's sample."""
    rows = []
    for stratum, pairs in STRATA.items():
        n = search.test_tasks if stratum == "test" else search.tasks_per_relation
        for pair, size, beam in zip(pairs, _allocate(n, len(pairs)), _allocate(search.beam_tasks, len(pairs)),
                                    strict=True):
            index = ROOM_PAIRS.index(pair)
            rng = np.random.default_rng(np.random.SeedSequence(SAMPLE_ENTROPY, spawn_key=(index,)))
            drawn = rng.permutation(pair_tasks(pair))[:size]
            in_beam = set(drawn[:beam].tolist())
            rows += [{"task": int(t), "pair": index, "stratum": stratum, "beam": int(t) in in_beam}
                     for t in sorted(drawn.tolist())]
    return pd.DataFrame(rows)


# --- training a set of curricula with shared prefixes ---

@dataclass(frozen=True, eq=False)
class Trie:
    """A set of curricula as a prefix tree, nodes in depth-first pre-order (a node's parent comes before it).

    parent: int64 (n_nodes,), -1 for the root (the empty prefix). action: int64 (n_nodes,), the source a node
    adds to its parent's prefix. evaluate: bool (n_nodes,), whether the target is trained after the node's
    prefix (the prefix is one of the curricula). node: int64 (n_curricula,), each curriculum's node, in the
    order the curricula were given. depth: sources of the longest curriculum."""

    curricula: tuple[tuple[int, ...], ...]
    parent: np.ndarray
    action: np.ndarray
    evaluate: np.ndarray
    node: np.ndarray
    depth: int


def build_trie(curricula) -> Trie:
    """The prefix tree of ``curricula`` (sequences of source actions 0..8; repeats allowed)."""
    curricula = tuple(tuple(int(a) for a in c) for c in curricula)
    for c in curricula:
        if any(not 0 <= a < N_SOURCES for a in c):
            raise ValueError(f"curriculum {c!r} is not allowed: sources are CMDP actions 0..{N_SOURCES - 1}")
    # Tuples sort lexicographically with a prefix before its extensions: that is depth-first pre-order.
    prefixes = sorted({c[:k] for c in curricula for k in range(len(c) + 1)})
    index = {p: i for i, p in enumerate(prefixes)}
    wanted = set(curricula)
    return Trie(curricula,
                np.array([index[p[:-1]] if p else -1 for p in prefixes], dtype=np.int64),
                np.array([p[-1] if p else -1 for p in prefixes], dtype=np.int64),
                np.array([p in wanted for p in prefixes], dtype=np.bool_),
                np.array([index[c] for c in curricula], dtype=np.int64),
                max((len(c) for c in curricula), default=0))


@numba.njit(cache=True)
def _trie_kernel(parent, action, evaluate, successors, terminal, starts, n_starts, reference, delta, seeds,
                 goal_reward, epsilon, alpha, gamma, lam, convergence_episodes, max_steps, trace_horizon):
    """Train every node of a trie (see `Trie`) once, from a fresh student (Q = 0) at the root.

    Tasks are indexed by CMDP action (0..7 static, 8 dynamic, 9 target): successors int64 (10, 400), terminal
    bool (10, 100), starts int64 (10, 100) of which the first n_starts[a] are task a's, reference int64 (10, 100),
    delta int64 (10,). seeds: int64 (depth + 1,), seeds[k] the student seed of a curriculum's k-th task.
    Returns per node int64 (n_nodes,) arrays: source steps of the prefix (cumulative), target steps after it (-1
    where not evaluated), and bool (n_nodes,): a source of the prefix capped, the target capped.
    """
    n_nodes = parent.shape[0]
    n_q = successors.shape[1]
    # One Q-table per depth: in pre-order, a node's parent is the last node visited at the depth above, so
    # q[d - 1] still holds the parent's student when a node at depth d is reached.
    q = np.zeros((seeds.shape[0], n_q))
    scratch = np.empty(n_q)
    depth = np.zeros(n_nodes, dtype=np.int64)
    source_steps = np.zeros(n_nodes, dtype=np.int64)
    target_steps = np.full(n_nodes, -1, dtype=np.int64)
    source_capped = np.zeros(n_nodes, dtype=np.bool_)
    target_capped = np.zeros(n_nodes, dtype=np.bool_)
    for i in range(n_nodes):
        if i > 0:
            p = parent[i]
            d = depth[p] + 1
            depth[i] = d
            q[d] = q[d - 1]
            a = action[i]
            steps, _, capped = _train_kernel(q[d], successors[a], terminal[a], starts[a, :n_starts[a]], reference[a],
                                             delta[a], goal_reward, epsilon, alpha, gamma, lam, convergence_episodes,
                                             max_steps, trace_horizon, seeds[d - 1])
            source_steps[i] = source_steps[p] + steps
            source_capped[i] = source_capped[p] or capped
        if evaluate[i]:
            d = depth[i]
            scratch[:] = q[d]
            steps, _, capped = _train_kernel(scratch, successors[TARGET], terminal[TARGET],
                                             starts[TARGET, :n_starts[TARGET]], reference[TARGET],
                                             delta[TARGET], goal_reward, epsilon, alpha, gamma, lam,
                                             convergence_episodes, max_steps, trace_horizon, seeds[d])
            target_steps[i] = steps
            target_capped[i] = capped
    return source_steps, target_steps, source_capped, target_capped


def task_of(action: int, task_id: int, deltas: tuple[int, int, int]) -> gw.Task:
    """The task CMDP action ``action`` trains for target ``task_id`` (as `curgen.cmdp.CurriculumEnv` does)."""
    start, goal = (int(c) for c in gw.TASKS[task_id])
    if action == TARGET:
        return gw.target_task(start, goal, deltas)
    if action == DYNAMIC:
        return gw.dynamic_source(goal, deltas)
    return gw.static_source(action, deltas)


@lru_cache(maxsize=16)  # the study works through one task at a time; a stack is about 45 kB
def _task_stack(task_id: int, deltas: tuple[int, int, int]) -> tuple[np.ndarray, ...]:
    """The 10 tasks of target ``task_id``'s CMDP, stacked as `_trie_kernel` takes them."""
    tasks = [task_of(a, task_id, deltas) for a in range(TARGET + 1)]
    starts = np.zeros((len(tasks), gw.N_CELLS), dtype=np.int64)
    for a, task in enumerate(tasks):
        starts[a, :len(task.starts)] = task.starts
    return (np.stack([t.successors.reshape(-1) for t in tasks]), np.stack([t.terminal for t in tasks]), starts,
            np.array([len(t.starts) for t in tasks], dtype=np.int64), np.stack([t.reference for t in tasks]),
            np.array([t.delta for t in tasks], dtype=np.int64))


@dataclass(frozen=True)
class Costs:
    """What each of a set of curricula cost one student seed, in the curricula's order: int64 (n,) source steps
    and target steps (their sum is the CMDP cost), bool (n,) whether any training hit the step cap; and the
    student steps actually trained (with prefix sharing, fewer than the costs add up to)."""

    source_steps: np.ndarray
    target_steps: np.ndarray
    capped: np.ndarray
    trained_steps: int

    @property
    def cost(self) -> np.ndarray:
        return self.source_steps + self.target_steps


def curriculum_seeds(run_seed: int, task_id: int, depth: int) -> np.ndarray:
    """Student seeds of the 0th..depth-th task of a curriculum for ``task_id`` under study seed ``run_seed``:
    int64 (depth + 1,)."""
    return np.array([student_seed(run_seed, task_id, k) for k in range(depth + 1)], dtype=np.int64)


def run_trie(student: StudentConfig, task_id: int, run_seed: int, trie: Trie) -> Costs:
    """Costs of every curriculum of ``trie`` for target ``task_id`` under study seed ``run_seed``, each prefix
    trained once (exactly equal to `run_reference`, which trains every curriculum from scratch)."""
    c = student
    src, tgt, src_capped, tgt_capped = _trie_kernel(
        trie.parent, trie.action, trie.evaluate, *_task_stack(int(task_id), c.delta),
        curriculum_seeds(run_seed, task_id, trie.depth), float(c.goal_reward), float(c.epsilon), float(c.alpha),
        float(c.gamma), float(c.lam), c.convergence_episodes, c.max_steps, c.trace_horizon)
    own = src.copy()
    own[1:] -= src[trie.parent[1:]]
    trained = int(own.sum() + tgt[trie.evaluate].sum())
    return Costs(src[trie.node], tgt[trie.node], src_capped[trie.node] | tgt_capped[trie.node], trained)


def run_reference(student: StudentConfig, task_id: int, run_seed: int, curricula) -> Costs:
    """`run_trie` the plain way, the test oracle: each curriculum from a fresh `Student`, through `Student.train`."""
    src, tgt, capped = [], [], []
    for curriculum in curricula:
        learner, steps, cap = Student(student), 0, False
        for k, action in enumerate(curriculum):
            result = learner.train(task_of(action, task_id, student.delta), student_seed(run_seed, task_id, k))
            steps, cap = steps + result.steps, cap or result.capped
        result = learner.train(task_of(TARGET, task_id, student.delta),
                               student_seed(run_seed, task_id, len(curriculum)))
        src.append(steps)
        tgt.append(result.steps)
        capped.append(cap or result.capped)
    src, tgt = np.array(src, dtype=np.int64), np.array(tgt, dtype=np.int64)
    return Costs(src, tgt, np.array(capped, dtype=np.bool_), int(src.sum() + tgt.sum()))


@dataclass
class Sums:
    """Costs of curricula added up over study seeds: int64 (n,) source and target steps, bool (n,) capped."""

    source_steps: np.ndarray
    target_steps: np.ndarray
    capped: np.ndarray

    @property
    def cost(self) -> np.ndarray:
        return self.source_steps + self.target_steps


@dataclass
class _Tally:
    """Student steps trained, for the steps-per-second report."""

    steps: int = 0


def _sum_over_seeds(student: StudentConfig, task_id: int, seeds, trie: Trie, tally: _Tally) -> Sums:
    n = len(trie.curricula)
    total = Sums(np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.int64), np.zeros(n, dtype=np.bool_))
    for seed in seeds:
        costs = run_trie(student, task_id, seed, trie)
        total.source_steps += costs.source_steps
        total.target_steps += costs.target_steps
        total.capped |= costs.capped
        tally.steps += costs.trained_steps
    return total


# --- the selections ---

def ranking(cost: np.ndarray, k: int) -> np.ndarray:
    """Indices of the k cheapest entries of ``cost``, cheapest first, ties to the lower index."""
    return np.argsort(cost, kind="stable")[:k]


def transfer(pair_cost: dict[tuple[int, int], np.ndarray], curricula: list[tuple[int, ...]],
             image: tuple[int, int] = TEST_PAIR) -> tuple[int, ...]:
    """The curriculum for room pair ``image`` that the other diagonal pairs' stage-1 data favour: curriculum c
    scores the summed stage-1 cost, over every other diagonal pair P in ``pair_cost`` (P -> int64 (n,) summed
    cost of each of ``curricula`` on P's tasks and seeds) and every symmetry h taking ``image`` to P, of h(c) on
    P; the cheapest wins. ``curricula`` must be closed under the symmetries (all curricula up to a length are)."""
    index = {c: i for i, c in enumerate(curricula)}
    score = np.zeros(len(curricula), dtype=np.int64)
    used = 0
    for source, cost in pair_cost.items():
        if pair_relation(source) != "diagonal" or source == image:
            continue
        for h in symmetries_between(image, source):
            score += cost[[index[map_curriculum(h, c)] for c in curricula]]
            used += 1
    if not used:
        raise ValueError(f"no diagonal pair other than {pair_name(image)} in pair_cost: nothing to transfer from")
    return curricula[int(ranking(score, 1)[0])]


def beam_search(student: StudentConfig, task_id: int, seeds, curricula: list[tuple[int, ...]], cost: np.ndarray,
                search: SearchConfig, tally: _Tally) -> dict[int, tuple[tuple[int, ...], Sums]]:
    """Longer curricula for one task: from the beam_width cheapest of ``curricula`` (cost: int64 (n,), summed over
    ``seeds``) with exactly max_sources sources, insert one source anywhere in each, keep the beam_width cheapest
    on ``seeds``, and repeat to long_max_sources. Returns length -> (the cheapest curriculum of that length, its
    sums over ``seeds``)."""
    exact = [i for i, c in enumerate(curricula) if len(c) == search.max_sources]
    beam = [curricula[exact[i]] for i in ranking(cost[exact], search.beam_width)]
    best = {}
    for length in search.long_lengths:
        candidates = sorted({b[:p] + (x,) + b[p:] for b in beam for p in range(len(b) + 1) for x in range(N_SOURCES)})
        trie = build_trie(candidates)
        sums = _sum_over_seeds(student, task_id, seeds, trie, tally)
        order = ranking(sums.cost, search.beam_width)
        beam = [candidates[i] for i in order]
        i = int(order[0])
        best[length] = (candidates[i], Sums(sums.source_steps[i:i + 1], sums.target_steps[i:i + 1],
                                            sums.capped[i:i + 1]))
    return best


# --- the study ---

def expected_rows(config: RunConfig, reading: str, search: SearchConfig | None = None) -> int:
    """Rows of `run_search`'s frame for any reading (the runner's unit integrity check):
    n_tasks * (2 + top) + n_beam * n_long                    stage 1, per task
    + 16 * n_curricula(max_sources)                           stage 1, per room pair
    + n_stage2_seeds * (n_tasks * (3 + top) + test_tasks + n_beam * n_long)   stage 2
    with n_tasks = 3 * tasks_per_relation + test_tasks, n_beam = 4 * beam_tasks, n_long = long_max_sources -
    max_sources (0 without a beam)."""
    s = search_of(config, search)
    n_tasks = 3 * s.tasks_per_relation + s.test_tasks
    n_long = len(s.long_lengths)
    n_beam = 4 * s.beam_tasks
    stage1 = n_tasks * (2 + s.top) + n_beam * n_long + len(ROOM_PAIRS) * n_curricula(s.max_sources)
    return stage1 + len(s.stage2_seeds) * (n_tasks * (3 + s.top) + s.test_tasks + n_beam * n_long)


def _row(reading: str, student: StudentConfig, stage: str, kind: str, task: int, pair: tuple[int, int], seed: int,
         runs: int, curriculum: tuple[int, ...], source: int, target: int, baseline: int, capped: bool) -> dict:
    return {"reading": reading, "goal_reward": student.goal_reward, "stage": stage, "kind": kind, "task": task,
            "relation": pair_relation(pair), "pair": pair_name(pair), "seed": seed, "runs": runs,
            "curriculum": curriculum_name(curriculum), "n_sources": len(curriculum), "source_steps": int(source),
            "target_steps": int(target), "cost": int(source + target), "baseline_cost": int(baseline),
            "capped": bool(capped)}


def run_search(config: RunConfig, reading: str, seed: int = 0, search: SearchConfig | None = None) -> pd.DataFrame:
    """The whole study under one reading, as one tidy frame with SEARCH_SCHEMA's columns and
    `expected_rows(config, reading)` rows. ``seed`` must be 0: the study derives its own seeds (see the module
    docstring); ``search``: its sizes (default: `search_of(config)`)."""
    return study(config, reading, seed, search)[0]


def study(config: RunConfig, reading: str, seed: int = 0,
          search: SearchConfig | None = None) -> tuple[pd.DataFrame, int]:
    """`run_search`'s frame and the student steps it trained."""
    if seed != 0:
        raise ValueError(f"seed {seed!r} is not allowed: the search is one unit per reading, run with seed 0 (its "
                         f"seeds are SearchConfig.stage1_seeds and stage2_seeds)")
    s = search_of(config, search)
    student = config.student_for(reading)
    sample = sample_tasks(s)
    tasks, pairs = sample["task"].to_numpy(), [ROOM_PAIRS[p] for p in sample["pair"]]
    curricula = all_curricula(s.max_sources)
    index = {c: i for i, c in enumerate(curricula)}
    n1 = len(s.stage1_seeds)
    tally = _Tally()
    rows: list[dict] = []

    # Stage 1: every short curriculum, and the natural one, on every sampled task and stage-1 seed.
    stage1, natural = [], []
    for task in tasks:
        nat = natural_sources(int(task))
        trie = _stage1_trie(s.max_sources, None if nat in index else nat)
        sums = _sum_over_seeds(student, int(task), s.stage1_seeds, trie, tally)
        stage1.append(Sums(sums.source_steps[:len(curricula)], sums.target_steps[:len(curricula)],
                           sums.capped[:len(curricula)]))
        at = index.get(nat, len(curricula))
        natural.append((nat, Sums(sums.source_steps[at:at + 1], sums.target_steps[at:at + 1], sums.capped[at:at + 1])))
    cost1 = np.stack([x.cost for x in stage1])  # (n_tasks, n_curricula), summed over the stage-1 seeds
    base1 = cost1[:, index[()]]
    tops = [[curricula[j] for j in ranking(cost1[i], s.top)] for i in range(len(tasks))]

    pair_rows, pair_cost, rooms_only = [], {}, {}
    for pair in ROOM_PAIRS:
        members = [i for i, p in enumerate(pairs) if p == pair]
        src = np.sum([stage1[i].source_steps for i in members], axis=0)
        tgt = np.sum([stage1[i].target_steps for i in members], axis=0)
        capped = np.any([stage1[i].capped for i in members], axis=0)
        pair_cost[pair] = src + tgt
        rooms_only[pair] = curricula[int(ranking(pair_cost[pair], 1)[0])]
        base = int(base1[members].sum())
        pair_rows += [_row(reading, student, "stage1-pair", "pair", -1, pair, -1, len(members) * n1, c, src[j],
                           tgt[j], base, capped[j]) for j, c in enumerate(curricula)]
    transferred = transfer(pair_cost, curricula)

    # Longer curricula on the beam subset, selected on the stage-1 seeds too.
    long = {i: beam_search(student, int(tasks[i]), s.stage1_seeds, curricula, cost1[i], s, tally)
            for i in np.flatnonzero(sample["beam"].to_numpy())}

    for i, task in enumerate(tasks):
        selected = [("target-only", (), stage1[i], index[()]), ("natural", *natural[i], 0)]
        selected += [(f"top-{k + 1}", c, stage1[i], index[c]) for k, c in enumerate(tops[i])]
        selected += [(f"long-{n}", c, sums, 0) for n, (c, sums) in long.get(i, {}).items()]
        rows += [_row(reading, student, "stage1", kind, int(task), pairs[i], -1, n1, c, sums.source_steps[j],
                      sums.target_steps[j], base1[i], sums.capped[j]) for kind, c, sums, j in selected]
    rows += pair_rows

    # Stage 2: each task's candidates on the fresh seeds.
    for i, task in enumerate(tasks):
        candidates = [("target-only", ()), ("natural", natural[i][0])]
        candidates += [(f"top-{k + 1}", c) for k, c in enumerate(tops[i])]
        candidates.append(("rooms-only", rooms_only[pairs[i]]))
        if pairs[i] == TEST_PAIR:
            candidates.append(("transfer", transferred))
        candidates += [(f"long-{n}", c) for n, (c, _) in long.get(i, {}).items()]
        trie = build_trie([c for _, c in candidates])
        for seed2 in s.stage2_seeds:
            costs = run_trie(student, int(task), seed2, trie)
            tally.steps += costs.trained_steps
            base = costs.cost[0]
            rows += [_row(reading, student, "stage2", kind, int(task), pairs[i], seed2, 1, c, costs.source_steps[j],
                          costs.target_steps[j], base, costs.capped[j]) for j, (kind, c) in enumerate(candidates)]
    return conform(pd.DataFrame(rows), SEARCH_SCHEMA), tally.steps


@cache
def _stage1_trie(max_sources: int, extra: tuple[int, ...] | None) -> Trie:
    """Every curriculum of at most ``max_sources`` sources, then ``extra`` (a natural curriculum too long to be
    among them), as one trie."""
    curricula = all_curricula(max_sources)
    return build_trie(curricula if extra is None else [*curricula, extra])


@dataclass(frozen=True)
class Timing:
    """Wall time and student steps of one reading's study."""

    reading: str
    seconds: float
    cpu_seconds: float
    steps: int
    rows: int

    def __str__(self) -> str:
        # CPU time beside wall time: on a shared machine the wall time also counts other people's processes.
        return (f"search, {self.reading}: {self.rows} rows, {self.seconds:.1f} s wall, {self.cpu_seconds:.1f} s CPU, "
                f"{self.steps:,} student steps, {self.steps / self.cpu_seconds / 1e6:.2f} M steps per CPU second")


def main(argv: list[str] | None = None) -> int:
    """Run the study for the given readings, one after another, print its time and student steps per second, and
    write the frames (readings in order) to ``--out``."""
    from curgen.config import READINGS

    parser = argparse.ArgumentParser(description="Run the search study (issue 12) and time it.")
    parser.add_argument("--readings", default="goal-reward", help=f"comma-separated, from {list(READINGS)}")
    parser.add_argument("--quick", action="store_true", help="the tiny QUICK_SEARCH version")
    parser.add_argument("--out", type=Path, help="write the CSV here")
    args = parser.parse_args(argv)
    readings = args.readings.split(",")
    unknown = [r for r in readings if r not in READINGS]
    if unknown:
        print(f"curgen.studies.search: error: readings {unknown} are unknown: choose from {list(READINGS)}", file=sys.stderr)
        return 2
    search = QUICK_SEARCH if args.quick else SearchConfig()
    frames = []
    for reading in readings:
        began, cpu = time.perf_counter(), time.process_time()
        df, steps = study(RunConfig(), reading, 0, search)
        print(Timing(reading, time.perf_counter() - began, time.process_time() - cpu, steps, len(df)), flush=True)
        frames.append(df)
    if args.out:
        write_atomic(args.out, to_csv_bytes(pd.concat(frames, ignore_index=True)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
