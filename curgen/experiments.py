"""One function per experiment; each computes one unit of work, (reading, seed), as a tidy DataFrame whose
columns are the experiment's schema in curgen.results."""

from __future__ import annotations

import numpy as np
import pandas as pd

from curgen import gridworld as gw
from curgen.cmdp import TARGET, CurriculumEnv
from curgen.config import RunConfig
from curgen.curricula import NaturalCurriculum
from curgen.seeding import student_seed, task_rng, teacher_seed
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


def task_sequence(pool: np.ndarray, n: int, rng: np.random.Generator) -> np.ndarray:
    """``n`` task ids drawn from ``pool`` without replacement, reshuffled each time the pool is exhausted."""
    chunks, total = [], 0
    while total < n:
        chunks.append(rng.permutation(pool))
        total += len(pool)
    return np.concatenate(chunks)[:n]


def run_curricula(experiment: str, config: RunConfig, reading: str, seed: int, tasks: np.ndarray,
                  phases: list[str], policy, learn: bool = True) -> pd.DataFrame:
    """One CMDP episode per target in ``tasks`` with ``policy`` choosing the curriculum (a DQNTeacher, or
    one of curgen.curricula), through the Gymnasium API. One row per episode; ``baseline_cost`` is the
    paired target-only cost (the student seed of step 0 of the same episode)."""
    from curgen.teacher import run_episode

    student_config = config.student_for(reading)
    env = CurriculumEnv(reading, tasks=tasks, seed=seed, student=student_config, cmdp=config.cmdp)
    rows = []
    for episode, (task_id, phase) in enumerate(zip(tasks, phases, strict=True)):
        records = run_episode(env, policy, options={"task": int(task_id)}, learn=learn)
        infos = [r["info"] for r in records]
        source_steps = sum(i["steps"] for i in infos[:-1])
        target_steps = infos[-1]["steps"]
        if infos[0]["executed"] == TARGET:
            baseline_cost = target_steps  # the target trained first, on the baseline's own seed
        else:
            start, goal = (int(c) for c in gw.TASKS[task_id])
            baseline_cost = Student(student_config).train(gw.target_task(start, goal, student_config.delta),
                                                          student_seed(seed, episode, 0)).steps
        rows.append({
            "experiment": experiment, "reading": reading, "goal_reward": student_config.goal_reward,
            "seed": seed, "episode": episode, "phase": phase, **task_columns(int(task_id)),
            "curriculum": " ".join(i["task"] for i in infos), "n_sources": len(infos) - 1,
            "source_steps": source_steps, "target_steps": target_steps, "cost": source_steps + target_steps,
            "baseline_cost": baseline_cost, "capped": any(i["capped"] for i in infos),
            "epsilon": round(records[0]["epsilon"], 6),
        })
    return pd.DataFrame(rows)


def make_teacher(config: RunConfig, episodes: int, seed: int):
    """A fresh DQN teacher planning ``episodes`` CMDP episodes of at most max_sources + 1 steps."""
    from curgen.teacher import DQNTeacher

    return DQNTeacher(config.teacher, planned_steps=episodes * (config.cmdp.max_sources + 1),
                      seed=teacher_seed(seed))


def run_interpolation(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """Interpolation (Figure 1(b)): a seeded shuffle of all 9900 tasks, one new target per CMDP episode, the
    teacher learning online throughout."""
    n = config.interpolation_episodes
    tasks = task_sequence(np.arange(len(gw.TASKS)), n, task_rng(seed))
    return run_curricula("interpolation", config, reading, seed, tasks, ["online"] * n,
                         make_teacher(config, n, seed))


def run_extrapolation(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """Extrapolation (Figure 1(c)): train-set targets for the first episodes, then test-set targets (start in
    the top-left room, goal in the bottom-right room), reshuffled when exhausted; the teacher keeps
    learning."""
    n_train, n_test = config.extrapolation_train_episodes, config.extrapolation_test_episodes
    train, test = gw.split()
    rng = task_rng(seed)
    tasks = np.concatenate([task_sequence(train, n_train, rng), task_sequence(test, n_test, rng)])
    return run_curricula("extrapolation", config, reading, seed, tasks, ["train"] * n_train + ["test"] * n_test,
                         make_teacher(config, n_train + n_test, seed))


def run_natural(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """The hand-designed curriculum (static sources along the room path, the dynamic source, the target) on
    every ``natural_stride``-th task, against the paired target-only baseline."""
    tasks = np.arange(0, len(gw.TASKS), config.natural_stride)
    return run_curricula("natural", config, reading, seed, tasks, ["all"] * len(tasks), NaturalCurriculum(),
                         learn=False)


RUNNERS = {"baseline": run_baseline, "interpolation": run_interpolation, "extrapolation": run_extrapolation,
           "natural": run_natural}
"""Experiment name -> function computing one (reading, seed) unit."""
