"""One function per experiment; each computes one unit of work, (reading, seed), as a tidy DataFrame whose
columns are the experiment's schema in curgen.results."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pandas as pd

from curgen import gridworld as gw
from curgen.cmdp import TARGET, CurriculumEnv
from curgen.config import RunConfig, StudentConfig
from curgen.curricula import NaturalCurriculum
from curgen.seeding import curriculum_seed, student_seed, task_rng, teacher_seed
from curgen.student import Student, TrainResult


def task_columns(task_id: int) -> dict:
    """The task columns of a results row: id, coordinates and room relation of target task ``task_id``."""
    start, goal = (int(c) for c in gw.TASKS[task_id])
    (sx, sy), (gx, gy) = gw.coords(start), gw.coords(goal)
    return {"task": int(task_id), "start_x": sx, "start_y": sy, "goal_x": gx, "goal_y": gy,
            "relation": gw.relation(start, goal)}


def baseline_tasks(config: RunConfig) -> np.ndarray:
    """Ids of the target tasks the baseline runs: every ``config.baseline_stride``-th task."""
    return np.arange(0, len(gw.TASKS), config.baseline_stride)


def target_only(student_config: StudentConfig, task_id: int, run_seed: int, episode: int) -> TrainResult:
    """A fresh student (Q = 0) trained on target ``task_id`` alone, with the student seed of CMDP step 0 of
    ``episode``: the paired baseline of that episode."""
    start, goal = (int(c) for c in gw.TASKS[task_id])
    return Student(student_config).train(gw.target_task(start, goal, student_config.delta),
                                         student_seed(run_seed, episode, 0))


def run_baseline(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """Target-only baseline: a fresh student (Q = 0) trained on each target alone until convergence.

    The student seed of task ``i`` is that of CMDP step 0 of episode ``i``: the experiment's episodes are
    the tasks in id order. One row per task.
    """
    student_config = config.student_for(reading)
    rows = []
    for task_id in baseline_tasks(config):
        result = target_only(student_config, int(task_id), seed, int(task_id))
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
                  phases: list[str], policy, learn: bool = True, teacher: str = "paper",
                  explore: bool = True, baseline_costs: np.ndarray | None = None) -> pd.DataFrame:
    """One CMDP episode per target in ``tasks`` with ``policy`` choosing the curriculum (a DQNTeacher, or
    one of curgen.curricula), through the Gymnasium API. One row per episode, labelled ``teacher``;
    ``baseline_cost`` is the paired target-only cost (the student seed of step 0 of the same episode), taken
    from ``baseline_costs`` (int (len(tasks),)) when another run on the same tasks and seed computed it."""
    from curgen.teacher import run_episode

    student_config = config.student_for(reading)
    env = CurriculumEnv(tasks=tasks, seed=seed, student=student_config, cmdp=config.cmdp)
    rows = []
    for episode, (task_id, phase) in enumerate(zip(tasks, phases, strict=True)):
        records = run_episode(env, policy, options={"task": int(task_id)}, learn=learn, explore=explore)
        infos = [r["info"] for r in records]
        source_steps = sum(i["steps"] for i in infos[:-1])
        target_steps = infos[-1]["steps"]
        if baseline_costs is not None:
            baseline_cost = int(baseline_costs[episode])
        elif infos[0]["executed"] == TARGET:
            baseline_cost = target_steps  # the target trained first, on the baseline's own seed
        else:
            baseline_cost = target_only(student_config, int(task_id), seed, episode).steps
        rows.append({
            "experiment": experiment, "teacher": teacher, "reading": reading, "goal_reward": student_config.goal_reward,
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


def interpolation_tasks(config: RunConfig, seed: int) -> np.ndarray:
    """The targets of interpolation: a seeded shuffle of all 9900 tasks (reshuffled if the run is longer)."""
    return task_sequence(np.arange(len(gw.TASKS)), config.interpolation_episodes, task_rng(seed))


def run_interpolation(config: RunConfig, reading: str, seed: int, teacher: str = "paper",
                      policy=None) -> pd.DataFrame:
    """Interpolation (Figure 1(b)): one new target per CMDP episode, the teacher learning online throughout.
    ``policy``: a curriculum that is not learned (curgen.curricula) instead of a fresh DQN teacher."""
    n = config.interpolation_episodes
    return run_curricula("interpolation", config, reading, seed, interpolation_tasks(config, seed), ["online"] * n,
                         policy or make_teacher(config, n, seed), learn=policy is None, teacher=teacher)


def extrapolation_tasks(config: RunConfig, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The targets of extrapolation: (train phase (n_train,), test phase (n_test,)), each a seeded shuffle of
    its split, reshuffled when exhausted."""
    train, test = gw.split()
    rng = task_rng(seed)
    return (task_sequence(train, config.extrapolation_train_episodes, rng),
            task_sequence(test, config.extrapolation_test_episodes, rng))


