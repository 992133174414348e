"""Frozen configurations. Every default is the paper's value, or an assumption whose reason is given here
and in paper.md ("Assumptions")."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from curgen.world.gridworld import ADJACENT, DELTA, STATIC_SOURCES

# The two readings of the student's reward (paper.md, "Two readings of the student's reward").
READINGS: dict[str, float] = {"literal": 0.0, "goal-reward": 10.0}


def _check_unit_interval(name: str, value: float) -> None:
    if not (isinstance(value, int | float) and 0.0 <= value <= 1.0):
        raise ValueError(f"{name} = {value!r} is not allowed: it must lie in [0, 1]")


def _check_int(name: str, value, low: int, high: int | None = None, why: str = "") -> None:
    """One line naming the value and what is allowed unless ``value`` is an integer in low..high."""
    ok = isinstance(value, int | np.integer) and not isinstance(value, bool) and value >= low
    ok = ok and (high is None or value <= high)
    if not ok:
        allowed = ("a positive integer" if low == 1 and high is None else f"an integer >= {low}" if high is None
                   else f"an integer in {low}..{high}")
        raise ValueError(f"{name} = {value!r} is not allowed: it must be {allowed}{why}")


def _check_positive_int(name: str, value: int) -> None:
    _check_int(name, value, 1)


@dataclass(frozen=True)
class StudentConfig:
    """The tabular Sarsa(lambda) student (paper, section 4, "Gridworld Navigation")."""

    epsilon: float = 0.1
    """Exploration rate of the epsilon-greedy policy (paper)."""
    alpha: float = 0.1
    """Learning rate (paper)."""
    gamma: float = 1.0
    """Discount factor (paper)."""
    lam: float = 0.7
    """Eligibility-trace decay rate lambda (paper); replacing traces (assumption: the paper does not say)."""
    goal_reward: float = 0.0
    """Reward R added on reaching a task's goal, on top of -1 per step. Assumption: the paper never states the
    student's reward; 0 is the literal reading of "the reward given is the negative of the steps taken"."""
    max_steps: int = 200_000
    """Safety cap on student steps per task; a task stopped by it is recorded as capped (assumption)."""
    convergence_episodes: int = 5
    """Episodes averaged by the convergence test, Eq. 2 (paper: "averaged over the last 5 episodes")."""
    delta: tuple[int, int, int] = DELTA
    """Slack of Eq. 2 for same, adjacent and diagonal rooms (paper)."""
    trace_horizon: int = 64
    """Eligibility traces older than this many steps (weight lam**64 = 1e-10 at lam = 0.7) are dropped.
    Assumption for speed: the per-step update then touches at most 64 entries instead of all 400;
    tests/test_student.py shows the costs do not change measurably against a horizon of 2048."""

    def __post_init__(self) -> None:
        _check_unit_interval("epsilon", self.epsilon)
        _check_unit_interval("gamma", self.gamma)
        _check_unit_interval("lam", self.lam)
        if not (isinstance(self.alpha, int | float) and 0.0 < self.alpha <= 1.0):
            raise ValueError(f"alpha = {self.alpha!r} is not allowed: it must lie in (0, 1]")
        if not (isinstance(self.goal_reward, int | float) and math.isfinite(self.goal_reward)):
            raise ValueError(f"goal_reward = {self.goal_reward!r} is not allowed: it must be a finite number")
        _check_positive_int("max_steps", self.max_steps)
        _check_positive_int("convergence_episodes", self.convergence_episodes)
        _check_positive_int("trace_horizon", self.trace_horizon)
        if len(self.delta) != 3 or any(not isinstance(d, int) or d < 0 for d in self.delta):
            raise ValueError(f"delta = {self.delta!r} is not allowed: it must be three non-negative integers")


