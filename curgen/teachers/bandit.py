"""A contextual bandit over whole curricula: Thompson sampling with a Bayesian linear model of what a
curriculum does to its target's cost, conditioned on the target.

An arm is a whole curriculum: a sequence of at most ``max_length`` sources (any of the 9, repeats allowed),
then the target; with the default of 3 that is 1 + 9 + 81 + 729 = 820 arms, the empty one being target-only.
At the start of each CMDP episode the bandit picks one arm for the episode's target and plays it; at the end
it learns from what the curriculum cost: every student step of its sources and of its target (the CMDP
cost), each step's count read from the step's ``info["steps"]``.

Features it uses. Two forms (`curgen.teachers.FORMS`). Blind (``curriculum-bandit``): the context is the
target's (start room, goal room) (16 contexts) and an arm is a sequence of world sources. Handed the square's
symmetries (``curriculum-bandit+symmetry``): the context is the target's room relation (same, adjacent,
diagonal) in the target's canonical frame (`curgen.teachers.frame`: the world's symmetry that carries the
start room to TL), so an arm is a sequence of *canonical* sources, mapped back to the world for each target,
and the targets alike up to symmetry share one model. Both take log ||start - goal||_1 of the target as a
covariate, learn from the steps the CMDP reports, and never read the student's Q-table.

The model, per context, predicts a curriculum's expected total cost as two parts:

- the target's steps: log(target steps) = w . phi + noise, noise ~ N(0, sigma^2), with phi = [1, log
  distance, presence of each of the 9 sources (9), presence of each unordered pair of sources in the arm, a
  source twice counting as the pair (i, i) (45)]; the pairs let the model learn that two sources together do
  what neither does alone (one source leading into the room of the next). Normal-inverse-gamma prior:
  sigma^2 ~ InvGamma(noise_shape, noise_scale), w | sigma^2 ~ N(m0, sigma^2 diag(1 / precision)), the
  precision ``intercept_precision`` for the first two weights and ``prior_precision`` for the arm features,
  m0 = ``source_prior_mean`` for the 9 presence weights (a source is presumed to make the target dearer until
  the data say otherwise) and 0 elsewhere. Conjugate updates: the posterior after n curricula is exact
  (`nig_posterior`).
- the sources' steps: the mean steps of each (source, first or repeated in the curriculum), counted per
  context, shrunk by one pseudo-count to the context's mean source steps (`expected_source_steps`).

An arm's predicted cost is its mean source steps + exp(w . phi + sigma^2 / 2), the mean of a lognormal
target cost: the bandit minimises the CMDP's expected cost, not a log of it.

Choosing. Thompson sampling: draw sigma^2 and w from the posterior (the draw's deviation from the mean scaled
by the *Thompson scale*), play the arm of least predicted cost. The Thompson scale falls linearly from
``exploration_scale`` to 0 over the first ``exploration_fraction`` of the run's planned episodes; at 0, and
whenever the bandit acts without exploration (the frozen zero-shot test), it plays the arm of least cost
under the posterior mean with the target's log cost raised by ``pessimism`` posterior sd of its mean: with
820 noisy estimates the least is biased low (the winner's curse), and the penalty asks an arm seldom played
to look clearly better before it replaces one played often.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from curgen.config import BanditConfig, RunConfig
from curgen.seeding import TEACHER_KEYS
from curgen.teachers import frame, linalg
from curgen.teachers.base import InCanonicalFrame, check_max_length, check_planned
from curgen.world import gridworld as gw
from curgen.world.gridworld import N_SOURCES, TARGET

SEED_KEY = TEACHER_KEYS["curriculum-bandit"]
"""Spawn key of the bandit's generator under the run seed (distinct from curgen.seeding's keys)."""
CANDIDATES = 32
"""Arms of least predicted cost among which a pessimistic greedy choice is made (the penalty is computed for
these alone, to save time)."""


PAIRS = tuple(itertools.combinations_with_replacement(range(N_SOURCES), 2))


def arm_features(sources, pairs: bool = True) -> np.ndarray:
    """Features of a curriculum given as its sources (CMDP actions 0..8, in order), float64 (9,) or (54,)
    with pairs: presence of each source, then presence of each pair (i <= j) of PAIRS."""
    counts = np.bincount(np.asarray(sources, dtype=np.int64), minlength=N_SOURCES)[:N_SOURCES]
    present = (counts > 0).astype(np.float64)
    if not pairs:
        return present
    both = np.array([counts[i] >= 2 if i == j else counts[i] > 0 and counts[j] > 0 for i, j in PAIRS],
                    dtype=np.float64)
    return np.concatenate([present, both])


SOURCE_KINDS = tuple((source, repeat) for repeat in (False, True) for source in range(N_SOURCES))
"""A source step's kind for the source-steps model: (source, whether it was already played in the curriculum)."""


