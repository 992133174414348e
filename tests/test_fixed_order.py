"""Tests of curgen/teachers/fixed_order.py: its tanh against the correctly rounded one and torch's; every piece of the
update (forward pass, double-Q target, Huber gradient, backward pass, clipping, Adam) and whole updates against the
torch path to a few float32 ulps; the teacher API dispatching on `TeacherConfig.arithmetic`; and, end to end, a
teacher run whose rows and weights are byte-identical under every MKL code path, ATen CPU capability and CPU that
numba compiles for."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
import torch
import torch.nn.functional as F

from curgen.config import TeacherConfig
from curgen.teachers import fixed_order
from curgen.teachers.dqn import DQNTeacher, clip_grad_per_tensor, double_q_target, features, fused_adam, huber_loss
from tests.dqn_helpers import SMALL, fake_transitions, params

pytestmark = pytest.mark.usefixtures("one_thread")

FIXED = TeacherConfig(arithmetic="fixed-order", learning_starts=8, target_network_update_freq=5)
"""The paper's network and batch in the fixed-order kernels, learning after 8 transitions."""
REPO = Path(__file__).resolve().parents[1]


def ulps(a, b) -> np.ndarray:
    """Float32 ulps between a and b elementwise: how many float32 values lie between them."""
    a, b = (np.ascontiguousarray(x, dtype=np.float32).view(np.int32).astype(np.int64) for x in (a, b))
    a, b = (np.where(x < 0, -(x & 0x7FFFFFFF), x) for x in (a, b))
    return np.abs(a - b)


def scaled_error(mine, reference) -> float:
    """Largest |mine - reference| in ulps of the reference's largest magnitude: a sum's rounding error scales with
    its terms, not with its result, so an element that cancels to near zero can differ by many of its own ulps."""
    mine, reference = np.asarray(mine, dtype=np.float64), np.asarray(reference, dtype=np.float64)
    return float(np.abs(mine - reference).max() / np.spacing(np.float32(np.abs(reference).max())))


# --------------------------------------------------------------------------------------------------------
# tanh


def test_tanh_is_the_correctly_rounded_one_and_within_an_ulp_of_torchs():
    rng = np.random.default_rng(0)
    x = np.concatenate([rng.standard_normal(1_000_000) * 3, rng.uniform(-12, 12, 500_000),
                        rng.standard_normal(200_000) * 1e-3, rng.standard_normal(100_000) * 1e-6,
                        [0.0, 9.0, 9.01, 9.1, 10.0, 11.0, 1e30, 1e-30, 1e-40, 1e-45]]).astype(np.float32)
    x = np.concatenate([x, -x])
    mine = x.copy()
    fixed_order.tanh_(mine)
    rounded = np.tanh(x.astype(np.float64)).astype(np.float32)  # float64 tanh rounded once: correct but in ~1e-9
    assert ulps(mine, rounded).max() <= 1 and np.mean(mine != rounded) < 1e-5
    assert ulps(mine, torch.tanh(torch.from_numpy(x)).numpy()).max() <= 1
    assert np.array_equal(np.signbit(mine), np.signbit(x))  # odd, signed zeros included
    assert mine.max() == 1.0 and mine.min() == -1.0


# --------------------------------------------------------------------------------------------------------
# Pieces of the update against torch's


def _network_and_batch(cfg: TeacherConfig = FIXED, seed: int = 0):
    teacher = DQNTeacher(cfg, planned_steps=100, seed=seed)
    for transition in fake_transitions(80, seed=seed + 10):
        obs, info, action, reward, next_obs, next_info, done = transition
        teacher.buffer.add(obs, info["n_sources"], action, reward, next_obs, next_info["n_sources"], done,
                           next_info["action_mask"])
    return teacher, teacher.buffer.sample(cfg.batch_size)


def _weights(net) -> tuple[tuple, tuple]:
    arrays = [p.detach().numpy() for p in net.parameters()]
    return tuple(arrays[0::2]), tuple(arrays[1::2])


def test_the_forward_pass_is_torchs_to_a_few_ulps():
    teacher, batch = _network_and_batch()
    q_feat, task_feat = features(batch.obs, batch.n_sources, FIXED, 5)
    q_feat = np.ascontiguousarray(q_feat)
    w, b = _weights(teacher.online)
    values, acts = fixed_order._forward(fixed_order._transposed(w), b, q_feat, task_feat)
    with torch.no_grad():
        reference = teacher.online(torch.from_numpy(q_feat), torch.from_numpy(task_feat)).numpy()
        hidden = teacher.online.head[0]
        merged = teacher.online.merge(torch.from_numpy(q_feat), torch.from_numpy(task_feat))
        reference_hidden = torch.tanh(F.linear(merged, hidden.weight, hidden.bias)).numpy()
    assert scaled_error(values, reference) <= 16 and scaled_error(acts[5], reference_hidden) <= 16
    assert np.median(ulps(values, reference)) <= 16
    # Acting: one state, through the teacher's API.
    obs, info = fake_transitions(1, seed=3)[0][:2]
    with torch.no_grad():
        alone = teacher.online(*(torch.from_numpy(a)[None] for a in features(obs, info["n_sources"], FIXED, 5)))
    assert scaled_error(teacher.q_values(obs, info), alone[0].numpy()) <= 16


