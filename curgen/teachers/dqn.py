"""The teacher: a DQN over the paper's two-stream universal value function, acting in the curriculum MDP.

Paper, section 4, "Architecture and Learning Parameters": the task/goal features pass through one hidden
layer, the agent-knowledge features (the student's Q-table) through three; every hidden layer has 128 tanh
units; the streams are merged by element-wise product and pass through a final hidden layer to the
action-values (Figure 2). The learning parameters (`TeacherConfig`) are named after OpenAI Baselines'
`deepq.learn`, and what the paper leaves open follows that code: Huber loss, double-Q targets, Adam with TF's
epsilon, per-tensor gradient clipping, a linear epsilon schedule, uniform replay.

The module has three layers, so each can be tested alone:

- the network `TwoStreamQNetwork` and the input builder `features`;
- pure functions `epsilon_at`, `double_q_target`, `huber_loss`, `clip_grad_per_tensor`;
- the stateful `ReplayBuffer`, `FusedAdam` and `DQNTeacher`, a `curgen.cmdp.CurriculumPolicy` that
  `curgen.cmdp.run_episode` drives.

The network's arithmetic is torch's, or with `TeacherConfig.arithmetic` "fixed-order" that of
`curgen.teachers.fixed_order`'s numba kernels: the same network and update, to a few float32 ulps, whose bits
are the same on every x86-64 CPU type.

What the teacher reads of the curriculum MDP (`curgen.cmdp`): an observation float32 (404,), the student's
scaled Q-table (400 values) then the target task's 4 scaled coordinates; ``info["action_mask"]`` (bool (10,),
the actions allowed in the returned state) and ``info["n_sources"]`` (int, source tasks used so far this
episode); the reward, minus the (scaled) student steps.

Step convention (`DQNTeacher.observe`). Let t = 0, 1, 2, ... index the transitions observed. After storing
transition t, and only while ``learning`` is on:

- a gradient step is taken iff ``t >= learning_starts and t % train_freq == 0``;
- then the target network is synced iff ``t >= learning_starts and t % target_network_update_freq == 0``.

With the defaults (learning_starts 64, train_freq 1, target_network_update_freq 50): gradient steps at
t = 64, 65, ...; syncs at t = 100, 150, 200, ..., each after that step's gradient step. Baselines' loop is
the same except that it tests ``t > learning_starts``; the two differ only at t = learning_starts. The target
network is also a copy of the online one at construction, as Baselines' initial `update_target()`.
"""

from __future__ import annotations

import copy
from collections.abc import Iterable
from typing import Any, NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from curgen.checks import check_int
from curgen.cmdp import N_ACTIONS, OBS_DIM, Q_DIM, TASK_DIM
from curgen.config import TeacherConfig
from curgen.teachers import fixed_order, representation, torch_private

# --------------------------------------------------------------------------------------------------------
# Network and its inputs


