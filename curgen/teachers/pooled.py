"""The curriculum bandit's learner made to generalize across targets: one pooled model of what a curriculum does to
its target's cost, whose covariates are a representation of the target.

The representation study crosses learners with representations (`curgen.teachers.representation`) to find whether
the learner or the representation makes a curriculum carry to an unseen room pair. This is its Bayesian learner.
`curgen.teachers.bandit.CurriculumBandit` keeps one model per context (a room pair, or a room relation in the
canonical frame), so a room pair it never trained on has only its prior; here every target shares one model, and
what sets two targets apart is their vector r = `representation.vector(name, task)` (float32 (dim,)), which is all
the teacher sees of a target: the arms, the Thompson schedule, the greedy choice with ``pessimism`` and the
episode's bookkeeping are the bandit's (this class is one, with the per-context models replaced).

The model predicts a curriculum's expected total cost as the bandit's does, in two parts:

- the target's steps: log(target steps) = w . (phi(arm) (x) psi(r)) + noise, noise ~ N(0, sigma^2), with
  phi(arm) = [1, presence of each of the 9 sources] (10,) and psi(r) = [1, r - mean r] (1 + dim,), the mean taken
  over all 9900 targets' vectors (a constant of the representation, no cost in it): 10 (1 + dim) weights, 50 for
  the coordinates, 240 for the map's 23 features. The Kronecker product lets what each source does depend on the
  target, linearly in r; the bandit's 45 pair features are left out (``BanditConfig.pairs`` is not read), for their
  product with r would be ten times as wide. Centring r makes the [1]-weights of each block what they mean at the
  average target, so the prior on them (below) is said there and not at r = 0, a corner of the square, and keeps
  them from trading off against the r-weights. The bandit's normal-inverse-gamma
  prior (`ThompsonConfig`): m0 = ``source_prior_mean`` on each presence x [1] weight (a source presumed to make the
  target dearer until the data say otherwise), 0 elsewhere; precision ``intercept_precision`` on the [1] x psi
  block (the target-only cost and how it varies with r, nearly flat) and ``prior_precision`` on every presence x
  psi weight. Conjugate updates (`bandit.nig_posterior`), one posterior for all targets, computed once per
  learned episode.
- the sources' steps: the mean steps of each (source, first or repeated in the curriculum), pooled over every
  target, shrunk by one pseudo-count to the mean of all source steps, as the bandit's per context; except the
  dynamic source, whose goal is the target's goal (what the protocol says of it) and whose cost therefore depends
  on the target: its steps, first or repeated, are a linear model in psi(r), the posterior mean of a Bayesian
  regression with one pseudo-count per weight around [that overall mean, 0, ..., 0] (with no r it is the same
  shrunk mean). A static source's cells are the same for every target, and a fresh student starts every episode,
  so its steps owe nothing to the target.

An arm's predicted cost is its mean source steps + exp(w . x + sigma^2 / 2), and the choice is the bandit's
(`CurriculumBandit.choose`): a Thompson draw at each episode's start while the Thompson scale is above 0, else the
posterior mean with the target's log cost raised by ``pessimism`` posterior sd of its mean.

What it reads. A blind representation (``coordinates``, ``rooms``, ``geometry``) makes a blind teacher: r, the
sources' rooms and the steps the CMDP reports. ``map`` hands it the map through r alone. ``frame`` hands it the
symmetries: it then works in the target's canonical frame (`InCanonicalFrame`, ``symmetry`` True): its arms are
canonical sources, mapped to the world's for the target when played and back when learned from, so a target and
its images, which share r, are given one canonical curriculum. Targets whose vectors are equal are one to it: its
`context` of a target is the first target with the same vector.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from curgen.config import BanditConfig, RunConfig
from curgen.seeding import TEACHER_KEYS
from curgen.teachers import linalg
from curgen.teachers.bandit import (
    SOURCE_KINDS,
    CurriculumBandit,
    NIGPosterior,
    NIGStats,
    arm_features,
    expected_noise,
    nig_posterior,
    source_kinds,
)
from curgen.teachers.base import check_max_length, check_planned
from curgen.teachers.representation import REPRESENTATIONS, check_name, vector, vectors
from curgen.world.gridworld import DYNAMIC, N_SOURCES

SEED_KEY = TEACHER_KEYS["pooled"]
"""Spawn key of the teacher's generator under the run seed."""
ARM_WIDTH = 1 + N_SOURCES
"""Width of phi(arm): 1, then the presence of each source."""
DYNAMIC_KINDS = (SOURCE_KINDS.index((DYNAMIC, False)), SOURCE_KINDS.index((DYNAMIC, True)))
"""Indices in SOURCE_KINDS of the dynamic source, first and repeated: the kinds whose steps depend on the target."""


