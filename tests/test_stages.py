"""curgen/teachers/stages.py: the features on cases worked by hand and their widths per representation, what a blind
representation never reads, the vectorised predictions against the rows they stand for, the canonical frame's
choices on a target's images, a short run through the CMDP, and determinism."""

from __future__ import annotations

import copy
from dataclasses import replace

import numpy as np
import pytest

from curgen.config import RunConfig
from curgen.studies import experiments as ex
from curgen.teachers import factored, frame, representation, stages
from curgen.teachers.representation import REPRESENTATIONS
from curgen.world import gridworld as gw
from curgen.world import symmetry

D = gw.DYNAMIC
TL, TR, BL, BR = range(4)
BLIND = ("coordinates", "rooms", "geometry")
DIAGONAL = gw.task_id(gw.cell(3, 1), gw.cell(8, 6))
ADJACENT = gw.task_id(gw.cell(1, 2), gw.cell(7, 4))
SAME = gw.task_id(gw.cell(1, 3), gw.cell(3, 0))
"""Targets whose cells no symmetry but the identity fixes, so each image names its sources one way."""


def source(a: int, b: int) -> int:
    return gw.STATIC_SOURCES.index((a, b))


@pytest.fixture
def teach():
    """``teach(teacher, task, curriculum, steps)`` plays one CMDP episode into ``teacher.observe`` as the episode
    loop does: each source of ``curriculum`` (world actions) then the target, ``steps[i]`` student steps each."""
    obs = np.zeros(404, dtype=np.float32)

    def episode(teacher, task: int, curriculum: list[int], steps: list[int]) -> float | None:
        assert len(steps) == len(curriculum) + 1
        y = None
        for k, (action, cost) in enumerate(zip([*curriculum, gw.TARGET], steps, strict=True)):
            y = teacher.observe(obs, {"target": task, "n_sources": k}, action, -1.0, obs, {"steps": cost},
                                action == gw.TARGET)
        return y

    return episode


def sources_help(teacher, teach, rng: np.random.Generator, n: int = 40) -> None:
    """Teach ``teacher`` ``n`` episodes on random targets where a curriculum through the goal's room makes the
    target cheap and each source costs 20 steps: the target costs 30 after a static source ending in the goal's
    room, 2000 otherwise."""
    for _ in range(n):
        task = int(rng.integers(len(gw.TASKS)))
        goal_room = int(gw.ROOM_OF[gw.TASKS[task][1]])
        curriculum = [int(s) for s in rng.integers(0, gw.N_SOURCES, size=rng.integers(0, 4))]
        enters = any(s < stages.N_STATIC and gw.STATIC_SOURCES[s][1] == goal_room for s in curriculum)
        teach(teacher, task, curriculum, [20] * len(curriculum) + [30 if enters else 2000])


def test_the_curriculum_terms_worked_by_hand():
    """Goal in BR: S(TL>TR) S(TR>BR) D ends with the dynamic source, its last static source entering BR."""
    arms = np.array([[source(TL, TR), source(TR, BR), D, -1, -1], [source(BR, TR), source(BR, TR), -1, -1, -1],
                     [source(TR, BR), D, source(BL, TL), -1, -1], [-1] * 5])
    block = stages.curriculum_block(arms, BR)
    presence, tail = block[:, :gw.N_SOURCES], block[:, gw.N_SOURCES:]
    assert np.flatnonzero(presence[0]).tolist() == sorted([source(TL, TR), source(TR, BR), D])
    names = ["repeats", "sources", "dynamic_last", "enters", "none"]
    assert dict(zip(names, tail[0], strict=True)) == dict(repeats=0, sources=0.6, dynamic_last=1, enters=1, none=0)
    assert dict(zip(names, tail[1], strict=True)) == dict(repeats=0.2, sources=0.4, dynamic_last=0, enters=0, none=0)
    assert tail[2, 3] == 0.0  # the last static source, S(BL>TL), does not enter BR
    assert tail[3].tolist() == [0, 0, 0, 0, 1] and presence[3].sum() == 0


