"""Fills numba's cache before the suite starts: ``python -m tests.compile_kernels fixed-order`` compiles the DQN's
fixed-order kernels, ``python -m tests.compile_kernels others`` the student's, the search's and the bootstrap's.

In a fresh clone nothing is compiled yet, and each of the suite's workers, and each run a test starts before the
cache is written, would compile the same kernels again: about 20 s of CPU a process for the student's and the
teacher's. tests/conftest.py runs the two parts side by side, one a core, before any test. The calls are the
library's own on tiny inputs, so the kernels are compiled for the argument types that runs use."""

from __future__ import annotations

import sys
from dataclasses import replace

import numpy as np

from curgen.config import QUICK, QUICK_SEARCH, TeacherConfig


def fixed_order() -> None:
    """One gradient step and one act of a fixed-order DQN teacher (`curgen.teachers.fixed_order`), and one
    Monte-Carlo step of the literature's DQN (`curgen.teachers.dqn_mc`)."""
    from curgen.config import DQNMCConfig
    from curgen.teachers.dqn import DQNTeacher
    from curgen.teachers.dqn_mc import DQNMCTeacher
    from tests.dqn_helpers import fake_transitions

    rng = np.random.default_rng(0)
    monte_carlo = DQNMCTeacher(DQNMCConfig(batch_size=4), seed=0)
    monte_carlo.learn_step(rng.random((4, 400), dtype=np.float32), rng.random((4, 13), dtype=np.float32),
                           rng.integers(0, 10, 4), rng.random(4, dtype=np.float32))

    config = TeacherConfig(arithmetic="fixed-order", learning_starts=8)
    teacher = DQNTeacher(config, planned_steps=100, seed=0)
    for obs, info, action, reward, next_obs, next_info, done in fake_transitions(16):
        teacher.buffer.add(obs, info["n_sources"], action, reward, next_obs, next_info["n_sources"], done,
                           next_info["action_mask"])
    teacher.learn_step(teacher.buffer.sample(config.batch_size))
    teacher.act(obs, info)


def others() -> None:
    """The student's kernel (and the seeding's), the search's trie and the crossing's bootstrap."""
    from curgen.analysis import stats
    from curgen.studies.experiments import run_baseline
    from curgen.studies.search.study import run_search

    run_baseline(QUICK, "literal", 0)
    run_search(QUICK, "literal", search=replace(QUICK_SEARCH, tasks_per_relation=1, test_tasks=1))
    curve = np.linspace(2.0, 1.0, 2 * 60).reshape(2, 60)
    stats.crossing(curve, np.full_like(curve, 1.5), np.arange(60), n_resamples=10)


PARTS = {"fixed-order": fixed_order, "others": others}

if __name__ == "__main__":
    PARTS[sys.argv[1]]()
