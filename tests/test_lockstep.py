"""Tests of curgen/teachers/stacked.py and curgen/teachers/lockstep.py: T teachers stacked compute, bit for bit,
what each computes alone; a seed's rows do not depend on how many seeds ran beside it; the hub serves requests only when
every thread waits and survives a failing thread; units are batched as documented."""

from __future__ import annotations

import dataclasses
import threading
from dataclasses import replace

import numpy as np
import pytest
import torch

from curgen.config import RunConfig, TeacherConfig
from curgen.run.units import MAX_LOCKSTEP, Unit, batches
from curgen.studies.experiments import EXPERIMENTS, run_frozen
from curgen.teachers import lockstep
from curgen.teachers.dqn import DQNTeacher
from curgen.teachers.stacked import Stack, StackedDQN, dqn_teacher
from tests.dqn_helpers import SMALL, fake_transitions, params, same

pytestmark = pytest.mark.usefixtures("one_thread")

PAPER_SIZED = TeacherConfig(learning_starts=8, target_network_update_freq=5)
"""The paper's network and batch (128 hidden units, batch 64), learning after 8 transitions."""


def stacked_slot(stack: Stack, slot: int) -> list[torch.Tensor]:
    return [p[slot].clone() for p in stack.online]


FIXED = replace(PAPER_SIZED, arithmetic="fixed-order")
"""PAPER_SIZED with the network's arithmetic in `curgen.teachers.fixed_order`'s kernels."""


@pytest.mark.parametrize("cfg", [PAPER_SIZED, replace(PAPER_SIZED, mask_forced=True, time_aware=True),
                                 replace(PAPER_SIZED, goal_blind=True, double_q=False), SMALL, FIXED,
                                 replace(FIXED, mask_forced=True, time_aware=True),
                                 replace(FIXED, goal_blind=True, double_q=False),
                                 replace(SMALL, arithmetic="fixed-order")],
                         ids=["paper", "mask-forced+time-aware", "goal-blind-single-q", "small", "fixed-order",
                              "fixed-order-mask-forced+time-aware", "fixed-order-goal-blind-single-q",
                              "fixed-order-small"])
def test_a_stack_of_teachers_updates_each_exactly_as_it_would_alone(cfg):
    """Three teachers' gradient steps in one Stack.learn call, against three DQNTeachers' learn_step on the same
    batches: every slice's parameters and every loss agree bit for bit after every step."""
    alone = [DQNTeacher(cfg, planned_steps=100, seed=seed) for seed in (0, 1, 2)]
    stacked = [DQNTeacher(cfg, planned_steps=100, seed=seed) for seed in (0, 1, 2)]
    stack = Stack(cfg, len(stacked), stacked[0].online, max_sources=5)
    for slot, teacher in enumerate(stacked):
        stack.adopt(slot, teacher)
    for slot, seed in enumerate((10, 11, 12)):
        for transition in fake_transitions(80, seed=seed):
            alone[slot].buffer.add(*_stored(transition))
            stacked[slot].buffer.add(*_stored(transition))
    for step in range(1, 8):
        batches_ = [t.buffer.sample(cfg.batch_size) for t in stacked]
        expected = [t.learn_step(t.buffer.sample(cfg.batch_size)) for t in alone]
        losses = stack.learn(stack.online, stack.target_t, stack.exp_avg, stack.exp_avg_sq, batches_, step)
        assert losses.tolist() == expected
        for slot, teacher in enumerate(alone):
            assert same(stacked_slot(stack, slot), params(teacher.online))
            assert same(params(stacked[slot].online), params(teacher.online))  # the teacher's views see it


def _stored(transition: tuple) -> tuple:
    obs, info, action, reward, next_obs, next_info, done = transition
    return obs, info["n_sources"], action, reward, next_obs, next_info["n_sources"], done, next_info["action_mask"]


def drive(teacher: DQNTeacher, seed: int, n: int = 60) -> tuple[list, list, list[torch.Tensor]]:
    actions, losses = [], []
    for transition in fake_transitions(n, seed=seed):
        actions.append(teacher.act(transition[0], transition[1]))
        losses.append(teacher.observe(*transition))
    return actions, losses, params(teacher.online) + params(teacher.target)


@pytest.mark.parametrize("cfg", [PAPER_SIZED, FIXED], ids=["torch", "fixed-order"])
def test_stacked_teachers_in_threads_act_and_learn_as_plain_ones(cfg):
    """Five StackedDQNs, driven in lockstep threads (each on its own transitions; one stops learning half way,
    one sees fewer transitions), against plain DQNTeachers: same actions, losses and weights, both networks."""

    def run(seed: int):
        teacher = dqn_teacher(cfg, planned_steps=60, seed=seed)
        n = 40 if seed == 3 else 60
        if seed == 1:
            first = drive(teacher, seed, 30)
            teacher.learning = False
            actions = [teacher.act(t[0], t[1]) for t in fake_transitions(20, seed=99)]
            return type(teacher), (first, actions)
        return type(teacher), drive(teacher, seed, n)

    together = lockstep.run(run, list(range(5)))
    for seed, (kind, result) in enumerate(together):
        assert kind is StackedDQN
        kind_alone, alone = run(seed)  # outside lockstep.run: a plain DQNTeacher
        assert kind_alone is DQNTeacher
        if seed == 1:
            (a_actions, a_losses, a_weights), a_frozen = alone
            (b_actions, b_losses, b_weights), b_frozen = result
            assert a_actions == b_actions and a_losses == b_losses and same(a_weights, b_weights)
            assert a_frozen == b_frozen
        else:
            assert alone[0] == result[0] and alone[1] == result[1] and same(alone[2], result[2])


