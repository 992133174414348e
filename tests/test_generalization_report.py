"""The generalization curve and the marks for a teacher built to generalize in the report, on small results
folders whose answers are known by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen.report import tables as report
from curgen.results import SCHEMAS, csv_path, write_csv
from tests.helpers import rows, run, write

TEST_TASKS = np.arange(1000, 1004)


def frozen(teacher: str, reading: str, seed: int, cost: int) -> pd.DataFrame:
    """A frozen run of the teachers study: its 4 zero-shot test episodes, each costing ``cost`` against 100."""
    return run("zero-shot", teacher, reading, seed, [cost] * 4, phase="zero-shot", tasks=TEST_TASKS)


def curve_row(teacher: str, seed: int, train_episodes: int, cost: int) -> dict:
    """A row of the generalization schema: 4 frozen episodes summing 4 * cost against 4 * 100."""
    return {"teacher": teacher, "reading": "goal-reward", "goal_reward": 0.0, "seed": seed,
            "train_episodes": train_episodes, "episodes": 4, "n_sources": 8, "source_steps": 0,
            "target_steps": 4 * cost, "cost": 4 * cost, "baseline_cost": 400, "capped": 0, "baseline_capped": 0}


def make_results(folder, natural_zero_shot: int, longest: int) -> None:
    """Seeds 10 and 11. Zero-shot after 200 train episodes: factored 50 and 54 (ratio 0.52 [0.50, 0.54]), the
    bandit handed the symmetries 40 (not blind, so not asked), the natural curriculum ``natural_zero_shot``.
    Goal-reward interpolation: factored 50 from the first episode (0.50, crossing 0), dqn-mc 80. Literal
    interpolation: tscl 98 and 99 (0.985 [0.98, 0.99]), natural 90 (not learned, so not asked). The curve: factored
    ``longest`` at 2000 train episodes, 56 at 200; the bandit with the symmetries 40; natural 60."""
    study = []
    for seed, factored in ((10, 50), (11, 54)):
        study += [frozen("factored", "goal-reward", seed, factored),
                  frozen("curriculum-bandit+symmetry", "goal-reward", seed, 40),
                  frozen("natural", "goal-reward", seed, natural_zero_shot),
                  run("interpolation", "factored", "goal-reward", seed, [50] * 600),
                  run("interpolation", "dqn-mc", "goal-reward", seed, [80] * 600),
                  run("interpolation", "tscl", "literal", seed, [88 + seed] * 600),
                  run("interpolation", "natural", "literal", seed, [90] * 600)]
    write(folder, "teachers", *study)
    curve = [curve_row(t, seed, n, c) for seed in (10, 11)
             for t, n, c in (("factored", 200, 56), ("factored", 2000, longest),
                             ("curriculum-bandit+symmetry", 200, 40), ("curriculum-bandit+symmetry", 2000, 40),
                             ("natural", 0, 60))]
    write_csv(pd.DataFrame(curve), csv_path(folder, "generalization"), SCHEMAS["generalization"])


@pytest.mark.parametrize(("natural_zero_shot", "longest", "expected"), [
    (60, 49, ["met", "met", "met", "met"]),
    (53, 51, ["not met", "not met", "met", "met"]),  # the natural curriculum's 0.53 overlaps; 0.51 above 0.50
])
def test_each_mark_names_the_closest_teacher_it_is_asked_of(tmp_path, natural_zero_shot, longest, expected):
    make_results(tmp_path, natural_zero_shot, longest)
    got = rows(report.marks_table(tmp_path))
    assert [r[6] for r in got] == expected
    assert [r[3] for r in got] == ["factored", "factored", "factored", "tscl"]
    assert got[0][5] == f"0.520 [0.500, 0.540]; natural {natural_zero_shot / 100:.3f} " \
                        f"[{natural_zero_shot / 100:.3f}, {natural_zero_shot / 100:.3f}]"
    assert got[1][1].startswith("zero-shot after 2000 train episodes") and got[1][4] == "2"
    assert got[2][5] == "0.500 [0.500, 0.500], crossing 0 [0, 0]"
    assert got[3][5] == "0.985 [0.980, 0.990]"
    # Missed by: 0.51 over 0.50 at the longest train phase; the first mark's estimate (0.52) is within its 0.55,
    # so where only the interval's overlap misses it there is no ratio gap to show.
    assert [r[7] for r in got] == (["-"] * 4 if longest == 49 else ["-", "0.010", "-", "-"])


def test_the_generalization_table_has_each_length_and_the_natural_curriculum_below(tmp_path):
    make_results(tmp_path, 60, 49)
    table = report.generalization_table(tmp_path)
    got = {r[1]: r[2:] for r in rows(table)}
    assert list(got) == ["curriculum-bandit+symmetry", "factored"]  # registry order, natural not a row
    assert got["factored"] == ["nothing", "2", "0.560 [0.560, 0.560]", "0.490 [0.490, 0.490]"]
    assert got["curriculum-bandit+symmetry"][0] == "symmetry"
    assert "natural curriculum (not learned) 0.600 [0.600, 0.600]" in table
    assert "Limits" not in table  # no search.csv in the folder
