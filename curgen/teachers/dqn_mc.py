"""A DQN for this CMDP as an RL engineer would build it: the paper's two-stream network kept, with what
paper.md found and what the CMDP's shape suggests changed. Each change is a named deviation from the paper's
teacher (`curgen.teachers.dqn.DQNTeacher`), with the field of `curgen.config.DQNMCConfig` that controls it (the
frame of 4 is the form's, `curgen.teachers.FORMS`):

1. **The forced step masked** (always on). After the 5th source the teacher acts, and its returns are
   computed, as the environment executes: only the target is allowed (`info["action_mask"]`). paper.md
   ("Teacher ablation") found this the one change that matters for the paper's DQN.
2. **A time feature** (always on): the sources used so far / 5 enter the task stream, so a state after the
   5th source is not confused with one before it.
3. **Monte-Carlo returns** (always on). An episode lasts at most 6 steps and gamma = 1, so the return of a
   step is known exactly at the episode's end: G_t = sum of the rewards from t on (minus the student steps
   from t on, / reward_scale). The network regresses Q(s_t, a_t) on G_t (Huber loss), with no bootstrap and
   hence no target network and none of the max-over-untrained-actions overestimation that paper.md blames
   for the paper's teacher using all 5 sources. The value learned is that of the exploring policy (as
   Sarsa's), which tends to the greedy one as epsilon falls.
4. **Target features that tell rooms apart** (both forms). Blind (``dqn-mc``) the task stream sees the world
   coordinates (start x, start y, goal x, goal y) / 9 and the start and goal rooms as one-hot (4 + 4), and
   the network's 10 outputs are the CMDP's actions. Handed the square's symmetries (``dqn-mc+symmetry``) the
   teacher works in the target's canonical frame (`curgen.teachers.frame`): the Q-table is permuted into that
   frame, the task stream sees the canonical coordinates / 9 and the relation as one-hot (3), and the
   outputs are canonical actions, mapped back to the world for each target; the 8 targets alike up to
   symmetry are one to the network (as AlphaGo's dihedral symmetry is, here by construction rather than by
   augmentation).
5. **Updates per episode** (``updates_per_episode``): the returns exist only at the episode's end, so the
   gradient steps are taken then, a fixed number per episode, on minibatches drawn uniformly from the last
   ``buffer_size`` steps.
6. **Exploration by episodes** (``exploration_episodes``): epsilon falls linearly from 1 to
   ``final_epsilon`` over that many episodes, then stays (the paper: over 5% of the planned steps).

Kept from the paper's teacher: the network (task stream one layer, Q-table stream three, element-wise
product, one hidden layer, 10 outputs; 128 tanh units; Glorot weights, zero biases), Adam at 5e-4 with TF's
epsilon (`FusedAdam`), the Huber loss, per-tensor gradient clipping to norm 10, minibatches of 64, a replay
memory of 5000 steps, the CMDP's reward scale. Features it uses (`curgen.teachers.FORMS`): blind, the
student's Q-table (obs[:400]), the target's cells and rooms, the sources used so far and the CMDP's rewards;
with the symmetries, the same seen in the target's canonical frame (the relation in place of the rooms).
"""

from __future__ import annotations

import numpy as np
import torch

from curgen.config import DQNMCConfig, RunConfig
from curgen.seeding import TEACHER_KEYS
from curgen.teachers import fixed_order, frame, torch_private
from curgen.teachers.base import InCanonicalFrame, check_planned
from curgen.teachers.dqn import FusedAdam, TwoStreamQNetwork, clip_grad_per_tensor, huber_loss, stack_of_one
from curgen.world import gridworld as gw

Q_DIM = gw.N_CELLS * gw.N_MOVES
N_ACTIONS = gw.N_TASK_KINDS
SEED_KEY = TEACHER_KEYS["dqn-mc"]
"""Spawn key of the teacher's generators under the run seed (distinct from curgen.seeding's keys)."""


def monte_carlo_returns(rewards) -> np.ndarray:
    """G_t = sum of rewards[t:], float64 (n,), for an episode's rewards (n,) (gamma = 1)."""
    return np.cumsum(np.asarray(rewards, dtype=np.float64)[::-1])[::-1].copy()


def task_dim(symmetry: bool) -> int:
    """Width of the task stream's input: 4 coordinates + 3 relation (with ``symmetry``) or 8 room one-hots + 1
    time."""
    return 4 + (3 if symmetry else 8) + 1


