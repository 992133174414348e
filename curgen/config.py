"""Frozen configurations. Every default is the paper's value, or an assumption whose reason is given here
and in paper.md ("Assumptions")."""

from __future__ import annotations

import math
import types
import typing
from dataclasses import dataclass, fields, is_dataclass, replace

from curgen.checks import (
    check_bool,
    check_choice,
    check_int,
    check_names,
    check_number,
    check_seeds,
    check_str,
    check_tuple,
    check_unit_interval,
    is_int,
    is_number,
)
from curgen.world.gridworld import ADJACENT, DELTA, N_SOURCES, ROOM_PAIRS, TEST_PAIR
from curgen.world.rng import MAX_SEED

# The two readings of the student's reward (paper.md, "Two readings of the student's reward").
READINGS: dict[str, float] = {"literal": 0.0, "goal-reward": 10.0}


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
        for name in ("epsilon", "gamma", "lam"):
            check_unit_interval(name, getattr(self, name))
        check_number("alpha", self.alpha, 0.0, 1.0, low_open=True)
        check_number("goal_reward", self.goal_reward)
        for name in ("max_steps", "convergence_episodes", "trace_horizon"):
            check_int(name, getattr(self, name), 1)
        check_tuple("delta", self.delta, lambda d: is_int(d) and d >= 0, "non-negative integers", length=3,
                    why=" (same, adjacent and diagonal rooms)")


ARITHMETICS = ("torch", "fixed-order")
"""The values of `DQNNetworkConfig.arithmetic`."""


@dataclass(frozen=True)
class DQNNetworkConfig:
    """What the paper's two-stream DQN teacher (`TeacherConfig`) and the DQN with Monte-Carlo returns
    (`DQNMCConfig`) share: the network's width, its optimiser and its replay, at the paper's values."""

    hidden: int = 128
    """Units of every hidden layer (paper)."""
    lr: float = 5e-4
    """Adam learning rate (paper)."""
    buffer_size: int = 5000
    """Replay buffer capacity, in transitions (CMDP steps) (paper)."""
    batch_size: int = 64
    """Minibatch size (paper)."""
    grad_norm_clipping: float = 10.0
    """Each parameter tensor's gradient is clipped to this norm (Baselines' deepq default)."""
    arithmetic: str = "fixed-order"
    """How the network's floating-point arithmetic is computed: "fixed-order" (`curgen.teachers.fixed_order`:
    numba kernels whose every operation's order is the code's, the same network and update as torch's to a few
    float32 ulps) or "torch" (torch's kernels, MKL's matrix products). Why fixed-order: torch and MKL pick their
    kernels by the CPU they find, so a torch teacher run is byte-identical only on the CPU type that made it; a
    fixed-order one is byte-identical on every x86-64 CPU type (docs/engineering-notes.md)."""

    def __post_init__(self) -> None:
        for name in ("hidden", "buffer_size", "batch_size"):
            check_int(name, getattr(self, name), 1)
        for name in ("lr", "grad_norm_clipping"):
            check_number(name, getattr(self, name), 0.0, low_open=True)
        check_choice("arithmetic", self.arithmetic, ARITHMETICS)


