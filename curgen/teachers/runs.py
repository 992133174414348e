"""The three runs of issue 13 for one teacher of this package: interpolation, extrapolation and zero-shot, each
with a fresh teacher from the teacher's `make` factory, through the existing harness
(`curgen.experiments.run_curricula`), so the targets, the paired student seeds and every row's
``baseline_cost`` are those of every other curriculum of the same (reading, seed).

Rows per (reading, seed) unit: interpolation ``interpolation_episodes`` (2000), extrapolation
``extrapolation_train_episodes + extrapolation_test_episodes`` (1000), zero-shot
``extrapolation_train_episodes + zero_shot_tasks`` (825); the ``teacher`` column holds the teacher's label and
``experiment`` the run.
"""

from __future__ import annotations

import importlib

import numpy as np
import pandas as pd

from curgen.config import RunConfig
from curgen.experiments import extrapolation_tasks, interpolation_tasks, run_curricula, zero_shot_tasks

MODULES = {"tscl": "curgen.teachers.tscl", "curriculum-bandit": "curgen.teachers.bandit",
           "retrieval": "curgen.teachers.retrieval", "dqn-mc": "curgen.teachers.dqn_mc"}
"""Teacher name -> module exposing ``make(config, planned_episodes, seed)``."""
RUNS = ("interpolation", "extrapolation", "zero-shot")


def factory(name: str):
    """The ``make`` factory of teacher ``name`` (a key of MODULES)."""
    if name not in MODULES:
        raise ValueError(f"teacher {name!r} is unknown: choose from {list(MODULES)}")
    return importlib.import_module(MODULES[name]).make


def run_teacher(name: str, config: RunConfig, reading: str, seed: int, runs: tuple[str, ...] = RUNS,
                make=None) -> pd.DataFrame:
    """The rows of ``runs`` (a subset of RUNS) for teacher ``name`` under ``reading`` with run seed ``seed``.
    ``make``: a factory to use instead of the named teacher's (tuning passes one with other hyperparameters).

    interpolation: one new target per episode, learning throughout. extrapolation: 200 train-set targets then
    800 test-set targets, learning throughout. zero-shot: the 200 train episodes of extrapolation (same
    targets and seeds), then the teacher frozen (``learning = False``, no ``observe``, no exploration) builds
    one curriculum for each of the 625 test tasks (phase 'zero-shot')."""
    unknown = [r for r in runs if r not in RUNS]
    if unknown:
        raise ValueError(f"runs {unknown!r} are unknown: choose from {list(RUNS)}")
    make = make or factory(name)
    frames = []
    if "interpolation" in runs:
        n = config.interpolation_episodes
        policy = make(config, n, seed)
        frames.append(run_curricula("interpolation", config, reading, seed, interpolation_tasks(config, seed),
                                    ["online"] * n, policy, teacher=policy.label))
    train, test = extrapolation_tasks(config, seed)
    planned = len(train) + len(test)
    if "extrapolation" in runs:
        policy = make(config, planned, seed)
        frames.append(run_curricula("extrapolation", config, reading, seed, np.concatenate([train, test]),
                                    ["train"] * len(train) + ["test"] * len(test), policy, teacher=policy.label))
    if "zero-shot" in runs:
        policy = make(config, planned, seed)
        frames.append(run_curricula("zero-shot", config, reading, seed, train, ["train"] * len(train), policy,
                                    teacher=policy.label))
        policy.learning = False
        unseen = zero_shot_tasks(config)
        frames.append(run_curricula("zero-shot", config, reading, seed, unseen, ["zero-shot"] * len(unseen), policy,
                                    learn=False, explore=False, teacher=policy.label))
    return pd.concat(frames, ignore_index=True)
