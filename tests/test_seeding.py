"""Tests of curgen/seeding.py: the fast student seed is NumPy's SeedSequence word, and the seeds are distinct."""

from __future__ import annotations

import numpy as np
import pytest

from curgen.seeding import STUDENT, student_seed


def seed_sequence(run_seed: int, episode: int, step: int) -> int:
    return int(np.random.SeedSequence(run_seed, spawn_key=(STUDENT, episode, step)).generate_state(1, np.uint32)[0])


def test_the_fast_student_seed_is_numpys_seed_sequence_word():
    rng = np.random.default_rng(0)
    edges = [(0, 0, 0), (2**32 - 1, 2**32 - 1, 2**32 - 1), (9, 9899, 5), (1, 0, 2**32 - 1)]
    wide = [tuple(int(x) for x in rng.integers(0, 2**32, 3)) for _ in range(500)]
    small = [tuple(int(x) for x in rng.integers(0, 30, 3)) for _ in range(500)]
    for case in edges + wide + small:
        assert student_seed(*case) == seed_sequence(*case), case


@pytest.mark.parametrize("case", [(2**32, 1, 2), (2**70, 3, 0), (4, 2**32, 0), (4, 0, 2**40)])
def test_numbers_past_32_bits_fall_back_to_seed_sequence(case):
    assert student_seed(*case) == seed_sequence(*case)


def test_student_seeds_differ_across_episodes_steps_and_runs():
    seeds = {student_seed(r, e, s) for r in range(3) for e in range(50) for s in range(6)}
    assert len(seeds) == 3 * 50 * 6


def test_a_negative_run_seed_is_refused():
    with pytest.raises(ValueError, match="non-negative"):
        student_seed(-1, 0, 0)
