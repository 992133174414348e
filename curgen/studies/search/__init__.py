"""The `search` study: what could any short curriculum save over training on the target alone, for a
teacher that knew the target exactly, or knew only its rooms? An exhaustive search over short curricula on a
stratified sample of targets, re-measured on fresh seeds so the numbers carry no winner's curse.

Stage 1, selection. For every sampled target, every curriculum of at most ``max_sources`` sources (CMDP actions
0..8) followed by the target, 1 + 9 + 81 + 729 = 820 at 3 sources, runs on each stage-1 seed, and so does the
natural curriculum. It selects, per task, its ``top`` cheapest curricula; per (start room, goal room) pair, the
one curriculum cheapest over the pair's sampled tasks and seeds (the rooms-only curriculum); and, for the test
pair (top-left to bottom-right), the curriculum the other diagonal pairs' stage-1 data favour once mapped onto
it by the square's symmetries (`curgen.world.symmetry`) (the transferred curriculum).

Longer curricula. For a smaller sample (``beam_tasks`` per relation and of the test pair), a beam search grows
the ``beam_width`` cheapest curricula of exactly ``max_sources`` sources by inserting one source at any position,
keeps the ``beam_width`` cheapest on the stage-1 seeds, and repeats up to ``long_max_sources`` sources: the best
of each length is kept (in the spirit of Foglino et al.'s HTS-CR, which grows long curricula from good heads
and tails).

The rooms-level pick at the cap. The CMDP lets a teacher build up to 5 sources, so the limit of a teacher that
knows only the rooms must range over that many. For every room pair the same beam runs on the pair's summed
stage-1 cost (every sampled task of the pair, every stage-1 seed, the sum the rooms-only pick minimises): from the
pair's ``cap_beam_width`` cheapest curricula of exactly ``max_sources`` sources, one source inserted anywhere,
the ``cap_beam_width`` cheapest kept, up to ``long_max_sources``. The rooms-cap curriculum is the cheapest on
stage 1 of all of them, every length 0..long_max_sources (ties to the shorter: it is the rooms-only curriculum
unless a longer one beats it). Why this search: lengths up to ``max_sources`` are already exhaustive, so only
the longer lengths need a search; starting each length from the best of exactly the length before (rather than
from the best of at most ``max_sources``, which are often shorter and would grow only into lengths already
searched) spends every candidate on a length not yet covered; and a sum over a pair's tasks and seeds is far
less noisy than one task's, so a narrow beam follows it well. One trie of each round's candidates serves every
task and seed of the pair, each prefix trained once per (task, seed).

Stage 2, measurement. Each task's candidates (target-only, natural, top-1..top-k, rooms-only and rooms-cap of
its pair, for test tasks the transferred curriculum, for the beam sample the best longer ones) run again on the
stage-2 seeds, which never took part in a selection. Only stage-2 numbers measure a curriculum.

Seeds. The k-th task of a curriculum (k = 0 its first source, or the target if it has none) for target task id
t under study seed s trains with ``student_seed(s, t, k)``: the CMDP's rule with the task id as the episode. So
the empty curriculum on seed s costs exactly what `curgen.studies.experiments.run_baseline` records for task t and seed
s, every curriculum is paired with target-only on the same student seed, and a prefix's trainings do not depend
on what follows it, which makes prefix sharing exact: the numba driver of `curgen.studies.search.trie` trains
each distinct prefix once and copies the student's Q-table (400 float64) before each continuation.

One unit of work is one reading, because stage 2 needs stage 1's selection across seeds: the runner calls
``run_search(config, reading, 0)``; the study's own seeds are SearchConfig.stage1_seeds and stage2_seeds, and
the task sample is drawn from the fixed SAMPLE_ENTROPY, the same for both readings.

The package by job: `sample` (the targets and the candidate curricula), `trie` (training curricula with shared
prefixes, and the plain-loop oracle), `select` (transfer by symmetry, the beam search), `study` (the two stages
as one unit's rows), and ``python -m curgen.studies.search``, which times the study. The limits and a
teacher's share of them are `curgen.analysis.limits`'s.
"""

from curgen.studies.search.sample import (
    SAMPLE_ENTROPY,
    STRATA,
    all_curricula,
    curriculum_name,
    n_curricula,
    natural_sources,
    sample_tasks,
)
from curgen.studies.search.select import beam_search, cap_pick, grow, insertions, pair_beam_search, ranking, transfer
from curgen.studies.search.study import SEARCH_SCHEMA, expected_rows, run_search, search_of, study
from curgen.studies.search.trie import Costs, Sums, Trie, build_trie, curriculum_seeds, run_reference, run_trie, task_of

__all__ = ["SAMPLE_ENTROPY", "SEARCH_SCHEMA", "STRATA", "Costs", "Sums", "Trie", "all_curricula", "beam_search",
           "build_trie", "cap_pick", "curriculum_name", "curriculum_seeds", "expected_rows", "grow", "insertions",
           "n_curricula", "natural_sources", "pair_beam_search", "ranking", "run_reference", "run_search",
           "run_trie", "sample_tasks", "search_of", "study", "task_of", "transfer"]