def arm_phi(sources) -> np.ndarray:
    """phi of a curriculum given as its sources (own-frame actions 0..8): [1, presence of each source], float64
    (10,)."""
    return np.concatenate([[1.0], arm_features(sources, pairs=False)])


def kronecker_rows(phi: np.ndarray, psi: np.ndarray) -> np.ndarray:
    """Rows phi_k (x) psi of the target model, float64 (n, 10 len(psi)), for ``phi`` (n, 10): entry i len(psi) + j
    of a row is phi_k[i] psi[j]."""
    return (phi[:, :, None] * psi[None, None, :]).reshape(len(phi), -1)


def source_means(table: np.ndarray, dynamic: list[NIGStats], psi: np.ndarray) -> np.ndarray:
    """Predicted steps of each source kind for a target with covariates ``psi``, float64 (19,), the last 0 (no
    source): the mean of each kind's steps in ``table`` ((18, 2): steps, count), shrunk by one pseudo-count to the
    mean of all (0 before any); for the dynamic kinds, psi . the posterior mean of their regressions ``dynamic``
    (X^T X over psi, X^T y over steps) under a prior of one pseudo-count per weight around [that mean, 0, ...]."""
    total, count = table.sum(axis=0)
    overall = total / count if count else 0.0
    means = np.append((table[:, 0] + overall) / (table[:, 1] + 1.0), 0.0)
    prior_mean = np.zeros(len(psi))
    prior_mean[0] = overall
    for kind, stats in zip(DYNAMIC_KINDS, dynamic, strict=True):
        means[kind] = psi @ nig_posterior(stats, prior_mean, np.ones(len(psi)), 1.0, 1.0).mean
    return means


