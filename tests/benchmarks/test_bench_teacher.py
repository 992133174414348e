"""Benchmarks of the teacher: one DQN update at the paper's batch size, the same update for T teachers stacked
(`curgen.teachers.stacked`, per teacher and as a ratio to the one-teacher update of the same session), the stacked
update in the fixed-order arithmetic (`curgen.teachers.fixed_order`, as a ratio to torch's stacked update), one
action choice, and CMDP training with units alone and side by side (`curgen.teachers.lockstep`).

Run with ``pytest tests/benchmarks/test_bench_teacher.py --benchmark-enable -s``; in the default run they are a
one-round smoke test. Torch runs on one thread, as in a replication that runs one seed per core.
"""

from __future__ import annotations

import numpy as np
import pytest
import torch

from curgen.cmdp import N_ACTIONS, OBS_DIM
from curgen.config import TeacherConfig
from curgen.teachers.dqn import DQNTeacher
from curgen.teachers.stacked import Stack
from tests.benchmarks.conftest import size

TORCH = TeacherConfig(arithmetic="torch")
"""The paper's DQN in torch's arithmetic: the benchmarks of torch's update and optimisers, and the reference the
fixed-order update is timed against."""

MEANS: dict[str, float] = {}
"""Mean seconds of the benchmarks that ran in this pytest run, by name: the stacked update's ratio reads the
one-teacher update's."""


def _mean(benchmark) -> float | None:
    stats = getattr(benchmark, "stats", None)
    return None if stats is None or getattr(stats, "stats", None) is None else stats.stats.mean


class _TorchAdam(torch.optim.Adam):
    def __init__(self, params, lr, fused):
        super().__init__(list(params), lr=lr, eps=1e-8, fused=fused, foreach=not fused)

    def zero_grad(self):
        super().zero_grad(set_to_none=True)


def filled_teacher(config: TeacherConfig, n: int = 2000) -> DQNTeacher:
    teacher = DQNTeacher(config, planned_steps=10_000, seed=0)
    rng = np.random.default_rng(0)
    for i in range(n):
        teacher.buffer.add(
            rng.random(OBS_DIM, dtype=np.float32), i % 6, int(rng.integers(N_ACTIONS)), -float(rng.random()),
            rng.random(OBS_DIM, dtype=np.float32), i % 6 + 1, i % 6 == 5, rng.random(N_ACTIONS) < 0.8,
        )  # fmt: skip
    return teacher


@pytest.mark.parametrize("optimizer", ["fused-call", "torch-adam-fused", "torch-adam-foreach"])
@pytest.mark.parametrize("mask_forced", [False, True], ids=["unmasked", "masked"])
def test_bench_update(benchmark, one_thread, optimizer, mask_forced):
    """Sample a batch of 64 and take one gradient step (the per-CMDP-step cost of learning); against
    torch.optim.Adam, to show what the direct fused call saves."""
    teacher = filled_teacher(TeacherConfig(arithmetic="torch", mask_forced=mask_forced))
    if optimizer != "fused-call":
        teacher.optimizer = _TorchAdam(teacher.online.parameters(), teacher.config.lr,
                                       fused=optimizer == "torch-adam-fused")
    batch_size = teacher.config.batch_size

    def update():
        return teacher.learn_step(teacher.buffer.sample(batch_size))

    for _ in range(50):  # warm-up: allocator caches, Adam state, oneDNN/MKL kernel selection
        update()
    loss = benchmark(update)
    assert np.isfinite(loss)
    if _mean(benchmark) is not None:
        MEANS[f"update-{optimizer}-{'masked' if mask_forced else 'unmasked'}"] = _mean(benchmark)


def stacked_update(config: TeacherConfig, teachers: int):
    """A function taking one gradient step for each of ``teachers`` stacked teachers of ``config``, each on its own
    batch of 64 from its own filled buffer; returns the losses."""
    members = [filled_teacher(config) for _ in range(teachers)]
    for slot, teacher in enumerate(members):
        teacher.buffer.rng = np.random.default_rng(slot)
    stack = Stack(config, teachers, members[0].online, max_sources=5)
    for slot, teacher in enumerate(members):
        stack.adopt(slot, teacher)
    step = [0]

    def update():
        step[0] += 1
        batches = [t.buffer.sample(64) for t in members]
        return stack.learn(stack.online, stack.target_t, stack.exp_avg, stack.exp_avg_sq, batches, step[0])

    return update


PAIRS, BLOCK = 15, 10
"""The interleaved ratio (`_interleaved_ratio`) alternates PAIRS pairs of blocks: BLOCK stacked rounds, then
BLOCK times T single-teacher updates."""


