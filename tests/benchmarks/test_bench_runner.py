"""Overhead of the runner (resume checks, assembly, manifest, atomic writes) against the compute of the
`--quick` run it manages.

    pytest tests/benchmarks/test_bench_runner.py --benchmark-enable -s
"""

from __future__ import annotations

import time

from curgen.config import EXPERIMENTS, QUICK
from curgen.runner import assemble, plan, run_units, unit_path, write_manifest, write_unit


def test_runner_overhead(benchmark, tmp_path):
    units = plan(QUICK, EXPERIMENTS)
    began = time.perf_counter()
    first = run_units(units, QUICK, tmp_path, workers=1)
    compute = time.perf_counter() - began
    assert len(first.computed) == len(units)

    def overhead():
        summary = run_units(units, QUICK, tmp_path, workers=1)  # every unit validated and reused
        assert len(summary.reused) == len(units)
        assemble(units, QUICK, tmp_path)
        write_manifest(tmp_path, QUICK, units, summary, ["--quick"], 1, None)
        for unit in units:  # the atomic writes (temp file, fsync, rename) a computing run makes
            path = unit_path(tmp_path, unit, QUICK)
            write_unit(path, path.read_bytes())

    benchmark.pedantic(overhead, rounds=3, iterations=1)
    stats = getattr(benchmark.stats, "stats", None)
    if stats is not None:
        share = stats.mean / compute
        benchmark.extra_info["overhead_share_of_quick_run"] = round(share, 4)
        print(f"\nrunner overhead {stats.mean * 1e3:.0f} ms = {share:.2%} of the quick run's {compute:.1f} s compute")