@dataclass(frozen=True)
class TeacherConfig(DQNNetworkConfig):
    """The two-stream DQN teacher (paper, section 4, "Architecture and Learning Parameters"). The paper's
    parameter names are those of OpenAI Baselines' `deepq.learn`; what the paper does not list follows that
    function's defaults unless said otherwise. The network, optimiser and replay fields are `DQNNetworkConfig`'s."""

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
    double_q: bool = True
    """Double Q-learning targets (Baselines' deepq default)."""
    mask_forced: bool = False
    """Act and bootstrap only over the allowed actions of a state (off: the paper does not mention it)."""
    time_aware: bool = False
    """Feed the number of sources used so far, divided by 5, to the task stream (off: not in the paper)."""
    goal_blind: bool = False
    """Zero the task stream's input (a baseline: a teacher that cannot see the target)."""
    representation: str = "coordinates"
    """What the task stream is fed: the target's coordinates from the observation (paper), or another representation
    of the target (`curgen.teachers.representation`, the representation study's); one in the target's canonical
    frame puts the Q-table stream's input and the actions in that frame too (`curgen.teachers.shown`)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        check_str("representation", self.representation)
        for name in ("target_network_update_freq", "train_freq"):
            check_int(name, getattr(self, name), 1)
        for name in ("exploration_fraction", "exploration_initial_eps", "exploration_final_eps", "gamma"):
            check_unit_interval(name, getattr(self, name))
        if self.exploration_steps is not None:
            check_int("exploration_steps", self.exploration_steps, 1,
                      why=" or None (the decay then lasts exploration_fraction x planned steps)")
        check_int("learning_starts", self.learning_starts, 0)
        for name in ("double_q", "mask_forced", "time_aware", "goal_blind"):
            check_bool(name, getattr(self, name))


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
        check_int("max_sources", self.max_sources, 1)
        for name in ("reward_scale", "q_scale", "coord_scale"):
            check_number(name, getattr(self, name), 0.0, low_open=True)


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


STAGE1_SEEDS = (0, 1, 2)
"""Study seeds of the search that select curricula (stage 1 and the beam search)."""
STAGE2_SEEDS = tuple(range(1000, 1030))
"""Study seeds of the search that measure the selected curricula (stage 2), a block far from the stage-1 seeds."""


@dataclass(frozen=True)
class SearchConfig:
    """Sizes of the `search` study. Every size is an assumption of ours (the paper runs no such search); the
    defaults are the minimums the study was specified with (48 tasks per relation and 48 test tasks, every
    curriculum of at most 3 sources, 30 measuring seeds); README gives the run's time."""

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
    """The beam grows curricula up to this many sources (the CMDP's cap is 5), and so does the rooms-level beam
    behind the rooms-cap pick."""
    cap_beam_width: int = 3
    """Curricula the rooms-level beam keeps at each length (for every room pair, over the pair's sampled tasks
    and the stage-1 seeds)."""

    def __post_init__(self) -> None:
        check_int("tasks_per_relation", self.tasks_per_relation, 2 * len(ADJACENT), 3 * 625,
                  " (at least one task per room pair; the 3 diagonal train pairs have 625 tasks each)")
        check_int("test_tasks", self.test_tasks, 1, 625, " (there are 625 test tasks)")
        check_seeds("stage1_seeds", self.stage1_seeds, 1, MAX_SEED)
        check_seeds("stage2_seeds", self.stage2_seeds, 2, MAX_SEED)
        shared = sorted(set(self.stage1_seeds) & set(self.stage2_seeds))
        if shared:
            raise ValueError(f"stage2_seeds {shared} are also stage1_seeds: the seeds that measure must never "
                             f"have selected")
        check_int("max_sources", self.max_sources, 1, 4, " (9**4 = 6561 curricula of 4 sources)")
        check_int("top", self.top, 1, sum(N_SOURCES ** k for k in range(self.max_sources + 1)))
        check_int("beam_tasks", self.beam_tasks, 0, min(self.tasks_per_relation, self.test_tasks),
                  " (a subset of every stratum of the sample)")
        check_int("beam_width", self.beam_width, 1, N_SOURCES ** self.max_sources)
        check_int("long_max_sources", self.long_max_sources, self.max_sources)
        check_int("cap_beam_width", self.cap_beam_width, 1, N_SOURCES ** self.max_sources)

    @property
    def long_lengths(self) -> tuple[int, ...]:
        """Source counts of the beam's curricula: max_sources + 1 .. long_max_sources (empty without a beam)."""
        return tuple(range(self.max_sources + 1, self.long_max_sources + 1)) if self.beam_tasks else ()

    @property
    def cap_lengths(self) -> tuple[int, ...]:
        """Source counts the rooms-level beam grows: max_sources + 1 .. long_max_sources, with or without the
        per-task beam."""
        return tuple(range(self.max_sources + 1, self.long_max_sources + 1))


