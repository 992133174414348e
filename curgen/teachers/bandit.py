"""A contextual bandit over whole curricula: Thompson sampling with a Bayesian linear model of a curriculum's
log cost, conditioned on the target.

An arm is a whole curriculum: a sequence of at most ``max_length`` sources (any of the 9, repeats allowed),
then the target; with the default of 3 that is 1 + 9 + 81 + 729 = 820 arms, the empty one being target-only.
At the start of each CMDP episode the bandit picks one arm for the episode's target and plays it; at the end
it learns from what the curriculum cost (the CMDP cost: every student step of its sources and target).

Features it uses. The context is the target's room relation (same, adjacent, diagonal) in the target's
canonical frame (`curgen.teachers.frame`: the world's symmetry that carries the start room to TL), so an arm
is a sequence of *canonical* sources, mapped back to the world for each target; the model of a context also
takes log ||start - goal||_1 of the target as a covariate. With ``canonical = False`` the context is the
(start room, goal room) pair instead (16 contexts) and arms are world actions. It never reads the student's
Q-table.

The model, one per context: y = log(cost) = w . phi(target, arm) + noise, noise ~ N(0, sigma^2), with
phi = [1, log distance, presence of each of the 9 sources (9), presence of each unordered pair of sources in
the arm, a source twice counting as the pair (i, i) (45)]; the pairs let the model learn that two sources
together do what neither does alone (one source leading into the room of the next). Normal-inverse-gamma
prior: sigma^2 ~ InvGamma(noise_shape, noise_scale), w | sigma^2 ~ N(0, sigma^2 diag(1 / precision)), the
precision ``intercept_precision`` for the first two weights and ``prior_precision`` for the arm features.
Conjugate updates, so the posterior after n curricula is exact (`nig_posterior`). Thompson sampling: draw
sigma^2 and w from the posterior, play the arm of least predicted log cost (for a lognormal cost with a
common sigma that is also the arm of least expected cost). Acting without exploration plays the arm of least
posterior-mean log cost.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

from curgen import gridworld as gw
from curgen.config import RunConfig
from curgen.teachers import frame

N_SOURCES = frame.DYNAMIC + 1
"""Sources an arm chooses from: the 8 static sources and the dynamic one (CMDP actions 0..8)."""
SEED_KEY = (13, 2)
"""Spawn key of the bandit's generator under the run seed (distinct from curgen.seeding's keys)."""


@dataclass(frozen=True)
class BanditConfig:
    """Hyperparameters of `CurriculumBandit` (chosen on tuning seeds 100..104: notes/teachers-tuning.md)."""

    max_length: int = 3
    """Longest curriculum among the arms, in sources (the natural curriculum's longest is 3)."""
    prior_precision: float = 1.0
    """Prior precision of the arm features' weights, in units of 1 / sigma^2 (1: a source moves log cost by
    about sigma a priori)."""
    intercept_precision: float = 0.01
    """Prior precision of the intercept and distance weights (nearly flat)."""
    source_prior_mean: float = 0.0
    """Prior mean of each source's presence weight, in log cost (> 0: a source is presumed to cost more than it
    saves until the data say otherwise, so the 820-way argmin of a draw does not favour unexplored arms)."""
    exploration_scale: float = 1.0
    """Thompson draws use w = mean + exploration_scale * sigma L^-T z (1: exact posterior sampling; smaller
    explores less, as in Agrawal & Goyal's scaled LinTS)."""
    exploration_episodes: int = 0
    """If positive, the Thompson scale falls linearly from exploration_scale to final_exploration_scale over
    this many of the bandit's episodes, then stays (0: it stays at exploration_scale)."""
    final_exploration_scale: float = 0.0
    """The Thompson scale after exploration_episodes (0: the posterior mean, greedy)."""
    pessimism: float = 0.0
    """A greedy choice (no exploration, or a Thompson scale of 0) plays the arm of least posterior mean plus
    pessimism x posterior sd of its mean log cost (> 0 guards against the winner's curse of an argmin over
    820 noisy estimates: an arm seldom played must look clearly better to be chosen)."""
    noise_shape: float = 2.0
    """Shape a0 of the inverse-gamma prior on the noise variance of log cost."""
    noise_scale: float = 1.0
    """Scale b0 of that prior (prior mean of sigma^2: b0 / (a0 - 1) = 1)."""
    pairs: bool = True
    """Include the 45 pair features (False: presence only, an additive model in log cost)."""
    canonical: bool = True
    """Key contexts and arms on the target's canonical frame (False: on its (start room, goal room) pair)."""
    split_cost: bool = True
    """Model the sources' steps and the target's steps apart and choose by expected total cost (see the
    module docstring); False: one model of the log of the total cost, choosing by its least prediction."""

    def __post_init__(self) -> None:
        if not (isinstance(self.max_length, int) and not isinstance(self.max_length, bool)
                and 0 <= self.max_length <= 5):
            raise ValueError(f"max_length = {self.max_length!r} is not allowed: it must be an integer in 0..5")
        if not (isinstance(self.source_prior_mean, int | float) and math.isfinite(self.source_prior_mean)):
            raise ValueError(f"source_prior_mean = {self.source_prior_mean!r} is not allowed: it must be a finite "
                             "number")
        if not (isinstance(self.exploration_episodes, int) and not isinstance(self.exploration_episodes, bool)
                and self.exploration_episodes >= 0):
            raise ValueError(f"exploration_episodes = {self.exploration_episodes!r} is not allowed: it must be an "
                             "integer >= 0")
        if not (isinstance(self.final_exploration_scale, int | float) and math.isfinite(self.final_exploration_scale)
                and self.final_exploration_scale >= 0):
            raise ValueError(f"final_exploration_scale = {self.final_exploration_scale!r} is not allowed: it must "
                             "be a number >= 0")
        if not (isinstance(self.pessimism, int | float) and math.isfinite(self.pessimism) and self.pessimism >= 0):
            raise ValueError(f"pessimism = {self.pessimism!r} is not allowed: it must be a number >= 0")
        for name in ("prior_precision", "intercept_precision", "noise_shape", "noise_scale", "exploration_scale"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r} is not allowed: it must be a positive number")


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
    chol = np.linalg.cholesky(precision)
    mean = np.linalg.solve(chol.T, np.linalg.solve(chol, prior_precision * prior_mean + stats.xty))
    residual = stats.yty + float(prior_mean @ (prior_precision * prior_mean)) - float(mean @ precision @ mean)
    return NIGPosterior(mean, precision, a0 + 0.5 * stats.n, b0 + 0.5 * max(residual, 0.0), chol)


def sample_weights(post: NIGPosterior, rng: np.random.Generator, scale: float = 1.0) -> np.ndarray:
    """One draw of w from the posterior: sigma^2 = scale_post / Gamma(shape, 1), then
    w = mean + ``scale`` sigma L^-T z with z standard normal (``scale`` 1: an exact draw)."""
    sigma2 = post.scale / rng.gamma(post.shape)
    z = rng.standard_normal(post.mean.shape[0])
    return post.mean + scale * math.sqrt(sigma2) * np.linalg.solve(post.chol.T, z)


class CurriculumBandit:
    """Thompson sampling over whole curricula (see the module docstring). ``seed``: the run seed; the
    generator is `numpy.random.SeedSequence(seed, spawn_key=SEED_KEY)`'s.

    State: one `NIGStats` per context, learned only while ``learning``; the arm chosen for the episode at its
    first step (``plan``, world actions), the cost accumulated so far (``cost``, student steps)."""

    label = "curriculum-bandit"

    def __init__(self, config: BanditConfig, seed: int) -> None:
        self.config = config
        self.rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=SEED_KEY))
        self.arms = all_arms(config.max_length)
        self.arm_x = np.array([arm_features(a, config.pairs) for a in self.arms])
        self.dim = 2 + self.arm_x.shape[1]
        n_arm = self.arm_x.shape[1]
        self.prior = np.concatenate([np.full(2, config.intercept_precision), np.full(n_arm, config.prior_precision)])
        self.prior_mean = np.zeros(self.dim)
        self.prior_mean[2:2 + N_SOURCES] = config.source_prior_mean
        self.stats: dict[int, NIGStats] = {}
        # Source steps: per context, [sum, count] of each (source, repeat) of SOURCE_KINDS.
        self.source_steps: dict[int, np.ndarray] = {}
        self.arm_kinds = np.array([source_kinds(a, config.max_length) for a in self.arms], dtype=np.int64)
        self.episodes = 0
        self.learning = True
        self.plan: list[int] = []
        self.sources: list[int] = []
        self.source_costs: list[int] = []
        self.cost = 0

    @property
    def epsilon(self) -> float:
        """0.0: Thompson sampling explores by drawing from its posterior, never by a uniform action."""
        return 0.0

    @property
    def thompson_scale(self) -> float:
        """The scale of the next episode's Thompson draw (see BanditConfig.exploration_episodes)."""
        c = self.config
        if c.exploration_episodes == 0:
            return c.exploration_scale
        fraction = min(self.episodes / c.exploration_episodes, 1.0)
        return c.exploration_scale + fraction * (c.final_exploration_scale - c.exploration_scale)

    def context(self, task: int) -> int:
        """Index of target ``task``'s context: its relation (canonical) or 4 x start room + goal room."""
        if self.config.canonical:
            return frame.relation_of(task)
        start, goal = gw.TASKS[task]
        return int(4 * gw.ROOM_OF[start] + gw.ROOM_OF[goal])

    def _own_frame(self, task: int, action: int) -> int:
        return frame.to_canonical(task, action) if self.config.canonical else action

    def _world(self, task: int, action: int) -> int:
        return frame.to_world(task, action) if self.config.canonical else action

    @staticmethod
    def covariates(task: int) -> np.ndarray:
        """[1, log ||start - goal||_1] of target ``task``."""
        start, goal = gw.TASKS[task]
        return np.array([1.0, math.log(gw.manhattan(int(start), int(goal)))])

    def posterior(self, context: int) -> NIGPosterior:
        stats = self.stats.get(context) or NIGStats.empty(self.dim)
        return nig_posterior(stats, self.prior_mean, self.prior, self.config.noise_shape, self.config.noise_scale)

    def predicted(self, task: int, weights: np.ndarray) -> np.ndarray:
        """Predicted log cost of every arm for target ``task`` under ``weights``, float64 (n_arms,)."""
        return self.covariates(task) @ weights[:2] + self.arm_x @ weights[2:]

    def choose(self, task: int, explore: bool) -> tuple[int, ...]:
        """The arm (own-frame sources) for target ``task`` of least predicted cost (`scores`) under a
        Thompson draw, or greedily under the posterior mean plus ``pessimism`` posterior sd (ties: the first
        arm, i.e. the shortest)."""
        post = self.posterior(self.context(task))
        scale = self.thompson_scale
        if explore and scale > 0:
            sigma2 = post.scale / self.rng.gamma(post.shape)
            z = self.rng.standard_normal(post.mean.shape[0])
            weights = post.mean + scale * math.sqrt(sigma2) * np.linalg.solve(post.chol.T, z)
            log_target = self.predicted(task, weights)
        else:
            sigma2 = post.scale / max(post.shape - 1.0, 1.0)
            log_target = self.predicted(task, post.mean)
            if self.config.pessimism > 0:
                log_target = log_target + self.config.pessimism * self.mean_sd(task, post)
        return self.arms[int(np.argmin(self.scores(task, log_target, sigma2)))]

    def scores(self, task: int, log_prediction: np.ndarray, sigma2: float) -> np.ndarray:
        """What the bandit minimises over arms, float64 (n_arms,): with split_cost the expected total cost in
        student steps, mean source steps + exp(log target prediction + sigma^2 / 2) (a lognormal's mean);
        else the log prediction of the total cost itself."""
        if not self.config.split_cost:
            return log_prediction
        return self.expected_source_steps(self.context(task)) + np.exp(log_prediction + 0.5 * sigma2)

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

    def mean_sd(self, task: int, post: NIGPosterior) -> np.ndarray:
        """Posterior sd of every arm's mean log cost for target ``task``, float64 (n_arms,):
        sqrt(E[sigma^2] x' precision^-1 x), with E[sigma^2] = scale / (shape - 1)."""
        x = np.concatenate([np.broadcast_to(self.covariates(task), (len(self.arms), 2)), self.arm_x], axis=1)
        v = np.linalg.solve(post.chol, x.T)
        return np.sqrt(post.scale / max(post.shape - 1.0, 1e-9) * np.einsum("ij,ij->j", v, v))

    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        task, k = int(info["target"]), int(info["n_sources"])
        if k == 0:
            self.plan = [self._world(task, a) for a in self.choose(task, explore)] + [frame.TARGET]
            self.sources, self.source_costs, self.cost = [], [], 0
        return self.plan[min(k, len(self.plan) - 1)]

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """Accumulate the step's student steps; at the episode's end, add (phi, log cost) to its context's
        statistics. Returns the log cost learned from at the end, else None."""
        if not self.learning:
            return None
        task = int(info["target"])
        steps = int(next_info["steps"])
        self.cost += steps
        if not done:
            self.sources.append(self._own_frame(task, int(action)))
            self.source_costs.append(steps)
            return None
        context = self.context(task)
        x = np.concatenate([self.covariates(task), arm_features(self.sources, self.config.pairs)])
        y = math.log(max(steps if self.config.split_cost else self.cost, 1))
        self.stats.setdefault(context, NIGStats.empty(self.dim)).add(x, y)
        table = self.source_steps.setdefault(context, np.zeros((len(SOURCE_KINDS), 2)))
        for kind, cost in zip(source_kinds(self.sources, len(self.sources)), self.source_costs, strict=True):
            table[kind] += (cost, 1.0)
        self.episodes += 1
        return y


def make(config: RunConfig, planned_episodes: int, seed: int, bandit: BanditConfig | None = None
         ) -> CurriculumBandit:
    """A fresh `CurriculumBandit` for a run of ``planned_episodes`` episodes with run seed ``seed``.
    ``bandit``: its hyperparameters (default `BanditConfig()`)."""
    bandit = bandit or BanditConfig()
    if bandit.max_length > config.cmdp.max_sources:
        raise ValueError(f"max_length = {bandit.max_length} is not allowed: the CMDP caps curricula at "
                         f"{config.cmdp.max_sources} sources")
    if not (isinstance(planned_episodes, int) and planned_episodes > 0):
        raise ValueError(f"planned_episodes = {planned_episodes!r} is not allowed: it must be a positive integer")
    return CurriculumBandit(bandit, seed)