def run_extrapolation(config: RunConfig, reading: str, seed: int, teacher: str = "paper",
                      policy=None) -> pd.DataFrame:
    """Extrapolation (Figure 1(c)): train-set targets for the first episodes, then test-set targets (start in
    the top-left room, goal in the bottom-right room); the teacher keeps learning. ``policy``: as for
    `run_interpolation`."""
    train, test = extrapolation_tasks(config, seed)
    return run_curricula("extrapolation", config, reading, seed, np.concatenate([train, test]),
                         ["train"] * len(train) + ["test"] * len(test),
                         policy or make_teacher(config, len(train) + len(test), seed), learn=policy is None,
                         teacher=teacher)


ABLATION: dict[str, dict] = {
    "mask-forced": {"mask_forced": True},
    "time-aware": {"time_aware": True},
    "mask-forced+time-aware": {"mask_forced": True, "time_aware": True},
    "slow-exploration": {"exploration_steps": 3000},
    "learning-starts-1000": {"learning_starts": 1000},
    "goal-blind": {"goal_blind": True},
}
"""Teacher variants of the ablation, as TeacherConfig overrides (the paper's teacher is the main run).
``goal-blind`` zeroes the task stream's input: if it does as well, the goal encoding is not what generalises."""


def with_teacher(config: RunConfig, overrides: dict) -> RunConfig:
    """``config`` with its teacher's fields overridden."""
    return replace(config, teacher=replace(config.teacher, **overrides))