class TwoStreamQNetwork(nn.Module):
    """The paper's Figure 2: a universal value function Q(student knowledge, target task, action).

    ``task_stream`` (one layer), ``q_stream`` (three layers) and ``head`` (a hidden layer, then the output
    layer to the action-values) hold the `nn.Linear` layers; every layer but the output one is followed by
    tanh. The streams' outputs are multiplied element-wise (`merge`). `forward` applies the layers'
    parameters with `F.linear` instead of calling the modules (so module hooks do not fire): module calls
    cost about 10% of a batch-64 forward here and 20% of a batch-1 one.

    Initialisation: Glorot-uniform weights and zero biases, the defaults of the TF layers Baselines builds
    its networks from (`tf.contrib.layers.fully_connected`). Assumption: the paper does not say. Construct it
    inside `torch.random.fork_rng` (as `DQNTeacher` does) and pass ``generator`` to keep the global stream
    untouched. With ``arithmetic`` "fixed-order" (`TeacherConfig.arithmetic`) the same draws give the weights
    torch's AVX2 and AVX-512 kernels give, on any CPU (`curgen.teachers.fixed_order.glorot_uniform_`).
    """

    def __init__(
        self,
        task_dim: int = TASK_DIM,
        hidden: int = 128,
        q_dim: int = Q_DIM,
        n_actions: int = N_ACTIONS,
        generator: torch.Generator | None = None,
        arithmetic: str = "torch",
    ) -> None:
        super().__init__()
        self.task_dim, self.q_dim, self.n_actions = task_dim, q_dim, n_actions
        self.task_stream = nn.ModuleList([nn.Linear(task_dim, hidden)])
        self.q_stream = nn.ModuleList(
            [nn.Linear(q_dim, hidden), nn.Linear(hidden, hidden), nn.Linear(hidden, hidden)]
        )
        self.head = nn.ModuleList([nn.Linear(hidden, hidden), nn.Linear(hidden, n_actions)])
        with torch.no_grad():
            for module in self.modules():
                if isinstance(module, nn.Linear):
                    if arithmetic == "fixed-order":
                        fixed_order.glorot_uniform_(module.weight, generator)
                    else:
                        nn.init.xavier_uniform_(module.weight, generator=generator)
                    nn.init.zeros_(module.bias)

    @staticmethod
    def _tanh_layers(x: torch.Tensor, layers: nn.ModuleList) -> torch.Tensor:
        for layer in layers:
            x = torch.tanh(F.linear(x, layer.weight, layer.bias))
        return x

    def merge(self, q_features: torch.Tensor, task_features: torch.Tensor) -> torch.Tensor:
        """Merged representation float32 (B, hidden): q stream's output times task stream's output."""
        q_out = self._tanh_layers(q_features, self.q_stream)
        return q_out * self._tanh_layers(task_features, self.task_stream)

    def forward(self, q_features: torch.Tensor, task_features: torch.Tensor) -> torch.Tensor:
        """Action-values float32 (B, 10) from q_features float32 (B, 400) and task_features (B, task_dim)."""
        hidden, out = self.head
        x = torch.tanh(F.linear(self.merge(q_features, task_features), hidden.weight, hidden.bias))
        return F.linear(x, out.weight, out.bias)


def represented_dim(config: TeacherConfig) -> int:
    """Width of the target's features in the observation the network reads: the CMDP's 4 coordinates, or the
    representation's width (`curgen.teachers.representation`)."""
    if config.representation == "coordinates":
        return TASK_DIM
    representation.check_name(config.representation)
    return representation.REPRESENTATIONS[config.representation].dim


def task_dim(config: TeacherConfig) -> int:
    """Width of the task stream's input: the target's features (`represented_dim`), plus n_sources / max_sources
    when time-aware."""
    return represented_dim(config) + 1 if config.time_aware else represented_dim(config)


def features(
    obs: np.ndarray, n_sources: int | np.ndarray, config: TeacherConfig, max_sources: int
) -> tuple[np.ndarray, np.ndarray]:
    """The network's inputs from observations.

    obs: float (..., 400 + represented_dim(config)), one observation or a batch: the CMDP's (404 wide) or, with
    another representation, the one `curgen.teachers.shown` builds; n_sources: int or int array (...,), the
    sources used before the observation; max_sources: the CMDP's cap (`CMDPConfig.max_sources`). Returns float32
    arrays q_feat (..., 400), a view of obs, and task_feat (..., task_dim(config)). Time-aware appends
    n_sources / max_sources, in [0, 1], to the task features; goal-blind zeros the whole task-stream input
    (the config's definition), the time feature included.
    """
    obs = np.asarray(obs, dtype=np.float32)
    width = Q_DIM + represented_dim(config)
    if obs.shape[-1] != width:
        raise ValueError(f"an observation has {obs.shape[-1]} features; the teacher expects {width}")
    q_feat = obs[..., :Q_DIM]  # a strided view: gemm reads it in place, a copy would cost more
    if config.goal_blind:
        return q_feat, np.zeros((*obs.shape[:-1], task_dim(config)), dtype=np.float32)
    task_feat = obs[..., Q_DIM:]
    if config.time_aware:
        time = np.asarray(n_sources, dtype=np.float32)[..., None] / np.float32(max_sources)
        task_feat = np.concatenate([task_feat, np.broadcast_to(time, (*obs.shape[:-1], 1))], axis=-1)
    return q_feat, np.ascontiguousarray(task_feat)


# --------------------------------------------------------------------------------------------------------
# Pure functions of the update


