"""The search's targets and candidate curricula: a stratified sample of target tasks per room pair, and every
curriculum of at most a few sources."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from curgen.config import SearchConfig
from curgen.teachers.fixed import natural_actions
from curgen.world import gridworld as gw

SAMPLE_ENTROPY = 12
"""Root of the task sample's SeedSequence : fixed, so both readings search the same targets."""


STRATA: dict[str, tuple[tuple[int, int], ...]] = {
    "same": tuple(p for p in gw.ROOM_PAIRS if gw.pair_relation(p) == "same"),
    "adjacent": tuple(p for p in gw.ROOM_PAIRS if gw.pair_relation(p) == "adjacent"),
    "diagonal": tuple(p for p in gw.ROOM_PAIRS if gw.pair_relation(p) == "diagonal" and p != gw.TEST_PAIR),
    "test": (gw.TEST_PAIR,),
}
"""The sample's strata and their room pairs: the three relations over the 9275 train tasks, and the test pair."""



def all_curricula(max_sources: int) -> list[tuple[int, ...]]:
    """Every curriculum of at most ``max_sources`` sources (the target is implied), by length, then
    lexicographically: (), (0,), ..., (8,), (0, 0), ... Ties between equally cheap curricula go to the first."""
    out: list[tuple[int, ...]] = [()]
    for length in range(1, max_sources + 1):
        out += itertools.product(range(gw.N_SOURCES), repeat=length)
    return out


def n_curricula(max_sources: int) -> int:
    """len(all_curricula(max_sources)): 820 at 3."""
    return sum(gw.N_SOURCES ** k for k in range(max_sources + 1))


def curriculum_name(actions: tuple[int, ...]) -> str:
    """A curriculum as the CSVs write it, the target included: 'S(TL>TR) D T'; 'T' for the empty one."""
    return " ".join(gw.TASK_NAMES[a] for a in (*actions, gw.TARGET))


def natural_sources(task_id: int) -> tuple[int, ...]:
    """The natural curriculum's sources (`curgen.teachers.fixed.natural_actions` without the target)."""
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
            index = gw.ROOM_PAIRS.index(pair)
            rng = np.random.default_rng(np.random.SeedSequence(SAMPLE_ENTROPY, spawn_key=(index,)))
            drawn = rng.permutation(gw.pair_tasks(pair))[:size]
            in_beam = set(drawn[:beam].tolist())
            rows += [{"task": int(t), "pair": index, "stratum": stratum, "beam": int(t) in in_beam}
                     for t in sorted(drawn.tolist())]
    return pd.DataFrame(rows)