def test_the_prefix_terms_worked_by_hand():
    """Goal in TR: S(TL>TR) enters it, S(TR>BR) leaves it, S(BL>BR) is another static source."""
    holds = np.zeros((2, gw.N_SOURCES), dtype=bool)
    holds[0, [source(TL, TR), source(TR, BR), source(BL, BR), D]] = True
    assert stages.prefix_terms(holds, TR).tolist() == [[1, 1, 1, 0.2], [0, 0, 0, 0]]


@pytest.mark.parametrize("name", list(REPRESENTATIONS))
def test_the_stage_features_have_the_widths_of_their_priors(name):
    teacher = stages.make(RunConfig(), 100, 0, representation=name)
    dim = REPRESENTATIONS[name].dim
    r = teacher.shown(DIAGONAL)
    assert r.shape == (dim,) and r.dtype == np.float64
    dynamic = stages.dynamic_features([source(TL, TR)], r, BR)
    target = stages.target_features(r, [source(TL, TR), D], BR)
    assert dynamic.shape == (stages.dynamic_terms(dim),) == teacher.priors["dynamic"].shape
    assert target.shape == (stages.target_terms(dim),) == teacher.priors["target"].shape
    assert teacher.priors["static"].shape == (factored.STATIC_DIM,)
    np.testing.assert_array_equal(dynamic[1:1 + dim], r)
    np.testing.assert_array_equal(target[1:1 + dim], r)
    cross = target[1 + dim + gw.N_SOURCES:-stages.TAIL].reshape(dim, gw.N_SOURCES)
    np.testing.assert_array_equal(cross, np.outer(r, target[1 + dim:1 + dim + gw.N_SOURCES]))
    c = RunConfig().factored
    assert teacher.priors["target"][1 + dim:1 + dim + gw.N_SOURCES].tolist() == [c.presence_precision] * 9
    assert teacher.symmetry == REPRESENTATIONS[name].in_frame


class Forbidden:
    """Stands for a map or symmetry fact: any use of it fails."""

    def __init__(self, name: str) -> None:
        self.name = name

    def fail(self, *args, **kwargs):
        raise AssertionError(f"read {self.name}")

    __call__ = __getitem__ = __iter__ = __contains__ = __len__ = __array__ = __index__ = fail

    def __getattr__(self, attribute: str):
        raise AssertionError(f"read {self.name}.{attribute}")


MAP = ("DOORS", "ADJACENT", "DOOR_OFFSET", "door_cell", "room_distance", "ROOM_DISTANCE", "room_path", "relation",
       "pair_relation")
FACTORED_MAP = ("door_distances", "moves", "pair_features", "geometry", "target_features", "dynamic_rows",
                "dynamic_features", "target_rows", "target_log_steps", "_pair_block")


@pytest.fixture
def without_map_or_symmetry(monkeypatch):
    """The map's facts (gridworld's, factored's features built from them) and the symmetries (`curgen.world.symmetry`,
    `curgen.teachers.frame`) replaced by `Forbidden`; the representations' tables rebuilt under it."""
    for module, names in ((gw, MAP), (factored, FACTORED_MAP),
                          (symmetry, [n for n in vars(symmetry) if not n.startswith("_")]),
                          (frame, [n for n in vars(frame) if not n.startswith("_")])):
        for name in names:
            if not isinstance(getattr(module, name), type(gw)):  # leave the modules they import alone
                monkeypatch.setattr(module, name, Forbidden(f"{module.__name__}.{name}"))
    representation.vectors.cache_clear()
    yield
    representation.vectors.cache_clear()  # the tables built under it hold nothing forbidden, but start afresh