def source_kinds(sources, length: int) -> list[int]:
    """Index in SOURCE_KINDS of each source of a curriculum, padded to ``length`` with len(SOURCE_KINDS) (no
    source, no cost)."""
    kinds = [source + N_SOURCES * (source in sources[:k]) for k, source in enumerate(sources)]
    return kinds + [len(SOURCE_KINDS)] * (length - len(kinds))


def all_arms(max_length: int) -> list[tuple[int, ...]]:
    """Every curriculum of at most ``max_length`` sources, shortest first: 1 + 9 + 81 + ... arms."""
    return [arm for n in range(max_length + 1) for arm in itertools.product(range(N_SOURCES), repeat=n)]


@dataclass
class NIGStats:
    """Sufficient statistics of Bayesian linear regression: X^T X (d, d), X^T y (d,), y^T y and n."""

    xtx: np.ndarray
    xty: np.ndarray
    yty: float = 0.0
    n: int = 0

    @classmethod
    def empty(cls, d: int) -> NIGStats:
        return cls(np.zeros((d, d)), np.zeros(d))

    def add(self, x: np.ndarray, y: float) -> None:
        self.xtx += np.outer(x, x)
        self.xty += x * y
        self.yty += y * y
        self.n += 1


@dataclass(frozen=True)
class NIGPosterior:
    """w | sigma^2 ~ N(mean, sigma^2 precision^-1), sigma^2 ~ InvGamma(shape, scale)."""

    mean: np.ndarray
    precision: np.ndarray
    shape: float
    scale: float
    chol: np.ndarray = field(repr=False)
    """Lower Cholesky factor of ``precision``."""


def nig_posterior(stats: NIGStats, prior_mean: np.ndarray, prior_precision: np.ndarray, a0: float, b0: float
                  ) -> NIGPosterior:
    """The normal-inverse-gamma posterior after the data summarised by ``stats``, for the prior
    w | sigma^2 ~ N(m0, sigma^2 diag(p0)^-1), sigma^2 ~ InvGamma(a0, b0), with m0 = ``prior_mean`` (d,) and
    p0 = ``prior_precision`` (d,): precision = diag(p0) + X^T X, mean = precision^-1 (p0 m0 + X^T y),
    shape = a0 + n / 2, scale = b0 + (y^T y + m0^T diag(p0) m0 - mean^T precision mean) / 2."""
    precision = np.diag(prior_precision) + stats.xtx
    chol = linalg.cholesky(precision)
    mean = linalg.solve_upper_transposed(chol, linalg.solve_lower(chol, prior_precision * prior_mean + stats.xty))
    residual = stats.yty + float(prior_mean @ (prior_precision * prior_mean)) - float(mean @ precision @ mean)
    return NIGPosterior(mean, precision, a0 + 0.5 * stats.n, b0 + 0.5 * max(residual, 0.0), chol)


def thompson_scale(config, episodes: int, planned_episodes: int) -> float:
    """The scale of a Thompson draw after ``episodes`` learned from: ``config.exploration_scale`` falling linearly
    to 0 over ``config.exploration_fraction`` x ``planned_episodes`` (the bandit's and the factored teacher's)."""
    span = config.exploration_fraction * planned_episodes
    if span <= 0:
        return 0.0
    return config.exploration_scale * max(0.0, 1.0 - episodes / span)


def thompson_draw(post: NIGPosterior, rng: np.random.Generator, scale: float) -> tuple[np.ndarray, float]:
    """(weights, sigma^2) drawn from ``post``: sigma^2 from its inverse gamma, then the weights' deviation from the
    mean, drawn given sigma^2, scaled by ``scale`` (two draws of ``rng``: a gamma, then d standard normals)."""
    sigma2 = post.scale / rng.gamma(post.shape)
    z = rng.standard_normal(len(post.mean))
    return post.mean + scale * math.sqrt(sigma2) * linalg.solve_upper_transposed(post.chol, z), sigma2


