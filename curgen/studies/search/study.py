"""The search study under one reading: stage 1 selects, stage 2 measures (the package docstring says how)."""

from __future__ import annotations

from functools import cache

import numpy as np
import pandas as pd

from curgen.config import RunConfig, SearchConfig, StudentConfig
from curgen.results import SCHEMAS, conform
from curgen.studies.search.sample import all_curricula, curriculum_name, n_curricula, natural_sources, sample_tasks
from curgen.studies.search.select import beam_search, cap_pick, pair_beam_search, ranking, transfer
from curgen.studies.search.trie import Sums, Trie, _sum_over_seeds, _Tally, build_trie, run_trie
from curgen.world import gridworld as gw

SEARCH_SCHEMA: dict[str, str] = SCHEMAS["search"]
"""Columns of search.csv, one row per

- stage ``stage1`` (selection; ``seed`` -1, sums over the stage-1 seeds): a sampled task's candidate, ``kind``
  one of target-only, natural, top-1..top-k, long-4.. (beam sample only);
- stage ``stage1-pair`` (``task`` -1, ``seed`` -1, sums over the pair's sampled tasks and the stage-1 seeds): a
  (start room, goal room) pair and, ``kind`` pair, one curriculum of at most ``max_sources`` sources; ``kind``
  pair-L for each L from max_sources + 1 to ``long_max_sources``, the rooms-level beam's best of L sources;
  ``kind`` rooms-cap, the rooms-level pick at the cap (the cheapest of all these);
- stage ``stage2`` (measurement, one row per stage-2 seed): a sampled task's candidate, ``kind`` one of
  target-only, natural, top-1..top-k, rooms-only, rooms-cap, transfer (test tasks only), long-4.. (beam sample
  only).

``runs`` is the number of (task, seed) trainings a row adds up (1 in stage 2), so a stage-1 row's ratio to
target-only is ``cost / baseline_cost`` and its mean cost ``cost / runs``. ``pair`` names the rooms, e.g.
'TL>BR'; ``curriculum`` the CMDP actions as the other CSVs do, e.g. 'S(TL>TR) D T'; ``cost`` = ``source_steps``
+ ``target_steps`` in student steps; ``baseline_cost`` the paired target-only cost; ``capped`` whether any
training stopped at the student's step cap."""


def search_of(config: RunConfig, search: SearchConfig | None = None) -> SearchConfig:
    """The study's sizes: ``search`` if given, else ``config.search``."""
    return search if search is not None else config.search


def expected_rows(config: RunConfig, reading: str, search: SearchConfig | None = None) -> int:
    """Rows of `run_search`'s frame for any reading (the runner's unit integrity check):
    n_tasks * (2 + top) + n_beam * n_long                    stage 1, per task
    + 16 * (n_curricula(max_sources) + n_cap + 1)             stage 1, per room pair
    + n_stage2_seeds * (n_tasks * (4 + top) + test_tasks + n_beam * n_long)   stage 2
    with n_tasks = 3 * tasks_per_relation + test_tasks, n_beam = 4 * beam_tasks, n_cap = long_max_sources -
    max_sources, n_long = n_cap (0 without a beam)."""
    s = search_of(config, search)
    n_tasks = 3 * s.tasks_per_relation + s.test_tasks
    n_long = len(s.long_lengths)
    n_beam = 4 * s.beam_tasks
    n_pair = n_curricula(s.max_sources) + len(s.cap_lengths) + 1
    stage1 = n_tasks * (2 + s.top) + n_beam * n_long + len(gw.ROOM_PAIRS) * n_pair
    return stage1 + len(s.stage2_seeds) * (n_tasks * (4 + s.top) + s.test_tasks + n_beam * n_long)


def _row(reading: str, student: StudentConfig, stage: str, kind: str, task: int, pair: tuple[int, int], seed: int,
         runs: int, curriculum: tuple[int, ...], source: int, target: int, baseline: int, capped: bool) -> dict:
    return {"reading": reading, "goal_reward": student.goal_reward, "stage": stage, "kind": kind, "task": task,
            "relation": gw.pair_relation(pair), "pair": gw.pair_name(pair), "seed": seed, "runs": runs,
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
    tasks, pairs = sample["task"].to_numpy(), [gw.ROOM_PAIRS[p] for p in sample["pair"]]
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

    pair_rows, pair_cost, rooms_only, rooms_cap = [], {}, {}, {}
    for pair in gw.ROOM_PAIRS:
        members = [i for i, p in enumerate(pairs) if p == pair]
        sums = Sums(np.sum([stage1[i].source_steps for i in members], axis=0),
                    np.sum([stage1[i].target_steps for i in members], axis=0),
                    np.any([stage1[i].capped for i in members], axis=0))
        pair_cost[pair] = sums.cost
        rooms_only[pair] = curricula[int(ranking(pair_cost[pair], 1)[0])]
        # The rooms-level beam to the cap, on the same tasks and stage-1 seeds as the pair's rows above.
        longer = pair_beam_search(student, tasks[members], s.stage1_seeds, curricula, sums.cost, s, tally)
        rooms_cap[pair], cap_sums = cap_pick(curricula, sums, longer)
        base = int(base1[members].sum())
        picked = [("pair", c, sums, j) for j, c in enumerate(curricula)]
        picked += [(f"pair-{n}", c, beam_sums, 0) for n, (c, beam_sums) in longer.items()]
        picked.append(("rooms-cap", rooms_cap[pair], cap_sums, 0))
        pair_rows += [_row(reading, student, "stage1-pair", kind, -1, pair, -1, len(members) * n1, c,
                           x.source_steps[j], x.target_steps[j], base, x.capped[j]) for kind, c, x, j in picked]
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
        candidates += [("rooms-only", rooms_only[pairs[i]]), ("rooms-cap", rooms_cap[pairs[i]])]
        if pairs[i] == gw.TEST_PAIR:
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