QUICK_SEARCH = SearchConfig(tasks_per_relation=8, test_tasks=2, stage1_seeds=(0,), stage2_seeds=(1000, 1001),
                            max_sources=2, top=2, beam_tasks=1, beam_width=2, long_max_sources=3, cap_beam_width=2)
"""A tiny version of the study (seconds) for `--quick` and the tests."""


# The teachers from the literature (curgen/teachers/{bandit,tscl,retrieval,dqn_mc}.py). Their defaults were
# tuned on seeds 100..104, the bandit's, TSCL's and the retrieval teacher's last rounds on 100..109 (dqn-mc's on
# 100..104 only), never the reported 0..19 (scripts/teachers-tuning.md).
# Each lives here rather than beside its teacher's module: RunConfig holds them all, and the configs sit below the
# teachers in the layers (curgen.catalog names the RunConfig field each teacher reads).


@dataclass(frozen=True)
class ThompsonConfig:
    """What the contextual bandit (`BanditConfig`) and the factored cost model (`FactoredConfig`) share: a Bayesian
    linear model of log target cost, its normal-inverse-gamma prior, and Thompson sampling over the curricula it
    scores. Each of the two sets its own ``max_length`` and ``pessimism``."""

    max_length: int = 5
    """Longest curriculum scored, in sources (5, the CMDP's cap)."""
    prior_precision: float = 1.0
    """Prior precision of the weights of the arm features (the bandit) or the relational features (the factored
    model), in units of 1 / sigma^2."""
    intercept_precision: float = 0.01
    """Prior precision of the intercepts and of the target's geometry, its distances included (nearly flat)."""
    exploration_scale: float = 1.0
    """Thompson scale at the first episode (1: exact posterior sampling)."""
    exploration_fraction: float = 0.5
    """Fraction of the planned episodes over which the Thompson scale falls linearly to 0 (tuned for the bandit:
    1000 of 2000 interpolation episodes beat 500, 700, 1500 and no decay)."""
    pessimism: float = 0.0
    """Posterior sd of a mean log target cost added in greedy choices."""
    noise_shape: float = 2.0
    """Shape a0 of the inverse-gamma prior on the noise variance of log target steps (each stage model's, in the
    factored model)."""
    noise_scale: float = 1.0
    """Scale b0 of that prior (prior mean of sigma^2: b0 / (a0 - 1) = 1)."""

    def __post_init__(self) -> None:
        check_int("max_length", self.max_length, 0, 5)
        check_unit_interval("exploration_fraction", self.exploration_fraction)
        for name in ("pessimism", "exploration_scale"):
            check_number(name, getattr(self, name), 0.0)
        for name in ("prior_precision", "intercept_precision", "noise_shape", "noise_scale"):
            check_number(name, getattr(self, name), 0.0, low_open=True)