def epsilon_at(t: int, planned_steps: int, config: TeacherConfig) -> float:
    """Exploration rate at step t (0-based), Baselines' `LinearSchedule`: from exploration_initial_eps to
    exploration_final_eps linearly over `exploration_steps` steps if set, else over
    int(exploration_fraction x planned_steps) (at least 1), then constant."""
    if config.exploration_steps is not None:
        schedule_steps = config.exploration_steps
    else:
        schedule_steps = max(1, int(config.exploration_fraction * planned_steps))
    fraction = min(float(t) / schedule_steps, 1.0)
    initial, final = config.exploration_initial_eps, config.exploration_final_eps
    return initial + fraction * (final - initial)


@torch.no_grad()
def double_q_target(
    reward: torch.Tensor,
    done: torch.Tensor,
    q_next_online: torch.Tensor | None,
    q_next_target: torch.Tensor,
    gamma: float,
    next_mask: torch.Tensor | None = None,
    double_q: bool = True,
) -> torch.Tensor:
    """Bootstrapped targets float32 (B,), without gradient (Baselines' `build_train`).

    reward, done: float (B,), done 1 for terminal next states; q_next_online, q_next_target: float (B, 10),
    the online and target networks' values of the next states (q_next_online may be None without
    double_q); next_mask: optional bool (B, 10), the actions allowed in the next states. Any leading
    dimensions (T, B, ...) work the same (`curgen.teachers.stacked` passes T teachers' batches).

    target = reward + gamma (1 - done) q_next_target[a*], with a* = argmax of q_next_online (double Q,
    van Hasselt et al. 2016) or of q_next_target (plain DQN), over the allowed actions when next_mask is
    given. A row whose mask allows nothing is treated as allowing everything, so the target stays finite.
    """
    mask = None
    if next_mask is not None:
        mask = next_mask | ~next_mask.any(dim=-1, keepdim=True)
    scores = q_next_online if double_q else q_next_target
    if scores is None:
        raise ValueError("double_q needs q_next_online")
    if mask is not None:
        scores = scores.masked_fill(~mask, -torch.inf)
    best = scores.argmax(dim=-1, keepdim=True)
    q_best = q_next_target.gather(-1, best).squeeze(-1)
    return torch.addcmul(reward, 1.0 - done, q_best, value=gamma)


def huber_loss(q_taken: torch.Tensor, target: torch.Tensor) -> torch.Tensor:
    """Mean over the batch of the Huber loss with delta 1 of q_taken - target, both float (B,) (Baselines'
    `U.huber_loss` then `tf.reduce_mean`); no gradient flows into target."""
    return F.huber_loss(q_taken, target.detach(), reduction="mean", delta=1.0)


@torch.no_grad()
def clip_grad_per_tensor(parameters: Iterable[torch.Tensor], max_norm: float) -> None:
    """Clip each parameter's gradient to L2 norm max_norm on its own, in place, as Baselines'
    `minimize_and_clip` does with `tf.clip_by_norm` per variable: g <- g * max_norm / max(|g|, max_norm).
    Parameters without a gradient are skipped. A few fused `_foreach` kernels (`torch_private`), no host syncs."""
    grads = [p.grad for p in parameters if p.grad is not None]
    if not grads:
        return
    norms = torch.stack(torch_private.foreach_norm(grads))
    scales = max_norm / norms.clamp_min(max_norm)
    torch_private.foreach_mul_(grads, scales.unbind(0))


# --------------------------------------------------------------------------------------------------------
# Replay


class Batch(NamedTuple):
    """A minibatch of B transitions as NumPy arrays (fresh copies, not views of the buffer)."""

    obs: np.ndarray  # float32 (B, 404)
    n_sources: np.ndarray  # int64 (B,)
    action: np.ndarray  # int64 (B,)
    reward: np.ndarray  # float32 (B,)
    next_obs: np.ndarray  # float32 (B, 404)
    next_n_sources: np.ndarray  # int64 (B,)
    done: np.ndarray  # float32 (B,), 1.0 if the next state is terminal
    next_mask: np.ndarray  # bool (B, 10), actions allowed in the next state


