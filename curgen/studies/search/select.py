"""The search's selections beyond each task's cheapest: the curriculum transferred to the test pair by the
square's symmetries, and the beam search that grows longer curricula."""

from __future__ import annotations

import numpy as np

from curgen.config import SearchConfig, StudentConfig
from curgen.studies.search.trie import Sums, _sum_over_seeds, _Tally, build_trie
from curgen.world import gridworld as gw
from curgen.world import symmetry
from curgen.world.gridworld import N_SOURCES


def ranking(cost: np.ndarray, k: int) -> np.ndarray:
    """Indices of the k cheapest entries of ``cost``, cheapest first, ties to the lower index."""
    return np.argsort(cost, kind="stable")[:k]


def transfer(pair_cost: dict[tuple[int, int], np.ndarray], curricula: list[tuple[int, ...]],
             image: tuple[int, int] = gw.TEST_PAIR) -> tuple[int, ...]:
    """The curriculum for room pair ``image`` that the other diagonal pairs' stage-1 data favour: curriculum c
    scores the summed stage-1 cost, over every other diagonal pair P in ``pair_cost`` (P -> int64 (n,) summed
    cost of each of ``curricula`` on P's tasks and seeds) and every symmetry h taking ``image`` to P, of h(c) on
    P; the cheapest wins. ``curricula`` must be closed under the symmetries (all curricula up to a length are)."""
    index = {c: i for i, c in enumerate(curricula)}
    score = np.zeros(len(curricula), dtype=np.int64)
    used = 0
    for source, cost in pair_cost.items():
        if gw.pair_relation(source) != "diagonal" or source == image:
            continue
        for h in symmetry.between(image, source):
            score += cost[[index[symmetry.map_curriculum(h, c)] for c in curricula]]
            used += 1
    if not used:
        raise ValueError(f"no diagonal pair other than {gw.pair_name(image)} in pair_cost: nothing to transfer from")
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
