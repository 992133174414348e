"""The paper's DQN update for T teachers at once: their parameters stacked on a leading axis, every operation
one batched call.

Why: one gradient step of one teacher at batch 64 spends more time on per-operation overhead (dispatch, autograd
bookkeeping, Python) than on arithmetic. Stacked, T teachers pay that overhead once.

The contract is exact: slice i of every result is, bit for bit, what `curgen.teachers.dqn.DQNTeacher.learn_step`
computes for teacher i alone, whatever the other slices hold and however many there are. Three things make it
so, and tests/test_lockstep.py checks it on every run:

- every matrix product is a batched call (`torch.baddbmm`, `torch.bmm`) that computes each slice with the kernel
  and summation order of the single-teacher `F.linear`/`mm` on this CPU;
- the backward pass is written out with the operations autograd runs for `F.linear`, `tanh`, the streams'
  product, `gather` and the Huber loss (`AddmmBackward0` computes the weight's gradient as ``grad.t() @ input``
  for a transposed weight, and the bias's as ``grad.sum(0)``), so no summation is reordered;
- nothing reduces across teachers: norms, sums and the Adam step count are per slice.

With `TeacherConfig.arithmetic` "fixed-order", `Stack.learn` and `Stack.values` run
`curgen.teachers.fixed_order`'s kernels instead, which compute the slices one after another, each from its own
alone, with the code `DQNTeacher` runs for one teacher: the contract holds the same way.

Parameters are lists of 12 tensors in the order of ``TwoStreamQNetwork.parameters()``, each (T, *shape):
task stream (weight, bias), the q stream's three layers, the head's hidden layer, the output layer.

`make` is the factory of the paper's teacher and of every variant of it (`curgen.catalog.TEACHERS`): stacked
inside `curgen.teachers.lockstep.run`, a plain `curgen.teachers.dqn.DQNTeacher` outside it.
"""

from __future__ import annotations

from dataclasses import replace
from typing import NamedTuple

import numpy as np
import torch
import torch.nn.functional as F
from torch import nn

from curgen.config import RunConfig, TeacherConfig
from curgen.seeding import teacher_seed
from curgen.teachers import fixed_order, lockstep
from curgen.teachers.base import CurriculumPolicy
from curgen.teachers.dqn import Batch, DQNTeacher, double_q_target, features, fused_adam
from curgen.teachers.lockstep import Hub

Params = list[torch.Tensor]
_tanh_backward = torch.ops.aten.tanh_backward  # what TanhBackward0 runs: grad * (1 - output**2)


class Activations(NamedTuple):
    """What the backward pass needs from a forward pass, each float32 (T, B, hidden) unless said otherwise."""

    task_in: torch.Tensor  # (T, B, task_dim), the task stream's input
    task_out: torch.Tensor
    q_in: torch.Tensor  # (T, B, 400), the q stream's input
    q_outs: tuple[torch.Tensor, ...]  # the q stream's three layers' outputs
    merged: torch.Tensor
    hidden: torch.Tensor  # the head's hidden layer's output


def _linear(x: torch.Tensor, weight_t: torch.Tensor, bias: torch.Tensor) -> torch.Tensor:
    """x (T, B, in) times weight_t (T, in, out), a weight transposed, plus bias (T, out): F.linear per slice,
    bit for bit, whether weight_t is a transposed view or contiguous."""
    return torch.baddbmm(bias.unsqueeze(1), x, weight_t)


def transposed(params: Params) -> Params:
    """The parameters as `forward` takes them: every weight (T, out, in) as a (T, in, out) view."""
    return [p.transpose(1, 2) if p.dim() == 3 else p for p in params]


def forward(params_t: Params, q_in: torch.Tensor, task_in: torch.Tensor) -> tuple[torch.Tensor, Activations]:
    """Action-values float32 (T, B, 10) of T networks on their own inputs q_in (T, B, 400), task_in
    (T, B, task_dim), with the activations for `backward`. params_t: the parameters with every weight
    transposed, (T, in, out) (`transposed`, or `Stack.target_t`)."""
    wt, bt, w1, b1, w2, b2, w3, b3, wh, bh, wo, bo = params_t
    task_out = torch.tanh(_linear(task_in, wt, bt))
    q1 = torch.tanh(_linear(q_in, w1, b1))
    q2 = torch.tanh(_linear(q1, w2, b2))
    q3 = torch.tanh(_linear(q2, w3, b3))
    merged = q3 * task_out
    hidden = torch.tanh(_linear(merged, wh, bh))
    return _linear(hidden, wo, bo), Activations(task_in, task_out, q_in, (q1, q2, q3), merged, hidden)