@dataclass(frozen=True)
class BanditConfig(ThompsonConfig):
    """Hyperparameters of `curgen.teachers.bandit.CurriculumBandit`, chosen on tuning seeds 100..104 (three early
    settings on 2 of them), the last round on 100..109 (scripts/teachers-tuning.md), with the form handed the
    symmetries; the blind form reads them too. The model's prior and Thompson fields are `ThompsonConfig`'s."""

    max_length: int = 3
    """Longest curriculum among the arms, in sources (length 2 cannot express the 3-source curricula that
    diagonal targets need; 4 would make 7381 arms)."""
    pessimism: float = 3.0
    """Posterior sd of a mean log target cost added in greedy choices (tuned: 3 beat 0, 1 and 2)."""
    source_prior_mean: float = 0.3
    """Prior mean of each source's presence weight on log target steps (tuned: 0.3 beat 0, 0.6 and 1.0)."""
    pairs: bool = True
    """Include the 45 pair features (False: presence only, additive in log target cost)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        check_number("source_prior_mean", self.source_prior_mean)
        check_bool("pairs", self.pairs)


@dataclass(frozen=True)
class FactoredConfig(ThompsonConfig):
    """Hyperparameters of `curgen.teachers.factored.FactoredTeacher`, chosen on tuning seeds 100..104, zero-shot
    on the test pair included (scripts/teachers-tuning.md); the priors are the bandit's where the two models share
    a part (`ThompsonConfig`)."""

    max_length: int = 5
    """Longest curriculum searched, in sources (5, the CMDP's cap: 66,430 curricula)."""
    pessimism: float = 0.0
    """Posterior sd of a mean log target cost added in greedy choices, against the winner's curse over 66,430
    curricula (tuned: 0 beat 0.5, 1 and 3; the curricula share their features, so few are estimated alone)."""
    presence_precision: float = 100.0
    """Prior precision of the weights of each world source's presence in the target stage: they can only say what
    a source did for the room pairs seen, so they are held nearer 0 than the relational ones (tuned: 100 beat 1
    and 10)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        check_number("presence_precision", self.presence_precision, 0.0, low_open=True)


TSCL_VARIANTS = ("sampling", "window")
"""The two bandits of Matiisen et al.'s TSCL that `curgen.teachers.tscl.TSCLTeacher` implements."""


@dataclass(frozen=True)
class TSCLConfig:
    """Hyperparameters of `curgen.teachers.tscl.TSCLTeacher`, chosen on tuning seeds 100..109 (the first three
    settings on 100..104; scripts/teachers-tuning.md) with the form handed the symmetries and the model; the blind
    form reads them too."""

    variant: str = "sampling"
    """'sampling' (Matiisen's Sampling: one of each arm's last ``window`` rewards drawn, the largest played) or
    'window' (the arm of largest rate over its last ``window`` pulls); tuned: sampling beat window."""
    window: int = 10
    """Pulls of an arm, in a context, that its estimate uses (Matiisen's K; tuned: 10 against 20)."""
    epsilon: float = 0.02
    """Probability of a uniformly random source instead of the bandit's choice (both variants: one poor pull
    must not retire a source for good; tuned: 0.02 against 0.05)."""
    ridge: float = 100.0
    """Weight of the progress scale's prior on its slope, in squared log steps of its covariate (about that many
    pseudo-episodes one log step apart); the intercept is free (tuned: 100 against 10, with the model's proxy as
    the covariate; the blind form's covariate is the log distance from start to goal)."""
    prior_slope: float = 1.0
    """Prior mean of the progress scale's slope b (1: the target's cost proportional to the student's expected
    episode length on it, or in the blind form to its distance from start to goal, until the teacher's own
    episodes say otherwise; tuned: 1 against 0.5)."""
    room_context: bool = True
    """Keep arms' measurements per (relation, rooms the student has learned in) rather than per relation."""

    def __post_init__(self) -> None:
        check_choice("variant", self.variant, TSCL_VARIANTS)
        check_int("window", self.window, 1)
        check_unit_interval("epsilon", self.epsilon)
        check_number("ridge", self.ridge, 0.0, low_open=True)
        check_number("prior_slope", self.prior_slope, 0.0)
        check_bool("room_context", self.room_context)


@dataclass(frozen=True)
class RetrievalConfig:
    """Hyperparameters of `curgen.teachers.retrieval.RetrievalTeacher`, chosen on tuning seeds 100..109 (the
    first six settings on 100..104 or seed 100 alone; scripts/teachers-tuning.md) with the form handed the
    symmetries; the blind form reads them too."""

    k: int = 20
    """Nearest remembered targets a curriculum is retrieved from (AGAIN's k experts; tuned: 20 against 10
    and 40)."""
    prior_count: float = 1.0
    """Pseudo-entries at the neighbourhood's mean log cost added to each curriculum's mean (shrinkage; tuned:
    1 against 0.5 and 3)."""
    pessimism: float = 0.0
    """A curriculum's score is raised by pessimism x s / sqrt(entries + prior_count), s the sd of the k
    neighbours' log costs: one seldom run must look clearly better to be replayed (the winner's curse of
    taking the least of many noisy means). Tuned: 1 and 2 brought the literal ratio nearer 1 but cost
    goal-reward more, so 0."""
    max_length: int = 3
    """Most sources a mutation may leave in a curriculum."""
    explore_initial: float = 1.0
    """Mutation probability at the first episode."""
    explore_final: float = 0.05
    """Mutation probability after ``explore_episodes`` episodes (tuned: 0.05 beat 0.1 and 0.2)."""
    explore_episodes: int = 300
    """Episodes over which the mutation probability falls linearly (tuned: 300 beat 600 and 1000)."""

    def __post_init__(self) -> None:
        check_int("k", self.k, 1)
        for name in ("prior_count", "pessimism"):
            check_number(name, getattr(self, name), 0.0)
        check_int("max_length", self.max_length, 0, 5)
        for name in ("explore_initial", "explore_final"):
            check_unit_interval(name, getattr(self, name))
        check_int("explore_episodes", self.explore_episodes, 1)


@dataclass(frozen=True)
class DQNMCConfig(DQNNetworkConfig):
    """Hyperparameters of `curgen.teachers.dqn_mc.DQNMCTeacher` (chosen on tuning seeds 100..104 only, with the
    form handed the symmetries: scripts/teachers-tuning.md; the blind form reads them too); the paper's values where
    the paper's teacher has them, its network, optimiser and replay fields `DQNNetworkConfig`'s. The deviations
    named are those of curgen/teachers/dqn_mc.py's docstring."""

    updates_per_episode: int = 4
    """Gradient steps after each episode (deviation 5; the paper's DQN takes one per step, up to 6)."""
    exploration_episodes: int = 100
    """Episodes over which epsilon falls linearly from 1 to final_epsilon (deviation 6)."""
    final_epsilon: float = 0.02
    """Epsilon after the decay (Baselines' default, as the paper's teacher)."""

    def __post_init__(self) -> None:
        super().__post_init__()
        check_int("exploration_episodes", self.exploration_episodes, 1)
        check_int("updates_per_episode", self.updates_per_episode, 0)
        check_unit_interval("final_epsilon", self.final_epsilon)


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
    """Seeds of the teachers study: teachers_seeds of them from its first seed on
    (`curgen.studies.experiments.TEACHERS_FIRST_SEED`: seeds that no tuning decision saw)."""
    generalization_lengths: tuple[int, ...] = (200, 500, 1000, 2000)
    """Train-phase lengths, in CMDP episodes, after which the generalization study freezes each teacher (200:
    the paper's zero-shot test)."""
    generalization_seeds: int = 5
    """Seeds of the generalization study, from the teachers study's first seed on (5: ten would take twice its
    time, README)."""
    generalization_readings: tuple[str, ...] = ("goal-reward",)
    """Readings of the generalization study (the one under which learned teachers beat target-only zero-shot)."""
    representation_seeds: int = 10
    """Seeds of the representation study, from its first seed on
    (`curgen.studies.experiments.REPRESENTATION_FIRST_SEED`: seeds that no design decision saw)."""
    representation_readings: tuple[str, ...] = ("goal-reward",)
    """Readings of the representation study (the one under which curricula can pay at all)."""
    heldout_pair: tuple[int, int] | None = None
    """A train room pair (start room, goal room), held out of the train phase of extrapolation and zero-shot and
    frozen on in the test pair's place: how settings are validated without ever running the test pair. None: the
    paper's split, the test pair TL>BR."""
    student: StudentConfig = StudentConfig()
    """The student; its goal_reward is replaced by each reading's."""
    teacher: TeacherConfig = TeacherConfig()
    """The teacher."""
    cmdp: CMDPConfig = CMDPConfig()
    """The curriculum MDP."""
    search: SearchConfig = SearchConfig()
    """Sizes of the search study (curgen.studies.search)."""
    bandit: BanditConfig = BanditConfig()
    """The contextual bandit of the teachers study (`curgen.teachers.bandit`)."""
    tscl: TSCLConfig = TSCLConfig()
    """The TSCL teacher of the teachers study (`curgen.teachers.tscl`)."""
    retrieval: RetrievalConfig = RetrievalConfig()
    """The retrieval teacher of the teachers study (`curgen.teachers.retrieval`)."""
    dqn_mc: DQNMCConfig = DQNMCConfig()
    """The DQN with Monte-Carlo returns of the teachers study (`curgen.teachers.dqn_mc`)."""
    factored: FactoredConfig = FactoredConfig()
    """The factored cost model's teacher (`curgen.teachers.factored`)."""
    policy: str = "paper"
    """The teacher of interpolation and extrapolation: a name in `curgen.teachers.REGISTRY`, or FILE.py:FACTORY
    for a teacher of your own (README, "Add your own teacher")."""
    only_teacher: str | None = None
    """A teacher (as ``policy``) that the studies taking one (zero-shot, teachers, generalization:
    `curgen.studies.experiments.Experiment.takes_teacher`) run alone, on their own targets, seeds and paired
    student seeds, in the place of their built-in teachers and fixed curricula: its rows pair row for row with
    theirs. None: each runs its own teachers. ``--teacher`` sets it with ``policy``."""

    def __post_init__(self) -> None:
        for name in ("seeds", "baseline_stride", "interpolation_episodes", "extrapolation_train_episodes",
                     "extrapolation_test_episodes", "ablation_seeds", "long_episodes", "sensitivity_seeds",
                     "teachers_seeds", "generalization_seeds", "representation_seeds"):
            check_int(name, getattr(self, name), 1)
        if self.heldout_pair is not None:
            pairs = [pair for pair in ROOM_PAIRS if pair[0] != pair[1] and pair != TEST_PAIR]
            check_choice("heldout_pair", self.heldout_pair, pairs,
                         " (a pair of two rooms, 0..3 as TL, TR, BL, BR, other than the test pair (0, 3)) or None")
        check_int("zero_shot_tasks", self.zero_shot_tasks, 1, 625, " (there are 625 test tasks)")
        rewards = self.sensitivity_rewards
        check_tuple("sensitivity_rewards", rewards, is_number, "finite numbers", distinct=True)
        check_tuple("sensitivity_teacher_rewards", self.sensitivity_teacher_rewards, is_number, "finite numbers",
                    at_least=0)
        # Named in a list of their own: the teacher's points must be points of the sweep.
        stray = [r for r in self.sensitivity_teacher_rewards if r not in rewards]
        if stray:
            raise ValueError(f"sensitivity_teacher_rewards {stray!r} are not allowed: each must be one of "
                             f"sensitivity_rewards {list(rewards)!r}")
        check_str("policy", self.policy, " (a teacher's name or FILE.py:FACTORY)")
        if self.only_teacher is not None:
            check_str("only_teacher", self.only_teacher, " (a teacher's name, FILE.py:FACTORY or None)")
        check_names("readings", self.readings, READINGS)
        check_names("generalization_readings", self.generalization_readings, READINGS)
        check_names("representation_readings", self.representation_readings, READINGS)
        lengths = self.generalization_lengths
        check_tuple("generalization_lengths", lengths, lambda n: is_int(n) and n >= 1, "positive integers")
        if list(lengths) != sorted(set(lengths)):
            raise ValueError(f"generalization_lengths {lengths!r} are not allowed: they must increase")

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
                  teachers_seeds=1, generalization_lengths=(3, 6), generalization_seeds=1, representation_seeds=1,
                  search=QUICK_SEARCH)
