"""Speed of the curriculum search: student steps per second of the prefix-sharing driver on one stage-1
task (all 820 curricula of at most 3 sources), against training every curriculum from scratch, and the tiny
`--quick` study end to end.

    pytest tests/benchmarks/test_bench_search.py --benchmark-enable -s
"""

from __future__ import annotations

from curgen.config import QUICK_SEARCH, RunConfig
from curgen.studies.search import all_curricula, build_trie, run_reference, run_trie, study
from tests.benchmarks.conftest import report_rate

STUDENT = RunConfig().student_for("goal-reward")
CURRICULA = all_curricula(3)
TRIE = build_trie(CURRICULA)
TASKS = (10, 2500, 4321, 7777, 9876)  # one stage-1 (task, seed) of every relation, as the student's benchmark


def shared_workload() -> int:
    return sum(run_trie(STUDENT, task, 0, TRIE).trained_steps for task in TASKS)


def test_search_prefix_sharing_steps_per_second(benchmark):
    steps = shared_workload()  # JIT warm-up (and the cache), outside the timing
    assert benchmark.pedantic(shared_workload, rounds=3, iterations=1) == steps
    report_rate(benchmark, steps)


def test_search_from_scratch_steps_per_second(benchmark):
    """The same 820 curricula of one task, each from a fresh student: what prefix sharing saves."""
    run_trie(STUDENT, TASKS[0], 0, TRIE)
    costs = benchmark.pedantic(run_reference, args=(STUDENT, TASKS[2], 0, CURRICULA), rounds=1, iterations=1)
    shared = run_trie(STUDENT, TASKS[2], 0, TRIE)
    assert (costs.cost == shared.cost).all()
    # From scratch trains every step the costs add up; sharing trains each prefix once.
    benchmark.extra_info["shared_trains_share"] = round(shared.trained_steps / costs.trained_steps, 3)
    print(f"\nprefix sharing trains {shared.trained_steps:,} of the {costs.trained_steps:,} steps training from "
          f"scratch takes for the same 820 costs ({shared.trained_steps / costs.trained_steps:.0%})")
    report_rate(benchmark, costs.trained_steps)


def test_search_quick_study(benchmark):
    study(RunConfig(), "goal-reward", 0, QUICK_SEARCH)
    df, steps = benchmark.pedantic(study, args=(RunConfig(), "goal-reward", 0, QUICK_SEARCH), rounds=1, iterations=1)
    assert len(df) > 0
    report_rate(benchmark, steps)
