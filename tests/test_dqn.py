"""Tests of curgen/teachers/dqn.py: network structure, hand-worked targets and losses, the epsilon schedule, the
learn/sync step convention, gradient clipping, replay, determinism, and an end-to-end episode loop."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest
import torch
from torch import nn

from curgen.cmdp import N_ACTIONS, OBS_DIM, run_episode
from curgen.config import TeacherConfig
from curgen.teachers.base import CurriculumPolicy
from curgen.teachers.dqn import (
    DQNTeacher,
    FusedAdam,
    ReplayBuffer,
    TwoStreamQNetwork,
    clip_grad_per_tensor,
    double_q_target,
    epsilon_at,
    features,
    huber_loss,
)
from tests.dqn_helpers import SMALL, fake_transitions, params, same


class FakeCMDP(gym.Env):
    """A deterministic stand-in for the curriculum MDP with its interface: obs float32 (404,), Discrete(10),
    info with "action_mask" and "n_sources". Actions 0..8 are sources, 9 the target; after 5 sources only
    the target is allowed, and any action then ends the episode as the target would."""

    max_sources = 5

    def __init__(self) -> None:
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (OBS_DIM,), np.float32)
        self.action_space = gym.spaces.Discrete(N_ACTIONS)

    def _info(self) -> dict:
        mask = np.ones(N_ACTIONS, dtype=bool)
        if self.n_sources >= self.max_sources:
            mask[:9] = False
        return {"action_mask": mask, "n_sources": self.n_sources}

    def reset(self, seed=None, options=None):
        super().reset(seed=seed)
        self.n_sources = 0
        self.obs = np.zeros(OBS_DIM, dtype=np.float32)
        self.obs[400:] = (options or {}).get("target", (0.0, 0.0, 1.0, 1.0))
        return self.obs.copy(), self._info()

    def step(self, action):
        action = int(action)
        if action == 9 or self.n_sources >= self.max_sources:
            return self.obs.copy(), -1.0 + 0.1 * self.n_sources, True, False, self._info()
        self.n_sources += 1
        self.obs[action * 40 : (action + 1) * 40] += 0.1
        return self.obs.copy(), -0.05 * (action + 1), False, False, self._info()


# --------------------------------------------------------------------------------------------------------
# Network


def n_linear(stream: nn.Module) -> int:
    return sum(isinstance(m, nn.Linear) for m in stream.modules())


def test_network_structure():
    net = TwoStreamQNetwork(task_dim=4, hidden=128)
    assert n_linear(net.task_stream) == 1
    assert n_linear(net.q_stream) == 3
    assert n_linear(net.head) == 2
    assert [layer.out_features for layer in net.q_stream] == [128, 128, 128]
    assert net.task_stream[0].in_features == 4 and net.q_stream[0].in_features == 400
    out = net(torch.zeros(7, 400), torch.zeros(7, 4))
    assert out.shape == (7, 10) and out.dtype == torch.float32


def test_time_aware_widens_task_stream():
    teacher = DQNTeacher(dataclasses.replace(SMALL, time_aware=True), planned_steps=100, seed=0)
    assert teacher.online.task_stream[0].in_features == 5
    assert DQNTeacher(SMALL, 100, 0).online.task_stream[0].in_features == 4


@pytest.mark.parametrize("zeroed", ["q_stream", "task_stream"])
def test_merge_is_an_elementwise_product(zeroed):
    torch.manual_seed(0)
    net = TwoStreamQNetwork(hidden=32)
    q1, t1, q2, t2 = torch.randn(5, 400), torch.randn(5, 4), torch.randn(5, 400), torch.randn(5, 4)
    with torch.no_grad():
        expected = torch.tanh(net.task_stream[0](t1))
        h = q1
        for layer in net.q_stream:
            h = torch.tanh(layer(h))
        torch.testing.assert_close(net.merge(q1, t1), h * expected, rtol=0, atol=0)
        for p in net.head.parameters():  # non-zero biases so the check below is not 0 == 0
            p.add_(0.1)
        last = getattr(net, zeroed)[-1]
        last.weight.zero_()
        last.bias.zero_()
        assert torch.count_nonzero(net.merge(q1, t1)) == 0
        hidden, out = net.head
        only_bias_path = out(torch.tanh(hidden.bias)).expand(5, 10)
        torch.testing.assert_close(net(q1, t1), only_bias_path)
        torch.testing.assert_close(net(q2, t2), only_bias_path)  # independent of the other stream


def test_fresh_network_outputs_the_final_bias_when_a_stream_is_zero():
    net = TwoStreamQNetwork(hidden=16)
    with torch.no_grad():
        net.task_stream[0].weight.zero_()  # zero-initialised biases: the task stream now outputs tanh(0) = 0
        out = net(torch.randn(3, 400), torch.randn(3, 4))
    torch.testing.assert_close(out, net.head[-1].bias.expand(3, 10))


def test_features():
    obs = np.arange(OBS_DIM, dtype=np.float32) / 1000
    q, t = features(obs, 3, TeacherConfig(), 5)
    assert q.shape == (400,) and t.shape == (4,) and q.dtype == t.dtype == np.float32
    np.testing.assert_array_equal(t, obs[400:])
    _, t = features(obs, 3, TeacherConfig(time_aware=True), 5)
    np.testing.assert_allclose(t, [*obs[400:], 0.6])
    q, t = features(obs, 3, TeacherConfig(goal_blind=True), 5)
    np.testing.assert_array_equal(q, obs[:400])
    assert t.shape == (4,) and not t.any()
    batch = np.stack([obs, obs])
    q, t = features(batch, np.array([0, 5]), TeacherConfig(time_aware=True), 5)
    assert q.shape == (2, 400) and t.shape == (2, 5)
    np.testing.assert_allclose(t[:, 4], [0.0, 1.0])
    with pytest.raises(ValueError):
        features(np.zeros(10, np.float32), 0, TeacherConfig(), 5)


# --------------------------------------------------------------------------------------------------------
# Pure functions


def hand_batch():
    reward = torch.tensor([1.0, -1.0, 0.5, 0.0])
    done = torch.tensor([0.0, 1.0, 0.0, 0.0])
    q_online = torch.tensor([[1.0, 3.0, 2.0], [9.0, 0.0, 0.0], [5.0, 1.0, 0.0], [0.0, 4.0, 1.0]])
    q_target = torch.tensor([[10.0, 20.0, 30.0], [7.0, 7.0, 7.0], [1.0, 2.0, 3.0], [5.0, 6.0, 1.0]])
    mask = torch.tensor([[True] * 3, [True] * 3, [False, True, True], [False, False, False]])
    return reward, done, q_online, q_target, mask


def test_double_q_target_by_hand():
    reward, done, q_online, q_target, mask = hand_batch()
    gamma = 0.9
    # Row 0: online argmax 1 -> target 20; row 1 terminal; row 2 argmax 0 -> 1; row 3 argmax 1 -> 6.
    got = double_q_target(reward, done, q_online, q_target, gamma)
    torch.testing.assert_close(got, torch.tensor([1 + 0.9 * 20, -1.0, 0.5 + 0.9 * 1, 0.9 * 6]))
    # Plain DQN bootstraps on the target net's max: 30, -, 3, 6. Differs from double Q on rows 0 and 2.
    got = double_q_target(reward, done, None, q_target, gamma, double_q=False)
    torch.testing.assert_close(got, torch.tensor([1 + 0.9 * 30, -1.0, 0.5 + 0.9 * 3, 0.9 * 6]))
    # Masked: row 2 may not take action 0, so the online argmax is 1 -> 2 (plain: max of 2, 3 -> 3); row 3
    # allows nothing and falls back to all actions.
    got = double_q_target(reward, done, q_online, q_target, gamma, next_mask=mask)
    torch.testing.assert_close(got, torch.tensor([1 + 0.9 * 20, -1.0, 0.5 + 0.9 * 2, 0.9 * 6]))
    got = double_q_target(reward, done, q_online, q_target, gamma, next_mask=mask, double_q=False)
    torch.testing.assert_close(got, torch.tensor([1 + 0.9 * 30, -1.0, 0.5 + 0.9 * 3, 0.9 * 6]))


def test_double_q_target_has_no_gradient():
    reward, done, q_online, q_target, _ = hand_batch()
    q_online.requires_grad_(True)
    q_target.requires_grad_(True)
    assert not double_q_target(reward, done, q_online, q_target, 1.0).requires_grad


def test_huber_loss_by_hand():
    q = torch.zeros(4, requires_grad=True)
    target = torch.tensor([0.5, -2.0, 3.0, 0.0], requires_grad=True)
    loss = huber_loss(q, target)
    # 0.5 * 0.5**2, |-2| - 0.5, |3| - 0.5, 0 -> mean
    assert loss.item() == pytest.approx((0.125 + 1.5 + 2.5 + 0.0) / 4)
    loss.backward()
    torch.testing.assert_close(q.grad, torch.tensor([-0.5, 1.0, -1.0, 0.0]) / 4)
    assert target.grad is None


def test_epsilon_schedule():
    cfg = TeacherConfig()  # fraction 0.05 of 1000 planned steps: 50 steps from 1.0 to 0.02
    assert epsilon_at(0, 1000, cfg) == 1.0
    assert epsilon_at(25, 1000, cfg) == pytest.approx(0.51)
    assert epsilon_at(50, 1000, cfg) == pytest.approx(0.02)
    assert epsilon_at(10_000, 1000, cfg) == pytest.approx(0.02)
    cfg = TeacherConfig(exploration_steps=10)
    assert epsilon_at(5, 1000, cfg) == pytest.approx(0.51)
    assert epsilon_at(10, 1000, cfg) == pytest.approx(0.02)
    # int(0.05 * 10) = 0 steps: the schedule lasts at least one step.
    assert epsilon_at(0, 10, TeacherConfig()) == 1.0
    assert epsilon_at(1, 10, TeacherConfig()) == pytest.approx(0.02)


def test_clip_grad_per_tensor():
    big, small, none = torch.zeros(3, requires_grad=True), torch.zeros(2, requires_grad=True), torch.zeros(2)
    big.grad = torch.tensor([60.0, 80.0, 0.0])  # norm 100
    small.grad = torch.tensor([0.6, 0.8])  # norm 1
    none.requires_grad_(True)
    clip_grad_per_tensor([big, small, none], 10.0)
    torch.testing.assert_close(big.grad, torch.tensor([6.0, 8.0, 0.0]))
    assert torch.equal(small.grad, torch.tensor([0.6, 0.8]))
    assert none.grad is None
    clip_grad_per_tensor([none], 10.0)  # nothing to clip


# --------------------------------------------------------------------------------------------------------
# Replay


def add(buffer: ReplayBuffer, i: int) -> None:
    obs = np.full(OBS_DIM, i, dtype=np.float32)
    buffer.add(obs, i % 6, i % 10, -float(i), obs + 1, i % 6 + 1, i % 2 == 0, np.arange(10) <= i)


def test_buffer_wraps_around():
    buffer = ReplayBuffer(3, seed=0)
    for i in range(5):
        add(buffer, i)
    assert len(buffer) == 3 and buffer.pos == 2
    np.testing.assert_array_equal(buffer.obs[:, 0], [3, 4, 2])
    np.testing.assert_array_equal(buffer.reward, [-3, -4, -2])
    np.testing.assert_array_equal(buffer.done, [0, 1, 1])
    batch = buffer.sample(50)
    assert set(batch.obs[:, 0]) == {2.0, 3.0, 4.0}
    np.testing.assert_array_equal(batch.next_obs[:, 0], batch.obs[:, 0] + 1)
    np.testing.assert_array_equal(batch.reward, -batch.obs[:, 0])
    np.testing.assert_array_equal(batch.action, batch.obs[:, 0] % 10)
    np.testing.assert_array_equal(batch.next_mask.sum(axis=1), batch.obs[:, 0] + 1)
    assert batch.obs.dtype == np.float32 and batch.action.dtype == np.int64 and batch.next_mask.dtype == bool


def test_buffer_sampling_is_reproducible():
    def draws(seed):
        buffer = ReplayBuffer(10, seed=seed)
        for i in range(7):
            add(buffer, i)
        return np.concatenate([buffer.sample(16).obs[:, 0] for _ in range(3)])

    np.testing.assert_array_equal(draws(1), draws(1))
    assert not np.array_equal(draws(1), draws(2))
    with pytest.raises(ValueError):
        ReplayBuffer(4, seed=0).sample(1)


# --------------------------------------------------------------------------------------------------------
# The agent's step convention


def test_learning_and_sync_steps():
    cfg = SMALL  # learning_starts 5, train_freq 1, target_network_update_freq 3
    teacher = DQNTeacher(cfg, planned_steps=100, seed=0)
    initial = params(teacher.online)
    assert same(initial, params(teacher.target))
    synced_at, updated_at = [], []
    for t, transition in enumerate(fake_transitions(20)):
        before = params(teacher.target)
        n_updates, n_syncs = teacher.n_updates, teacher.n_syncs
        loss = teacher.observe(*transition)
        assert teacher.t == t + 1
        if teacher.n_updates > n_updates:
            updated_at.append(t)
            assert np.isfinite(loss)
        else:
            assert loss is None
        if teacher.n_syncs > n_syncs:
            synced_at.append(t)
            assert same(params(teacher.target), params(teacher.online))
        else:
            assert same(params(teacher.target), before)
        if t < cfg.learning_starts:
            assert same(params(teacher.online), initial)
    assert updated_at == list(range(5, 20))
    assert synced_at == [6, 9, 12, 15, 18]


def test_train_freq_and_learning_off():
    teacher = DQNTeacher(dataclasses.replace(SMALL, train_freq=2), planned_steps=100, seed=0)
    updated_at = []
    for t, transition in enumerate(fake_transitions(12)):
        n = teacher.n_updates
        teacher.observe(*transition)
        if teacher.n_updates > n:
            updated_at.append(t)
    assert updated_at == [6, 8, 10]
    teacher.learning = False
    before = params(teacher.online), teacher.n_syncs
    for transition in fake_transitions(10, seed=1):
        assert teacher.observe(*transition) is None
    assert same(params(teacher.online), before[0]) and teacher.n_syncs == before[1]
    assert teacher.t == 22 and len(teacher.buffer) == 22


def test_act():
    cfg = dataclasses.replace(SMALL, exploration_steps=1, exploration_final_eps=0.0)
    teacher = DQNTeacher(cfg, planned_steps=100, seed=0)
    obs = np.random.default_rng(0).random(OBS_DIM, dtype=np.float32)
    info = {"action_mask": np.ones(N_ACTIONS, bool), "n_sources": 0}
    assert teacher.epsilon == 1.0
    assert len({teacher.act(obs, info) for _ in range(200)}) == N_ACTIONS  # uniform over all actions
    greedy = int(np.argmax(teacher.q_values(obs, info)))
    state = teacher.rng.bit_generator.state
    assert teacher.act(obs, info, explore=False) == greedy
    assert teacher.rng.bit_generator.state == state  # no draw without exploration
    teacher.t = 1  # epsilon 0
    assert teacher.act(obs, info) == greedy


def test_act_with_mask_forced():
    cfg = dataclasses.replace(SMALL, mask_forced=True, exploration_steps=1, exploration_final_eps=0.0)
    teacher = DQNTeacher(cfg, planned_steps=100, seed=0)
    obs = np.random.default_rng(0).random(OBS_DIM, dtype=np.float32)
    target_only = {"action_mask": np.arange(N_ACTIONS) == 9, "n_sources": 5}
    assert {teacher.act(obs, target_only) for _ in range(50)} == {9}
    mask = np.zeros(N_ACTIONS, bool)
    mask[[2, 5]] = True
    assert {teacher.act(obs, {"action_mask": mask, "n_sources": 1}) for _ in range(100)} == {2, 5}
    q = teacher.q_values(obs, {"n_sources": 1})
    assert teacher.act(obs, {"action_mask": mask, "n_sources": 1}, explore=False) == [2, 5][int(q[5] > q[2])]


# --------------------------------------------------------------------------------------------------------
# Determinism


def drive(seed: int, cfg: TeacherConfig = SMALL) -> tuple[list[int], list[torch.Tensor]]:
    teacher = DQNTeacher(cfg, planned_steps=40, seed=seed)
    actions = []
    for transition in fake_transitions(30):
        actions.append(teacher.act(transition[0], transition[1]))
        teacher.observe(*transition)
    return actions, params(teacher.online)


def test_same_seed_same_teacher_other_seed_differs():
    # The legacy global NumPy stream is read only to check that nothing draws from it.
    torch_state, np_state = torch.random.get_rng_state(), np.random.get_state()  # noqa: NPY002
    actions, weights = drive(3)
    assert torch.equal(torch.random.get_rng_state(), torch_state)  # the global streams stay untouched
    assert np.random.get_state()[1].tolist() == np_state[1].tolist()  # noqa: NPY002
    torch.manual_seed(12345)  # and are not read either
    actions2, weights2 = drive(3)
    assert actions == actions2 and same(weights, weights2)
    actions3, weights3 = drive(4)
    assert actions != actions3 and not same(weights, weights3)


def test_a_teacher_is_a_function_of_its_seed_and_what_it_saw_step_by_step():
    """Two teachers of one seed fed the same transitions agree after every step, in action, loss and both
    networks' weights (not only at the end), whatever else ran between their steps."""
    a, b = DQNTeacher(SMALL, planned_steps=40, seed=5), DQNTeacher(SMALL, planned_steps=40, seed=5)
    other = DQNTeacher(SMALL, planned_steps=40, seed=6)
    losses = 0
    for tr in fake_transitions(30):
        assert a.act(tr[0], tr[1]) == b.act(tr[0], tr[1])
        other.observe(*tr)  # another teacher learning in between shares no state with them
        loss = a.observe(*tr)
        assert loss == b.observe(*tr)
        losses += loss is not None
        assert same(params(a.online), params(b.online)) and same(params(a.target), params(b.target))
    assert losses == 30 - SMALL.learning_starts and a.n_syncs == b.n_syncs > 0