"""A tiny budget for a smoke run (`--quick`)."""


# --------------------------------------------------------------------------------------------------------
# Setting one field of the config tree from text (`python replicate.py --set KEY=VALUE`)

SET_ELSEWHERE: dict[str, str] = {
    "student.goal_reward": "each reading sets it (--readings; the sensitivity study sweeps it)",
}
"""Dotted paths `override` refuses, and why: setting them would change nothing."""


class _Unparsable(Exception):
    """Text that is not a value of the field's type; the argument says what is allowed."""


def _parse(text: str, hint):
    """``text`` as a value of type ``hint``: int, float, bool, str, a tuple of them, or one of them | None."""
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if origin in (types.UnionType, typing.Union) and type(None) in args:
        (inner,) = [a for a in args if a is not type(None)]
        if text.strip().lower() == "none":
            return None
        try:
            return _parse(text, inner)
        except _Unparsable as error:
            raise _Unparsable(f"{error} or none") from None
    if origin is tuple:
        items = [item.strip() for item in text.split(",")] if text.strip() else []
        homogeneous = len(args) == 2 and args[1] is Ellipsis
        kinds = [args[0]] * len(items) if homogeneous else list(args)
        plural = {int: "integers", float: "numbers", bool: "true/false values", str: "names"}
        what = (f"comma-separated {plural.get(args[0], 'values')}" if homogeneous
                else f"{len(args)} comma-separated {plural.get(args[0], 'values')}")
        if len(kinds) != len(items):
            raise _Unparsable(what)
        try:
            return tuple(_parse(item, kind) for item, kind in zip(items, kinds, strict=True))
        except _Unparsable:
            raise _Unparsable(what) from None
    if hint is bool:
        if text.strip().lower() not in ("true", "false"):
            raise _Unparsable("true or false")
        return text.strip().lower() == "true"
    if hint is int:
        try:
            return int(text)
        except ValueError:
            raise _Unparsable("an integer") from None
    if hint is float:
        try:
            return float(text)
        except ValueError:
            raise _Unparsable("a number") from None
    if hint is str:
        return text
    raise _Unparsable(f"a value of a type the command line cannot write ({hint})")


