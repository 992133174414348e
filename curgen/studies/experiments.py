"""The experiments, each declared once in ``EXPERIMENTS``: its function, which computes one unit of work
(reading, seed) as a tidy DataFrame with the columns of its schema in curgen.results, and everything the runner
and the CLI need to know to compute it. It names no figure and no report block: those declare which experiments'
CSVs they read (`figures.DRAWN_BY` and each figure's ``READS``, `curgen.report.blocks.BLOCKS`).

Adding an experiment is one function ``run_<name>(config, reading, seed) -> DataFrame`` and one `Experiment`
declaration in ``EXPERIMENTS``, naming the teachers it builds (`Experiment.teachers`): its units' keys hash their
code.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import pandas as pd

from curgen import catalog, teachers
from curgen.cmdp import TARGET, CurriculumEnv, run_episode
from curgen.config import RunConfig, StudentConfig
from curgen.results import EPISODE_SUMS, SCHEMAS, conform, derive, schema_name
from curgen.seeding import student_seed, task_rng
from curgen.studies import search
from curgen.teachers import representation
from curgen.teachers.base import CurriculumPolicy
from curgen.world import gridworld as gw
from curgen.world.student import Student, TrainResult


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
                  phases: list[str], policy: CurriculumPolicy, explore: bool = True,
                  baseline_costs: np.ndarray | None = None) -> pd.DataFrame:
    """One CMDP episode per target in ``tasks`` (phase ``phases[i]``) with ``policy`` choosing the curriculum
    and learning while ``policy.learning``, through `curgen.cmdp.run_episode`. One row per episode, labelled
    ``policy.label``. ``baseline_cost`` is the paired target-only cost (the student seed of step 0 of the same
    episode), taken from ``baseline_costs`` (int (len(tasks),)) when another run on the same tasks and seed
    computed it."""
    student_config = config.student_for(reading)
    env = CurriculumEnv(tasks=tasks, seed=seed, student=student_config, cmdp=config.cmdp)
    rows = []
    for episode, (task_id, phase) in enumerate(zip(tasks, phases, strict=True)):
        records = run_episode(env, policy, options={"task": int(task_id)}, explore=explore)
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
            "experiment": experiment, "teacher": policy.label, "reading": reading,
            "goal_reward": student_config.goal_reward, "seed": seed, "episode": episode, "phase": phase,
            **task_columns(int(task_id)), "curriculum": " ".join(i["task"] for i in infos),
            "n_sources": len(infos) - 1, "source_steps": source_steps, "target_steps": target_steps,
            "cost": source_steps + target_steps, "baseline_cost": baseline_cost,
            "capped": any(i["capped"] for i in infos), "epsilon": round(records[0]["epsilon"], 6),
        })  # fmt: skip
    return pd.DataFrame(rows)


def interpolation_tasks(config: RunConfig, seed: int) -> np.ndarray:
    """The targets of interpolation: a seeded shuffle of all 9900 tasks (reshuffled if the run is longer)."""
    return task_sequence(np.arange(len(gw.TASKS)), config.interpolation_episodes, task_rng(seed))


def run_interpolation(config: RunConfig, reading: str, seed: int, teacher: str | None = None,
                      baseline_costs: np.ndarray | None = None) -> pd.DataFrame:
    """Interpolation (Figure 1(b)): one new target per CMDP episode, a fresh ``teacher`` (a name in
    `curgen.teachers.REGISTRY`; default ``config.policy``, the paper's DQN) learning online throughout.
    ``baseline_costs``: the paired target-only costs if already computed (`baseline_costs`)."""
    name = teachers.resolve(teacher or config.policy)
    n = config.interpolation_episodes
    return run_curricula("interpolation", config, reading, seed, interpolation_tasks(config, seed), ["online"] * n,
                         teachers.make(name, config, n, seed), baseline_costs=baseline_costs)


def split(config: RunConfig) -> tuple[np.ndarray, np.ndarray]:
    """(train targets, test targets) of extrapolation and zero-shot, ascending int64: the paper's split
    (`gridworld.split`: the test pair TL>BR against every other pair), or, with ``config.heldout_pair``, every train
    target but the held-out pair's against the held-out pair's, so that settings are chosen without the test pair."""
    train, test = gw.split()
    if config.heldout_pair is None:
        return train, test
    held = gw.pair_tasks(tuple(config.heldout_pair))
    return np.setdiff1d(train, held), np.array(held)


def extrapolation_tasks(config: RunConfig, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The targets of extrapolation: (train phase (n_train,), test phase (n_test,)), each a seeded shuffle of
    its split (`split`), reshuffled when exhausted."""
    train, test = split(config)
    rng = task_rng(seed)
    return (task_sequence(train, config.extrapolation_train_episodes, rng),
            task_sequence(test, config.extrapolation_test_episodes, rng))


def run_extrapolation(config: RunConfig, reading: str, seed: int, teacher: str | None = None,
                      baseline_costs: np.ndarray | None = None) -> pd.DataFrame:
    """Extrapolation (Figure 1(c)): train-set targets for the first episodes, then test-set targets (start in
    the top-left room, goal in the bottom-right room); the teacher keeps learning. ``teacher``, ``baseline_costs``:
    as for `run_interpolation`."""
    name = teachers.resolve(teacher or config.policy)
    train, test = extrapolation_tasks(config, seed)
    return run_curricula("extrapolation", config, reading, seed, np.concatenate([train, test]),
                         ["train"] * len(train) + ["test"] * len(test),
                         teachers.make(name, config, len(train) + len(test), seed), baseline_costs=baseline_costs)


ABLATION: tuple[str, ...] = tuple(t.name for t in catalog.TEACHERS if t.kind == "ablation")
"""Teacher variants of the ablation, the catalog's of kind "ablation" in its order (`curgen.catalog.TEACHERS`); the
paper's teacher is the main run."""


def run_ablation(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """Interpolation and extrapolation for every teacher variant of ABLATION, on the main runs' targets and
    student seeds; the ``teacher`` column names the variant."""
    frames = []
    for name in ABLATION:
        frames.append(run_interpolation(config, reading, seed, teacher=name))
        frames.append(run_extrapolation(config, reading, seed, teacher=name))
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
    longer = replace(config, interpolation_episodes=config.long_episodes)
    return run_interpolation(longer, reading, seed, teacher=LONG_RUN_TEACHER)


def run_sensitivity(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """One point of the reward-sensitivity sweep: ``reading`` is a `RunConfig.sweep_readings` name (goal reward
    R). The natural and random curricula run every baseline task in id order (episode i trains the i-th of them,
    which at the default stride of 1 is task i, so that its paired target-only cost is the baseline experiment's
    at the same R); at the ``sensitivity_teacher_rewards``, LONG_RUN_TEACHER also runs interpolation, as in the
    ablation. Rows of the sensitivity schema (`sensitivity_rows`)."""
    tasks = baseline_tasks(config)
    phases = ["sweep"] * len(tasks)
    natural = run_curricula("sensitivity", config, reading, seed, tasks, phases,
                            teachers.make("natural", config, len(tasks), seed))
    # Same tasks, same seeds: the paired target-only costs are natural's, so compute them once.
    random = run_curricula("sensitivity", config, reading, seed, tasks, phases,
                           teachers.make("random", config, len(tasks), seed),
                           baseline_costs=natural["baseline_cost"].to_numpy())
    teacher = (run_interpolation(config, reading, seed, teacher=LONG_RUN_TEACHER)
               if sweep_runs_teacher(config, reading) else None)
    return sensitivity_rows([natural, random], teacher, sweep_relations(config),
                            config.student_for(reading).max_steps)


def episode_sums(episodes: pd.DataFrame, max_steps: int) -> dict[str, int]:
    """What a row of the sensitivity or the generalization schema holds for the curriculum rows ``episodes``:
    their number, the sums of `curgen.results.EPISODE_SUMS`, and how many paired target-only runs were capped
    (their cost reached ``max_steps``, where a capped student stops; the curriculum rows have no flag for it)."""
    return {"episodes": len(episodes), **{c: int(episodes[c].sum()) for c in EPISODE_SUMS},
            "baseline_capped": int((episodes["baseline_cost"] >= max_steps).sum())}


RUN_COLUMNS = ("experiment", "teacher", "reading", "goal_reward", "seed", "phase")
"""The columns every episode of one run shares, which a row summing its episodes keeps (`summed_row`)."""


def summed_row(episodes: pd.DataFrame, max_steps: int, **fields) -> dict:
    """A row of a summing schema for the curriculum rows ``episodes`` of one run: their RUN_COLUMNS, task -1, no
    curriculum, ``fields`` (its episode and whatever its schema adds) and their `episode_sums`."""
    first = episodes.iloc[0]
    return {**{c: first[c] for c in RUN_COLUMNS}, "task": -1, "curriculum": "", **fields,
            **episode_sums(episodes, max_steps)}


def sensitivity_rows(fixed: list[pd.DataFrame], teacher: pd.DataFrame | None, relations: tuple[str, ...],
                     max_steps: int) -> pd.DataFrame:
    """One sweep unit's rows of the sensitivity schema (curgen.results) from its curriculum rows: each frame of
    ``fixed`` (one curriculum's episodes on the sweep's tasks) summed per room relation of ``relations``, in that
    order, then the ``teacher``'s rows, if any, one per episode (`episode_sums`: what counts as capped)."""
    rows = []
    for episodes in fixed:
        for relation in relations:
            part = episodes[(episodes["relation"] == relation).to_numpy()]
            rows.append(summed_row(part, max_steps, relation=relation, episode=-1,
                                   epsilon=float(part["epsilon"].mean())))
    frames = [pd.DataFrame(rows)] if rows else []
    if teacher is not None:
        frames.append(per_episode(teacher, max_steps))
    return conform(pd.concat(frames, ignore_index=True), SCHEMAS["sensitivity"])


def sweep_relations(config: RunConfig) -> tuple[str, ...]:
    """The room relations of the sweep's tasks (`baseline_tasks`), in gridworld.RELATIONS order: a fixed
    curriculum has one row per relation at each sweep point."""
    pairs = np.unique(gw.ROOM_OF[gw.TASKS[baseline_tasks(config)]], axis=0)
    present = {gw.pair_relation((int(start), int(goal))) for start, goal in pairs}
    return tuple(relation for relation in gw.RELATIONS if relation in present)


def sweep_runs_teacher(config: RunConfig, reading: str) -> bool:
    """Whether the sweep point ``reading`` also runs LONG_RUN_TEACHER (its R is a sensitivity_teacher_reward)."""
    return config.student_for(reading).goal_reward in config.sensitivity_teacher_rewards


ZERO_SHOT_TEACHERS = ("paper", "mask-forced")
"""Teachers frozen for the zero-shot test (names in `curgen.teachers.REGISTRY`)."""
ZERO_SHOT_FIXED = ("random", "natural")
"""Curricula that are not learned, run on the zero-shot test tasks beside the frozen teachers."""


def chosen_teachers(config: RunConfig, learned: tuple[str, ...],
                    fixed: tuple[str, ...]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(the learned teachers, the fixed curricula) a study that takes a teacher runs (`Experiment.takes_teacher`):
    its own ``learned`` and ``fixed``, or ``config.only_teacher`` alone, in the place of its kind (a name of
    `curgen.teachers.FIXED` is a fixed curriculum; any other, a file's factory included, learns). Names are as
    given: a name in `curgen.teachers.REGISTRY` or FILE.py:FACTORY, which the study resolves."""
    name = config.only_teacher
    if name is None:
        return learned, fixed
    return ((), (name,)) if name in teachers.FIXED else ((name,), ())


def zero_shot_tasks(config: RunConfig) -> np.ndarray:
    """The test tasks of the zero-shot test: the first ``zero_shot_tasks`` of the 625 of the test pair (or of the
    held-out pair, `split`), in id order."""
    return split(config)[1][: config.zero_shot_tasks]


def run_frozen(config: RunConfig, reading: str, seed: int, teacher: str,
               baseline_costs: tuple[np.ndarray, np.ndarray] | None = None) -> pd.DataFrame:
    """A fresh ``teacher`` trained on the train phase of extrapolation (its targets and seeds, phase 'train'),
    then frozen (``learning`` False, no exploration) building one curriculum for each zero-shot test task
    (phase 'zero-shot'); experiment 'zero-shot'. ``baseline_costs``: the paired target-only costs of the two
    phases if already computed."""
    train, _ = extrapolation_tasks(config, seed)
    planned = config.extrapolation_train_episodes + config.extrapolation_test_episodes
    test = zero_shot_tasks(config)
    train_costs, test_costs = baseline_costs if baseline_costs is not None else (None, None)
    policy = teachers.make(teachers.resolve(teacher), config, planned, seed)
    frames = [run_curricula("zero-shot", config, reading, seed, train, ["train"] * len(train), policy,
                            baseline_costs=train_costs)]
    policy.learning = False
    frames.append(run_curricula("zero-shot", config, reading, seed, test, ["zero-shot"] * len(test), policy,
                                explore=False, baseline_costs=test_costs))
    return pd.concat(frames, ignore_index=True)


def run_zero_shot(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """The paper's zero-shot claim tested directly. Each teacher of ZERO_SHOT_TEACHERS trains on the train
    phase of extrapolation and is then frozen (`run_frozen`); the random and natural curricula run the same
    test tasks with the same paired student seeds. Rows: the training episodes (phase 'train') and the test
    episodes ('zero-shot'). With ``config.only_teacher``, that teacher alone, run as the test runs one of its kind
    (`chosen_teachers`): its rows are those it has in the full test."""
    test = zero_shot_tasks(config)
    learned, fixed = chosen_teachers(config, ZERO_SHOT_TEACHERS, ZERO_SHOT_FIXED)
    frames = [run_frozen(config, reading, seed, name) for name in learned]
    for name in fixed:
        frames.append(run_curricula("zero-shot", config, reading, seed, test, ["zero-shot"] * len(test),
                                    teachers.make(teachers.resolve(name), config, len(test), seed)))
    return pd.concat(frames, ignore_index=True)


NEW_TEACHERS: tuple[str, ...] = tuple(dict.fromkeys(t.form_of for t in catalog.TEACHERS if t.kind == "literature"))
"""The teachers from the literature beyond the paper's (plain names in `curgen.teachers.FORMS`), in the catalog's
order."""
STUDIED = ("paper", "tuned", "literature", "built")
"""The kinds of teacher the teachers study runs (`curgen.catalog.KINDS`)."""
STUDY_TEACHERS: tuple[str, ...] = tuple(t.name for t in catalog.TEACHERS if t.kind in STUDIED)
"""The learned teachers of `run_teachers`, in the catalog's order: the paper's DQN, its variant tuned like the
others, every form of each teacher from the literature, blind first (labels in `curgen.teachers.HANDED`), and the
teacher built to generalize (`curgen.teachers.factored`), whose features encode the symmetries and the map. The two
DQNs come first: side by side (`curgen.teachers.lockstep`) the seeds then reach their gradient steps together."""
TEACHERS_FIRST_SEED = 10
"""The teachers study's first seed. Seeds 0..9 are the paper's runs', on which the literature teachers were
once compared while their settings were still open; no run any tuning decision saw used a seed from 10 on
(tuning runs use 100 and above), so the study reports seeds 10 onwards, the paper's teacher and the natural
curriculum included."""


def baseline_costs(config: RunConfig, reading: str, seed: int, tasks: np.ndarray) -> np.ndarray:
    """The paired target-only cost of each episode of a run on ``tasks`` (int64 (len(tasks),)): what
    `run_curricula` computes for each of them, once for all the curricula run on the same targets."""
    student_config = config.student_for(reading)
    return np.array([target_only(student_config, int(task), seed, episode).steps
                     for episode, task in enumerate(tasks)], dtype=np.int64)


def run_teachers(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """Every teacher of STUDY_TEACHERS on the paper's three tests, each a fresh teacher on the targets and paired
    student seeds of every other curriculum: interpolation, extrapolation (learning on the test tasks, as Figure
    1(c)) and zero-shot (frozen after the train phase, `run_frozen`); then the natural curriculum on the same
    targets (``experiment`` says which run's). The paired target-only costs are computed once per run's targets.
    A frozen run stores its test phase only: its train phase is the extrapolation run's first episodes row for
    row (the same fresh teacher, seed, plan, targets and student seeds), which the extrapolation rows hold.

    With ``config.only_teacher``, that teacher alone, run as the study runs one of its kind (`chosen_teachers`):
    its rows are those it has in the full study, in their order, and it computes its own paired costs."""
    learned, fixed = chosen_teachers(config, STUDY_TEACHERS, ("natural",))
    train, test = extrapolation_tasks(config, seed)
    interpolation = extrapolation = frozen_test = frozen = None
    if len(learned) + len(fixed) > 1:  # costs shared by several curricula; one computes its own (the same)
        interpolation = baseline_costs(config, reading, seed, interpolation_tasks(config, seed))
        extrapolation = baseline_costs(config, reading, seed, np.concatenate([train, test]))
        frozen_test = baseline_costs(config, reading, seed, zero_shot_tasks(config))
        frozen = (extrapolation[: len(train)], frozen_test)
    frames = []
    for name in learned:
        frames += [run_interpolation(config, reading, seed, name, interpolation),
                   run_extrapolation(config, reading, seed, name, extrapolation)]
        rows = run_frozen(config, reading, seed, name, frozen)
        frames.append(rows[rows["phase"] == "zero-shot"])
    for name in fixed:
        frames += [run_interpolation(config, reading, seed, name, interpolation),
                   run_extrapolation(config, reading, seed, name, extrapolation)]
    tasks = zero_shot_tasks(config)
    for name in fixed:
        frames.append(run_curricula("zero-shot", config, reading, seed, tasks, ["zero-shot"] * len(tasks),
                                    teachers.make(teachers.resolve(name), config, len(tasks), seed),
                                    baseline_costs=frozen_test))
    return pd.concat(frames, ignore_index=True)


GENERALIZATION_TEACHERS: tuple[str, ...] = STUDY_TEACHERS
"""The learned teachers of the generalization curve: the teachers study's, blind and with priors."""


def run_generalization(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """The generalization curve's unit: for each N of ``generalization_lengths`` and each teacher of
    GENERALIZATION_TEACHERS, a fresh teacher trained on the first N targets of the extrapolation train set's seeded
    shuffle, planning N + extrapolation_test_episodes episodes, then frozen on the zero-shot test tasks, and the
    natural curriculum on those tasks (``train_episodes`` 0). A row sums one teacher's frozen episodes after one
    train phase (SCHEMAS["generalization"], `episode_sums`); the train phases are not stored. At N =
    extrapolation_train_episodes a teacher's frozen episodes are `run_frozen`'s zero-shot episodes: same targets,
    student seeds and plan. Each teacher's train phases are prefixes of one sequence, and share its paired
    target-only costs. With ``config.only_teacher``, that teacher alone, run as the curve runs one of its kind
    (`chosen_teachers`): its rows are those it has in the full curve."""
    learned, fixed = chosen_teachers(config, GENERALIZATION_TEACHERS, ("natural",))
    train_set, _ = split(config)
    lengths = config.generalization_lengths
    train = task_sequence(train_set, lengths[-1], task_rng(seed))
    test = zero_shot_tasks(config)
    train_costs = baseline_costs(config, reading, seed, train) if learned else None
    test_costs = baseline_costs(config, reading, seed, test)
    max_steps = config.student_for(reading).max_steps
    rows = []

    def frozen(policy: CurriculumPolicy, n: int) -> None:
        episodes = run_curricula("generalization", config, reading, seed, test, ["zero-shot"] * len(test), policy,
                                 explore=False, baseline_costs=test_costs)
        rows.append({"teacher": policy.label, "reading": reading, "seed": seed, "train_episodes": n,
                     **episode_sums(episodes, max_steps)})

    for name in learned:
        name = teachers.resolve(name)
        for n in lengths:
            policy = teachers.make(name, config, n + config.extrapolation_test_episodes, seed)
            run_curricula("generalization", config, reading, seed, train[:n], ["train"] * n, policy,
                          baseline_costs=train_costs[:n])
            policy.learning = False
            frozen(policy, n)
    for name in fixed:
        frozen(teachers.make(teachers.resolve(name), config, len(test), seed), 0)
    return derive(pd.DataFrame(rows), SCHEMAS["generalization"])


CROSSED: tuple[str, ...] = tuple(t.name for t in catalog.TEACHERS if t.kind == "represented")
"""Every learner of `curgen.catalog.LEARNERS` shown every representation of `curgen.catalog.REPRESENTED`, learner by
learner, the paper's DQN first."""
HEADLINE_RERUN: tuple[str, ...] = ("paper", "paper-tuned", "curriculum-bandit+symmetry", "factored+symmetry+map")
"""The headline's learned curricula, rerun on the study's fresh seeds (docs/preregistration.md, "The confirmatory
rerun of the headline"): the paper's DQN with the paper's values (``dqn@coordinates`` is the same learner with the
setting its tuning kept), the best blind form and the best forms with priors of the teachers study."""
REPRESENTATION_TEACHERS: tuple[str, ...] = (*CROSSED[:len(catalog.REPRESENTED)], *HEADLINE_RERUN[:2],
                                            *CROSSED[len(catalog.REPRESENTED):], *HEADLINE_RERUN[2:])
"""The learned teachers of the representation study: CROSSED and HEADLINE_RERUN, the DQNs first (side by side,
their seeds' gradient steps are batched, `curgen.teachers.lockstep`)."""
REPRESENTATION_FIRST_SEED = 20
"""The representation study's first seed: seeds 0..19 are the paper's runs' and the teachers study's, whose results
shaped the study's design; no run any design or tuning decision saw used a seed from 20 to 99 (tuning uses 100
and above, docs/preregistration.md)."""
WINDOW = 500
"""Interpolation episodes one row of the representation study sums: its readers take the last 500 episodes, as
the headline does, and the coarse curve of the four windows."""


def windowed(episodes: pd.DataFrame, max_steps: int) -> pd.DataFrame:
    """Rows of the representation schema summing the curriculum rows ``episodes`` (one run, in episode order) per
    WINDOW episodes (`episode_sums`): each row's ``episode`` is its window's first, ``task`` -1, no curriculum."""
    return pd.DataFrame([summed_row(episodes.iloc[start:start + WINDOW], max_steps, episode=start)
                         for start in range(0, len(episodes), WINDOW)])


def per_episode(episodes: pd.DataFrame, max_steps: int) -> pd.DataFrame:
    """The curriculum rows ``episodes`` as rows of a summing schema, one episode each."""
    return episodes.assign(episodes=1, capped=episodes["capped"].astype(np.int64),
                           baseline_capped=(episodes["baseline_cost"] >= max_steps).astype(np.int64))


def sampled_test_tasks(config: RunConfig) -> np.ndarray:
    """The zero-shot test tasks the search measures its limits on (its sample of the test pair,
    `curgen.studies.search.sample_tasks`), in id order: the tasks on which a run's share of a limit's saving is
    taken (`curgen.analysis.limits.judge`)."""
    sample = search.sample_tasks(config.search)
    drawn = sample.loc[sample["stratum"] == "test", "task"].to_numpy()
    tasks = zero_shot_tasks(config)
    return tasks[np.isin(tasks, drawn)]


def frozen_rows(episodes: pd.DataFrame, max_steps: int, sampled: np.ndarray) -> pd.DataFrame:
    """Rows of a summing schema for one frozen run's test episodes ``episodes``: one row summing them all (phase
    'zero-shot', `episode_sums`; its ``episode`` the first's, ``task`` -1, no curriculum), then one row per episode
    on the tasks ``sampled`` (phase 'sampled', `per_episode`, with its curriculum)."""
    total = summed_row(episodes, max_steps, episode=episodes["episode"].iloc[0])
    kept = per_episode(episodes[episodes["task"].isin(sampled).to_numpy()], max_steps).assign(phase="sampled")
    return pd.concat([pd.DataFrame([total]), kept], ignore_index=True)


def run_representation(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """The representation study's unit: every teacher of REPRESENTATION_TEACHERS, each a fresh teacher on the
    targets and paired student seeds of the teachers study's tests, in interpolation (learning online) and
    zero-shot (trained on the train phase, then frozen on the test tasks, `run_frozen`), then the natural curriculum
    on the same targets. Rows of the representation schema (curgen.results): interpolation summed per WINDOW
    episodes (`windowed`), zero-shot summed over the test tasks with one row per task of the search's sample
    (`frozen_rows`); the frozen runs' train phases are not stored. The paired target-only costs are computed once
    per run's targets. With ``config.only_teacher``, that teacher alone (`chosen_teachers`): its rows are those it
    has in the full study."""
    learned, fixed = chosen_teachers(config, REPRESENTATION_TEACHERS, ("natural",))
    train, _ = extrapolation_tasks(config, seed)
    tasks = zero_shot_tasks(config)
    sampled = sampled_test_tasks(config)
    interpolation = baseline_costs(config, reading, seed, interpolation_tasks(config, seed))
    frozen = (baseline_costs(config, reading, seed, train) if learned else None,
              baseline_costs(config, reading, seed, tasks))
    max_steps = config.student_for(reading).max_steps
    frames = []
    for name in (*learned, *fixed):
        frames.append(windowed(run_interpolation(config, reading, seed, name, interpolation), max_steps))
        if name in learned:
            rows = run_frozen(config, reading, seed, name, frozen)
            test = rows[(rows["phase"] == "zero-shot").to_numpy()]
        else:
            test = run_curricula("zero-shot", config, reading, seed, tasks, ["zero-shot"] * len(tasks),
                                 teachers.make(teachers.resolve(name), config, len(tasks), seed),
                                 baseline_costs=frozen[1])
        frames.append(frozen_rows(test, max_steps, sampled))
    return conform(pd.concat(frames, ignore_index=True), SCHEMAS["representation"])


def run_in_distribution(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """How far the zero-shot test's targets lie inside its train targets' under each representation of the
    representation study (`curgen.teachers.representation.in_distribution`): one row per representation. It
    depends on no seed and no reading; the unit's reading is the study's."""
    train, test = split(config)
    rows = []
    for name, shown in representation.REPRESENTATIONS.items():
        coverage = representation.in_distribution(name, train, test)
        rows.append({"reading": reading, "representation": name, "handed": "+".join(shown.handed), "dim": shown.dim,
                     "train_tasks": len(train), "test_tasks": len(test), "typical": coverage.typical,
                     "equal": coverage.equal, "near": coverage.near})
    return conform(pd.DataFrame(rows), SCHEMAS["in-distribution"])


def run_natural(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """The hand-designed curriculum (static sources along the room path, the dynamic source, the target) on
    the targets of interpolation and of extrapolation, episode for episode: same tasks, same student seeds, so
    its rows pair with the teacher's and share its paired target-only cost. ``experiment`` says which run's
    targets a row follows."""
    return pd.concat([run_interpolation(config, reading, seed, "natural"),
                      run_extrapolation(config, reading, seed, "natural")], ignore_index=True)


def run_random(config: RunConfig, reading: str, seed: int) -> pd.DataFrame:
    """A uniformly random curriculum (under the same 5-source cap) on the targets of interpolation and of
    extrapolation, paired as `run_natural`."""
    return pd.concat([run_interpolation(config, reading, seed, "random"),
                      run_extrapolation(config, reading, seed, "random")], ignore_index=True)


# --------------------------------------------------------------------------------------------------------
# The registry


def _both_runs(config: RunConfig) -> int:
    return config.interpolation_episodes + config.extrapolation_train_episodes + config.extrapolation_test_episodes


def _n_baseline_tasks(config: RunConfig) -> int:
    return len(baseline_tasks(config))


def _frozen_rows(config: RunConfig) -> int:
    return config.extrapolation_train_episodes + config.zero_shot_tasks


def _zero_shot_rows(config: RunConfig) -> int:
    learned, fixed = chosen_teachers(config, ZERO_SHOT_TEACHERS, ZERO_SHOT_FIXED)
    return len(learned) * _frozen_rows(config) + len(fixed) * config.zero_shot_tasks


def _generalization_rows(config: RunConfig, reading: str) -> int:
    learned, fixed = chosen_teachers(config, GENERALIZATION_TEACHERS, ("natural",))
    return len(learned) * len(config.generalization_lengths) + len(fixed)


def _generalization_episodes(config: RunConfig, reading: str) -> int:
    """CMDP episodes of one generalization unit: every learned teacher's train phases and frozen test runs, and
    each fixed curriculum's test run."""
    learned, fixed = chosen_teachers(config, GENERALIZATION_TEACHERS, ("natural",))
    lengths = config.generalization_lengths
    per_teacher = sum(lengths) + len(lengths) * config.zero_shot_tasks
    return len(learned) * per_teacher + len(fixed) * config.zero_shot_tasks


def _teachers_rows(config: RunConfig, reading: str) -> int:
    learned, fixed = chosen_teachers(config, STUDY_TEACHERS, ("natural",))
    return (len(learned) + len(fixed)) * (_both_runs(config) + config.zero_shot_tasks)


def _teachers_episodes(config: RunConfig, reading: str) -> int:
    """CMDP episodes of one teachers-study unit: its rows and the learned teachers' frozen runs' train phases,
    which it does not store."""
    learned, _ = chosen_teachers(config, STUDY_TEACHERS, ("natural",))
    return _teachers_rows(config, reading) + len(learned) * config.extrapolation_train_episodes


def _representation_rows(config: RunConfig, reading: str) -> int:
    learned, fixed = chosen_teachers(config, REPRESENTATION_TEACHERS, ("natural",))
    windows = -(-config.interpolation_episodes // WINDOW)
    return (len(learned) + len(fixed)) * (windows + 1 + len(sampled_test_tasks(config)))


def _representation_episodes(config: RunConfig, reading: str) -> int:
    """CMDP episodes of one representation-study unit: every interpolation episode, the frozen runs' train phases
    and every zero-shot episode."""
    learned, fixed = chosen_teachers(config, REPRESENTATION_TEACHERS, ("natural",))
    return ((len(learned) + len(fixed)) * (config.interpolation_episodes + config.zero_shot_tasks)
            + len(learned) * config.extrapolation_train_episodes)


def _study_settings(names) -> tuple[str, ...]:
    """The RunConfig fields holding the settings of the teachers ``names`` (`curgen.teachers.SETTINGS`), each once:
    a study's units are keyed by its own teachers' settings, not by every teacher's."""
    return tuple(dict.fromkeys(teachers.SETTINGS[name] for name in names if name in teachers.SETTINGS))


@dataclass(frozen=True)
class Experiment:
    """What one experiment is, declared once: what the runner and the CLI need to compute it."""

    name: str
    """Its name: of ``--only``, of results/<name>.csv and of its unit files."""
    run: Callable[[RunConfig, str, int], pd.DataFrame]
    """Computes one unit, (reading, seed), as rows of its schema."""
    fields: tuple[str, ...]
    """The RunConfig fields ``run`` reads besides the student, teacher and CMDP configs (part of the unit key; a
    field at None, only_teacher unset, keys nothing)."""
    rows: Callable[[RunConfig, str], int]
    """Rows of one complete unit under a config and reading (the integrity check)."""
    paper: bool = False
    """Part of the default run (the paper's figures); otherwise a study of ``--all``."""
    seeds_field: str | None = "seeds"
    """The RunConfig field giving its seed count (capped by ``seeds``); None: one unit per reading, seed 0 (the
    experiment derives its own seeds)."""
    first_seed: int = 0
    """Its first seed: it runs first_seed, first_seed + 1, ..."""
    sweep: bool = False
    """Runs every goal reward of the sensitivity sweep as its readings, instead of the config's readings."""
    torch: bool = False
    """Its teachers compute with torch, whose CPU kernel choices the manifest then records (`curgen.run.machine`)."""
    lockstep: bool = False
    """Its units of one reading may run side by side in one process (`curgen.teachers.lockstep`), their DQN teachers'
    gradient steps batched: set where the paper's DQN or a variant of it does most of the work."""
    readings_field: str | None = None
    """The RunConfig field giving its readings, where they are its own (default: the run's ``readings``)."""
    in_all: bool = True
    """Run by ``--all``; otherwise only by ``--only`` (a study too long for the hour ``--all`` is meant to take)."""
    episodes: Callable[[RunConfig, str], int] | None = None
    """CMDP episodes one unit computes where they are more than its rows (phases it does not store), for the time
    left a run's progress shows; None: one per row."""
    teachers: Callable[[RunConfig], tuple[str, ...]] = lambda config: ()
    """The teachers ``run`` builds under a config (names in `curgen.teachers.REGISTRY`, or FILE.py:FACTORY): a
    unit's key hashes their modules' code and nothing of the other teachers' (`curgen.run.units.experiment_code`)."""
    takes_teacher: bool = False
    """Runs the teacher ``--teacher`` names: interpolation and extrapolation as their teacher (`RunConfig.policy`),
    the studies that take one alone in the place of theirs (`RunConfig.only_teacher`). An experiment that does not
    take one either builds no learned teacher and runs as it is beside it, or builds learned teachers of its own
    and refuses it (`refuses_teacher`)."""

    @property
    def schema(self) -> str:
        """Its CSV's schema, a key of curgen.results.SCHEMAS (`curgen.results.schema_name`)."""
        return schema_name(self.name)

    def seeds(self, config: RunConfig) -> range:
        """The seeds it runs: first_seed .. first_seed + n - 1, n its seeds_field's value, at most ``config.seeds``."""
        if self.seeds_field is None:
            return range(1)
        return range(self.first_seed, self.first_seed + min(getattr(config, self.seeds_field), config.seeds))

    def readings(self, config: RunConfig) -> tuple[str, ...]:
        """The readings it runs."""
        if self.sweep:
            return tuple(config.sweep_readings)
        return getattr(config, self.readings_field) if self.readings_field else config.readings

    def refuses_teacher(self, config: RunConfig) -> bool:
        """Whether it refuses ``--teacher``: it takes no teacher and builds learned teachers of its own under
        ``config`` (a teacher of `teachers` not in `curgen.teachers.FIXED`: the DQN variants of the ablation, its
        long run and the reward sweep)."""
        return not self.takes_teacher and any(name not in teachers.FIXED for name in self.teachers(config))


_EPISODES = ("interpolation_episodes", "extrapolation_train_episodes", "extrapolation_test_episodes")
_TEACHER = ("policy",)
_ONLY = ("only_teacher",)


def _policy(config: RunConfig) -> tuple[str, ...]:
    return (config.policy,)


def _study_teachers(learned: tuple[str, ...], fixed: tuple[str, ...]) -> Callable[[RunConfig], tuple[str, ...]]:
    """`Experiment.teachers` of a study that takes a teacher: its ``learned`` and ``fixed``, or
    ``config.only_teacher`` alone (`chosen_teachers`)."""
    return lambda config: tuple(name for kind in chosen_teachers(config, learned, fixed) for name in kind)


def _sensitivity_teachers(config: RunConfig) -> tuple[str, ...]:
    return ("natural", "random", *((LONG_RUN_TEACHER,) if config.sensitivity_teacher_rewards else ()))


EXPERIMENTS: dict[str, Experiment] = {e.name: e for e in (
    Experiment("baseline", run_baseline, ("baseline_stride",), lambda c, r: _n_baseline_tasks(c),
               paper=True),
    Experiment("natural", run_natural, _EPISODES, lambda c, r: _both_runs(c), paper=True,
               teachers=lambda c: ("natural",)),
    Experiment("interpolation", run_interpolation, ("interpolation_episodes", *_TEACHER),
               lambda c, r: c.interpolation_episodes, paper=True, torch=True, lockstep=True, teachers=_policy,
               takes_teacher=True),
    Experiment("extrapolation", run_extrapolation, (*_EPISODES[1:], "heldout_pair", *_TEACHER),
               lambda c, r: c.extrapolation_train_episodes + c.extrapolation_test_episodes,
               paper=True, torch=True, lockstep=True, teachers=_policy, takes_teacher=True),
    Experiment("random", run_random, _EPISODES, lambda c, r: _both_runs(c), teachers=lambda c: ("random",)),
    Experiment("zero-shot", run_zero_shot, (*_EPISODES[1:], "zero_shot_tasks", "heldout_pair", *_ONLY),
               lambda c, r: _zero_shot_rows(c), torch=True, lockstep=True,
               teachers=_study_teachers(ZERO_SHOT_TEACHERS, ZERO_SHOT_FIXED), takes_teacher=True),
    Experiment("ablation", run_ablation, _EPISODES, lambda c, r: len(ABLATION) * _both_runs(c),
               seeds_field="ablation_seeds", torch=True, lockstep=True, teachers=lambda c: ABLATION, in_all=False),
    Experiment("long-run", run_long, ("long_episodes",), lambda c, r: c.long_episodes,
               seeds_field="ablation_seeds", torch=True, lockstep=True, teachers=lambda c: (LONG_RUN_TEACHER,)),
    Experiment("sensitivity", run_sensitivity,
               ("baseline_stride", "interpolation_episodes", "sensitivity_teacher_rewards"),
               lambda c, r: 2 * len(sweep_relations(c)) + (c.interpolation_episodes if sweep_runs_teacher(c, r) else 0),
               seeds_field="sensitivity_seeds", sweep=True, torch=True, lockstep=True,
               teachers=_sensitivity_teachers),
    Experiment("teachers", run_teachers,
               (*_EPISODES, "zero_shot_tasks", "heldout_pair", *_study_settings(STUDY_TEACHERS), *_ONLY),
               _teachers_rows,
               seeds_field="teachers_seeds", first_seed=TEACHERS_FIRST_SEED, torch=True, lockstep=True,
               in_all=False, episodes=_teachers_episodes, teachers=_study_teachers(STUDY_TEACHERS, ("natural",)),
               takes_teacher=True),
    Experiment("search", search.run_search, ("search",), search.expected_rows,
               seeds_field=None),
    Experiment("in-distribution", run_in_distribution, ("heldout_pair",), lambda c, r: len(catalog.REPRESENTED),
               seeds_field=None, readings_field="representation_readings"),
    Experiment("representation", run_representation,
               (*_EPISODES, "zero_shot_tasks", "heldout_pair", *_study_settings(REPRESENTATION_TEACHERS), *_ONLY),
               _representation_rows, seeds_field="representation_seeds", first_seed=REPRESENTATION_FIRST_SEED,
               torch=True, lockstep=True, readings_field="representation_readings", in_all=False,
               episodes=_representation_episodes, teachers=_study_teachers(REPRESENTATION_TEACHERS, ("natural",)),
               takes_teacher=True),
    Experiment("generalization", run_generalization,
               ("generalization_lengths", "extrapolation_test_episodes", "zero_shot_tasks", "heldout_pair",
                *_study_settings(GENERALIZATION_TEACHERS), *_ONLY), _generalization_rows,
               seeds_field="generalization_seeds", first_seed=TEACHERS_FIRST_SEED, torch=True, lockstep=True,
               readings_field="generalization_readings", in_all=False, episodes=_generalization_episodes,
               teachers=_study_teachers(GENERALIZATION_TEACHERS, ("natural",)), takes_teacher=True),
)}
"""Every experiment, in the order they run: the paper's (``paper``) first, then the studies of ``--all``."""

PAPER = tuple(name for name, e in EXPERIMENTS.items() if e.paper)
"""The experiments of the default `python replicate.py`."""