def task_features(task: int, n_sources: int, symmetry: bool, max_sources: int = 5) -> np.ndarray:
    """Task-stream input float32 (task_dim(symmetry),) of target ``task`` after ``n_sources`` sources: in the
    target's canonical frame with ``symmetry``, else in the world's."""
    if symmetry:
        start, goal = frame.canonical_cells(task)
        rooms = np.eye(3)[frame.relation_of(task)]
    else:
        start, goal = (int(c) for c in gw.TASKS[task])
        rooms = np.concatenate([np.eye(4)[gw.ROOM_OF[start]], np.eye(4)[gw.ROOM_OF[goal]]])
    (sx, sy), (gx, gy) = gw.coords(start), gw.coords(goal)
    coords = np.array([sx, sy, gx, gy], dtype=np.float64) / (gw.SIZE - 1)
    return np.concatenate([coords, rooms, [n_sources / max_sources]]).astype(np.float32)


def linear_epsilon(episode: int, episodes: int, final: float) -> float:
    """Epsilon at CMDP episode ``episode`` (0-based): linear from 1 to ``final`` over ``episodes``, then flat."""
    fraction = min(episode / episodes, 1.0)
    return 1.0 + fraction * (final - 1.0)


class MCReplay:
    """The last ``capacity`` steps as (Q-table features float32 (400,), task features float32 (d,), action,
    return), sampled uniformly with replacement by its own generator."""

    def __init__(self, capacity: int, task_dim: int, rng: np.random.Generator) -> None:
        self.capacity, self.rng = capacity, rng
        self.q = np.zeros((capacity, Q_DIM), dtype=np.float32)
        self.task = np.zeros((capacity, task_dim), dtype=np.float32)
        self.action = np.zeros(capacity, dtype=np.int64)
        self.ret = np.zeros(capacity, dtype=np.float32)
        self.pos = self.size = 0

    def add(self, q: np.ndarray, task: np.ndarray, action: int, ret: float) -> None:
        i = self.pos
        self.q[i], self.task[i], self.action[i], self.ret[i] = q, task, action, ret
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> tuple[np.ndarray, ...]:
        idx = self.rng.integers(0, self.size, size=batch_size)
        return self.q[idx], self.task[idx], self.action[idx], self.ret[idx]