def override(config, path: str, text: str):
    """``config`` (a `RunConfig`, or any config dataclass) with the field at the dotted ``path`` (e.g.
    'bandit.pessimism', 'student.alpha', 'seeds') set to ``text`` parsed by the field's declared type: an int,
    a float, a bool as 'true'/'false', a str as is, a tuple as comma-separated items ('' is the empty tuple),
    None as 'none' where the type allows it. Every config on the path is rebuilt with `dataclasses.replace`,
    so each one's own checks judge the new value.

    Raises ValueError, one line, for a key that names no field (naming the fields at that level), a key that
    names a group of fields rather than one, a path in SET_ELSEWHERE, or a value not allowed."""
    names = path.split(".")
    if path in SET_ELSEWHERE:
        raise ValueError(f"key {path!r} cannot be set: {SET_ELSEWHERE[path]}")
    return _override(config, names, 0, text)


def _override(config, names: list[str], depth: int, text: str):
    path, here = ".".join(names), ".".join(names[:depth])
    declared = {f.name: f for f in fields(config)}
    name = names[depth]
    if name not in declared:
        level = f"{here} has" if here else "the run config has"
        raise ValueError(f"key {path!r} is unknown: {level} the fields {', '.join(declared)}")
    value = getattr(config, name)
    full = ".".join(names[:depth + 1])
    if depth + 1 < len(names):
        if not is_dataclass(value):
            raise ValueError(f"key {path!r} is unknown: {full} is a single setting and has no fields")
        return replace(config, **{name: _override(value, names, depth + 1, text)})
    if is_dataclass(value):
        raise ValueError(f"key {path!r} is a group of settings, not one: give one of "
                         f"{', '.join(f'{full}.{f.name}' for f in fields(value))}")
    try:
        parsed = _parse(text, typing.get_type_hints(type(config))[name])
    except _Unparsable as error:
        raise ValueError(f"{full} = {text!r} is not allowed: it must be {error}") from None
    try:
        return replace(config, **{name: parsed})
    except ValueError as error:
        # The config's own check names the field as it knows it; name it by its whole path.
        message = str(error)
        raise ValueError(f"{here}.{message}" if here and message.startswith(f"{name} = ") else message) from None
