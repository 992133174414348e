"""The environments under Stable-Baselines3, the library most people train Gymnasium agents with: a short DQN
run on each registered env, wrapped in Gymnasium's RecordEpisodeStatistics, and SB3's own env checker."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

import curgen  # noqa: F401  (registers the environments)

sb3 = pytest.importorskip("stable_baselines3")  # in the test extra; skipped only outside it
from stable_baselines3.common.env_checker import check_env as sb3_check_env  # noqa: E402


@pytest.mark.parametrize("env_id", ["curgen/Curriculum-v0", "curgen/FourRooms-v0"])
def test_dqn_learns_through_episode_statistics(env_id, one_thread):
    """SB3 reads info["episode"] as RecordEpisodeStatistics' dict of return, length and time; the CMDP's own
    episode index must not sit under that key. learn() dumps its logs at each episode's end (log_interval=1),
    which is where a non-dict under the key crashed."""
    env = gym.wrappers.RecordEpisodeStatistics(gym.make(env_id))
    model = sb3.DQN("MlpPolicy", env, learning_starts=16, batch_size=16, buffer_size=500, train_freq=2,
                    policy_kwargs={"net_arch": [32]}, device="cpu", seed=0)
    model.learn(150, log_interval=1)
    assert model.num_timesteps == 150
    assert len(model.ep_info_buffer) > 0
    episode = model.ep_info_buffer[0]
    assert set(episode) >= {"r", "l", "t"} and episode["l"] >= 1


@pytest.mark.parametrize("env_id", ["curgen/Curriculum-v0", "curgen/FourRooms-v0"])
def test_sb3_check_env_without_warnings(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        sb3_check_env(gym.make(env_id).unwrapped)


def test_action_masks_reach_through_wrappers_and_vec_env():
    """MaskablePPO asks the VecEnv for env_method("action_masks"), which looks through Gymnasium's wrappers."""
    from stable_baselines3.common.vec_env import DummyVecEnv

    from curgen.cmdp import TARGET

    vec = DummyVecEnv([lambda: gym.wrappers.RecordEpisodeStatistics(gym.make("curgen/Curriculum-v0"))])
    vec.reset()
    assert vec.env_method("action_masks")[0].all()
    for _ in range(5):
        vec.step(np.array([0]))
    assert np.flatnonzero(vec.env_method("action_masks")[0]).tolist() == [TARGET]
