"""The search's selections beyond each task's cheapest: the curriculum transferred to the test pair by the
square's symmetries, the beam search that grows longer curricula for one task, and the same beam for a room
pair, whose cheapest curriculum of at most the CMDP's cap of sources is the rooms-level pick at the cap."""

from __future__ import annotations

from collections.abc import Callable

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


def insertions(beam: list[tuple[int, ...]]) -> list[tuple[int, ...]]:
    """Every curriculum one source longer than one of ``beam``: each source 0..8 inserted at each position of each,
    without repeats, sorted (so ties between equally cheap candidates go to the lexicographically first)."""
    return sorted({b[:p] + (x,) + b[p:] for b in beam for p in range(len(b) + 1) for x in range(N_SOURCES)})


def grow(start: list[tuple[int, ...]], lengths, width: int,
         evaluate: Callable[[list[tuple[int, ...]]], Sums]) -> dict[int, tuple[tuple[int, ...], Sums]]:
    """The beam: from ``start`` (curricula of one length), for each of ``lengths`` (consecutive, each one more),
    evaluate every `insertions` of the beam (``evaluate``: candidates -> their Sums, in order) and keep the
    ``width`` cheapest as the next beam. Returns length -> (the cheapest curriculum of that length, its Sums)."""
    beam, best = start, {}
    for length in lengths:
        candidates = insertions(beam)
        sums = evaluate(candidates)
        order = ranking(sums.cost, width)
        beam = [candidates[i] for i in order]
        i = int(order[0])
        best[length] = (candidates[i], Sums(sums.source_steps[i:i + 1], sums.target_steps[i:i + 1],
                                            sums.capped[i:i + 1]))
    return best


def _exact(curricula: list[tuple[int, ...]], cost: np.ndarray, n_sources: int, width: int) -> list[tuple[int, ...]]:
    """The ``width`` cheapest of ``curricula`` (cost: int64 (n,)) with exactly ``n_sources`` sources."""
    exact = [i for i, c in enumerate(curricula) if len(c) == n_sources]
    return [curricula[exact[i]] for i in ranking(cost[exact], width)]


def beam_search(student: StudentConfig, task_id: int, seeds, curricula: list[tuple[int, ...]], cost: np.ndarray,
                search: SearchConfig, tally: _Tally) -> dict[int, tuple[tuple[int, ...], Sums]]:
    """Longer curricula for one task: from the beam_width cheapest of ``curricula`` (cost: int64 (n,), summed over
    ``seeds``) with exactly max_sources sources, insert one source anywhere in each, keep the beam_width cheapest
    on ``seeds``, and repeat to long_max_sources. Returns length -> (the cheapest curriculum of that length, its
    sums over ``seeds``)."""
    def evaluate(candidates):
        return _sum_over_seeds(student, task_id, seeds, build_trie(candidates), tally)

    return grow(_exact(curricula, cost, search.max_sources, search.beam_width), search.long_lengths,
                search.beam_width, evaluate)


def pair_beam_search(student: StudentConfig, task_ids, seeds, curricula: list[tuple[int, ...]], cost: np.ndarray,
                     search: SearchConfig, tally: _Tally) -> dict[int, tuple[tuple[int, ...], Sums]]:
    """`beam_search` for a room pair: the same beam (width cap_beam_width, from the cheapest curricula of exactly
    max_sources sources, to long_max_sources), each candidate costed by its sum over the pair's sampled tasks
    ``task_ids`` and ``seeds`` (``cost``: int64 (n,), each of ``curricula`` summed so). One trie of the candidates
    serves every task and seed, each trained with its prefixes shared."""
    def evaluate(candidates):
        trie = build_trie(candidates)
        parts = [_sum_over_seeds(student, int(t), seeds, trie, tally) for t in task_ids]
        return Sums(np.sum([p.source_steps for p in parts], axis=0), np.sum([p.target_steps for p in parts], axis=0),
                    np.any([p.capped for p in parts], axis=0))

    return grow(_exact(curricula, cost, search.max_sources, search.cap_beam_width), search.cap_lengths,
                search.cap_beam_width, evaluate)


def cap_pick(curricula: list[tuple[int, ...]], sums: Sums,
             longer: dict[int, tuple[tuple[int, ...], Sums]]) -> tuple[tuple[int, ...], Sums]:
    """The rooms-level pick at the cap: the cheapest on stage 1 of every curriculum of ``curricula`` (``sums``:
    their Sums over the pair's tasks and stage-1 seeds; the cheapest is the rooms-only pick) and the pair beam's
    best of each longer length (``longer``, as `pair_beam_search` returns it). Ties go to the fewer sources."""
    i = int(ranking(sums.cost, 1)[0])
    best = (curricula[i], Sums(sums.source_steps[i:i + 1], sums.target_steps[i:i + 1], sums.capped[i:i + 1]))
    for length in sorted(longer):
        if longer[length][1].cost[0] < best[1].cost[0]:
            best = longer[length]
    return best