class PooledBandit(CurriculumBandit):
    """The curriculum bandit with one pooled model over targets seen through ``representation`` (see the module
    docstring). ``planned_episodes``: the episodes the run plans (the Thompson scale's schedule); ``seed``: the run
    seed, the generator being `numpy.random.SeedSequence(seed, spawn_key=SEED_KEY)`'s.

    State, learned only while ``learning``: the target model's statistics (``stats``, one `NIGStats` of width
    10 (1 + dim)), the source steps' sums and counts (``source_steps``, (18, 2)) and the dynamic source's
    regressions on psi (``dynamic_stats``, first and repeated); ``episodes`` learned from. The per-episode state
    (``plan``, ``sources``, ``source_costs``) and the arms (``arms``, ``arm_kinds``) are the bandit's; ``arm_x`` is
    phi of every arm, float64 (n_arms, 10)."""

    label = "pooled"

    def __init__(self, config: BanditConfig, planned_episodes: int, seed: int,
                 representation: str = "coordinates") -> None:
        shown = REPRESENTATIONS[representation]
        # The bandit's arms, Thompson schedule and episode state; its generator and per-context models replaced.
        super().__init__(config, planned_episodes, seed, symmetry=shown.in_frame)
        self.representation = representation
        self.rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=SEED_KEY))
        table = vectors(representation)
        self.centre = table.astype(np.float64).mean(axis=0)
        _, first, inverse = np.unique(table, axis=0, return_index=True, return_inverse=True)
        self.contexts = first[inverse.reshape(-1)]
        width = 1 + shown.dim
        self.arm_x = np.array([arm_phi(a) for a in self.arms])
        self.dim = ARM_WIDTH * width
        self.prior = np.full(self.dim, config.prior_precision)
        self.prior[:width] = config.intercept_precision
        self.prior_mean = np.zeros(self.dim)
        self.prior_mean[width::width] = config.source_prior_mean
        self.stats = NIGStats.empty(self.dim)
        self.source_steps = np.zeros((len(SOURCE_KINDS), 2))
        self.dynamic_stats = [NIGStats.empty(width) for _ in DYNAMIC_KINDS]
        self._posterior: NIGPosterior | None = None

    def context(self, task: int) -> int:
        """The first target whose vector equals target ``task``'s: the targets the representation cannot tell apart
        are one to the teacher (with ``frame``, a target and its images)."""
        return int(self.contexts[task])

    def covariates(self, task: int) -> np.ndarray:
        """psi of target ``task``: [1, r - mean r], float64 (1 + dim,)."""
        return np.concatenate([[1.0], vector(self.representation, task) - self.centre])

    def features(self, task: int, sources) -> np.ndarray:
        """The target model's row of curriculum ``sources`` (own-frame actions) on target ``task``: phi (x) psi,
        float64 (10 (1 + dim),)."""
        return np.kron(arm_phi(sources), self.covariates(task))

    def posterior(self, context: int) -> NIGPosterior:
        """The pooled target model's posterior, the same for every context (the prior before the first episode)."""
        if self._posterior is None:
            self._posterior = nig_posterior(self.stats, self.prior_mean, self.prior, self.config.noise_shape,
                                            self.config.noise_scale)
        return self._posterior

    def predicted(self, task: int, weights: np.ndarray) -> np.ndarray:
        """Predicted log target steps of every arm for target ``task`` under ``weights``, float64 (n_arms,):
        phi(arm) . (W psi), W = ``weights`` as (10, 1 + dim)."""
        return self.arm_x @ (weights.reshape(ARM_WIDTH, -1) @ self.covariates(task))

    def expected_source_steps(self, context: int) -> np.ndarray:
        """Mean source steps of every arm on the targets of ``context``, float64 (n_arms,): the sum over its
        sources of their kinds' `source_means`."""
        means = source_means(self.source_steps, self.dynamic_stats, self.covariates(context))
        return means[self.arm_kinds].sum(axis=1)

    def mean_sd(self, task: int, post: NIGPosterior, arms: np.ndarray) -> np.ndarray:
        """Posterior sd of the mean log target steps of arms ``arms`` (indices) for target ``task``, float64
        (n,): sqrt(E[sigma^2] x' precision^-1 x) (`bandit.expected_noise`)."""
        x = kronecker_rows(self.arm_x[arms], self.covariates(task))
        v = linalg.solve_lower(post.chol, np.ascontiguousarray(x.T))
        return np.sqrt(expected_noise(post) * np.einsum("ij,ij->j", v, v))

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """A source step: kept (the bandit's). The target step: add (phi (x) psi, log target steps) to the pooled
        model, each source step to the source-steps table and each dynamic one, with psi, to its regression.
        Returns the log target steps learned from at the end, else None."""
        if not (self.learning and done):
            return super().observe(obs, info, action, reward, next_obs, next_info, done)
        task = int(info["target"])
        psi = self.covariates(task)
        y = math.log(max(int(next_info["steps"]), 1))
        self.stats.add(self.features(task, self.sources), y)
        for kind, cost in zip(source_kinds(self.sources, len(self.sources)), self.source_costs, strict=True):
            self.source_steps[kind] += (cost, 1.0)
            if kind in DYNAMIC_KINDS:
                self.dynamic_stats[DYNAMIC_KINDS.index(kind)].add(psi, float(cost))
        self.episodes += 1
        self._posterior = None
        return y


def make(config: RunConfig, planned_episodes: int, seed: int, representation: str = "coordinates",
         **settings) -> PooledBandit:
    """A fresh `PooledBandit` shown targets through ``representation`` (a name of
    `curgen.teachers.representation.REPRESENTATIONS`), with the hyperparameters ``config.bandit`` and these field
    overrides (a representation-study teacher's kept settings, `curgen.catalog.TEACHERS`), for a run of
    ``planned_episodes`` episodes with run seed ``seed``."""
    bandit_config = replace(config.bandit, **settings)
    check_max_length(bandit_config.max_length, config.cmdp.max_sources)
    check_planned(planned_episodes)
    check_name(representation)
    return PooledBandit(bandit_config, planned_episodes, seed, representation)
