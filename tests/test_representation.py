"""Tests of curgen/teachers/representation.py and curgen/teachers/shown.py: the five representations of a target,
their coverage of the unseen pair, and the paper's DQN shown each of them (its Q-table stream and learning
unchanged, in the canonical frame where the representation is, the same in lockstep as alone); and of the
representation study's rows and its held-out validation pair."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from curgen import catalog, teachers
from curgen.config import RunConfig
from curgen.studies import experiments
from curgen.studies.experiments import run_frozen, split
from curgen.teachers import frame, lockstep, representation
from curgen.teachers.dqn import DQNTeacher, features, represented_dim
from curgen.teachers.shown import ShownDQN
from curgen.world import gridworld as gw
from curgen.world import symmetry

pytestmark = pytest.mark.usefixtures("one_thread")

NAMES = tuple(representation.REPRESENTATIONS)


def teachers_of(name: str, config: RunConfig):
    """A fresh built-in teacher ``name`` planning 100 episodes under run seed 20."""
    return teachers.make(name, config, 100, 20)


def test_the_representations_are_the_catalogs_and_label_what_they_encode():
    assert NAMES == tuple(catalog.REPRESENTED) == ("coordinates", "rooms", "geometry", "map", "frame")
    for name, shown in representation.REPRESENTATIONS.items():
        table = representation.vectors(name)
        assert table.shape == (len(gw.TASKS), shown.dim) and table.dtype == np.float32 and not table.flags.writeable
        assert np.isfinite(table).all() and len(np.unique(table, axis=0)) > 1
        assert shown.in_frame == ("symmetry" in shown.handed)
    assert [t.name for t in catalog.TEACHERS if t.kind == "represented"] == [
        catalog.represented_name(learner, name) for learner in catalog.LEARNERS for name in NAMES]


def test_the_paper_coordinates_are_the_cmdps_task_features():
    task = gw.task_id(gw.cell(1, 2), gw.cell(8, 7))
    assert representation.vector("coordinates", task).tolist() == pytest.approx([1 / 9, 2 / 9, 8 / 9, 7 / 9])
    assert representation.vector("rooms", task).tolist() == [1, 0, 0, 0, 0, 0, 0, 1]


def test_geometry_reads_coordinates_and_rooms_alone():
    # From (1, 2) in TL to (8, 7) in BR.
    task = gw.task_id(gw.cell(1, 2), gw.cell(8, 7))
    v = representation.vector("geometry", task)
    assert v[:5].tolist() == pytest.approx([7 / 9, 5 / 9, 7 / 9, 5 / 9, 12 / 18])
    source = gw.STATIC_SOURCES.index((0, 1))
    # S(TL>TR) starts in the start's room and ends in TR, whose nearest cell to the goal, (8, 4), is 3 rows up.
    assert v[5 + 2 * source: 7 + 2 * source].tolist() == pytest.approx([0.0, 3 / 9])
    assert v[-1] == pytest.approx(7 / 9)  # (1, 2) to the nearest cell of BR, (5, 5)


def test_the_map_names_the_room_paths_moves():
    task = gw.task_id(gw.cell(1, 2), gw.cell(8, 7))
    v = representation.vector("map", task)
    forward = {gw.SOURCE_NAMES[s] for s in np.flatnonzero(v[:8])}
    backward = {gw.SOURCE_NAMES[s] for s in np.flatnonzero(v[8:16])}
    assert forward == {"S(TL>TR)", "S(TR>BR)", "S(TL>BL)", "S(BL>BR)"}
    assert backward == {"S(TR>TL)", "S(BR>TR)", "S(BL>TL)", "S(BR>BL)"}
    assert v[-3:].tolist() == [0, 0, 1]  # diagonal


def test_the_frame_is_the_same_for_a_target_and_its_images_and_the_others_are_not():
    rng = np.random.default_rng(0)
    for task in rng.choice(len(gw.TASKS), size=40, replace=False):
        images = [int(symmetry.TASK_MAP[g, task]) for g in range(symmetry.N_SYMMETRIES)]
        assert len({representation.vector("frame", t).tobytes() for t in images}) == 1
    varying = {name: any(len({representation.vector(name, int(symmetry.TASK_MAP[g, t])).tobytes()
                             for g in range(symmetry.N_SYMMETRIES)}) > 1 for t in range(0, 9900, 97))
               for name in NAMES}
    assert varying == {name: name != "frame" for name in NAMES}


def test_coverage_counts_equal_and_near_vectors():
    # Three train targets along a row, one test target beside the last and one far off: spacing 1/9.
    cells = [(0, 0, 9, 9), (1, 0, 9, 9), (2, 0, 9, 9)]
    train = np.array([gw.task_id(gw.cell(a, b), gw.cell(c, d)) for a, b, c, d in cells])
    test = np.array([gw.task_id(gw.cell(3, 0), gw.cell(9, 9)), gw.task_id(gw.cell(0, 9), gw.cell(9, 0)),
                     train[0]])
    coverage = representation.in_distribution("coordinates", train, test)
    assert coverage.typical == pytest.approx(1 / 9)
    assert coverage.equal == pytest.approx(1 / 3) and coverage.near == pytest.approx(2 / 3)


def test_the_canonical_frame_puts_the_unseen_pair_on_train_vectors():
    assert representation.pair_coverage("frame").equal == 1.0
    assert representation.pair_coverage("map").equal == 0.0


# --- the paper's DQN shown a representation ---

def test_shown_coordinates_is_the_papers_teacher_and_the_others_wrap_it():
    config = RunConfig()
    paper = teachers_of("paper", config)
    assert type(paper) is DQNTeacher and type(teachers_of("dqn@coordinates", config)) is DQNTeacher
    for name in NAMES[1:]:
        teacher = teachers_of(catalog.represented_name("dqn", name), config)
        assert isinstance(teacher, ShownDQN) and teacher.inner.config.representation == name
        assert represented_dim(teacher.inner.config) == representation.REPRESENTATIONS[name].dim
        assert teacher.inner.online.task_dim == represented_dim(teacher.inner.config) + teacher.inner.config.time_aware
        assert teacher.symmetry == representation.REPRESENTATIONS[name].in_frame


def observation(task: int, rng: np.random.Generator) -> tuple[np.ndarray, dict]:
    start, goal = gw.TASKS[task]
    coords = np.array([*gw.coords(int(start)), *gw.coords(int(goal))], dtype=np.float32) / 9
    obs = np.concatenate([rng.normal(size=400).astype(np.float32), coords])
    mask = np.ones(10, dtype=bool)
    mask[rng.integers(0, 8)] = False
    return obs, {"target": task, "n_sources": 1, "action_mask": mask}


def test_the_shown_observation_is_the_q_table_then_the_vector_in_the_teachers_frame():
    rng = np.random.default_rng(1)
    task = gw.task_id(gw.cell(1, 2), gw.cell(8, 7))
    obs, info = observation(task, rng)
    for name in ("map", "frame"):
        shown = teachers_of(catalog.represented_name("dqn", name), RunConfig())
        own = shown.observation(obs, info)
        assert own is shown.observation(obs, info)  # one object per state: the stacked teacher's prefetch needs it
        q = frame.canonical_q(task, obs[:400]) if name == "frame" else obs[:400]
        assert np.array_equal(own, np.concatenate([q, representation.vector(name, task)]))
        q_feat, task_feat = features(own, 1, shown.inner.config, 5)
        assert np.array_equal(task_feat[:representation.REPRESENTATIONS[name].dim], representation.vector(name, task))
        mask = shown.own_info(info)["action_mask"]
        assert [mask[shown.to_own(task, a)] for a in range(10)] == info["action_mask"].tolist()


def test_a_frame_teacher_acts_alike_on_a_target_and_its_image():
    # The same Q-table seen from a target and from its image under a symmetry: the same canonical state, so the
    # same canonical action, mapped to each one's world.
    rng = np.random.default_rng(2)
    task = gw.task_id(gw.cell(1, 2), gw.cell(8, 7))
    obs, info = observation(task, rng)
    info["action_mask"] = np.ones(10, dtype=bool)
    for g in range(1, symmetry.N_SYMMETRIES):
        image = int(symmetry.TASK_MAP[g, task])
        image_q = np.empty(400, dtype=np.float32)  # the image's student's Q-table: the same one in the canonical frame
        image_q[symmetry.Q_PERMUTATION[frame.frame_of(image)]] = frame.canonical_q(task, obs[:400])
        image_obs, image_info = observation(image, rng)
        image_obs[:400] = image_q
        image_info["action_mask"] = np.ones(10, dtype=bool)
        one, other = (teachers_of("dqn@frame+symmetry", RunConfig()) for _ in range(2))
        a, b = one.act(obs, info, explore=False), other.act(image_obs, image_info, explore=False)
        assert one.to_own(task, a) == other.to_own(image, b)


@pytest.fixture(scope="module")
def tiny() -> RunConfig:
    config = RunConfig()
    return replace(config, interpolation_episodes=30, extrapolation_train_episodes=12, extrapolation_test_episodes=4,
                   zero_shot_tasks=6, teacher=replace(config.teacher, learning_starts=16))


@pytest.mark.parametrize("name", ["dqn@rooms", "dqn@frame+symmetry"])
def test_a_shown_dqn_in_lockstep_gives_its_rows_alone(tiny, name):
    alone = [run_frozen(tiny, "goal-reward", seed, name) for seed in (20, 21)]
    together = lockstep.run(lambda seed: run_frozen(tiny, "goal-reward", seed, name), [20, 21])
    assert all(a.equals(b) for a, b in zip(alone, together, strict=True))
    assert alone[0]["curriculum"].str.contains("S\\(").any()  # it chose sources, not only the target


def test_the_coordinates_dqn_is_the_papers_learner_with_its_kept_setting(tiny):
    # Its tuning kept mask_forced, paper-tuned's setting: the two are one teacher under two names.
    assert catalog.KEPT["dqn@coordinates"] == catalog.PAPER_TUNED
    tuned, shown = (run_frozen(tiny, "goal-reward", 20, name) for name in ("paper-tuned", "dqn@coordinates"))
    assert tuned.drop(columns="teacher").equals(shown.drop(columns="teacher"))


# --- the study's rows and its validation pair ---

def test_the_study_sums_interpolation_windows_and_the_test_keeping_the_searchs_tasks(tiny):
    config = replace(tiny, interpolation_episodes=1200, only_teacher="natural")
    rows = experiments.run_representation(config, "goal-reward", 20)
    online = rows[rows["phase"] == "online"]
    assert online["episode"].tolist() == [0, 500, 1000] and online["episodes"].tolist() == [500, 500, 200]
    natural = experiments.run_interpolation(config, "goal-reward", 20, "natural")
    assert online["cost"].sum() == (natural["source_steps"] + natural["target_steps"]).sum()
    assert online["baseline_cost"].tolist() == [int(natural["baseline_cost"][a:a + 500].sum()) for a in (0, 500, 1000)]
    tasks = experiments.zero_shot_tasks(config)
    test = experiments.run_curricula("zero-shot", config, "goal-reward", 20, tasks, ["zero-shot"] * len(tasks),
                                     teachers.make(teachers.resolve("natural"), config, len(tasks), 20))
    total = rows[rows["phase"] == "zero-shot"].iloc[0]
    assert (total["task"], total["episodes"]) == (-1, len(tasks)) and (rows["phase"] == "zero-shot").sum() == 1
    assert total["cost"] == test["cost"].sum() and total["baseline_cost"] == test["baseline_cost"].sum()
    # The search's sample of the test pair holds the third of these six, and only it: its row is kept as run.
    sampled = rows[rows["phase"] == "sampled"]
    assert experiments.sampled_test_tasks(config).tolist() == sampled["task"].tolist() == [tasks[2]]
    assert sampled[["cost", "baseline_cost", "curriculum"]].values.tolist() == \
        test.iloc[[2]][["cost", "baseline_cost", "curriculum"]].values.tolist()
    assert len(rows) == experiments.EXPERIMENTS["representation"].rows(config, "goal-reward")


def test_a_heldout_pair_leaves_the_train_phase_and_replaces_the_test_pair():
    config = RunConfig(heldout_pair=(1, 2))
    train, test = split(config)
    rooms = gw.ROOM_OF[gw.TASKS]
    assert set(map(tuple, rooms[test])) == {(1, 2)} and len(test) == 625
    assert not ((rooms[train, 0] == 1) & (rooms[train, 1] == 2)).any()
    assert not ((rooms[train, 0] == 0) & (rooms[train, 1] == 3)).any()  # the test pair is never run
    assert len(train) == len(gw.TASKS) - 2 * 625
    with pytest.raises(ValueError, match="heldout_pair = \\(0, 3\\) is not allowed"):
        RunConfig(heldout_pair=(0, 3))