def tiny() -> RunConfig:
    config = RunConfig()
    return replace(config, interpolation_episodes=40, extrapolation_train_episodes=10,
                   extrapolation_test_episodes=10, zero_shot_tasks=8,
                   teacher=replace(config.teacher, learning_starts=16))


@pytest.mark.parametrize("experiment", ["interpolation", "zero-shot"])
def test_seed_3_alone_and_in_a_full_stack_give_identical_rows(experiment):
    """Seed 3's unit computed alone, and side by side with the other seeds of the largest stack a run builds
    (MAX_LOCKSTEP)."""
    config = tiny()
    fn = EXPERIMENTS[experiment].run
    alone = fn(config, "goal-reward", 3)
    among = lockstep.run(lambda seed: fn(config, "goal-reward", seed), list(range(MAX_LOCKSTEP)))[3]
    assert alone.equals(among)


def test_a_frozen_teacher_beside_learning_ones_gives_its_own_rows():
    """run_frozen for three seeds side by side: each freezes when its own train phase ends, while the others
    may still learn."""
    config = tiny()
    alone = [run_frozen(config, "literal", seed, "mask-forced") for seed in range(3)]
    together = lockstep.run(lambda seed: run_frozen(config, "literal", seed, "mask-forced"), list(range(3)))
    assert all(a.equals(b) for a, b in zip(alone, together, strict=True))


# --------------------------------------------------------------------------------------------------------
# The hub


@dataclasses.dataclass
class Recorder:
    """A server that records each batch it serves and answers each request with its payload doubled."""

    rounds: list = dataclasses.field(default_factory=list)

    def serve(self, kind, requests):
        self.rounds.append((kind, [r.slot for r in requests]))
        for r in requests:
            r.result = 2 * r.payload


def test_requests_are_served_together_once_every_thread_waits():
    server = Recorder()

    def work(slot: int) -> list[int]:
        hub, me = lockstep.current()
        assert me == slot
        return [hub.serve(server, "x", me, 10 * me + i) for i in range(3)]

    assert lockstep.run(work, [0, 1, 2]) == [[0, 2, 4], [20, 22, 24], [40, 42, 44]]
    assert server.rounds == [("x", [0, 1, 2])] * 3


def test_threads_that_skip_requests_do_not_block_the_others():
    """Slot 1 makes no request and slot 2 ends early: every round serves who is waiting, in consecutive runs."""
    server = Recorder()

    def work(slot: int) -> int:
        hub, me = lockstep.current()
        n = {0: 2, 1: 0, 2: 1, 3: 2}[me]
        return sum(hub.serve(server, "x", me, 1) for _ in range(n))

    assert lockstep.run(work, [0, 1, 2, 3]) == [4, 0, 2, 4]
    served = [slot for _, slots in server.rounds for slot in slots]
    assert sorted(served) == [0, 0, 2, 3, 3]
    assert all(slots == list(range(slots[0], slots[0] + len(slots))) for _, slots in server.rounds)


def test_a_failing_thread_raises_after_the_others_finish():
    server, finished = Recorder(), []

    def work(slot: int) -> int:
        hub, me = lockstep.current()
        if me == 1:
            raise ValueError("seed 1 failed")
        value = sum(hub.serve(server, "x", me, 1) for _ in range(3))
        finished.append(me)
        return value

    with pytest.raises(ValueError, match="seed 1 failed"):
        lockstep.run(work, [0, 1, 2])
    assert sorted(finished) == [0, 2]


def test_outside_a_run_there_is_no_hub_and_the_factory_builds_a_plain_teacher():
    assert lockstep.current() is None
    assert type(dqn_teacher(SMALL, planned_steps=10, seed=0)) is DQNTeacher
    seen = []
    thread = threading.Thread(target=lambda: seen.append(lockstep.current()))
    thread.start()
    thread.join()
    assert seen == [None]


# --------------------------------------------------------------------------------------------------------
# Batches of units


def units(experiment: str, readings=("literal", "goal-reward"), seeds=range(10)) -> list[Unit]:
    return [Unit(experiment, r, s) for r in readings for s in seeds]


def test_units_of_a_reading_go_together_and_the_rest_alone():
    config = RunConfig()
    todo = units("baseline") + units("interpolation")
    got = batches(todo, config, workers=2)
    halves = [tuple(units("interpolation", (reading,), seeds)) for reading in ("literal", "goal-reward")
              for seeds in (range(5), range(5, 10))]
    assert got[:4] == halves  # at most MAX_LOCKSTEP each
    assert got[4:] == [(u,) for u in units("baseline")]


def test_batches_split_to_keep_the_workers_busy_and_stay_small():
    config = RunConfig()
    got = batches(units("interpolation"), config, workers=8)
    assert [len(b) for b in got] == [3, 3, 2, 2] * 2  # 4 per reading: 8 workers busy
    assert [u for b in got for u in b] == units("interpolation")  # every unit once, in plan order
    big = batches(units("interpolation", ("literal",), range(25)), config, workers=1)
    assert max(len(b) for b in big) <= MAX_LOCKSTEP and sum(len(b) for b in big) == 25


def test_a_teacher_file_of_ones_own_never_runs_side_by_side(tmp_path):
    config = RunConfig(policy=f"{tmp_path / 'mine.py'}:make")
    assert all(len(b) == 1 for b in batches(units("interpolation"), config, workers=2))
    assert np.all([len(b) > 1 for b in batches(units("zero-shot"), config, workers=2)])
