"""Student speed: env steps per second of the numba kernel and of the plain-Python reference on the same
workload, and the full 9900-task target-only baseline for one seed.

    pytest tests/benchmarks --benchmark-enable -s
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from curgen.config import RunConfig, StudentConfig
from curgen.studies.experiments import run_baseline
from curgen.world import gridworld as gw
from curgen.world import reference
from curgen.world.student import Student
from tests.benchmarks.conftest import report_rate, size

# Five target tasks of every relation, each from a fresh student: about 33,000 env steps.
WORKLOAD = [gw.target_task(int(s), int(g)) for s, g in gw.TASKS[[10, 2500, 4321, 7777, 9876]]]
CONFIG = StudentConfig()


def kernel_workload() -> int:
    return sum(Student(CONFIG).train(task, i).steps for i, task in enumerate(WORKLOAD))


def reference_workload() -> int:
    return sum(reference.train(np.zeros((100, 4)), task, CONFIG, i).steps for i, task in enumerate(WORKLOAD))


def test_kernel_steps_per_second(benchmark):
    steps = kernel_workload()  # JIT warm-up (and the cache), outside the timing
    assert benchmark(kernel_workload) == steps
    report_rate(benchmark, steps)


def test_reference_steps_per_second(benchmark):
    steps = kernel_workload()
    assert benchmark.pedantic(reference_workload, rounds=2, iterations=1) == steps
    report_rate(benchmark, steps)


def test_baseline_9900_tasks_one_seed(benchmark):
    """Every task (every 99th, untimed)."""
    kernel_workload()
    stride = size(benchmark, 1, 99)
    config = replace(RunConfig(), baseline_stride=stride)
    df = benchmark.pedantic(run_baseline, args=(config, "literal", 0), rounds=1, iterations=1)
    assert len(df) == 9900 // stride
    report_rate(benchmark, int(df["steps"].sum()))