def _interleaved_ratio(stacked_round, single_update, teachers: int) -> tuple[float, float, float]:
    """Median over PAIRS back-to-back pairs of blocks of (time per teacher stacked) / (time of one single-teacher
    update), with the medians of both (seconds). Taken pair by pair because this machine's speed drifts by up to
    2x within minutes, which makes a ratio of two benchmarks run a minute apart unreliable; the two blocks of a
    pair see the same machine, and each is long enough that its caches are warm for all but its first call."""
    import time

    ratios, stacked, single = [], [], []
    for _ in range(PAIRS):
        began = time.perf_counter()
        for _ in range(BLOCK):
            stacked_round()
        middle = time.perf_counter()
        for _ in range(BLOCK * teachers):
            single_update()
        ended = time.perf_counter()
        stacked.append((middle - began) / (BLOCK * teachers))
        single.append((ended - middle) / (BLOCK * teachers))
        ratios.append(stacked[-1] / single[-1])
    return float(np.median(ratios)), float(np.median(stacked)), float(np.median(single))


@pytest.mark.parametrize("teachers", [2, 5, 10])
def test_bench_stacked_update(benchmark, one_thread, teachers):
    """One gradient step for each of T teachers stacked (each on its own batch of 64, torch's arithmetic), the
    per-teacher share, and its ratio to `test_bench_update[unmasked-fused-call]` of the same session (the speed
    work aimed at 0.9 ms per teacher); then the same ratio measured pair by pair, stacked round and single updates
    alternating (`_interleaved_ratio`)."""
    update = stacked_update(TORCH, teachers)
    for _ in range(20):
        update()
    losses = benchmark(update)
    assert losses.shape == (teachers,) and bool(np.isfinite(losses.numpy()).all())
    mean = _mean(benchmark)
    if mean is not None:
        MEANS[f"stacked-{teachers}"] = mean
        per_teacher = mean / teachers
        benchmark.extra_info["ms_per_teacher"] = round(per_teacher * 1e3, 4)
        single = MEANS.get("update-fused-call-unmasked")
        line = f"\n{teachers} teachers stacked: {mean * 1e3:.3f} ms, {per_teacher * 1e3:.3f} ms per teacher"
        if single is not None:
            benchmark.extra_info["ratio_to_one_teacher"] = round(per_teacher / single, 4)
            line += f" = {per_teacher / single:.3f} of one teacher's update ({single * 1e3:.3f} ms)"
        alone = filled_teacher(TORCH)
        for _ in range(20):
            alone.learn_step(alone.buffer.sample(64))
        ratio, stacked_median, single_median = _interleaved_ratio(
            update, lambda: alone.learn_step(alone.buffer.sample(64)), teachers)
        benchmark.extra_info.update(interleaved_ratio=round(ratio, 4),
                                    interleaved_ms_per_teacher=round(stacked_median * 1e3, 4),
                                    interleaved_ms_one_teacher=round(single_median * 1e3, 4))
        line += (f"\n  interleaved, {PAIRS} pairs of blocks: ratio {ratio:.3f} (medians "
                 f"{stacked_median * 1e3:.3f} ms per teacher stacked, {single_median * 1e3:.3f} ms alone)")
        print(line)


@pytest.mark.parametrize("teachers", [2, 5, 10])
def test_bench_stacked_update_fixed_order(benchmark, one_thread, teachers):
    """`test_bench_stacked_update` in the fixed-order arithmetic (`TeacherConfig.arithmetic`), and its ratio to
    torch's stacked update of the same T in the same session (the target: at most 1.5); then the same ratio measured
    pair by pair, fixed-order and torch rounds alternating (`_interleaved_ratio`), which this machine's drifting
    speed leaves the more reliable of the two."""
    update = stacked_update(TeacherConfig(arithmetic="fixed-order"), teachers)
    for _ in range(20):  # warm-up, the kernels' compilation or cache load included
        update()
    losses = benchmark(update)
    assert losses.shape == (teachers,) and bool(np.isfinite(losses.numpy()).all())
    mean = _mean(benchmark)
    if mean is not None:
        line = (f"\n{teachers} teachers stacked, fixed-order: {mean * 1e3:.3f} ms, "
                f"{mean / teachers * 1e3:.3f} ms per teacher")
        torch_mean = MEANS.get(f"stacked-{teachers}")
        if torch_mean is not None:
            benchmark.extra_info["ratio_to_torch"] = round(mean / torch_mean, 4)
            line += f" = {mean / torch_mean:.3f} of torch's ({torch_mean * 1e3:.3f} ms)"
        reference = stacked_update(TORCH, teachers)
        for _ in range(20):
            reference()
        ratio, fixed_median, torch_median = _interleaved_ratio(update, reference, 1)
        benchmark.extra_info.update(interleaved_ratio_to_torch=round(ratio, 4),
                                    interleaved_ms_fixed_order=round(fixed_median * 1e3, 4),
                                    interleaved_ms_torch=round(torch_median * 1e3, 4))
        line += (f"\n  interleaved, {PAIRS} pairs of blocks: ratio {ratio:.3f} (medians {fixed_median * 1e3:.3f} ms "
                 f"fixed-order, {torch_median * 1e3:.3f} ms torch, per round of {teachers})")
        print(line)


