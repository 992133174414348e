"""The curriculum MDP and the four-room task as Gymnasium environments."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import curgen  # noqa: F401  (registers the environments)
from curgen.cmdp import DYNAMIC, N_ACTIONS, TARGET, CurriculumEnv
from curgen.config import StudentConfig
from curgen.seeding import student_seed
from curgen.world import gridworld as gw
from curgen.world import reference
from curgen.world.fourrooms import FourRoomsEnv
from curgen.world.student import Student

TASK = (gw.cell(1, 1), gw.cell(8, 8))


# The Q-table features keep infinite bounds: no finite one follows from Sarsa(lambda)'s update (cmdp.py's
# docstring says why). Every other warning of the checker is an error.
@pytest.mark.filterwarnings("ignore:.*Box observation space m.*infinity")
@pytest.mark.filterwarnings("error")
def test_check_env_curriculum():
    check_env(CurriculumEnv(seed=3), skip_render_check=True)


@pytest.mark.filterwarnings("error")
def test_check_env_fourrooms():
    check_env(FourRoomsEnv(goal_reward=10.0), skip_render_check=True)


def test_observation_bounds():
    """Task features in [0, 9 / coord_scale] (coordinates 0..9), Q-table features unbounded."""
    from curgen.config import CMDPConfig

    space = CurriculumEnv().observation_space
    assert np.array_equal(space.low[400:], np.zeros(4)) and np.array_equal(space.high[400:], np.ones(4))
    assert np.isneginf(space.low[:400]).all() and np.isposinf(space.high[:400]).all()
    assert np.allclose(CurriculumEnv(cmdp=CMDPConfig(coord_scale=4.5)).observation_space.high[400:], 2.0)


@pytest.mark.parametrize("reading", ["literal", "goal-reward"])
def test_random_curricula_stay_in_the_observation_space(reading):
    """Random actions, the forced step included, under both readings: every observation is finite and in the
    space, every info carries the episode index under "cmdp_episode" and leaves "episode" to the wrappers."""
    env = CurriculumEnv(reading=reading, seed=11)
    env.action_space.seed(11)
    for episode in range(4):
        obs, info = env.reset()
        assert env.observation_space.contains(obs) and np.isfinite(obs).all()
        terminated = False
        while not terminated:
            assert np.array_equal(env.action_masks(), info["action_mask"])
            obs, _, terminated, _, info = env.step(env.action_space.sample())
            assert env.observation_space.contains(obs) and np.isfinite(obs).all()
            assert info["cmdp_episode"] == episode and "episode" not in info


def test_make_without_arguments_is_literal_over_a_seeded_shuffle():
    env = gym.make("curgen/Curriculum-v0")
    obs, info = env.reset()
    assert obs.shape == (404,) and obs.dtype == np.float32
    assert env.unwrapped.student_config.goal_reward == 0.0
    assert sorted(env.unwrapped.tasks) == list(range(9900))
    assert not np.array_equal(env.unwrapped.tasks, np.arange(9900))
    assert info["action_mask"].all() and info["n_sources"] == 0
    assert gym.make("curgen/FourRooms-v0").reset(seed=0)[0] == gw.TASKS[0, 0]


def test_task_sequence_and_reset_seed():
    env = CurriculumEnv(tasks=[5, 17], seed=1)
    assert [env.reset()[1]["target"] for _ in range(3)] == [5, 17, 5]
    first = CurriculumEnv(seed=2).reset(seed=9)[0]
    assert np.array_equal(first, CurriculumEnv(seed=4).reset(seed=9)[0])


def test_observation_is_scaled_q_table_and_target():
    env = CurriculumEnv(seed=0)
    obs, _ = env.reset(options={"task": TASK})
    assert (obs[:400] == 0).all()
    assert np.allclose(obs[400:], np.array([1, 1, 8, 8]) / 9)
    obs, reward, terminated, truncated, info = env.step(0)
    assert not terminated and not truncated and info["task"] == "S(TL>TR)"
    assert np.array_equal(obs[:400], env.student.q.reshape(-1).astype(np.float32) / np.float32(10))
    assert (obs[:400] != 0).any()
    assert reward == -info["steps"] / 1000


def test_value_function_transfer_and_seeds():
    """Step k of episode e trains on the carried Q-table with student_seed(run seed, e, k)."""
    env = CurriculumEnv(seed=7)
    env.reset(options={"task": 3})
    env.reset(options={"task": TASK})  # episode 1
    mirror = Student(env.student_config)
    for k, action in enumerate([1, DYNAMIC, TARGET]):
        obs, _, _, _, info = env.step(action)
        task = env._task(action)
        assert mirror.train(task, student_seed(7, 1, k)).steps == info["steps"]
        assert np.array_equal(mirror.q, env.student.q)


def test_dynamic_source_follows_the_target():
    env = CurriculumEnv(seed=0)
    for start, goal in [TASK, (gw.cell(9, 0), gw.cell(0, 9))]:
        env.reset(options={"task": (start, goal)})
        env.step(DYNAMIC)
        task = env._task(DYNAMIC)
        assert task.name == "D" and np.flatnonzero(task.terminal).tolist() == [goal]
        assert set(task.starts) == set(gw.room_cells(gw.room_of(goal))) - {goal}


def test_target_first_costs_exactly_the_paired_baseline():
    env = CurriculumEnv(reading="goal-reward", seed=5)
    for episode, task in enumerate([TASK, 42, 9000]):
        env.reset(options={"task": task})
        _, reward, terminated, _, info = env.step(TARGET)
        start, goal = gw.TASKS[curgen.cmdp.resolve_task(task)]
        baseline = Student(StudentConfig(goal_reward=10.0)).train(gw.target_task(int(start), int(goal)),
                                                                  student_seed(5, episode, 0))
        assert terminated and info["steps"] == baseline.steps and reward == -baseline.steps / 1000


def test_five_source_cap_forces_the_target():
    env = CurriculumEnv(seed=0)
    _, info = env.reset(options={"task": TASK})
    for k in range(5):
        assert info["action_mask"].all()
        _, _, terminated, _, info = env.step(k % 8)
        assert not terminated and not info["forced"] and info["n_sources"] == k + 1
    assert info["action_mask"].tolist() == [False] * 9 + [True]
    _, _, terminated, _, info = env.step(2)
    assert terminated and info["forced"] and info["executed"] == TARGET and info["task"] == "T"
    assert info["action"] == 2


def test_choosing_the_target_after_the_cap_is_not_forced():
    env = CurriculumEnv(seed=0)
    env.reset(options={"task": TASK})
    for _ in range(5):
        env.step(DYNAMIC)
    _, _, terminated, _, info = env.step(TARGET)
    assert terminated and not info["forced"]


def test_capped_student_step_is_reported():
    env = CurriculumEnv(student=StudentConfig(max_steps=50), seed=0)
    env.reset(options={"task": TASK})
    _, reward, terminated, _, info = env.step(TARGET)
    assert info["capped"] and info["steps"] == 50 and reward == -0.05 and terminated


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"reading": "nope"}, "reading 'nope' is unknown"),
    ({"tasks": [9900]}, "out of range"),
    ({"tasks": [(3, 3)]}, "start == goal"),
    ({"tasks": []}, "tasks is empty"),
])
def test_bad_construction(kwargs, message):
    with pytest.raises(ValueError, match=message):
        CurriculumEnv(**kwargs)


def test_bad_step_and_options():
    env = CurriculumEnv()
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)
    env.reset()
    with pytest.raises(ValueError, match="action 10"):
        env.step(N_ACTIONS)
    with pytest.raises(ValueError, match="unknown"):
        env.reset(options={"target": 3})


@pytest.mark.parametrize("goal_reward", [0.0, 10.0])
@pytest.mark.parametrize("options", [{"task": TASK}, {"task": 123}, {"source": 5}, {"source": 8, "goal": 77}])
def test_fourrooms_dynamics_equal_the_kernel(options, goal_reward):
    """Sarsa(lambda) stepping through FourRoomsEnv reproduces the kernel's run bit for bit."""
    from curgen.world.fourrooms import task_from_options

    config = StudentConfig(goal_reward=goal_reward)
    task = task_from_options(options)
    student, q = Student(config), np.zeros((100, 4))
    env = FourRoomsEnv(goal_reward=goal_reward)
    assert reference.train(q, task, config, 11, env=env, env_options=options) == student.train(task, 11)
    assert np.array_equal(q, student.q)


def test_fourrooms_walls():
    env = FourRoomsEnv()
    env.reset(options={"task": (gw.cell(4, 0), gw.cell(9, 9))})
    assert env.step(gw.MOVE_NAMES.index("right"))[0] == gw.cell(4, 0)  # the wall between TL and TR
    env.reset(options={"task": (gw.cell(4, 2), gw.cell(9, 9))})
    assert env.step(gw.MOVE_NAMES.index("right"))[0] == gw.cell(5, 2)  # the door


def test_forced_step_is_stored_with_the_executed_action():
    """The teacher learns the forced step as the target it trained, not the source it asked for."""
    from curgen.cmdp import run_episode
    from curgen.config import TeacherConfig
    from curgen.teachers.dqn import DQNTeacher

    class AlwaysSource(DQNTeacher):
        def act(self, obs, info, explore=True):
            return 0

    teacher = AlwaysSource(TeacherConfig(), planned_steps=60, seed=0)
    records = run_episode(CurriculumEnv(seed=0), teacher, options={"task": TASK})
    assert [r["action"] for r in records] == [0] * 6 and records[-1]["info"]["forced"]
    assert teacher.buffer.action[: teacher.buffer.size].tolist() == [0] * 5 + [TARGET]
