"""Tests of the pooled curriculum bandit (curgen/teachers/pooled.py): its features per representation, that a blind
representation keeps it blind, its vectorised predictions against per-arm rows, one canonical curriculum for a
target and its images under the frame, what it learns from the CMDP, and seeded determinism. The toy CMDP and its
episode loop are tests/test_literature_teachers.py's."""

from __future__ import annotations

import math
import types

import numpy as np
import pytest

from curgen.cmdp import CurriculumEnv, run_episode
from curgen.config import RunConfig, override
from curgen.teachers import frame, pooled, representation
from curgen.teachers.bandit import SOURCE_KINDS, NIGStats, arm_features, source_kinds
from curgen.world import gridworld as gw
from curgen.world import symmetry
from tests import protocol_guard
from tests.test_literature_teachers import ADJACENT_TASK, GOOD, TINY, ToyCMDP, episode, learned

NAMES = tuple(representation.REPRESENTATIONS)
BLIND = tuple(name for name in NAMES if representation.REPRESENTATIONS[name].handed == ())
TEST_TARGETS = gw.split()[1]


def make(name: str = "coordinates", seed: int = 0, config: RunConfig = TINY, planned: int = 300) -> pooled.PooledBandit:
    return pooled.make(config, planned, seed, representation=name)


def fed(teacher: pooled.PooledBandit, episodes: int, seed: int = 0) -> pooled.PooledBandit:
    """``teacher`` after learning from ``episodes`` made-up episodes (random train targets, random arms, random
    steps), fed through `observe` as the CMDP would; the target's steps fall with the dynamic source's presence."""
    rng = np.random.default_rng(seed)
    train = gw.split()[0]
    for _ in range(episodes):
        task = int(rng.choice(train))
        arm = teacher.arms[int(rng.integers(len(teacher.arms)))]
        for k, source in enumerate(arm):
            teacher.observe(None, {"target": task, "n_sources": k}, teacher.to_world(task, source), 0.0, None,
                            {"steps": int(rng.integers(20, 400))}, False)
        steps = int(rng.integers(10, 200) if gw.DYNAMIC in arm else rng.integers(500, 2000))
        teacher.observe(None, {"target": task, "n_sources": len(arm)}, gw.TARGET, 0.0, None, {"steps": steps}, True)
    return teacher


# --------------------------------------------------------------------------------------------------------
# Features


@pytest.mark.parametrize("name", NAMES)
def test_feature_shapes_and_values_per_representation(name):
    teacher = make(name)
    dim = representation.REPRESENTATIONS[name].dim
    task = ADJACENT_TASK
    psi = teacher.covariates(task)
    assert psi.shape == (1 + dim,) and psi.dtype == np.float64 and psi[0] == 1.0
    np.testing.assert_allclose(psi[1:] + teacher.centre, representation.vector(name, task))
    assert teacher.dim == 10 * (1 + dim) and teacher.prior.shape == teacher.prior_mean.shape == (teacher.dim,)
    assert teacher.arm_x.shape == (820, 10)
    x = teacher.features(task, (2, 2, gw.DYNAMIC))
    assert x.shape == (teacher.dim,)
    phi = np.array([1, 0, 0, 1, 0, 0, 0, 0, 0, 1], dtype=np.float64)  # 1, then sources 2 and 8 present
    np.testing.assert_array_equal(x.reshape(10, 1 + dim), np.outer(phi, psi))
    # Prior: nearly flat on the [1] x psi block, the source prior mean on each presence x [1] weight.
    prior, mean = teacher.prior.reshape(10, 1 + dim), teacher.prior_mean.reshape(10, 1 + dim)
    assert (prior[0] == TINY.bandit.intercept_precision).all() and (prior[1:] == TINY.bandit.prior_precision).all()
    assert (mean[1:, 0] == TINY.bandit.source_prior_mean).all() and mean[0].sum() == mean[1:, 1:].sum() == 0.0
    assert teacher.symmetry == representation.REPRESENTATIONS[name].in_frame
    assert teacher.label == "pooled"


def test_targets_the_representation_cannot_tell_apart_share_a_context():
    rooms = make("rooms")
    tl_tr = [int(t) for t in gw.pair_tasks((0, 1))[:20]]
    assert {rooms.context(t) for t in tl_tr} == {tl_tr[0]}  # one vector for a whole room pair
    assert len({make("coordinates").context(t) for t in tl_tr}) == 20  # the coordinates tell every target apart