def run_ablation(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """Interpolation and extrapolation for every teacher variant of ABLATION, on the main runs' targets and
    student seeds; the ``teacher`` column names the variant."""
    frames = []
    for name, overrides in ABLATION.items():
        variant = with_teacher(config, overrides)
        frames.append(run_interpolation(variant, reading, seed, teacher=name))
        frames.append(run_extrapolation(variant, reading, seed, teacher=name))
    return pd.concat(frames, ignore_index=True)


LONG_RUN_TEACHER = "mask-forced+time-aware"
"""The ablation's best variant, run longer (`run_long`) and across goal rewards (`run_sensitivity`): in the
canonical 2000-episode ablation it has the lowest ratio to target-only averaged over the four (run, reading)
cells, and the lowest of all on extrapolation under the goal-reward reading (paper.md, "Teacher ablation")."""


def run_long(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """Interpolation with LONG_RUN_TEACHER for ``long_episodes`` CMDP episodes instead of
    ``interpolation_episodes``: does the teacher that fails within 2000 episodes cross later? Its first 2000
    targets and student seeds are those of the 2000-episode run; its exploration schedule, a fraction of the
    planned steps, is 2.5 times as long."""
    variant = with_teacher(replace(config, interpolation_episodes=config.long_episodes), ABLATION[LONG_RUN_TEACHER])
    return run_interpolation(variant, reading, seed, teacher=LONG_RUN_TEACHER)


def run_sensitivity(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """One point of the reward-sensitivity sweep: ``reading`` is a `RunConfig.sweep_readings` name (goal reward
    R). The natural and random curricula run every baseline task in id order (phase 'sweep'; episode i trains
    the i-th of them, which at the default stride of 1 is task i, so that its paired target-only cost is the
    baseline experiment's at the same R); at the ``sensitivity_teacher_rewards``, LONG_RUN_TEACHER also runs
    interpolation, as in the ablation."""
    from curgen.curricula import RandomCurriculum

    tasks = baseline_tasks(config)
    phases = ["sweep"] * len(tasks)
    natural = run_curricula("sensitivity", config, reading, seed, tasks, phases, NaturalCurriculum(), learn=False,
                            teacher="natural")
    # Same tasks, same seeds: the paired target-only costs are natural's, so compute them once.
    frames = [natural, run_curricula("sensitivity", config, reading, seed, tasks, phases,
                                     RandomCurriculum(curriculum_seed(seed)), learn=False, teacher="random",
                                     baseline_costs=natural["baseline_cost"].to_numpy())]
    if config.student_for(reading).goal_reward in config.sensitivity_teacher_rewards:
        frames.append(run_interpolation(with_teacher(config, ABLATION[LONG_RUN_TEACHER]), reading, seed,
                                        teacher=LONG_RUN_TEACHER))
    return pd.concat(frames, ignore_index=True)


ZERO_SHOT_TEACHERS: dict[str, dict] = {"paper": {}, "mask-forced": {"mask_forced": True}}
"""Teachers frozen for the zero-shot test, as TeacherConfig overrides."""


def zero_shot_tasks(config: RunConfig) -> np.ndarray:
    """The test tasks of the zero-shot test: the first ``zero_shot_tasks`` of the 625, in id order."""
    return gw.split()[1][: config.zero_shot_tasks]


def run_zero_shot(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """The paper's zero-shot claim tested directly. Each teacher of ZERO_SHOT_TEACHERS trains on the train
    phase of extrapolation (the same targets and seeds), is then frozen (greedy, no learning) and builds one
    curriculum for each test task; the random and natural curricula run the same test tasks with the same
    paired student seeds. Rows: the training episodes (phase 'train') and the test episodes ('zero-shot')."""
    from curgen.curricula import RandomCurriculum

    train, _ = extrapolation_tasks(config, seed)
    planned = config.extrapolation_train_episodes + config.extrapolation_test_episodes
    test = zero_shot_tasks(config)
    frames = []
    for name, overrides in ZERO_SHOT_TEACHERS.items():
        variant = with_teacher(config, overrides)
        teacher = make_teacher(variant, planned, seed)
        frames.append(run_curricula("zero-shot", variant, reading, seed, train, ["train"] * len(train), teacher,
                                    teacher=name))
        teacher.learning = False
        frames.append(run_curricula("zero-shot", variant, reading, seed, test, ["zero-shot"] * len(test), teacher,
                                    learn=False, explore=False, teacher=name))
    frames.append(run_curricula("zero-shot", config, reading, seed, test, ["zero-shot"] * len(test),
                                RandomCurriculum(curriculum_seed(seed)), learn=False, teacher="random"))
    frames.append(run_curricula("zero-shot", config, reading, seed, test, ["zero-shot"] * len(test),
                                NaturalCurriculum(), learn=False, teacher="natural"))
    return pd.concat(frames, ignore_index=True)


def run_natural(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """The hand-designed curriculum (static sources along the room path, the dynamic source, the target) on
    the targets of interpolation and of extrapolation, episode for episode: same tasks, same student seeds, so
    its rows pair with the teacher's and share its paired target-only cost. ``experiment`` says which run's
    targets a row follows."""
    return pd.concat([run_interpolation(config, reading, seed, "natural", NaturalCurriculum()),
                      run_extrapolation(config, reading, seed, "natural", NaturalCurriculum())], ignore_index=True)


def run_random(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """A uniformly random curriculum (under the same 5-source cap) on the targets of interpolation and of
    extrapolation, paired as `run_natural`."""
    from curgen.curricula import RandomCurriculum

    return pd.concat([run_interpolation(config, reading, seed, "random", RandomCurriculum(curriculum_seed(seed))),
                      run_extrapolation(config, reading, seed, "random", RandomCurriculum(curriculum_seed(seed)))],
                     ignore_index=True)


RUNNERS = {"baseline": run_baseline, "interpolation": run_interpolation, "extrapolation": run_extrapolation,
           "natural": run_natural, "random": run_random, "zero-shot": run_zero_shot, "ablation": run_ablation,
           "long-run": run_long, "sensitivity": run_sensitivity}
"""Experiment name -> function computing one (reading, seed) unit."""