@pytest.mark.parametrize("mask", [False, True])
@pytest.mark.parametrize("double_q", [True, False])
def test_the_double_q_target_is_torchs(mask, double_q):
    rng = np.random.default_rng(1)
    online, target = (rng.standard_normal((64, 10)).astype(np.float32) for _ in range(2))
    reward, done = -rng.random(64, dtype=np.float32), (rng.random(64) < 0.3).astype(np.float32)
    next_mask = rng.random((64, 10)) < 0.5
    next_mask[0] = False  # a row allowing nothing allows everything
    mine = fixed_order._double_q_target(reward, done, online, target, next_mask, mask, double_q, np.float32(0.9))
    reference = double_q_target(*(torch.from_numpy(a) for a in (reward, done, online, target)), 0.9,
                                torch.from_numpy(next_mask) if mask else None, double_q).numpy()
    assert scaled_error(mine, reference) <= 1  # torch fuses the multiply-add; reward and target may cancel


def test_the_huber_loss_and_its_gradient_are_torchs():
    rng = np.random.default_rng(2)
    q_taken, target = (rng.standard_normal(64).astype(np.float32) for _ in range(2))
    q_taken[:3] = target[:3] + np.float32([1.0, -1.0, 0.5])  # at the kink and inside
    loss, grad = fixed_order._huber(q_taken, target)
    q = torch.from_numpy(q_taken).requires_grad_(True)
    reference = huber_loss(q, torch.from_numpy(target))
    reference.backward()
    assert ulps(loss, reference.item()) <= 2
    assert np.array_equal(grad, q.grad.numpy())


def test_the_backward_pass_gives_autograds_gradients_to_a_few_ulps():
    teacher, batch = _network_and_batch()
    q_feat, task_feat = features(batch.obs, batch.n_sources, FIXED, 5)
    q_feat = np.ascontiguousarray(q_feat)
    w, b = _weights(teacher.online)
    values, acts = fixed_order._forward(fixed_order._transposed(w), b, q_feat, task_feat)
    grad_q = np.zeros_like(values)
    grad_q[np.arange(len(values)), batch.action] = np.random.default_rng(3).standard_normal(len(values)) / 64
    out = teacher.online(torch.from_numpy(q_feat), torch.from_numpy(task_feat))
    out.backward(torch.from_numpy(grad_q))
    dw, db = fixed_order._backward(w, acts, q_feat, task_feat, grad_q)
    mine = [g for pair in zip(dw, db, strict=True) for g in pair]
    for g, p in zip(mine, teacher.online.parameters(), strict=True):
        assert scaled_error(g, p.grad.numpy()) <= 32, p.shape


def test_clipping_is_torchs():
    rng = np.random.default_rng(4)
    grads = [rng.standard_normal(n).astype(np.float32) * s for n, s in ((51_200, 1.0), (128, 0.01), (17, 3.0))]
    tensors = [torch.zeros(len(g), requires_grad=True) for g in grads]
    for t, g in zip(tensors, grads, strict=True):
        t.grad = torch.from_numpy(g.copy())
    clip_grad_per_tensor(tensors, 10.0)
    for t, g in zip(tensors, grads, strict=True):
        norm = np.float32(np.sqrt(np.sum(g.astype(np.float64) ** 2)))  # float64 sum of exact squares, rounded
        exact = g * (np.float32(10.0) / max(norm, np.float32(10.0)))
        fixed_order._clip_(g, np.float32(10.0))
        assert np.array_equal(g, exact)
        assert ulps(g, t.grad.numpy()).max() <= 16  # torch's float32 norm is a few ulps off


def test_adam_is_torchs_fused_kernel():
    rng = np.random.default_rng(5)
    p = rng.standard_normal(1000).astype(np.float32)
    m, v = np.zeros_like(p), np.zeros_like(p)
    tp, tm, tv = (torch.from_numpy(a.copy()) for a in (p, m, v))
    for step in range(1, 30):
        g = rng.standard_normal(1000).astype(np.float32) * np.float32(step)
        step_size = np.float32(5e-4 / (1 - fixed_order._power(0.9, step)))
        bias2_sqrt = np.float32(np.sqrt(1 - fixed_order._power(0.999, step)))
        fixed_order._adam_(p, g, m, v, step_size, bias2_sqrt, 0.9, 0.999, 1e-8)
        fused_adam([tp], [torch.from_numpy(g)], [tm], [tv], [torch.tensor(float(step))], 5e-4)
    # torch fuses m's and v's multiply-adds (FMA): m, a running mean of signed gradients, may cancel to near zero
    assert ulps(p, tp.numpy()).max() <= 4 and scaled_error(m, tm.numpy()) <= 2 and ulps(v, tv.numpy()).max() <= 4