@pytest.mark.parametrize("arithmetic", ["fixed-order", "torch"])
@pytest.mark.parametrize("explore", [False, True], ids=["greedy", "epsilon-greedy"])
def test_bench_act(benchmark, one_thread, explore, arithmetic):
    """One action for one observation; greedy runs the network on a batch of one."""
    teacher = DQNTeacher(TeacherConfig(arithmetic=arithmetic), planned_steps=10_000, seed=0)
    teacher.t = 10_000  # epsilon at its floor, so epsilon-greedy mostly runs the network too
    obs = np.random.default_rng(0).random(OBS_DIM, dtype=np.float32)
    info = {"action_mask": np.ones(N_ACTIONS, dtype=bool), "n_sources": 2}
    for _ in range(50):
        teacher.act(obs, info, explore=explore)
    action = benchmark(teacher.act, obs, info, explore=explore)
    assert 0 <= action < N_ACTIONS


class _Timed:
    """Wraps an env's step to add up the time spent in it: the student's share of a CMDP run."""

    def __init__(self, env):
        self.env, self.seconds = env, 0.0

    def __getattr__(self, name):
        return getattr(self.env, name)

    def step(self, action):
        import time

        began = time.perf_counter()
        try:
            return self.env.step(action)
        finally:
            self.seconds += time.perf_counter() - began


def _cmdp_training(n_episodes: int):
    from curgen.cmdp import CurriculumEnv, run_episode

    env = _Timed(CurriculumEnv(reading="literal", seed=0))
    teacher = DQNTeacher(TeacherConfig(), planned_steps=n_episodes * 6, seed=0)
    episodes = [run_episode(env, teacher) for _ in range(n_episodes)]
    return env, sum(len(e) for e in episodes)


def test_bench_one_cmdp_episode(benchmark, one_thread):
    """One curriculum from a fresh student, the teacher acting (and, past learning_starts, learning)."""
    from curgen.cmdp import CurriculumEnv, run_episode

    env = CurriculumEnv(reading="literal", seed=0)
    teacher = filled_teacher(TeacherConfig())
    run_episode(env, teacher)
    records = benchmark(run_episode, env, teacher)
    assert records[-1]["terminated"]


def _interpolations(seeds: int, episodes: int, side_by_side: bool) -> None:
    from dataclasses import replace

    from curgen.config import RunConfig
    from curgen.studies.experiments import run_interpolation
    from curgen.teachers import lockstep

    config = replace(RunConfig(), interpolation_episodes=episodes)
    if side_by_side:
        lockstep.run(lambda seed: run_interpolation(config, "goal-reward", seed), list(range(seeds)))
    else:
        for seed in range(seeds):
            run_interpolation(config, "goal-reward", seed)


@pytest.mark.parametrize("side_by_side", [False, True], ids=["alone", "side-by-side"])
def test_bench_interpolation_of_three_seeds(benchmark, one_thread, side_by_side):
    """Three seeds' 300-episode interpolation (20 episodes untimed, past the teacher's first gradient steps), one
    after another or side by side (`curgen.teachers.lockstep`): the whole units, student and loop included, pinned
    to one core as a worker process of a run is."""
    import os

    from curgen.run.backends import keep_freed_memory

    keep_freed_memory()
    cores = os.sched_getaffinity(0)
    os.sched_setaffinity(0, {min(cores)})  # this thread, and the threads it starts
    try:
        _interpolations(1, 2, side_by_side)  # warm-up: numba's and torch's first calls
        benchmark.pedantic(_interpolations, args=(3, size(benchmark, 300, 20), side_by_side), rounds=1, iterations=1)
    finally:
        os.sched_setaffinity(0, cores)


def test_bench_100_cmdp_episodes_of_training(benchmark, one_thread):
    """100 CMDP episodes of training from scratch, and how the time splits between student and teacher."""
    import time

    _cmdp_training(2)  # warm-up: numba's and torch's first calls
    began = time.perf_counter()
    env, steps = benchmark.pedantic(_cmdp_training, args=(100,), rounds=1, iterations=1)
    total = time.perf_counter() - began
    benchmark.extra_info.update(cmdp_steps=steps, student_seconds=round(env.seconds, 3),
                                teacher_and_loop_seconds=round(total - env.seconds, 3))
    print(f"\n100 CMDP episodes ({steps} steps): {total:.2f} s, student {env.seconds:.2f} s, "
          f"teacher and loop {total - env.seconds:.2f} s")