def test_make_validates_its_arguments():
    with pytest.raises(ValueError, match="representation 'doors' is not allowed"):
        make("doors")
    with pytest.raises(ValueError, match=r"max_length = 3 is not allowed: it must be an integer in 0\.\.2"):
        make(config=override(TINY, "cmdp.max_sources", "2"))
    with pytest.raises(ValueError, match="planned_episodes = 0 is not allowed"):
        make(planned=0)


# --------------------------------------------------------------------------------------------------------
# The information protocol


@pytest.fixture
def guarded_world():
    """The world's map, model and symmetry facts fail while this test runs when a teacher's module reads them
    (tests/protocol_guard.py's guard, installed on the live modules and taken off afterwards). The representations'
    tables are rebuilt under it, so building them is guarded too."""
    modules = (gw, symmetry, frame)
    for module in modules:
        protocol_guard.guard(module, ["map", "model", "symmetry"])
    representation.vectors.cache_clear()
    representation._room_distances.cache_clear()
    try:
        yield
    finally:
        for module in modules:
            module.__class__ = types.ModuleType
            module.__dict__.pop("__guarded__", None)


def choose_and_learn(name: str) -> list[tuple[int, ...]]:
    teacher = make(name)
    learned(teacher, 15)
    teacher.learning = False
    return [teacher.choose(int(task), explore=False) for task in TEST_TARGETS[:5]]


@pytest.mark.parametrize("name", BLIND)
def test_a_blind_representation_reads_no_map_model_or_symmetry_fact(name, guarded_world):
    assert all(len(arm) <= 3 for arm in choose_and_learn(name))


@pytest.mark.parametrize("name", [name for name in NAMES if name not in BLIND])
def test_the_guard_stops_a_representation_handed_a_prior(name, guarded_world):
    with pytest.raises(protocol_guard.PriorUsed, match=representation.REPRESENTATIONS[name].handed[0]):
        choose_and_learn(name)


# --------------------------------------------------------------------------------------------------------
# The model


def test_vectorised_predictions_equal_the_per_arm_rows():
    teacher = fed(make("geometry"), 60)
    task = int(TEST_TARGETS[7])
    rows = np.array([teacher.features(task, arm) for arm in teacher.arms])
    weights = np.random.default_rng(1).normal(size=teacher.dim)
    np.testing.assert_allclose(teacher.predicted(task, weights), rows @ weights, rtol=1e-12, atol=1e-12)
    post = teacher.posterior(teacher.context(task))
    arms = np.array([0, 5, 100, 819])
    noise = post.scale / (post.shape - 1.0)
    sd = np.sqrt(noise * np.einsum("ij,jk,ik->i", rows[arms], np.linalg.inv(post.precision), rows[arms]))
    np.testing.assert_allclose(teacher.mean_sd(task, post, arms), sd, rtol=1e-9)
    # The whole cost: every arm's source means, summed per source kind, plus the lognormal mean of its target.
    means = pooled.source_means(teacher.source_steps, teacher.dynamic_stats, teacher.covariates(task))
    sources = np.array([sum(means[k] for k in source_kinds(arm, len(arm))) for arm in teacher.arms])
    log_target = teacher.predicted(task, post.mean)
    costs = teacher.costs(teacher.context(task), log_target, 0.3)
    np.testing.assert_allclose(costs, sources + np.exp(log_target + 0.15), rtol=1e-12)


def test_source_means_by_hand():
    table = np.zeros((len(SOURCE_KINDS), 2))
    table[0] = (300.0, 2.0)  # S(TL>TR) twice, 150 each
    table[pooled.DYNAMIC_KINDS[0]] = (100.0, 1.0)
    dynamic = [NIGStats.empty(2), NIGStats.empty(2)]
    psi = np.array([1.0, 0.5])
    dynamic[0].add(psi, 100.0)
    overall = 400.0 / 3
    means = pooled.source_means(table, dynamic, psi)
    assert means[0] == pytest.approx((300 + overall) / 3) and means[1] == pytest.approx(overall)
    assert means[-1] == 0.0 and len(means) == len(SOURCE_KINDS) + 1
    # The dynamic source: one pseudo-count per weight around [overall, 0], then one step of 100 at psi.
    w = np.linalg.solve(np.eye(2) + np.outer(psi, psi), np.array([overall, 0.0]) + 100.0 * psi)
    assert means[pooled.DYNAMIC_KINDS[0]] == pytest.approx(psi @ w)
    assert means[pooled.DYNAMIC_KINDS[1]] == pytest.approx(overall)  # never repeated: the overall mean
    far = np.array([1.0, 2.0])
    assert pooled.source_means(table, dynamic, far)[pooled.DYNAMIC_KINDS[0]] == pytest.approx(far @ w)