def _layer_grads(grad_out: torch.Tensor, layer_in: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Weight (T, out, in) and bias (T, out) gradients of a linear layer from its output's gradient
    (T, B, out), as `AddmmBackward0` computes them slice by slice."""
    return torch.bmm(grad_out.transpose(1, 2), layer_in), grad_out.sum(1)


def backward(params: Params, acts: Activations, grad_q: torch.Tensor) -> Params:
    """Gradients (same shapes as params) of a loss whose gradient with respect to the action-values is grad_q
    float32 (T, B, 10)."""
    _, _, _, _, w2, _, w3, _, wh, _, wo, _ = params
    q1, q2, q3 = acts.q_outs
    dwo, dbo = _layer_grads(grad_q, acts.hidden)
    d_hidden = _tanh_backward(torch.bmm(grad_q, wo), acts.hidden)
    dwh, dbh = _layer_grads(d_hidden, acts.merged)
    d_merged = torch.bmm(d_hidden, wh)
    d_task = _tanh_backward(d_merged * q3, acts.task_out)
    d3 = _tanh_backward(d_merged * acts.task_out, q3)
    dw3, db3 = _layer_grads(d3, q2)
    d2 = _tanh_backward(torch.bmm(d3, w3), q2)
    dw2, db2 = _layer_grads(d2, q1)
    d1 = _tanh_backward(torch.bmm(d2, w2), q1)
    dw1, db1 = _layer_grads(d1, acts.q_in)
    dwt, dbt = _layer_grads(d_task, acts.task_in)
    return [dwt, dbt, dw1, db1, dw2, db2, dw3, db3, dwh, dbh, dwo, dbo]


def huber_grad(q_taken: torch.Tensor, target: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
    """Per-teacher mean Huber loss (delta 1) over the batch, float32 (T,), and its gradient with respect to
    q_taken (T, B): ``F.huber_loss(reduction="mean")`` and its backward, slice by slice. The gradient of a mean
    over B = 64 is the elementwise one scaled by the exact power of two 1/64, so the 'none' reduction's backward
    fed 1/B gives the same bits."""
    batch = q_taken.shape[1]
    losses = F.huber_loss(q_taken, target, reduction="none", delta=1.0).mean(1)
    scale = torch.full_like(q_taken, 1.0 / batch)
    return losses, torch.ops.aten.huber_loss_backward(scale, q_taken, target, 0, 1.0)


@torch.no_grad()
def clip_grads(grads: Params, max_norm: float) -> None:
    """Clip each teacher's gradient of each parameter to L2 norm max_norm on its own, in place
    (`curgen.teachers.dqn.clip_grad_per_tensor` for every slice)."""
    for g in grads:
        norms = torch.linalg.vector_norm(g.reshape(len(g), -1), dim=1)
        g.mul_((max_norm / norms.clamp_min(max_norm)).view(-1, *[1] * (g.dim() - 1)))


VECTOR_BLOCK = 64
"""Elements an elementwise kernel's vectorised loop is assumed to take per iteration at most: a tensor whose
per-teacher size is a multiple of it is split into main body and scalar tail, teacher by teacher, as it would
be alone, so it can be processed stacked (torch's CPU loops take 2 vectors, 32 floats on AVX-512)."""


def _by_teacher(tensors: Params) -> list[torch.Tensor]:
    """The tensors as the elementwise kernels must see them: whole when each teacher's slice is a multiple of
    VECTOR_BLOCK elements, else one view per teacher (the output layer's bias, 10 per teacher)."""
    out = []
    for t in tensors:
        out += [t] if t[0].numel() % VECTOR_BLOCK == 0 else list(t.unbind(0))
    return out


def adam_step(params: Params, grads: Params, exp_avg: Params, exp_avg_sq: Params, step: int, lr: float) -> None:
    """Adam's step number ``step`` (1-based; every slice has taken step - 1 before it) in place: the fused
    kernel `curgen.teachers.dqn.FusedAdam` runs, elementwise."""
    params = _by_teacher(params)
    steps = [torch.tensor(float(step))] * len(params)  # the kernel only reads them: one tensor serves all
    fused_adam(params, _by_teacher(grads), _by_teacher(exp_avg), _by_teacher(exp_avg_sq), steps, lr)


# --------------------------------------------------------------------------------------------------------
# Teachers as slots of a stack


class Stack:
    """The online and target parameters and Adam's moments of ``size`` DQN teachers of one configuration,
    stacked; it serves their requests (`curgen.teachers.lockstep.Hub.serve`) of kind ``("learn", step)``: one gradient
    step each, Adam's ``step``-th, on the payload's batch, and then the action-values of the payload's next
    state (q features (400,), task features) under the updated network.

    The target network is held as `forward` takes it, ``target_t``: each weight transposed, (T, in, out)
    contiguous, the teachers' own target weights (out, in) views of it, as `DQNTeacher` stores its target
    network alone (why: `DQNTeacher.__init__`)."""

    def __init__(self, config: TeacherConfig, size: int, template: nn.Module, max_sources: int) -> None:
        self.config, self.max_sources = config, max_sources
        self.online = [torch.zeros(size, *p.shape) for p in template.parameters()]
        self.target_t = [torch.zeros(size, *p.shape[::-1]) for p in template.parameters()]
        self.exp_avg = [torch.zeros_like(p) for p in self.online]
        self.exp_avg_sq = [torch.zeros_like(p) for p in self.online]

    @torch.no_grad()
    def adopt(self, slot: int, teacher: DQNTeacher) -> None:
        """Make ``teacher``'s networks live in ``slot``: its values copied in, its parameters then views."""
        for whole, p in zip(self.online, teacher.online.parameters(), strict=True):
            whole[slot].copy_(p)
            p.data = whole[slot]
        for whole_t, p in zip(self.target_t, teacher.target.parameters(), strict=True):
            view = whole_t[slot].t()  # a weight's (out, in) view of its (in, out) slice; a bias's itself
            view.copy_(p)
            p.data = view

    @torch.no_grad()
    def serve(self, kind, requests: list) -> None:
        a, b = requests[0].slot, requests[-1].slot + 1
        _, step = kind
        online, target_t, exp_avg, exp_avg_sq = ([p[a:b] for p in state] for state in (
            self.online, self.target_t, self.exp_avg, self.exp_avg_sq))
        losses = self.learn(online, target_t, exp_avg, exp_avg_sq, [r.payload[0] for r in requests], step)
        # The updated networks' values of the states the teachers act in next (StackedDQN.q_values).
        q_feat = np.stack([r.payload[1][0] for r in requests])
        task_feat = np.stack([r.payload[1][1] for r in requests])
        values = self.values(online, q_feat, task_feat)
        for r, loss, v in zip(requests, losses.tolist(), values, strict=True):
            r.result = (loss, v)

    @torch.no_grad()
    def values(self, online: Params, q_feat: np.ndarray, task_feat: np.ndarray) -> np.ndarray:
        """Action-values float32 (T, 10) of the online networks ``online`` (a slice of ``online``), each of one
        state, q_feat (T, 400) and task_feat (T, task_dim): what `DQNTeacher.q_values` computes for each."""
        if self.config.arithmetic == "fixed-order":
            return fixed_order.values(online, q_feat[:, None], task_feat[:, None])[:, 0]
        values, _ = forward(transposed(online), torch.from_numpy(q_feat)[:, None], torch.from_numpy(task_feat)[:, None])
        return values[:, 0].numpy()

    def learn(self, online: Params, target_t: Params, exp_avg: Params, exp_avg_sq: Params, batches: list[Batch],
              step: int) -> torch.Tensor:
        """`DQNTeacher.learn_step` for every slice at once: Adam's ``step``-th step, each teacher on its own
        batch; target_t is the target network as `forward` takes it (a slice of ``target_t``). Returns the
        per-teacher losses before the step, float32 (T,)."""
        cfg = self.config

        def stacked(name: str) -> np.ndarray:
            return np.stack([getattr(batch, name) for batch in batches])

        q_feat, task_feat = (torch.from_numpy(a) for a in features(stacked("obs"), stacked("n_sources"), cfg,
                                                                   self.max_sources))
        next_q_feat, next_task_feat = (torch.from_numpy(a) for a in features(
            stacked("next_obs"), stacked("next_n_sources"), cfg, self.max_sources))
        if cfg.arithmetic == "fixed-order":
            return torch.from_numpy(fixed_order.learn(
                online, target_t, exp_avg, exp_avg_sq, q_feat.numpy(), task_feat.numpy(), next_q_feat.numpy(),
                next_task_feat.numpy(), stacked("reward"), stacked("done"), stacked("action"),
                stacked("next_mask") if cfg.mask_forced else None, step, cfg))
        online_t = transposed(online)
        q_next_target, _ = forward(target_t, next_q_feat, next_task_feat)
        q_next_online = forward(online_t, next_q_feat, next_task_feat)[0] if cfg.double_q else None
        next_mask = torch.from_numpy(stacked("next_mask")) if cfg.mask_forced else None
        td_target = double_q_target(torch.from_numpy(stacked("reward")), torch.from_numpy(stacked("done")),
                                    q_next_online, q_next_target, cfg.gamma, next_mask, cfg.double_q)
        values, acts = forward(online_t, q_feat, task_feat)
        action = torch.from_numpy(stacked("action"))[..., None]
        losses, grad_taken = huber_grad(values.gather(-1, action).squeeze(-1), td_target)
        grads = backward(online, acts, torch.zeros_like(values).scatter_add_(-1, action, grad_taken[..., None]))
        clip_grads(grads, cfg.grad_norm_clipping)
        adam_step(online, grads, exp_avg, exp_avg_sq, step, cfg.lr)
        return losses


class StackedDQN(DQNTeacher):
    """A `DQNTeacher` living in one slot of a `Stack`, inside `curgen.teachers.lockstep.run`: its gradient steps are
    served batched with the other slots', and are bit for bit what `DQNTeacher` computes
    (tests/test_lockstep.py). Everything else (acting, exploration draws, replay, target syncs, the step
    convention) is DQNTeacher's own code, run in its own thread on its own slot's views.

    Acting is not a request: then each thread makes exactly one request per CMDP step once learning has
    started, so the threads fall into step and every round serves all of them together. (Greedy actions as
    requests of their own would interleave with the gradient steps of threads that explored instead, and the
    rounds would split into ones of a single teacher.) Instead, a gradient step's request also carries the
    state the teacher acts in next, and the round returns the updated network's values of it, batched: the
    next greedy action then needs no network call of its own (`q_values` checks that it is that state).
    """

    def __init__(self, config: TeacherConfig, planned_steps: int, seed: int, max_sources: int, hub: Hub,
                 slot: int) -> None:
        super().__init__(config, planned_steps, seed, max_sources)
        key = ("dqn", config, int(planned_steps), int(max_sources))
        self.hub, self.slot = hub, slot
        self.stack = hub.stack((key, lockstep.occurrence(key)),
                               lambda: Stack(config, hub.size, self.online, self.max_sources))
        self.stack.adopt(slot, self)
        self.optimizer = None  # the stack holds Adam's state
        self._upcoming: tuple[np.ndarray, int] | None = None
        self._prefetched: tuple[np.ndarray, int, np.ndarray] | None = None

    def observe(self, obs, info, action, reward, next_obs, next_info, done):
        self._upcoming = (next_obs, int(next_info["n_sources"]))
        try:
            return super().observe(obs, info, action, reward, next_obs, next_info, done)
        finally:
            self._upcoming = None

    def q_values(self, obs: np.ndarray, info: dict) -> np.ndarray:
        prefetched, self._prefetched = self._prefetched, None
        if prefetched is not None and prefetched[0] is obs and prefetched[1] == info["n_sources"]:
            return prefetched[2]
        return super().q_values(obs, info)

    def learn_step(self, batch: Batch) -> float:
        next_obs, n_sources = self._upcoming
        upcoming = features(next_obs, n_sources, self.config, self.max_sources)
        loss, values = self.hub.serve(self.stack, ("learn", self.n_updates + 1), self.slot, (batch, upcoming))
        self.n_updates += 1
        self._prefetched = (next_obs, n_sources, values)
        return loss


def dqn_teacher(config: TeacherConfig, planned_steps: int, seed: int, max_sources: int = 5) -> DQNTeacher:
    """A `StackedDQN` in the calling thread's slot inside `curgen.teachers.lockstep.run`, else a plain `DQNTeacher`:
    the same teacher either way."""
    here = lockstep.current()
    if here is None:
        return DQNTeacher(config, planned_steps, seed, max_sources)
    return StackedDQN(config, planned_steps, seed, max_sources, *here)


def make(config: RunConfig, planned_episodes: int, seed: int, **overrides) -> CurriculumPolicy:
    """The paper's two-stream DQN teacher with the run's `TeacherConfig` and these field overrides (a variant's,
    `curgen.catalog.TEACHERS`; with another ``representation``, shown it through `curgen.teachers.shown`), planning
    ``planned_episodes`` CMDP episodes of at most max_sources + 1 steps (the epsilon schedule's length), its seed
    derived from the run seed ``seed``."""
    # One thread: at these sizes a second one only adds overhead, the runner's worker processes are the
    # parallelism, and a teacher's arithmetic then cannot depend on the machine's core count.
    torch.set_num_threads(1)
    max_sources = config.cmdp.max_sources
    # Inside curgen.teachers.lockstep.run a slot of a stack shared with the other seeds' teachers, else alone: the
    # same teacher, bit for bit, either way.
    teacher_config = replace(config.teacher, **overrides)
    teacher = dqn_teacher(teacher_config, planned_steps=planned_episodes * (max_sources + 1), seed=teacher_seed(seed),
                          max_sources=max_sources)
    if teacher_config.representation == "coordinates":  # the paper's: the CMDP's observation as it is
        return teacher
    from curgen.teachers.shown import ShownDQN  # shown imports dqn, as this module does

    return ShownDQN(teacher, teacher_config.representation)
