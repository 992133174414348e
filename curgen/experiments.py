"""One function per experiment; each computes one unit of work, (reading, seed), as a tidy DataFrame whose
columns are the experiment's schema in curgen.results."""

from __future__ import annotations

import numpy as np
import pandas as pd

from curgen import gridworld as gw
from curgen.config import RunConfig
from curgen.seeding import student_seed
from curgen.student import Student


def task_columns(task_id: int) -> dict:
    """The task columns of a results row: id, coordinates and room relation of target task ``task_id``."""
    start, goal = (int(c) for c in gw.TASKS[task_id])
    (sx, sy), (gx, gy) = gw.coords(start), gw.coords(goal)
    return {"task": int(task_id), "start_x": sx, "start_y": sy, "goal_x": gx, "goal_y": gy,
            "relation": gw.relation(start, goal)}


def baseline_tasks(config: RunConfig) -> np.ndarray:
    """Ids of the target tasks the baseline runs: every ``config.baseline_stride``-th task."""
    return np.arange(0, len(gw.TASKS), config.baseline_stride)


def run_baseline(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """Target-only baseline: a fresh student (Q = 0) trained on each target alone until convergence.

    The student seed of task ``i`` is that of CMDP step 0 of episode ``i``: the experiment's episodes are
    the tasks in id order. One row per task.
    """
    student_config = config.student_for(reading)
    rows = []
    for task_id in baseline_tasks(config):
        start, goal = (int(c) for c in gw.TASKS[task_id])
        result = Student(student_config).train(gw.target_task(start, goal, student_config.delta),
                                               student_seed(seed, int(task_id), 0))
        rows.append({"reading": reading, "goal_reward": student_config.goal_reward, "seed": seed,
                     **task_columns(int(task_id)), "steps": result.steps, "episodes": result.episodes,
                     "capped": result.capped})
    return pd.DataFrame(rows)


RUNNERS = {"baseline": run_baseline}
"""Experiment name -> function computing one (reading, seed) unit."""
