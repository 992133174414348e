"""Benchmarks run single-threaded, after a JIT warm-up, and report student env steps per second."""

from __future__ import annotations

import pytest


@pytest.fixture(autouse=True)
def _benchmarks_on_one_thread(one_thread):
    yield


def report_rate(benchmark, steps: int) -> None:
    """Record steps per second in the benchmark's extra info (only when timing is enabled)."""
    benchmark.extra_info["env_steps"] = steps
    stats = getattr(benchmark, "stats", None)
    if stats is not None and getattr(stats, "stats", None) is not None:
        rate = steps / stats.stats.mean
        benchmark.extra_info["env_steps_per_second"] = round(rate)
        print(f"\n{benchmark.name}: {steps} env steps, {rate / 1e6:.2f} M steps/s")


def size(benchmark, timed, smoke):
    """``timed`` when the benchmarks are timed (``--benchmark-enable``), else ``smoke``: in the default test run a
    benchmark only shows that its code runs, and a workload of a few seconds shows that as well as a minute's."""
    return smoke if benchmark.disabled else timed
