"""The generalization curve and the marks for a teacher built to generalize in the report, on small results
folders whose answers are known by hand."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen.report import tables as report
from curgen.results import SCHEMAS, csv_path, write_csv
from tests.helpers import few, rows, run, write

TEST_TASKS = np.arange(1000, 1004)


def frozen(teacher: str, reading: str, seed: int, cost: int) -> pd.DataFrame:
    """A frozen run of the teachers study: its 4 zero-shot test episodes, each costing ``cost`` against 100."""
    return run("zero-shot", teacher, reading, seed, [cost] * 4, phase="zero-shot", tasks=TEST_TASKS)


def curve_row(teacher: str, seed: int, train_episodes: int, cost: int) -> dict:
    """A row of the generalization schema: 4 frozen episodes summing 4 * cost against 4 * 100."""
    return {"teacher": teacher, "reading": "goal-reward", "goal_reward": 0.0, "seed": seed,
            "train_episodes": train_episodes, "episodes": 4, "n_sources": 8, "source_steps": 0,
            "target_steps": 4 * cost, "cost": 4 * cost, "baseline_cost": 400, "capped": 0, "baseline_capped": 0}


FACTORED = "factored+symmetry+map"


def make_results(folder, natural_zero_shot: int, longest: int) -> None:
    """Seeds 10 and 11. Zero-shot after 200 train episodes: the factored teacher 50 and 54 (ratio 0.52 [0.50,
    0.54]), the bandit handed the symmetries 60, blind dqn-mc 90, the natural curriculum ``natural_zero_shot``.
    Goal-reward interpolation: the factored teacher 50 from the first episode (0.50, crossing 0), dqn-mc 80.
    Literal interpolation: tscl 98 and 99 (0.985 [0.98, 0.99]), natural 90 (not learned, so not asked). The curve:
    the factored teacher ``longest`` at 2000 train episodes, 56 at 200; the bandit with the symmetries 60; dqn-mc
    90; natural 60."""
    study = []
    for seed, factored in ((10, 50), (11, 54)):
        study += [frozen(FACTORED, "goal-reward", seed, factored),
                  frozen("curriculum-bandit+symmetry", "goal-reward", seed, 60),
                  frozen("dqn-mc", "goal-reward", seed, 90),
                  frozen("natural", "goal-reward", seed, natural_zero_shot),
                  run("interpolation", FACTORED, "goal-reward", seed, [50] * 600),
                  run("interpolation", "dqn-mc", "goal-reward", seed, [80] * 600),
                  run("interpolation", "tscl", "literal", seed, [88 + seed] * 600),
                  run("interpolation", "natural", "literal", seed, [90] * 600)]
    write(folder, "teachers", *study)
    curve = [curve_row(t, seed, n, c) for seed in (10, 11)
             for t, n, c in ((FACTORED, 200, 56), (FACTORED, 2000, longest),
                             ("curriculum-bandit+symmetry", 200, 60), ("curriculum-bandit+symmetry", 2000, 60),
                             ("dqn-mc", 200, 90), ("dqn-mc", 2000, 90), ("natural", 0, 60))]
    write_csv(pd.DataFrame(curve), csv_path(folder, "generalization"), SCHEMAS["generalization"])


@pytest.mark.parametrize(("natural_zero_shot", "longest", "expected"), [
    (60, 49, ["missed", "met", "missed", "met", "missed", "met", "met"]),
    # the factored teacher against a natural curriculum of 0.53 on the same seeds: its interval reaches 1; and 0.51
    # lies above 0.50 at the longest train phase
    (53, 51, ["missed", "inconclusive", "missed", "missed", "missed", "met", "met"]),
])
def test_each_mark_judges_the_closest_blind_teacher_and_the_closest_with_priors(tmp_path, natural_zero_shot,
                                                                                 longest, expected):
    make_results(tmp_path, natural_zero_shot, longest)
    got = rows(report.marks_table(tmp_path))
    # Two seeds: every decisive word is descriptive.
    assert [r[7] for r in got] == [few(word) if word != "inconclusive" else word for word in expected]
    assert [r[3] for r in got] == ["dqn-mc", FACTORED] * 3 + ["tscl"]
    assert [r[4] for r in got] == ["nothing", "symmetry + map"] * 3 + ["nothing"]
    versus = (f"0.867 [0.833, 0.900], 2 of 2 seeds: {few('cheaper')}" if natural_zero_shot == 60
              else "0.981 [0.943, 1.019]")
    assert got[1][6].startswith(f"0.520 [0.500, 0.540]; against natural {versus}")
    assert got[3][1].startswith("zero-shot after 2000 train episodes") and got[3][5] == "2"
    assert got[5][6] == "0.500 [0.500, 0.500], crossing 0 [0, 0]"
    assert got[6][6] == "0.985 [0.980, 0.990]"


def test_the_generalization_table_has_each_length_and_the_natural_curriculum_below(tmp_path):
    make_results(tmp_path, 60, 49)
    table = report.generalization_table(tmp_path)
    got = {r[1]: r[2:] for r in rows(table)}
    assert list(got) == ["curriculum-bandit+symmetry", "dqn-mc", FACTORED]  # registry order, natural not a row
    assert got[FACTORED] == ["symmetry + map", "2", "0.560 [0.560, 0.560]", "0.490 [0.490, 0.490]"]
    assert got["curriculum-bandit+symmetry"][0] == "symmetry"
    assert "natural curriculum (not learned) 0.600 [0.600, 0.600]" in table
    assert "Limits" not in table  # no search.csv in the folder


def test_each_length_of_the_curve_is_set_against_the_natural_curriculum_on_the_same_seeds(tmp_path):
    make_results(tmp_path, 60, 49)
    got = {r[1]: r[3:] for r in rows(report.generalization_natural_table(tmp_path))}
    assert got[FACTORED] == [f"0.933 [0.933, 0.933], 2 of 2 seeds: {few('cheaper')}",
                             f"0.817 [0.817, 0.817], 2 of 2 seeds: {few('cheaper')}"]
    assert got["dqn-mc"][0] == f"1.500 [1.500, 1.500], 0 of 2 seeds: {few('costlier')}"