@dataclass(frozen=True)
class TeacherConfig:
    """The two-stream DQN teacher (paper, section 4, "Architecture and Learning Parameters"). The paper's
    parameter names are those of OpenAI Baselines' `deepq.learn`; what the paper does not list follows that
    function's defaults unless said otherwise."""

    hidden: int = 128
    """Units of every hidden layer (paper)."""
    lr: float = 5e-4
    """Adam learning rate (paper)."""
    buffer_size: int = 5000
    """Replay buffer capacity in transitions (paper)."""
    batch_size: int = 64
    """Minibatch size (paper)."""
    exploration_fraction: float = 0.05
    """Fraction of the planned steps over which epsilon decays linearly (paper)."""
    exploration_initial_eps: float = 1.0
    """Epsilon at step 0 (Baselines' deepq default)."""
    exploration_final_eps: float = 0.02
    """Epsilon after the decay (Baselines' deepq default)."""
    exploration_steps: int | None = None
    """If set, the decay lasts this many steps instead of exploration_fraction x planned steps (ablation)."""
    target_network_update_freq: int = 50
    """Steps between target-network syncs (paper)."""
    gamma: float = 1.0
    """Teacher discount (Baselines' deepq default): the CMDP cost is undiscounted."""
    learning_starts: int = 64
    """Steps before learning and syncs begin. Deviation: Baselines' default is 1000, but the extrapolation
    result comes after 200 episodes of at most 6 steps, so 1000 would leave the teacher almost untrained;
    64 is one batch."""
    train_freq: int = 1
    """Environment steps per gradient step (Baselines' deepq default)."""
    grad_norm_clipping: float = 10.0
    """Each parameter tensor's gradient is clipped to this norm (Baselines' deepq default)."""
    double_q: bool = True
    """Double Q-learning targets (Baselines' deepq default)."""
    mask_forced: bool = False
    """Act and bootstrap only over the allowed actions of a state (off: the paper does not mention it)."""
    time_aware: bool = False
    """Feed the number of sources used so far, divided by 5, to the task stream (off: not in the paper)."""
    goal_blind: bool = False
    """Zero the task stream's input (a baseline: a teacher that cannot see the target)."""

    def __post_init__(self) -> None:
        _check_positive_int("hidden", self.hidden)
        _check_positive_int("buffer_size", self.buffer_size)
        _check_positive_int("batch_size", self.batch_size)
        _check_positive_int("target_network_update_freq", self.target_network_update_freq)
        _check_positive_int("train_freq", self.train_freq)
        _check_unit_interval("exploration_fraction", self.exploration_fraction)
        _check_unit_interval("exploration_initial_eps", self.exploration_initial_eps)
        _check_unit_interval("exploration_final_eps", self.exploration_final_eps)
        _check_unit_interval("gamma", self.gamma)
        if self.exploration_steps is not None:
            _check_positive_int("exploration_steps", self.exploration_steps)
        if not (isinstance(self.learning_starts, int) and self.learning_starts >= 0):
            raise ValueError(f"learning_starts = {self.learning_starts!r} is not allowed: it must be >= 0")
        for name in ("lr", "grad_norm_clipping"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0 and math.isfinite(value)):
                raise ValueError(f"{name} = {value!r} is not allowed: it must be a positive number")


@dataclass(frozen=True)
class CMDPConfig:
    """The curriculum MDP (paper, section 4, "Action Space" and "Reward Function")."""

    max_sources: int = 5
    """Source tasks per curriculum before the target is forced (paper: "capped the number of actions the CMDP
    could take to 5, and trained on the target task thereafter")."""
    reward_scale: float = 1000.0
    """The teacher's reward is minus the student steps divided by this (assumption: keeps DQN's targets near
    unit scale; the paper gives the reward as "the negative of the steps taken")."""
    q_scale: float = 10.0
    """The student's Q-table is divided by this in the observation (assumption: fixed scale)."""
    coord_scale: float = 9.0
    """Task coordinates are divided by this in the observation (assumption: maps 0..9 to [0, 1])."""

    def __post_init__(self) -> None:
        _check_positive_int("max_sources", self.max_sources)
        for name in ("reward_scale", "q_scale", "coord_scale"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and value > 0 and math.isfinite(value)):
                raise ValueError(f"{name} = {value!r} is not allowed: it must be a positive number")


def sweep_reading(goal_reward: float) -> str:
    """Name of the reading with goal reward ``goal_reward`` in the reward-sensitivity sweep, e.g. 'R=5'."""
    return f"R={goal_reward:g}"


def goal_reward_of(reading: str) -> float:
    """The goal reward of a reading: a key of READINGS, or a sweep point's name 'R=<r>'."""
    if reading in READINGS:
        return READINGS[reading]
    if isinstance(reading, str) and reading.startswith("R="):
        try:
            value = float(reading[2:])
        except ValueError:
            value = math.nan
        if math.isfinite(value) and sweep_reading(value) == reading:
            return value
    raise ValueError(f"reading {reading!r} is unknown: choose from {list(READINGS)} or a sweep point 'R=<r>'")


MAX_SEED = 2**32 - 1
"""Largest seed of numba's generator (the student's)."""
N_SOURCES = len(STATIC_SOURCES) + 1
"""Source tasks a curriculum draws from: the static sources and the dynamic source."""
STAGE1_SEEDS = (0, 1, 2)
"""Study seeds of the search that select curricula (stage 1 and the beam search)."""
STAGE2_SEEDS = tuple(range(1000, 1030))
"""Study seeds of the search that measure the selected curricula (stage 2), a block far from the stage-1 seeds."""