class ReplayBuffer:
    """Circular replay memory of the last `capacity` transitions in preallocated arrays (Baselines'
    `ReplayBuffer`), sampled uniformly with replacement by its own generator.

    seed: anything `numpy.random.default_rng` takes (int, SeedSequence, Generator).
    """

    def __init__(self, capacity: int, seed: Any, obs_dim: int = OBS_DIM, n_actions: int = N_ACTIONS) -> None:
        check_int("capacity", capacity, 1)
        self.capacity = capacity
        self.rng = np.random.default_rng(seed)
        self.obs = np.zeros((capacity, obs_dim), dtype=np.float32)
        self.n_sources = np.zeros(capacity, dtype=np.int64)
        self.action = np.zeros(capacity, dtype=np.int64)
        self.reward = np.zeros(capacity, dtype=np.float32)
        self.next_obs = np.zeros((capacity, obs_dim), dtype=np.float32)
        self.next_n_sources = np.zeros(capacity, dtype=np.int64)
        self.done = np.zeros(capacity, dtype=np.float32)
        self.next_mask = np.zeros((capacity, n_actions), dtype=bool)
        self.pos = 0
        """Slot the next transition is written to."""
        self.size = 0

    def __len__(self) -> int:
        return self.size

    def add(
        self,
        obs: np.ndarray,
        n_sources: int,
        action: int,
        reward: float,
        next_obs: np.ndarray,
        next_n_sources: int,
        done: bool,
        next_mask: np.ndarray,
    ) -> None:
        """Store one transition, overwriting the oldest once full."""
        i = self.pos
        self.obs[i] = obs
        self.n_sources[i] = n_sources
        self.action[i] = action
        self.reward[i] = reward
        self.next_obs[i] = next_obs
        self.next_n_sources[i] = next_n_sources
        self.done[i] = float(done)
        self.next_mask[i] = next_mask
        self.pos = (i + 1) % self.capacity
        self.size = min(self.size + 1, self.capacity)

    def sample(self, batch_size: int) -> Batch:
        """batch_size transitions drawn uniformly with replacement from the stored ones (Baselines draws
        indices in [0, len) the same way)."""
        if self.size == 0:
            raise ValueError("cannot sample from an empty replay buffer")
        idx = self.rng.integers(0, self.size, size=batch_size)
        return Batch(
            self.obs[idx], self.n_sources[idx], self.action[idx], self.reward[idx],
            self.next_obs[idx], self.next_n_sources[idx], self.done[idx], self.next_mask[idx],
        )  # fmt: skip



# --------------------------------------------------------------------------------------------------------
# The agent


class FusedAdam:
    """Adam (TF's epsilon 1e-8, as Baselines' `tf.train.AdamOptimizer(lr)`) as one call of torch's fused CPU
    kernel per step: the arithmetic of ``torch.optim.Adam(params, lr, eps=1e-8, fused=True)``, bit for bit
    (tests/test_dqn.py), without its per-step Python bookkeeping, which costs about an eighth of a batch-64
    update.

    params: the tensors to optimise (all with gradients after each backward pass).
    """

    def __init__(self, params: Iterable[torch.Tensor], lr: float, betas: tuple[float, float] = (0.9, 0.999),
                 eps: float = 1e-8) -> None:
        self.params = list(params)
        self.lr, self.betas, self.eps = float(lr), betas, float(eps)
        self.exp_avg = [torch.zeros_like(p) for p in self.params]
        self.exp_avg_sq = [torch.zeros_like(p) for p in self.params]
        self.steps = [torch.zeros((), dtype=torch.float32) for _ in self.params]

    def zero_grad(self) -> None:
        for p in self.params:
            p.grad = None

    @torch.no_grad()
    def step(self) -> None:
        torch_private.foreach_add_(self.steps, 1.0)
        fused_adam(self.params, [p.grad for p in self.params], self.exp_avg, self.exp_avg_sq, self.steps, self.lr,
                   self.betas, self.eps)


@torch.no_grad()
def fused_adam(params: list[torch.Tensor], grads: list[torch.Tensor], exp_avg: list[torch.Tensor],
               exp_avg_sq: list[torch.Tensor], steps: list[torch.Tensor], lr: float,
               betas: tuple[float, float] = (0.9, 0.999), eps: float = 1e-8) -> None:
    """One Adam step in place, torch's fused CPU kernel over the lists; ``steps`` (one float32 scalar tensor per
    parameter) hold the step number, already counting this one. Shared by `FusedAdam` and the stacked
    teachers (`curgen.teachers.stacked.adam_step`), so both run the same arithmetic."""
    torch_private.fused_adam_(params, grads, exp_avg, exp_avg_sq, steps, lr, betas[0], betas[1], eps)