def test_frame_gives_a_target_and_its_images_one_canonical_curriculum():
    teacher = make("frame")
    learned(teacher, 60)
    teacher.learning = False
    canonical = teacher.choose(ADJACENT_TASK, explore=False)
    world = [teacher.act(None, {"target": ADJACENT_TASK, "n_sources": k}, explore=False) for k in range(4)]
    assert GOOD in world  # it learned something worth mapping
    for g in range(symmetry.N_SYMMETRIES):
        image = symmetry.map_task(g, ADJACENT_TASK)
        assert teacher.context(image) == teacher.context(ADJACENT_TASK)
        assert teacher.choose(image, explore=False) == canonical
        plan = [teacher.act(None, {"target": image, "n_sources": k}, explore=False) for k in range(4)]
        assert plan[:len(canonical)] == [frame.to_world(image, a) for a in canonical]
        assert tuple(plan) == symmetry.map_curriculum(g, tuple(world))  # an adjacent target's frame is unique
    blind = make("coordinates")
    assert len({blind.context(symmetry.map_task(g, ADJACENT_TASK)) for g in range(8)}) == 8


# --------------------------------------------------------------------------------------------------------
# Learning


@pytest.mark.parametrize("name", ["coordinates", "frame"])
def test_pooled_learns_the_plainly_best_action(name, one_thread):
    """One target, so r never varies: the pooled model must still find the toy's one good source, through the
    frame when it works in one."""
    teacher = make(name)
    costs = learned(teacher, 300)[1]
    early, late = np.mean(costs[:20]), np.mean(costs[-50:])
    assert late < min(300, early)  # target-only costs 1000, a random curriculum ~1100
    teacher.learning = False
    frozen_actions, frozen_cost = episode(ToyCMDP(ADJACENT_TASK, GOOD), teacher, learn=False, explore=False)
    assert GOOD in frozen_actions and frozen_cost <= 100 + 50 * 3


def test_it_learns_its_stats_from_the_cmdp_by_hand(one_thread):
    """A few episodes of the real CMDP: each episode's row and log target steps are in the pooled model, each
    source step in its kind's row, each dynamic one in its regression; frozen, it learns nothing."""
    teacher = make("coordinates", seed=3)
    env = CurriculumEnv("goal-reward", tasks=gw.split()[0][:6], seed=100)
    xs, ys, kinds, dynamic = [], [], [], 0
    for _ in range(6):
        records = run_episode(env, teacher)
        task, sources = records[0]["info"]["target"], [r["info"]["executed"] for r in records[:-1]]
        xs.append(np.kron(np.concatenate([[1.0], arm_features(sources, pairs=False)]), teacher.covariates(task)))
        ys.append(math.log(records[-1]["info"]["steps"]))
        kinds += source_kinds(sources, len(sources))
        dynamic += sources.count(gw.DYNAMIC)
    assert teacher.episodes == teacher.stats.n == 6
    np.testing.assert_allclose(teacher.stats.xtx, sum(np.outer(x, x) for x in xs))
    np.testing.assert_allclose(teacher.stats.xty, sum(y * x for x, y in zip(xs, ys, strict=True)))
    assert teacher.source_steps[:, 1].tolist() == np.bincount(kinds, minlength=len(SOURCE_KINDS)).tolist()
    assert sum(stats.n for stats in teacher.dynamic_stats) == dynamic
    teacher.learning = False
    run_episode(env, teacher, explore=False)
    assert teacher.stats.n == 6


@pytest.mark.parametrize("name", ["rooms", "frame"])
def test_pooled_is_deterministic_given_its_seed(name):
    first, second, other = (learned(make(name, seed=seed), 40)[0] for seed in (3, 3, 4))
    assert first == second
    assert first != other