def _check_seeds(name: str, seeds, at_least: int) -> None:
    ok = (isinstance(seeds, tuple) and len(seeds) >= at_least and len(set(seeds)) == len(seeds)
          and all(isinstance(s, int | np.integer) and not isinstance(s, bool) and 0 <= s <= MAX_SEED for s in seeds))
    if not ok:
        raise ValueError(f"{name} = {seeds!r} is not allowed: it must be a tuple of at least {at_least} distinct "
                         f"integers in 0..{MAX_SEED}")


@dataclass(frozen=True)
class SearchConfig:
    """Sizes of the `search` study (issue 12). Defaults are the issue's minimums; every size is an assumption of
    ours, the paper runs no such search."""

    tasks_per_relation: int = 48
    """Train tasks sampled per room relation (same, adjacent, diagonal), split evenly over its room pairs (the
    first pairs get any remainder): at 48, 12 per same-room pair, 6 per adjacent pair, 16 per diagonal pair."""
    test_tasks: int = 48
    """Test tasks (top-left to bottom-right) sampled."""
    stage1_seeds: tuple[int, ...] = STAGE1_SEEDS
    """Study seeds of stage 1 and of the beam search, which select curricula."""
    stage2_seeds: tuple[int, ...] = STAGE2_SEEDS
    """Study seeds of stage 2, which measure the selected curricula; disjoint from stage1_seeds, and at least 2
    (the per-task best is chosen on one half of them and measured on the other)."""
    max_sources: int = 3
    """Stage 1 runs every curriculum of at most this many sources: sum of 9**k for k = 0..max_sources."""
    top: int = 3
    """Each task's cheapest this many stage-1 curricula are measured in stage 2."""
    beam_tasks: int = 16
    """Tasks of the longer-curricula beam search per relation and of the test pair, a subset of the sample
    (0: no beam search)."""
    beam_width: int = 3
    """Curricula the beam keeps at each length."""
    long_max_sources: int = 5
    """The beam grows curricula up to this many sources (the CMDP's cap is 5)."""

    def __post_init__(self) -> None:
        _check_int("tasks_per_relation", self.tasks_per_relation, 2 * len(ADJACENT), 3 * 625,
                   " (at least one task per room pair; the 3 diagonal train pairs have 625 tasks each)")
        _check_int("test_tasks", self.test_tasks, 1, 625, " (there are 625 test tasks)")
        _check_seeds("stage1_seeds", self.stage1_seeds, 1)
        _check_seeds("stage2_seeds", self.stage2_seeds, 2)
        shared = sorted(set(self.stage1_seeds) & set(self.stage2_seeds))
        if shared:
            raise ValueError(f"stage2_seeds {shared} are also stage1_seeds: the seeds that measure must never "
                             f"have selected")
        _check_int("max_sources", self.max_sources, 1, 4, " (9**4 = 6561 curricula of 4 sources)")
        _check_int("top", self.top, 1, sum(N_SOURCES ** k for k in range(self.max_sources + 1)))
        _check_int("beam_tasks", self.beam_tasks, 0, min(self.tasks_per_relation, self.test_tasks),
                   " (a subset of every stratum of the sample)")
        _check_int("beam_width", self.beam_width, 1, N_SOURCES ** self.max_sources)
        _check_int("long_max_sources", self.long_max_sources, self.max_sources)

    @property
    def long_lengths(self) -> tuple[int, ...]:
        """Source counts of the beam's curricula: max_sources + 1 .. long_max_sources (empty without a beam)."""
        return tuple(range(self.max_sources + 1, self.long_max_sources + 1)) if self.beam_tasks else ()


QUICK_SEARCH = SearchConfig(tasks_per_relation=8, test_tasks=2, stage1_seeds=(0,), stage2_seeds=(1000, 1001),
                            max_sources=2, top=2, beam_tasks=1, beam_width=2, long_max_sources=3)
"""A tiny version of the study (seconds) for `--quick` and the tests."""