def test_the_teachers_implement_the_policy_interface():
    teacher = DQNTeacher(SMALL, planned_steps=40, seed=0, label="variant")
    assert isinstance(teacher, CurriculumPolicy) and teacher.label == "variant" and teacher.learning


def test_time_feature_divides_by_the_cmdp_cap():
    obs = np.zeros(OBS_DIM, np.float32)
    _, five = features(obs, 2, TeacherConfig(time_aware=True), 5)
    _, eight = features(obs, 2, TeacherConfig(time_aware=True), 8)
    assert five[-1] == np.float32(2) / np.float32(5) and eight[-1] == np.float32(2) / np.float32(8)


# --------------------------------------------------------------------------------------------------------
# End to end


def train(env, teacher, n_episodes, options=None):
    """n_episodes of `run_episode`; options: a function of the episode index, or None."""
    return [run_episode(env, teacher, options(i) if options else None) for i in range(n_episodes)]


def test_run_episode_end_to_end():
    env = FakeCMDP()
    teacher = DQNTeacher(dataclasses.replace(SMALL, exploration_steps=20), planned_steps=100, seed=0)
    records = run_episode(env, teacher, options={"target": (0.1, 0.2, 0.3, 0.4)})
    assert 1 <= len(records) <= 6 and records[-1]["terminated"]
    assert not any(r["terminated"] for r in records[:-1])
    assert teacher.t == len(records)
    assert [r["epsilon"] for r in records] == [epsilon_at(t, 100, teacher.config) for t in range(len(records))]
    n = 0
    for r in records[:-1]:  # sources cost 0.05 (a + 1); the target 1 - 0.1 n_sources
        assert r["reward"] == pytest.approx(-0.05 * (r["action"] + 1))
        n += 1
        assert r["info"]["n_sources"] == n
    assert records[-1]["reward"] == pytest.approx(-1.0 + 0.1 * n)
    assert set(records[0]) == {"action", "reward", "epsilon", "loss", "terminated", "truncated", "info"}

    episodes = train(env, teacher, 8, options=lambda i: {"target": (i / 8, 0.0, 1.0, 1.0)})
    steps = sum(len(e) for e in episodes) + len(records)
    assert teacher.t == steps and teacher.n_updates == steps - SMALL.learning_starts
    assert all(np.isfinite(r["loss"]) for e in episodes for r in e if r["loss"] is not None)

    frozen = params(teacher.online), teacher.t
    teacher.learning = False
    records = run_episode(env, teacher, explore=False)
    assert teacher.t == frozen[1] and same(params(teacher.online), frozen[0])
    assert all(r["epsilon"] == 0.0 and r["loss"] is None for r in records)
    again = run_episode(env, teacher, explore=False)
    assert [r["action"] for r in again] == [r["action"] for r in records]


def test_run_episode_is_deterministic():
    def run(seed):
        teacher = DQNTeacher(SMALL, planned_steps=60, seed=seed)
        episodes = train(FakeCMDP(), teacher, 10)
        return [r["action"] for e in episodes for r in e], params(teacher.online)

    actions, weights = run(0)
    actions2, weights2 = run(0)
    assert actions == actions2 and same(weights, weights2)
    assert not same(weights, run(1)[1])


def test_fused_adam_equals_torch_adam_bit_for_bit():
    torch.manual_seed(0)
    ours = [torch.randn(5, 3, requires_grad=True), torch.randn(7, requires_grad=True)]
    theirs = [p.detach().clone().requires_grad_(True) for p in ours]
    mine, reference = FusedAdam(ours, lr=5e-4), torch.optim.Adam(theirs, lr=5e-4, eps=1e-8, fused=True)
    for step in range(20):
        for a, b in zip(ours, theirs, strict=True):
            g = torch.randn_like(a) * (step + 1)
            a.grad, b.grad = g.clone(), g.clone()
        mine.step()
        reference.step()
        mine.zero_grad()
        reference.zero_grad()
    for a, b in zip(ours, theirs, strict=True):
        assert torch.equal(a, b)
