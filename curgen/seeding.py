"""The seeds of a run's parts, each derived from the run's seed: the student's trainings, the teacher, the order
of the targets, a random curriculum. A teacher derives its own generators from the seed its factory is given
(each under a spawn key of its own, `TEACHER_KEYS`), and the search's task sample has a fixed root of its
own (`curgen.studies.search.sample`); no random draw of a run comes from anywhere else.

A student's training on one task gets a 32-bit seed derived from (run seed, CMDP episode, CMDP step) with
`numpy.random.SeedSequence`, so a result never depends on which process ran it or in what order.
"""

from __future__ import annotations

import numba
import numpy as np

from curgen.checks import check_int

# Distinct spawn keys keep the streams of a run's parts apart even when their integer keys coincide.
STUDENT, TEACHER, TASK_ORDER, CURRICULUM = 0, 1, 2, 3

TEACHER_KEYS: dict[str, tuple[int, int]] = {
    "tscl": (13, 1), "curriculum-bandit": (13, 2), "retrieval": (13, 3), "dqn-mc": (13, 4), "factored": (13, 5),
    "stages": (13, 6), "pooled": (13, 7),
}
"""The spawn key under which each teacher that draws from its run seed directly (`numpy.random.SeedSequence(seed,
spawn_key=key)`) makes its generators, by plain name: one first word for all of them, apart from the run's parts
above, and a second word each, so no two teachers share a stream."""


def _check_seed(seed: int) -> None:
    check_int("seed", seed, 0)


def student_seed(run_seed: int, episode: int, step: int) -> int:
    """Seed of numba's generator for the student's training at CMDP step ``step`` of episode ``episode``:
    a uint32 as Python int, ``SeedSequence(run_seed, spawn_key=(STUDENT, episode, step)).generate_state(1,
    uint32)[0]``. The target-only baseline of an episode uses step 0 (paired comparison).

    Every student training asks for one, and SeedSequence takes about 45 us to build; `_seed_sequence_word`
    computes the same word in about 1 us when all three numbers fit in 32 bits (tests/test_seeding.py checks it
    against NumPy), SeedSequence itself otherwise."""
    _check_seed(run_seed)
    episode, step = int(episode), int(step)
    if run_seed <= _MASK32 and 0 <= episode <= _MASK32 and 0 <= step <= _MASK32:
        return int(_seed_sequence_word(int(run_seed), STUDENT, episode, step))
    entropy = np.random.SeedSequence(run_seed, spawn_key=(STUDENT, episode, step))
    return int(entropy.generate_state(1, np.uint32)[0])


# NumPy's SeedSequence (numpy/random/bit_generator.pyx), for the entropy [run_seed, 0, 0, 0, *spawn_key] that a
# 32-bit seed with a three-word spawn key assembles: its pool of 4 words, then the first uint32 of its state.
_MASK32 = 0xFFFFFFFF
_INIT_A, _MULT_A, _INIT_B, _MULT_B = 0x43B0D7E5, 0x931E8875, 0x8B51F9DD, 0x58F38DED
_MIX_MULT_L, _MIX_MULT_R, _XSHIFT = 0xCA01F9DD, 0x4973F715, 16
_POOL = 4


@numba.njit(cache=True)
def _seed_sequence_word(run_seed: int, key0: int, key1: int, key2: int) -> np.uint32:
    entropy = np.array([run_seed, 0, 0, 0, key0, key1, key2], dtype=np.uint64)
    mask = np.uint64(_MASK32)
    hash_const = np.uint64(_INIT_A)
    pool = np.zeros(_POOL, dtype=np.uint64)

    def hashmix(value, hash_const):
        value = (value ^ hash_const) & mask
        hash_const = (hash_const * np.uint64(_MULT_A)) & mask
        value = (value * hash_const) & mask
        return value ^ (value >> np.uint64(_XSHIFT)), hash_const

    def mix(x, y):
        result = (np.uint64(_MIX_MULT_L) * x - np.uint64(_MIX_MULT_R) * y) & mask
        return result ^ (result >> np.uint64(_XSHIFT))

    for i in range(_POOL):
        pool[i], hash_const = hashmix(entropy[i], hash_const)
    for i_src in range(_POOL):
        for i_dst in range(_POOL):
            if i_src != i_dst:
                value, hash_const = hashmix(pool[i_src], hash_const)
                pool[i_dst] = mix(pool[i_dst], value)
    for i_src in range(_POOL, entropy.size):
        for i_dst in range(_POOL):
            value, hash_const = hashmix(entropy[i_src], hash_const)
            pool[i_dst] = mix(pool[i_dst], value)
    value = (pool[0] ^ np.uint64(_INIT_B)) & mask
    value = (value * ((np.uint64(_INIT_B) * np.uint64(_MULT_B)) & mask)) & mask
    return np.uint32(value ^ (value >> np.uint64(_XSHIFT)))


def teacher_seed(run_seed: int) -> int:
    """Seed of the teacher (network init, exploration, replay sampling) of a run: a uint32 as Python int."""
    _check_seed(run_seed)
    return int(np.random.SeedSequence(run_seed, spawn_key=(TEACHER,)).generate_state(1, np.uint32)[0])


def task_rng(run_seed: int) -> np.random.Generator:
    """Generator that orders a run's target tasks (shuffles)."""
    _check_seed(run_seed)
    return np.random.default_rng(np.random.SeedSequence(run_seed, spawn_key=(TASK_ORDER,)))


def curriculum_seed(run_seed: int) -> int:
    """Seed of a random curriculum's action draws in a run: a uint32 as Python int."""
    _check_seed(run_seed)
    return int(np.random.SeedSequence(run_seed, spawn_key=(CURRICULUM,)).generate_state(1, np.uint32)[0])
