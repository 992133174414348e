"""What the report and selection tests share: runs in the curriculum schema whose right answers are known by hand,
written as a small results folder, and the cells of a markdown table."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd

from curgen.results import SCHEMAS, csv_path, write_csv
from curgen.world import gridworld as gw
from curgen.world.gridworld import RELATIONS

RELATION_CELLS = {"same": (0, 0, 1, 1), "adjacent": (0, 0, 7, 2), "diagonal": (0, 0, 9, 9)}
"""A (start x, start y, goal x, goal y) of each room relation: TL to TL, TL to TR, TL to BR."""


def run(experiment: str, teacher: str, reading: str, seed: int, cost, baseline=100, phase="online", tasks=None,
        curricula="T", relation="adjacent", first_episode: int = 0) -> pd.DataFrame:
    """One run's rows in the curriculum schema: episode i has ``cost[i]`` and ``baseline[i]`` (scalars repeat)."""
    cost = np.atleast_1d(np.asarray(cost, dtype=np.int64))
    n = len(cost)
    curricula = [curricula] * n if isinstance(curricula, str) else list(curricula)
    sx, sy, gx, gy = RELATION_CELLS[relation]
    return pd.DataFrame({
        "experiment": experiment, "teacher": teacher, "reading": reading, "goal_reward": 0.0, "seed": seed,
        "episode": np.arange(first_episode, first_episode + n), "phase": phase,
        "task": np.arange(n) if tasks is None else tasks, "start_x": sx, "start_y": sy, "goal_x": gx,
        "goal_y": gy, "relation": relation, "curriculum": curricula,
        "n_sources": [len(c.split()) - 1 for c in curricula], "source_steps": 0, "target_steps": cost,
        "cost": cost, "baseline_cost": np.broadcast_to(baseline, n), "capped": False, "epsilon": 0.0})


def extrapolation_run(experiment: str, teacher: str, reading: str, seed: int, test_cost, train_cost=100,
                      n_train: int = 2, n_test: int = 4) -> pd.DataFrame:
    """n_train train-phase episodes, then n_test test-phase ones (fewer than 500, so all count as late)."""
    return pd.concat([run(experiment, teacher, reading, seed, [train_cost] * n_train, phase="train"),
                      run(experiment, teacher, reading, seed, [test_cost] * n_test, phase="test",
                          tasks=np.arange(1000, 1000 + n_test), first_episode=n_train)], ignore_index=True)


POOLS = {rel: np.flatnonzero([gw.relation(int(s), int(g)) == rel for s, g in gw.TASKS]) for rel in RELATIONS}
"""Task ids of each room relation: results store a task by its id, and its relation is derived from it."""


def write(folder: Path, name: str, *frames: pd.DataFrame) -> None:
    """Write the frames as one results file, each row's task id replaced by a task of its relation (distinct
    ids stay distinct within a relation), so that what is stored says what the frame says."""
    df = pd.concat(frames, ignore_index=True)
    df["task"] = [POOLS[rel][task % len(POOLS[rel])] for rel, task in zip(df["relation"], df["task"], strict=True)]
    write_csv(df, csv_path(folder, name), SCHEMAS["curriculum"])


def rows(table: str) -> list[list[str]]:
    """The cells of each body row of a markdown table (the header and its rule dropped)."""
    return [[cell.strip() for cell in line.strip("|").split("|")] for line in table.splitlines()[2:]
            if line.startswith("|")]


def few(word: str, seeds: int = 2) -> str:
    """A decisive verdict's or mark's word as a table writes it from ``seeds`` seeds, fewer than a verdict needs
    to stand (`curgen.analysis.stats.MIN_VERDICT_SEEDS`): the small folders here hold two."""
    return f"{word} ({seeds} seeds: descriptive)"