@dataclass(frozen=True)
class RunConfig:
    """What one `python replicate.py` computes. Defaults are the paper's budget where it gives one."""

    seeds: int = 10
    """Seeds 0..seeds-1 of every experiment (assumption: the paper does not say how many it ran)."""
    readings: tuple[str, ...] = tuple(READINGS)
    """Readings of the student's reward to run (see READINGS)."""
    baseline_stride: int = 1
    """The baseline runs every stride-th of the 9900 target tasks (1: all of them)."""
    interpolation_episodes: int = 2000
    """CMDP episodes of interpolation, one new target each (assumption: Figure 1(b)'s x-axis reaches 2000);
    the natural curriculum runs the same targets."""
    extrapolation_train_episodes: int = 200
    """CMDP episodes on the train set before the test phase (paper: "the first 200 CMDP episodes")."""
    extrapolation_test_episodes: int = 800
    """CMDP episodes on the test set (assumption: Figure 1(c)'s x-axis reaches 1000)."""
    zero_shot_tasks: int = 625
    """Test tasks (in id order) on which the frozen teacher builds zero-shot curricula (all 625)."""
    ablation_seeds: int = 5
    """Seeds 0..ablation_seeds-1 of the teacher ablation and its longer run (fewer than the main runs: six
    variants)."""
    long_episodes: int = 5000
    """CMDP episodes of the ablation's longer interpolation run of its best variant."""
    sensitivity_rewards: tuple[float, ...] = (0, 1, 2, 3, 5, 7, 10, 15, 20, 30)
    """Goal rewards R of the reward-sensitivity sweep of the natural and random curricula (every baseline task)."""
    sensitivity_teacher_rewards: tuple[float, ...] = (0, 5, 10, 20)
    """Goal rewards at which the sweep also runs the best teacher variant on interpolation."""
    sensitivity_seeds: int = 3
    """Seeds 0..sensitivity_seeds-1 of the reward-sensitivity sweep."""
    teachers_seeds: int = 10
    """Seeds 0..teachers_seeds-1 of the teachers from the literature (one seed of all four, one reading, takes
    about a minute on one core)."""
    student: StudentConfig = StudentConfig()
    """The student; its goal_reward is replaced by each reading's."""
    teacher: TeacherConfig = TeacherConfig()
    """The teacher."""
    cmdp: CMDPConfig = CMDPConfig()
    """The curriculum MDP."""
    search: SearchConfig = SearchConfig()
    """Sizes of the search study (curgen.studies.search)."""
    policy: str = "paper"
    """The teacher of interpolation and extrapolation: a name in `curgen.teachers.REGISTRY`, or FILE.py:FACTORY
    for a teacher of your own (README, "Add your own teacher")."""

    def __post_init__(self) -> None:
        for name in ("seeds", "baseline_stride", "interpolation_episodes", "extrapolation_train_episodes",
                     "extrapolation_test_episodes", "zero_shot_tasks", "ablation_seeds", "long_episodes",
                     "sensitivity_seeds", "teachers_seeds"):
            _check_positive_int(name, getattr(self, name))
        rewards = self.sensitivity_rewards
        if (not rewards or len(set(rewards)) != len(rewards)
                or not all(isinstance(r, int | float) and math.isfinite(r) for r in rewards)):
            raise ValueError(f"sensitivity_rewards = {rewards!r} is not allowed: it must be distinct finite numbers")
        stray = [r for r in self.sensitivity_teacher_rewards if r not in rewards]
        if stray:
            raise ValueError(f"sensitivity_teacher_rewards {stray!r} are not allowed: each must be one of "
                             f"sensitivity_rewards {list(rewards)!r}")
        if self.zero_shot_tasks > 625:
            raise ValueError(f"zero_shot_tasks = {self.zero_shot_tasks} is not allowed: there are 625 test tasks")
        if not (isinstance(self.policy, str) and self.policy):
            raise ValueError(f"policy = {self.policy!r} is not allowed: give a teacher's name or FILE.py:FACTORY")
        unknown = [r for r in self.readings if r not in READINGS]
        if unknown or not self.readings:
            raise ValueError(f"readings {list(self.readings)!r} are not allowed: choose from {list(READINGS)}")

    @property
    def sweep_readings(self) -> dict[str, float]:
        """Reading name -> goal reward of every point of the reward-sensitivity sweep."""
        return {sweep_reading(r): float(r) for r in self.sensitivity_rewards}

    def student_for(self, reading: str) -> StudentConfig:
        """The student under ``reading``: a key of READINGS or of `sweep_readings`."""
        goal_reward = READINGS.get(reading, self.sweep_readings.get(reading))
        if goal_reward is None:
            raise ValueError(f"reading {reading!r} is unknown: choose from {list(READINGS)} or the sweep's "
                             f"{list(self.sweep_readings)}")
        return replace(self.student, goal_reward=goal_reward)


QUICK = RunConfig(seeds=2, baseline_stride=99, interpolation_episodes=12, extrapolation_train_episodes=6,
                  extrapolation_test_episodes=6, zero_shot_tasks=6, ablation_seeds=1, long_episodes=15,
                  sensitivity_rewards=(0, 10), sensitivity_teacher_rewards=(0,), sensitivity_seeds=1,
                  teachers_seeds=1, search=QUICK_SEARCH)
"""A tiny budget for a smoke run (`--quick`)."""
