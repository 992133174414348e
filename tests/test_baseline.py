"""The target-only baseline as a tidy DataFrame: schema, pairing of seeds, determinism."""

from __future__ import annotations

from dataclasses import replace

import pandas as pd
import pytest

from curgen.config import RunConfig
from curgen.results import SCHEMAS, conform
from curgen.studies.experiments import run_baseline

CONFIG = replace(RunConfig(), baseline_stride=199)


def test_schema_and_one_row_per_task():
    df = run_baseline(CONFIG, "literal", 0)
    assert list(conform(df, SCHEMAS["baseline"]).columns) == list(SCHEMAS["baseline"])
    assert df["task"].tolist() == list(range(0, 9900, 199))
    assert (df["reading"] == "literal").all() and (df["goal_reward"] == 0.0).all()
    assert (df["steps"] > 0).all() and (df["episodes"] >= 5).all()


def test_same_seed_identical_rows_other_seed_differs():
    a, b = run_baseline(CONFIG, "goal-reward", 3), run_baseline(CONFIG, "goal-reward", 3)
    pd.testing.assert_frame_equal(a, b)
    c = run_baseline(CONFIG, "goal-reward", 4)
    assert not a["steps"].equals(c["steps"])


def test_readings_differ_only_in_reward():
    literal, goal = run_baseline(CONFIG, "literal", 0), run_baseline(CONFIG, "goal-reward", 0)
    assert (goal["goal_reward"] == 10.0).all()
    assert literal["task"].equals(goal["task"])
    assert goal["steps"].mean() < literal["steps"].mean()


def test_unknown_reading():
    with pytest.raises(ValueError, match="reading 'nope' is unknown"):
        run_baseline(CONFIG, "nope", 0)


def test_sweep_readings_name_goal_rewards():
    config = RunConfig()
    assert list(config.sweep_readings) == ["R=0", "R=1", "R=2", "R=3", "R=5", "R=7", "R=10", "R=15", "R=20", "R=30"]
    assert config.student_for("R=7").goal_reward == 7.0 and config.student_for("goal-reward").goal_reward == 10.0
    with pytest.raises(ValueError, match="reading 'R=4' is unknown"):
        config.student_for("R=4")


@pytest.mark.parametrize(("overrides", "message"), [
    ({"sensitivity_rewards": ()}, "distinct finite numbers"),
    ({"sensitivity_rewards": (0, 0)}, "distinct finite numbers"),
    ({"sensitivity_rewards": (0, float("nan"))}, "distinct finite numbers"),
    ({"sensitivity_teacher_rewards": (4,)}, r"sensitivity_teacher_rewards \[4\] are not allowed"),
    ({"sensitivity_seeds": 0}, "sensitivity_seeds = 0 is not allowed"),
    ({"long_episodes": -1}, "long_episodes = -1 is not allowed"),
])
def test_bad_study_settings(overrides, message):
    with pytest.raises(ValueError, match=message):
        RunConfig(**overrides)