class DQNTeacher:
    """The teacher agent: epsilon-greedy DQN with replay and a target network (see the module docstring for
    the step convention).

    config: TeacherConfig; planned_steps: the CMDP steps the run plans (sets the epsilon schedule's length
    through exploration_fraction); seed: the root of all the teacher's randomness, split by
    `numpy.random.SeedSequence(seed).spawn(3)` into network init, exploration and replay sampling; max_sources:
    the CMDP's source cap, the time feature's divisor; label: its name in the results. Nothing depends on the
    global torch or NumPy generators, and neither is advanced.

    Public state: ``t`` (transitions observed), ``n_updates`` (gradient steps), ``n_syncs`` (target syncs
    after construction), ``learning`` (False: the episode loop no longer calls `observe`; called directly,
    `observe` still stores and counts, but neither trains nor syncs). Torch's thread count is the caller's
    business (one thread is fastest for these sizes).
    """

    def __init__(self, config: TeacherConfig, planned_steps: int, seed: int, max_sources: int = 5,
                 label: str = "paper") -> None:
        check_int("planned_steps", planned_steps, 1)
        self.config = config
        self.planned_steps = int(planned_steps)
        self.max_sources = int(max_sources)
        self.label = label
        init_seq, explore_seq, buffer_seq = np.random.SeedSequence(seed).spawn(3)
        generator = torch.Generator().manual_seed(int(init_seq.generate_state(1, np.uint64)[0]))
        # fork_rng: nn.Linear's own reset draws from the global generator before our re-initialisation.
        with torch.random.fork_rng(devices=[]):
            self.online = TwoStreamQNetwork(task_dim(config), config.hidden, generator=generator,
                                            arithmetic=config.arithmetic)
        self.target = copy.deepcopy(self.online)
        self.target.requires_grad_(False)
        # The target network's weights are stored transposed, (in, out) contiguous, and seen as (out, in) views.
        # Its one use is the forward pass over a batch of next states, where sgemm runs about a fifth faster on
        # a contiguous (in, out) operand than on the transposed view of an (out, in) one; at the paper's shapes
        # the bits are the same either way. (Not the online network: its batch-of-one forward when acting gives
        # other bits in that layout.) `curgen.teachers.stacked.Stack` stores it so too, so the two agree.
        for p in self.target.parameters():
            if p.dim() == 2:
                p.data = p.data.t().contiguous().t()
        self.optimizer = FusedAdam(self.online.parameters(), config.lr)
        self.rng = np.random.default_rng(explore_seq)
        self.buffer = ReplayBuffer(config.buffer_size, buffer_seq, Q_DIM + represented_dim(config))
        self.t = 0
        self.n_updates = 0
        self.n_syncs = 0
        self.learning = True

    @property
    def epsilon(self) -> float:
        """Exploration rate of the next action, at step t (transitions observed so far)."""
        return epsilon_at(self.t, self.planned_steps, self.config)

    @torch.no_grad()
    def q_values(self, obs: np.ndarray, info: dict) -> np.ndarray:
        """The online network's action-values, float32 (10,), of one observation float32 (404,)."""
        q_feat, task_feat = features(obs, info["n_sources"], self.config, self.max_sources)
        if self.config.arithmetic == "fixed-order":
            online = stack_of_one(self.online.parameters())
            return fixed_order.values(online, q_feat[None, None], task_feat[None, None])[0, 0]
        q = self.online(torch.from_numpy(q_feat)[None], torch.from_numpy(task_feat)[None])
        return q[0].numpy()

    def act(self, obs: np.ndarray, info: dict, explore: bool = True) -> int:
        """Action in 0..9 for observation obs float32 (404,) with its info dict.

        explore: one uniform draw u from the exploration generator; if u < epsilon, a uniform action (among
        the allowed ones when mask_forced, else among all 10), else greedy. Without explore: greedy and no
        draw. Greedy is the argmax of the online network's values, over the allowed actions when
        mask_forced (a mask allowing nothing counts as allowing everything); ties go to the lowest index.
        """
        mask = np.asarray(info["action_mask"], dtype=bool) if self.config.mask_forced else None
        if mask is not None and not mask.any():
            mask = None
        if explore and self.rng.random() < self.epsilon:
            if mask is None:
                return int(self.rng.integers(N_ACTIONS))
            allowed = np.flatnonzero(mask)
            return int(allowed[self.rng.integers(allowed.size)])
        q = self.q_values(obs, info)
        if mask is not None:
            q = np.where(mask, q, -np.inf)
        return int(np.argmax(q))

    def observe(
        self,
        obs: np.ndarray,
        info: dict,
        action: int,
        reward: float,
        next_obs: np.ndarray,
        next_info: dict,
        done: bool,
    ) -> float | None:
        """Store transition t, then train and sync per the module's step convention, then t += 1.

        done: the CMDP's ``terminated`` (a truncated episode would still bootstrap; the CMDP never
        truncates). Returns the minibatch loss of the gradient step taken, or None.
        """
        cfg = self.config
        self.buffer.add(
            obs, info["n_sources"], action, reward, next_obs, next_info["n_sources"], done,
            next_info["action_mask"],
        )  # fmt: skip
        t = self.t
        loss = None
        if self.learning and t >= cfg.learning_starts:
            if t % cfg.train_freq == 0:
                loss = self.learn_step(self.buffer.sample(cfg.batch_size))
            if t % cfg.target_network_update_freq == 0:
                self.sync_target()
        self.t = t + 1
        return loss

    def sync_target(self) -> None:
        """Copy the online network's parameters into the target network."""
        with torch.no_grad():
            torch_private.foreach_copy_(list(self.target.parameters()), list(self.online.parameters()))
        self.n_syncs += 1

    def learn_step(self, batch: Batch) -> float:
        """One Adam step on the mean Huber loss of batch's TD errors; returns the loss before the step."""
        cfg = self.config
        if cfg.arithmetic == "fixed-order":
            return self._fixed_order_step(batch)
        q_feat, task_feat = (torch.from_numpy(a) for a in features(batch.obs, batch.n_sources, cfg, self.max_sources))
        next_q_feat, next_task_feat = (
            torch.from_numpy(a) for a in features(batch.next_obs, batch.next_n_sources, cfg, self.max_sources)
        )
        with torch.no_grad():
            q_next_target = self.target(next_q_feat, next_task_feat)
            q_next_online = self.online(next_q_feat, next_task_feat) if cfg.double_q else None
        next_mask = torch.from_numpy(batch.next_mask) if cfg.mask_forced else None
        target = double_q_target(
            torch.from_numpy(batch.reward), torch.from_numpy(batch.done), q_next_online, q_next_target,
            cfg.gamma, next_mask, cfg.double_q,
        )  # fmt: skip
        action = torch.from_numpy(batch.action)
        q_taken = self.online(q_feat, task_feat).gather(1, action[:, None]).squeeze(1)
        loss = huber_loss(q_taken, target)
        self.optimizer.zero_grad()
        loss.backward()
        clip_grad_per_tensor(self.online.parameters(), cfg.grad_norm_clipping)
        self.optimizer.step()
        self.n_updates += 1
        return loss.item()

    def _fixed_order_step(self, batch: Batch) -> float:
        """`learn_step` by `curgen.teachers.fixed_order`: the same update, in place, on the same parameters, with
        `FusedAdam`'s moments and step counts as Adam's state (the kernel leaves no ``.grad``)."""
        cfg, adam = self.config, self.optimizer
        torch_private.foreach_add_(adam.steps, 1.0)
        q_feat, task_feat = features(batch.obs, batch.n_sources, cfg, self.max_sources)
        next_q_feat, next_task_feat = features(batch.next_obs, batch.next_n_sources, cfg, self.max_sources)
        target_t = [p.t() if p.dim() == 2 else p for p in self.target.parameters()]  # (in, out), contiguous
        losses = fixed_order.learn(
            stack_of_one(self.online.parameters()), stack_of_one(target_t), stack_of_one(adam.exp_avg),
            stack_of_one(adam.exp_avg_sq),
            q_feat[None], task_feat[None], next_q_feat[None], next_task_feat[None], batch.reward[None],
            batch.done[None], batch.action[None], batch.next_mask[None] if cfg.mask_forced else None,
            int(adam.steps[0].item()), cfg,
        )  # fmt: skip
        self.n_updates += 1
        return float(losses[0])


def stack_of_one(tensors: Iterable[torch.Tensor]) -> list[torch.Tensor]:
    """The tensors as a stack of one teacher, (1, *shape) views, as `curgen.teachers.fixed_order` takes them."""
    return [t.detach()[None] for t in tensors]