@pytest.mark.parametrize("name", BLIND)
def test_a_blind_representation_reads_no_map_or_symmetry_fact(name, without_map_or_symmetry, teach):
    config = RunConfig()
    teacher = stages.make(replace(config, factored=replace(config.factored, pessimism=1.0)), 20, 0, name)
    sources_help(teacher, teach, np.random.default_rng(0), n=5)
    assert teacher.stats["target"].n == 5
    for explore in (True, False):
        assert all(0 <= a < gw.TARGET for a in teacher.choose(DIAGONAL, explore))
    with pytest.raises(AssertionError, match="read curgen"):  # the guard reaches what the others read
        factored.make(config, 20, 0).choose(DIAGONAL, False)
    with pytest.raises(AssertionError, match="read curgen"):
        stages.make(config, 20, 0, "frame").choose(DIAGONAL, False)


@pytest.mark.parametrize("name", list(REPRESENTATIONS))
@pytest.mark.parametrize("task", [DIAGONAL, ADJACENT, SAME])
def test_the_target_stage_of_every_curriculum_is_its_rows_times_the_weights(name, task):
    """`target_log_steps` folds r and the interactions into the weights: equal to the rows it stands for, and the
    rows equal `target_features` of each curriculum."""
    t = factored.tree(3)
    r = representation.vector(name, task).astype(np.float64)
    goal_room = int(gw.ROOM_OF[gw.TASKS[task][1]])
    block = stages._target_block(3, goal_room)
    weights = np.random.default_rng(task).standard_normal(stages.target_terms(len(r)))
    rows = stages.target_rows(r, block)
    np.testing.assert_allclose(stages.target_log_steps(r, weights, block), rows @ weights, rtol=1e-12, atol=1e-12)
    for row in (0, 5, 97, 500, 819):
        arm = t.arms[row][t.arms[row] >= 0].tolist()
        np.testing.assert_array_equal(rows[row], stages.target_features(r, arm, goal_room))


@pytest.mark.parametrize("name", ["geometry", "frame"])
def test_the_source_costs_are_each_stage_predicted_and_summed_along_the_curriculum(name):
    teacher = stages.make(RunConfig(), 100, 0, name)
    dim = REPRESENTATIONS[name].dim
    rng = np.random.default_rng(1)
    static = (rng.standard_normal(factored.STATIC_DIM) * 0.1 + 5, 0.3)
    dynamic = (rng.standard_normal(stages.dynamic_terms(dim)) * 0.1 + 4, 0.2)
    r, goal_room = teacher.shown(DIAGONAL), teacher.goal_room(DIAGONAL)
    costs = teacher.source_costs(DIAGONAL, static, dynamic)
    for row in (0, 3, 50, 1234, 66_429):
        arm = teacher.tree.arms[row][teacher.tree.arms[row] >= 0].tolist()
        expected = 0.0
        for k, s in enumerate(arm):
            if s < stages.N_STATIC:
                expected += np.exp(factored.static_features(s, arm[:k], goal_room) @ static[0] + 0.5 * static[1])
            else:
                expected += np.exp(stages.dynamic_features(arm[:k], r, goal_room) @ dynamic[0] + 0.5 * dynamic[1])
        assert costs[row] == pytest.approx(expected, rel=1e-12)


def test_the_frame_learns_canonical_sources_with_the_canonical_goal_room(teach):
    teacher = stages.make(RunConfig(), 100, 0, "frame")
    world = gw.task_id(gw.cell(7, 8), gw.cell(1, 2))  # BR -> TL: canonically TL -> BR
    teach(teacher, world, [source(BR, TR)], [100, 50])
    own = frame.to_canonical(world, source(BR, TR))
    assert teacher.goal_room(world) == BR and gw.STATIC_SOURCES[own][0] == TL
    np.testing.assert_array_equal(teacher.stats["static"].xty, factored.static_features(own, [], BR) * np.log(100))
    np.testing.assert_array_equal(teacher.stats["target"].xty,
                                  stages.target_features(teacher.shown(world), [own], BR) * np.log(50))