class DQNMCTeacher(InCanonicalFrame):
    """See the module docstring. ``seed``: the run seed; `numpy.random.SeedSequence(seed,
    spawn_key=SEED_KEY).spawn(3)` seeds the network's initialisation, the exploration draws and the replay
    sampling. The global torch and NumPy generators are neither used nor advanced.

    State: ``episode`` (episodes learned from: the epsilon clock), ``n_updates``; the current episode's
    steps (``trajectory``) until its end, when they enter the replay memory with their returns. ``symmetry``:
    whether it is handed the square's symmetries (it then works in the target's canonical frame)."""

    label = "dqn-mc"

    def __init__(self, config: DQNMCConfig, seed: int, max_sources: int = 5, symmetry: bool = False) -> None:
        self.config = config
        self.max_sources = max_sources
        self.symmetry = symmetry
        init_seq, explore_seq, replay_seq = np.random.SeedSequence(seed, spawn_key=SEED_KEY).spawn(3)
        generator = torch.Generator().manual_seed(int(init_seq.generate_state(1, np.uint64)[0]))
        with torch.random.fork_rng(devices=[]):
            self.network = TwoStreamQNetwork(task_dim(symmetry), config.hidden, generator=generator,
                                             arithmetic=config.arithmetic)
        self.optimizer = FusedAdam(self.network.parameters(), config.lr)
        self.rng = np.random.default_rng(explore_seq)
        self.replay = MCReplay(config.buffer_size, task_dim(symmetry), np.random.default_rng(replay_seq))
        self.episode = 0
        self.n_updates = 0
        self.learning = True
        self.trajectory: list[tuple[np.ndarray, np.ndarray, int, float]] = []

    @property
    def epsilon(self) -> float:
        return linear_epsilon(self.episode, self.config.exploration_episodes, self.config.final_epsilon)

    def inputs(self, obs: np.ndarray, task: int, n_sources: int) -> tuple[np.ndarray, np.ndarray]:
        """(Q-table features float32 (400,), task features float32 (task_dim,)) of one observation."""
        q = np.asarray(obs[:Q_DIM], dtype=np.float32)
        if self.symmetry:
            q = frame.canonical_q(task, q)
        return np.ascontiguousarray(q), task_features(task, n_sources, self.symmetry, self.max_sources)



    @torch.no_grad()
    def q_values(self, obs: np.ndarray, info: dict) -> np.ndarray:
        """The network's values float32 (10,) of its own-frame actions in this state."""
        q, t = self.inputs(obs, int(info["target"]), int(info["n_sources"]))
        if self.config.arithmetic == "fixed-order":
            return fixed_order.values(stack_of_one(self.network.parameters()), q[None, None], t[None, None])[0, 0]
        return self.network(torch.from_numpy(q)[None], torch.from_numpy(t)[None])[0].numpy()

    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        """Epsilon-greedy over the allowed actions (one uniform draw, then a uniform allowed action if it falls
        below epsilon), else the allowed action of highest value (ties: lowest own-frame index)."""
        task = int(info["target"])
        mask = np.asarray(info["action_mask"], dtype=bool)
        own_mask = mask[frame.INVERSE_ACTION_MAP[frame.frame_of(task)]] if self.symmetry else mask
        allowed = np.flatnonzero(own_mask)
        if explore and self.rng.random() < self.epsilon:
            return self.to_world(task, int(allowed[self.rng.integers(allowed.size)]))
        values = np.where(own_mask, self.q_values(obs, info), -np.inf)
        return self.to_world(task, int(np.argmax(values)))

    def observe(self, obs, info, action, reward, next_obs, next_info, done) -> float | None:
        """Keep the step; at the episode's end push every step with its Monte-Carlo return into the replay
        memory and take ``updates_per_episode`` gradient steps. Returns the mean loss of those, or None."""
        if not self.learning:
            return None
        task = int(info["target"])
        q, t = self.inputs(obs, task, int(info["n_sources"]))
        self.trajectory.append((q, t, self.to_own(task, int(action)), float(reward)))
        if not done:
            return None
        returns = monte_carlo_returns([step[3] for step in self.trajectory])
        for (q, t, a, _), g in zip(self.trajectory, returns, strict=True):
            self.replay.add(q, t, a, g)
        self.trajectory = []
        self.episode += 1
        losses = [self.learn_step(*self.replay.sample(self.config.batch_size))
                  for _ in range(self.config.updates_per_episode)]
        return float(np.mean(losses)) if losses else None

    def learn_step(self, q: np.ndarray, task: np.ndarray, action: np.ndarray, ret: np.ndarray) -> float:
        """One Adam step on the mean Huber loss of Q(s, a) - G over a minibatch; the loss before the step. With
        ``config.arithmetic`` "fixed-order", the same step in `curgen.teachers.fixed_order`'s kernels, on the same
        parameters and `FusedAdam`'s moments and step counts (the kernel leaves no ``.grad``)."""
        if self.config.arithmetic == "fixed-order":
            adam = self.optimizer
            torch_private.foreach_add_(adam.steps, 1.0)
            losses = fixed_order.learn_mc(
                stack_of_one(self.network.parameters()), stack_of_one(adam.exp_avg), stack_of_one(adam.exp_avg_sq),
                q[None], task[None], action[None], ret[None], int(adam.steps[0].item()), self.config)
            self.n_updates += 1
            return float(losses[0])
        values = self.network(torch.from_numpy(q), torch.from_numpy(task))
        taken = values.gather(1, torch.from_numpy(action)[:, None]).squeeze(1)
        loss = huber_loss(taken, torch.from_numpy(ret))
        self.optimizer.zero_grad()
        loss.backward()
        clip_grad_per_tensor(self.network.parameters(), self.config.grad_norm_clipping)
        self.optimizer.step()
        self.n_updates += 1
        return loss.item()


def make(config: RunConfig, planned_episodes: int, seed: int, symmetry: bool = False) -> DQNMCTeacher:
    """A fresh `DQNMCTeacher` with the hyperparameters ``config.dqn_mc`` and run seed ``seed``, handed the
    square's symmetries if ``symmetry`` (else the blind form, ``dqn-mc``)."""
    check_planned(planned_episodes)
    return DQNMCTeacher(config.dqn_mc, seed, config.cmdp.max_sources, symmetry)
