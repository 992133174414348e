"""The target-only baseline as a tidy DataFrame: schema, pairing of seeds, determinism."""

from __future__ import annotations

from dataclasses import replace

import pandas as pd
import pytest

from curgen.config import RunConfig
from curgen.experiments import run_baseline
from curgen.results import SCHEMAS, conform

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