def expected_noise(post: NIGPosterior) -> float:
    """E[sigma^2] under ``post``, scale / (shape - 1), its shape floored at 2 so the prior's mean stays finite."""
    return post.scale / max(post.shape - 1.0, 1.0)


class CurriculumBandit(InCanonicalFrame):
    """Thompson sampling over whole curricula (see the module docstring). ``planned_episodes``: the episodes
    the run plans (the Thompson scale's schedule); ``seed``: the run seed, the generator being
    `numpy.random.SeedSequence(seed, spawn_key=SEED_KEY)`'s.

    State, learned only while ``learning``: per context, the target model's statistics (``stats``, `NIGStats`)
    and the source steps' sums and counts (``source_steps``, (18, 2)); ``episodes`` learned from. Per episode:
    the arm chosen at its first step (``plan``, world actions) and the steps so far. ``symmetry``: whether it
    is handed the square's symmetries (contexts are relations and arms canonical; else room pairs and world
    sources)."""

    label = "curriculum-bandit"

    def __init__(self, config: BanditConfig, planned_episodes: int, seed: int, symmetry: bool = False) -> None:
        self.config = config
        self.symmetry = symmetry
        self.planned_episodes = planned_episodes
        self.rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=SEED_KEY))
        self.arms = all_arms(config.max_length)
        self.arm_x = np.array([arm_features(a, config.pairs) for a in self.arms])
        n_arm = self.arm_x.shape[1]
        self.dim = 2 + n_arm
        self.prior = np.concatenate([np.full(2, config.intercept_precision), np.full(n_arm, config.prior_precision)])
        self.prior_mean = np.zeros(self.dim)
        self.prior_mean[2:2 + N_SOURCES] = config.source_prior_mean
        self.arm_kinds = np.array([source_kinds(a, config.max_length) for a in self.arms], dtype=np.int64)
        self.stats: dict[int, NIGStats] = {}
        self.source_steps: dict[int, np.ndarray] = {}
        self.episodes = 0
        self.learning = True
        self.plan: list[int] = []
        self.sources: list[int] = []
        self.source_costs: list[int] = []

    @property
    def epsilon(self) -> float:
        """0.0: Thompson sampling explores by drawing from its posterior, never by a uniform action."""
        return 0.0

    @property
    def thompson_scale(self) -> float:
        """The scale of the next episode's Thompson draw (`thompson_scale`)."""
        return thompson_scale(self.config, self.episodes, self.planned_episodes)

    def context(self, task: int) -> int:
        """Index of target ``task``'s context: its relation (with ``symmetry``) or 4 x start room + goal room."""
        if self.symmetry:
            return frame.relation_of(task)
        start, goal = gw.TASKS[task]
        return int(4 * gw.ROOM_OF[start] + gw.ROOM_OF[goal])



    @staticmethod
    def covariates(task: int) -> np.ndarray:
        """[1, log ||start - goal||_1] of target ``task``."""
        start, goal = gw.TASKS[task]
        return np.array([1.0, math.log(gw.manhattan(int(start), int(goal)))])

    def posterior(self, context: int) -> NIGPosterior:
        """The target model's posterior in ``context`` (the prior before its first episode)."""
        stats = self.stats.get(context) or NIGStats.empty(self.dim)
        return nig_posterior(stats, self.prior_mean, self.prior, self.config.noise_shape, self.config.noise_scale)

    def predicted(self, task: int, weights: np.ndarray) -> np.ndarray:
        """Predicted log target steps of every arm for target ``task`` under ``weights``, float64 (n_arms,)."""
        return self.covariates(task) @ weights[:2] + self.arm_x @ weights[2:]

    def expected_source_steps(self, context: int) -> np.ndarray:
        """Mean source steps of every arm in ``context``, float64 (n_arms,): the sum over its sources of the
        mean steps of that (source, first or repeated) in this context, each mean shrunk by one pseudo-count
        to the context's mean over all its source steps (0 before any)."""
        table = self.source_steps.get(context)
        if table is None:
            return np.zeros(len(self.arms))
        total, count = table[:, 0].sum(), table[:, 1].sum()
        prior = total / count if count else 0.0
        means = np.append((table[:, 0] + prior) / (table[:, 1] + 1.0), 0.0)
        return means[self.arm_kinds].sum(axis=1)

    def costs(self, context: int, log_target: np.ndarray, sigma2: float, arms: np.ndarray | None = None
              ) -> np.ndarray:
        """Predicted total cost in student steps of every arm (or of the indices ``arms``), given their log
        target predictions: mean source steps + exp(log target + sigma^2 / 2)."""
        sources = self.expected_source_steps(context)
        return (sources if arms is None else sources[arms]) + np.exp(log_target + 0.5 * sigma2)

    def mean_sd(self, task: int, post: NIGPosterior, arms: np.ndarray) -> np.ndarray:
        """Posterior sd of the mean log target steps of arms ``arms`` (indices) for target ``task``, float64
        (n,): sqrt(E[sigma^2] x' precision^-1 x), E[sigma^2] = scale / (shape - 1)."""
        x = np.concatenate([np.broadcast_to(self.covariates(task), (len(arms), 2)), self.arm_x[arms]], axis=1)
        v = linalg.solve_lower(post.chol, np.ascontiguousarray(x.T))
        return np.sqrt(post.scale / max(post.shape - 1.0, 1e-9) * np.einsum("ij,ij->j", v, v))

    def choose(self, task: int, explore: bool) -> tuple[int, ...]:
        """The arm (own-frame sources) for target ``task``: least predicted cost under a Thompson draw, or,
        without exploration or at a Thompson scale of 0, under the posterior mean with ``pessimism`` (ties: the
        first arm, the shortest)."""
        context = self.context(task)
        post = self.posterior(context)
        scale = self.thompson_scale
        if explore and scale > 0:
            weights, sigma2 = thompson_draw(post, self.rng, scale)
            return self.arms[int(np.argmin(self.costs(context, self.predicted(task, weights), sigma2)))]
        sigma2 = expected_noise(post)
        log_target = self.predicted(task, post.mean)
        if self.config.pessimism == 0:
            return self.arms[int(np.argmin(self.costs(context, log_target, sigma2)))]
        candidates = np.sort(np.argsort(self.costs(context, log_target, sigma2), kind="stable")[:CANDIDATES])
        penalised = log_target[candidates] + self.config.pessimism * self.mean_sd(task, post, candidates)
        return self.arms[int(candidates[np.argmin(self.costs(context, penalised, sigma2, candidates))])]

    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        task, k = int(info["target"]), int(info["n_sources"])
        if k == 0:
            self.plan = [self.to_world(task, a) for a in self.choose(task, explore)] + [TARGET]
            self.sources, self.source_costs = [], []
        return self.plan[min(k, len(self.plan) - 1)]

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """A source step: keep its source and steps. The target step: add (phi, log target steps) to the
        context's target model and each source step to its source-steps table. Returns the log target steps
        learned from at the end, else None."""
        if not self.learning:
            return None
        task = int(info["target"])
        steps = int(next_info["steps"])
        if not done:
            self.sources.append(self.to_own(task, int(action)))
            self.source_costs.append(steps)
            return None
        context = self.context(task)
        x = np.concatenate([self.covariates(task), arm_features(self.sources, self.config.pairs)])
        y = math.log(max(steps, 1))
        self.stats.setdefault(context, NIGStats.empty(self.dim)).add(x, y)
        table = self.source_steps.setdefault(context, np.zeros((len(SOURCE_KINDS), 2)))
        for kind, cost in zip(source_kinds(self.sources, len(self.sources)), self.source_costs, strict=True):
            table[kind] += (cost, 1.0)
        self.episodes += 1
        return y


def make(config: RunConfig, planned_episodes: int, seed: int, symmetry: bool = False) -> CurriculumBandit:
    """A fresh `CurriculumBandit` with the hyperparameters ``config.bandit``, for a run of ``planned_episodes``
    episodes with run seed ``seed``, handed the square's symmetries if ``symmetry`` (else the blind form,
    ``curriculum-bandit``)."""
    check_max_length(config.bandit.max_length, config.cmdp.max_sources)
    check_planned(planned_episodes)
    return CurriculumBandit(config.bandit, planned_episodes, seed, symmetry)