def test_powers_by_squaring():
    assert fixed_order._power(0.9, 0) == 1.0
    assert fixed_order._power(2.0, 10) == 1024.0
    assert abs(fixed_order._power(0.999, 12345) / 0.999**12345 - 1) < 1e-12  # log2(12345) roundings


# --------------------------------------------------------------------------------------------------------
# Whole updates, through the teacher API


@pytest.mark.parametrize("cfg", [FIXED, replace(FIXED, mask_forced=True, time_aware=True),
                                 replace(FIXED, goal_blind=True, double_q=False),
                                 replace(SMALL, arithmetic="fixed-order")],
                         ids=["paper", "mask-forced+time-aware", "goal-blind-single-q", "small"])
def test_updates_follow_torchs_closely(cfg):
    """Ten gradient steps of a fixed-order teacher and a torch one from the same network on the same batches: the
    losses agree to 1e-5 relative, and so do the parameters. (Bit for bit they differ from the first step: the
    parameters' last bits, and Adam's first step divides each gradient by its own magnitude, so that a gradient
    that cancels to near zero moves its weight by up to the learning rate either way.)"""
    fixed, _ = _network_and_batch(cfg)
    reference, _ = _network_and_batch(replace(cfg, arithmetic="torch"))
    for net in (reference.online, reference.target):  # the same start on any CPU (on AVX2 and up it is already)
        net.load_state_dict(fixed.online.state_dict())
    for _ in range(10):
        batch = fixed.buffer.sample(cfg.batch_size)
        reference.buffer.sample(cfg.batch_size)
        loss, expected = fixed.learn_step(batch), reference.learn_step(batch)
        assert abs(loss - expected) <= 1e-5 * abs(expected)
    assert fixed.n_updates == 10 and int(fixed.optimizer.steps[0]) == 10
    for a, b in zip(params(fixed.online), params(reference.online), strict=True):
        assert (a - b).abs().max() <= 2 * cfg.lr


@pytest.mark.parametrize("symmetry", [False, True], ids=["dqn-mc", "dqn-mc+symmetry"])
def test_monte_carlo_updates_follow_torchs_closely(symmetry):
    """The literature's DQN (`curgen.teachers.dqn_mc`, Q regressed on Monte-Carlo returns): ten fixed-order steps
    against torch's from the same network on the same minibatches, as the paper's DQN above, after acting's values
    agree to a few ulps."""
    from curgen.config import DQNMCConfig
    from curgen.teachers.dqn_mc import DQNMCTeacher

    teachers = [DQNMCTeacher(DQNMCConfig(batch_size=16, arithmetic=arithmetic), seed=0, symmetry=symmetry)
                for arithmetic in ("fixed-order", "torch")]
    fixed, reference = teachers
    reference.network.load_state_dict(fixed.network.state_dict())
    obs, info = fake_transitions(1, seed=3)[0][:2]
    info = {**info, "target": 123}
    assert scaled_error(fixed.q_values(obs, info), reference.q_values(obs, info)) <= 16
    rng = np.random.default_rng(6)
    dim = fixed.replay.task.shape[1]
    for _ in range(10):
        batch = (rng.random((16, 400), dtype=np.float32), rng.random((16, dim), dtype=np.float32),
                 rng.integers(0, 10, 16), -rng.random(16, dtype=np.float32) * 3)
        loss, expected = fixed.learn_step(*batch), reference.learn_step(*batch)
        assert abs(loss - expected) <= 1e-5 * abs(expected)
    assert fixed.n_updates == 10 and int(fixed.optimizer.steps[0]) == 10
    for a, b in zip(params(fixed.network), params(reference.network), strict=True):
        assert (a - b).abs().max() <= 2 * fixed.config.lr


def test_other_arithmetics_are_refused_in_one_line():
    with pytest.raises(ValueError, match=r"^arithmetic = 'numba' is not allowed: it must be one of \['torch', "
                                         r"'fixed-order'\]$"):
        TeacherConfig(arithmetic="numba")
    assert TeacherConfig().arithmetic == "fixed-order"  # the same bits on every x86-64 CPU type


# --------------------------------------------------------------------------------------------------------
# One machine standing for many

def _has_avx512() -> bool:
    """Whether this CPU offers AVX-512, from /proc/cpuinfo (False where there is none to read)."""
    try:
        return " avx512f" in Path("/proc/cpuinfo").read_text()
    except OSError:
        return False


