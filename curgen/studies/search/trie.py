"""Training a set of curricula with shared prefixes: the curricula as a prefix tree, and a numba driver that
trains each distinct prefix once, copying the student's Q-table (400 float64) before each continuation. Exact,
because the k-th task of a curriculum trains with a seed that depends only on k (`curriculum_seeds`), never on
what follows it; `run_reference`, which trains every curriculum from scratch, is its test oracle."""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numba
import numpy as np

from curgen.config import StudentConfig
from curgen.seeding import student_seed
from curgen.world import gridworld as gw
from curgen.world.gridworld import DYNAMIC, N_SOURCES, TARGET
from curgen.world.student import Student, _train_kernel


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
