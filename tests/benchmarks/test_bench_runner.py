"""Overhead of the runner (resume checks, assembly, manifest, atomic writes) against the time of the
`python replicate.py --quick` run it manages.

    pytest tests/benchmarks/test_bench_runner.py --benchmark-enable -s
"""

from __future__ import annotations

import shutil

from curgen.config import QUICK
from curgen.run.provenance import write_manifest
from curgen.run.runner import assemble, run_units
from curgen.run.units import plan, unit_path, write_unit
from curgen.studies.experiments import PAPER


def test_runner_overhead(benchmark, tmp_path, quick_run):
    out, quick = quick_run  # the run's wall time, its figures included
    shutil.copytree(out, tmp_path / "out")
    results, units = tmp_path / "out" / "results", plan(QUICK, PAPER)

    def overhead():
        summary = run_units(units, QUICK, results, workers=1)  # every unit validated and reused
        assert len(summary.reused) == len(units)
        assemble(units, QUICK, results)
        write_manifest(results, QUICK, units, summary, ["--quick"], "local, 1 worker(s)")
        for unit in units:  # the atomic writes (temp file, fsync, rename) a computing run makes
            path = unit_path(results, unit, QUICK)
            write_unit(path, path.read_bytes())

    benchmark.pedantic(overhead, rounds=5, iterations=1)
    stats = getattr(benchmark.stats, "stats", None)
    if stats is not None:
        share = stats.median / quick  # the median: one round may wait on a cold disk flush
        benchmark.extra_info["overhead_share_of_quick_run"] = round(share, 4)
        print(f"\nrunner overhead (median) {stats.median * 1e3:.0f} ms = {share:.2%} of "
              f"`replicate.py --quick` ({quick:.1f} s)")