_AVX2 = {"MKL_CBWR": "AVX2", "ATEN_CPU_CAPABILITY": "avx2"}
SETTINGS = {
    "this CPU's own paths": {},
    "MKL_CBWR=COMPATIBLE, ATEN_CPU_CAPABILITY=default, numba for x86-64":
        {"MKL_CBWR": "COMPATIBLE", "ATEN_CPU_CAPABILITY": "default", "NUMBA_CPU_NAME": "x86-64",
         "NUMBA_CPU_FEATURES": ""},
    **({"MKL_CBWR=AVX2, ATEN_CPU_CAPABILITY=avx2, numba for haswell":
        {**_AVX2, "NUMBA_CPU_NAME": "haswell", "NUMBA_CPU_FEATURES": ""}} if _has_avx512() else
       {"MKL_CBWR=AVX2, ATEN_CPU_CAPABILITY=avx2": _AVX2}),
}
"""Environments a run is repeated under: MKL's default path, its compatible branch and its AVX2 one; ATen's own CPU
capability, its unvectorised default and AVX2 (the dispatch that makes torch runs differ between CPU types); numba
compiling for this CPU and for the x86-64 baseline (SSE2, no FMA), and on a CPU with AVX-512 also for Haswell (AVX2
and FMA). Without AVX-512, this CPU's own target is already one of AVX2 and FMA, and a Haswell target would only
compile every kernel again (about 20 s in a fresh clone) for the same instruction set. Each of the settings is in
one environment, three to an environment beside the first, since a fresh interpreter costs seconds: any one
dispatch that reached the teacher's bits would part that environment's rows from the first's. NUMBA_CPU_FEATURES=""
makes the CPU name's own features the target's: without it numba adds this CPU's, and would compile for it under
any name."""

WORKER = """
import hashlib, json, sys
from dataclasses import replace
import torch
from curgen.config import RunConfig
from curgen.studies.experiments import run_interpolation
from curgen.teachers import stacked

torch.set_num_threads(1)
made = []
build = stacked.dqn_teacher
stacked.dqn_teacher = lambda *a, **k: made.append(build(*a, **k)) or made[-1]
config = RunConfig(interpolation_episodes=int(sys.argv[1]))
config = replace(config, teacher=replace(config.teacher, arithmetic="fixed-order", learning_starts=16))
rows = run_interpolation(config, "goal-reward", 0)
weights = hashlib.sha256(b"".join(p.detach().numpy().tobytes() for p in made[0].online.parameters())).hexdigest()
monte_carlo = run_interpolation(config, "goal-reward", 0, teacher="dqn-mc+symmetry")
print(json.dumps({"rows": hashlib.sha256(rows.to_csv(index=False).encode()).hexdigest(), "weights": weights,
                  "updates": made[0].n_updates,
                  "dqn-mc rows": hashlib.sha256(monte_carlo.to_csv(index=False).encode()).hexdigest()}))
"""


def _run(env: dict[str, str], episodes: int) -> dict:
    ours = {"MKL_CBWR", "ATEN_CPU_CAPABILITY", "NUMBA_CPU_NAME", "NUMBA_CPU_FEATURES"}
    clean = {k: v for k, v in os.environ.items() if k not in ours}
    done = subprocess.run([sys.executable, "-c", WORKER, str(episodes)], capture_output=True, text=True, cwd=REPO,
                          env={**clean, **env}, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.e2e
def test_a_fixed_order_run_is_byte_identical_under_every_cpu_dispatch():
    """Interpolation with a fixed-order teacher (30 CMDP episodes, goal-reward, seed 0), in a fresh interpreter per
    setting: identical rows and identical final weights in every one; the same for the literature's DQN
    (`dqn-mc+symmetry`, rows only). (The first run of each numba target compiles
    the kernels, about 20 s; they are cached after.)"""
    results = {name: _run(env, 30) for name, env in SETTINGS.items()}
    first = results["this CPU's own paths"]
    assert first["updates"] > 50  # the teacher did learn
    assert all(r == first for r in results.values()), json.dumps(results, indent=1)


def test_the_initialisation_is_torchs_avx2_one_on_any_cpu():
    """Same draws, same generator state after, and on this CPU (AVX2 or AVX-512) the same bits as torch's."""
    from curgen.teachers.dqn import TwoStreamQNetwork

    mine, theirs = torch.Generator().manual_seed(7), torch.Generator().manual_seed(7)
    fixed = TwoStreamQNetwork(generator=mine, arithmetic="fixed-order")
    reference = TwoStreamQNetwork(generator=theirs)
    assert torch.equal(torch.rand(5, generator=mine), torch.rand(5, generator=theirs))
    if torch.backends.cpu.get_cpu_capability() in ("AVX2", "AVX512"):
        assert all(torch.equal(a, b) for a, b in zip(fixed.parameters(), reference.parameters(), strict=True))