@pytest.mark.parametrize("task", [DIAGONAL, ADJACENT, SAME])
def test_in_the_frame_a_target_and_its_images_get_one_canonical_choice(task, teach):
    """A teacher trained once, copied: on each image of ``task`` its choice is the same canonical curriculum,
    played as that image's world sources (its choice on ``task`` mapped by the symmetry), greedy and under the
    same Thompson draw."""
    teacher = stages.make(RunConfig(), 100, 0, "frame")
    sources_help(teacher, teach, np.random.default_rng(2))
    greedy = teacher.choose(task, explore=False)
    assert any(a < stages.N_STATIC for a in greedy)  # a choice with sources in it, so the map is seen at work
    drawn = copy.deepcopy(teacher).choose(task, explore=True)
    for g in range(symmetry.N_SYMMETRIES):
        image = int(symmetry.TASK_MAP[g, task])
        assert teacher.choose(image, explore=False) == symmetry.map_curriculum(g, greedy)
        assert copy.deepcopy(teacher).choose(image, explore=True) == symmetry.map_curriculum(g, drawn)


def test_a_frozen_teacher_is_greedy_and_the_same_every_time(teach):
    teacher = stages.make(RunConfig(), 100, 0, "rooms")
    sources_help(teacher, teach, np.random.default_rng(3), n=10)
    teacher.learning = False
    assert len({teacher.choose(DIAGONAL, explore=False) for _ in range(3)}) == 1
    scale = teacher.thompson_scale
    assert teacher.observe(None, {"target": DIAGONAL}, gw.TARGET, -1.0, None, {"steps": 5}, True) is None
    assert teacher.thompson_scale == scale and teacher.stats["target"].n == 10


def test_same_seed_same_choices_another_seed_other_choices(teach):
    def choices(seed: int) -> list[tuple[int, ...]]:
        teacher = stages.make(RunConfig(), 100, seed, "geometry")
        rng, made = np.random.default_rng(4), []
        for _ in range(8):
            task = int(rng.integers(len(gw.TASKS)))
            made.append(teacher.choose(task, explore=True))
            teach(teacher, task, list(made[-1]), [20] * len(made[-1]) + [int(rng.integers(10, 3000))])
        return made

    assert choices(0) == choices(0)
    assert choices(0) != choices(1)


TINY = RunConfig(seeds=1, extrapolation_train_episodes=6)


@pytest.fixture(scope="module")
def cmdp_run():
    """A stages teacher shown the coordinates run through the CMDP on six train-pair targets: (its rows, the
    teacher)."""
    tasks = ex.extrapolation_tasks(TINY, 100)[0]
    teacher = stages.make(TINY, len(tasks), 100, "coordinates")
    rows = ex.run_curricula("extrapolation", TINY, "goal-reward", 100, tasks, ["train"] * len(tasks), teacher)
    return rows, teacher


def test_a_run_through_the_cmdp_teaches_each_stage_it_played(cmdp_run):
    rows, teacher = cmdp_run
    assert len(rows) == 6 and set(rows["teacher"]) == {"stages"}
    assert teacher.episodes == 6 and teacher.stats["target"].n == 6 and teacher.stages == []
    played = [name for curriculum in rows["curriculum"] for name in curriculum.split()[:-1]]
    assert teacher.stats["static"].n == sum(name.startswith("S(") for name in played)
    assert teacher.stats["dynamic"].n == played.count("D")
    np.testing.assert_allclose(teacher.stats["target"].yty, (np.log(rows["target_steps"]) ** 2).sum())
    assert teacher.thompson_scale < 1.0
    fitted = [stages.target_features(teacher.shown(int(task)), [gw.TASK_NAMES.index(n) for n in c.split()[:-1]],
                                     teacher.goal_room(int(task))) @ teacher.posterior("target").mean
              for task, c in zip(rows["task"], rows["curriculum"], strict=True)]
    y = np.log(rows["target_steps"].to_numpy())
    assert np.abs(fitted - y).mean() < 0.2 * np.abs(y).mean()  # from a prior mean of 0, it learned the steps' level
