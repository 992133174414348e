"""Every random draw of a run derives from its seed through these functions.

A student's training on one task gets a 32-bit seed derived from (run seed, CMDP episode, CMDP step) with
`numpy.random.SeedSequence`, so a result never depends on which process ran it or in what order.
"""

from __future__ import annotations

import numpy as np

# Distinct spawn keys keep the streams of a run's parts apart even when their integer keys coincide.
STUDENT, TEACHER, TASK_ORDER, CURRICULUM = 0, 1, 2, 3


def _check_seed(seed: int) -> None:
    if not (isinstance(seed, int | np.integer) and not isinstance(seed, bool) and seed >= 0):
        raise ValueError(f"seed {seed!r} is not allowed: a seed must be a non-negative integer")


def student_seed(run_seed: int, episode: int, step: int) -> int:
    """Seed of numba's generator for the student's training at CMDP step ``step`` of episode ``episode``:
    a uint32 as Python int. The target-only baseline of an episode uses step 0 (paired comparison)."""
    _check_seed(run_seed)
    entropy = np.random.SeedSequence(run_seed, spawn_key=(STUDENT, int(episode), int(step)))
    return int(entropy.generate_state(1, np.uint32)[0])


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
