"""The teachers from the literature in the report and their figure, on small results folders whose answers are
known by hand: the marks set for them, the tables they join, the figure's contract."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen.analysis import composition
from curgen.analysis.stats import Interval
from curgen.report import tables as report
from figures import teachers
from tests.helpers import extrapolation_run, rows, run, write


@pytest.mark.parametrize(("reading", "test", "ratio", "cross", "expected"), [
    ("goal-reward", "interpolation", Interval(0.55, 0.5, 0.6), 250, "met"),
    ("goal-reward", "interpolation", Interval(0.55, 0.5, 0.6), 450, "not met"),  # crosses too late
    ("goal-reward", "interpolation", Interval(0.55, 0.5, 0.6), None, "not met"),
    ("goal-reward", "interpolation", Interval(0.65, 0.6, 0.7), 10, "not met"),  # above 0.60
    ("goal-reward", "zero-shot", Interval(0.60, 0.5, 0.7), None, "met"),  # at most 0.60; no crossing asked
    ("goal-reward", "extrapolation", Interval(0.5, 0.4, 0.6), 10, "-"),  # no mark
    ("literal", "extrapolation", Interval(0.95, 0.9, 0.99), None, "met"),
    ("literal", "interpolation", Interval(0.95, 0.9, 1.0), 5, "not met"),  # the interval reaches 1
])
def test_the_marks_set_for_the_teachers(reading, test, ratio, cross, expected):
    assert report.goal_met(reading, test, ratio, cross) == expected


def teacher_rows(name: str, seed: int, cost: int) -> list[pd.DataFrame]:
    """One teacher's three tests: interpolation (600 episodes), extrapolation, zero-shot (train + frozen)."""
    return [run("interpolation", name, "literal", seed, [cost] * 600),
            extrapolation_run("extrapolation", name, "literal", seed, cost),
            run("zero-shot", name, "literal", seed, [100] * 2, phase="train"),
            run("zero-shot", name, "literal", seed, [cost] * 3, phase="zero-shot", tasks=np.arange(1000, 1003))]


@pytest.fixture
def results(tmp_path):
    """Baselines cost 100 everywhere; tscl 80 (seed 0) and 70 (seed 1), the paper's teacher 120, natural 90."""
    write(tmp_path, "teachers", *teacher_rows("tscl", 0, 80), *teacher_rows("tscl", 1, 70))
    write(tmp_path, "interpolation", *(run("interpolation", "paper", "literal", s, [120] * 600) for s in (0, 1)))
    write(tmp_path, "extrapolation", *(extrapolation_run("extrapolation", "paper", "literal", s, 120) for s in (0, 1)))
    write(tmp_path, "natural", *(run("interpolation", "natural", "literal", s, [90] * 600) for s in (0, 1)),
          *(extrapolation_run("extrapolation", "natural", "literal", s, 90) for s in (0, 1)))
    write(tmp_path, "zero-shot", *(run("zero-shot", t, "literal", s, [c] * 3, phase="zero-shot",
                                       tasks=np.arange(1000, 1003))
                                   for t, c in (("paper", 110), ("natural", 95)) for s in (0, 1)))
    return tmp_path


def test_teachers_table_sets_each_teacher_beside_the_paper_and_natural(results):
    got = {(r[1], r[2]): (r[4], r[5], r[6], r[7], r[8]) for r in rows(report.teachers_table(results))}
    assert [key[1] for key in got if key[0] == "interpolation"] == ["paper", "tscl", "natural"]  # registry order
    # tscl: 80 and 70 over baselines of 100, cheaper from episode 0: ratio 0.75, its interval [0.7, 0.8].
    assert got[("interpolation", "tscl")] == ("0 [0, 0]", "0.750 [0.700, 0.800]", "holds", "-", "met")
    assert got[("interpolation", "paper")][1:3] == ("1.200 [1.200, 1.200]", "does not hold")
    assert got[("extrapolation", "natural")][1:] == ("0.900 [0.900, 0.900]", "holds", "-", "met")
    assert got[("zero-shot", "tscl")] == ("-", "0.750 [0.700, 0.800]", "holds", "-", "met")
    assert got[("zero-shot", "paper")][1:3] == ("1.100 [1.100, 1.100]", "does not hold")


def test_the_teachers_join_the_baselines_zero_shot_and_composition_tables(results):
    write(results, "ablation", run("interpolation", "goal-blind", "literal", 0, [100] * 600),
          extrapolation_run("extrapolation", "goal-blind", "literal", 0, 100))
    write(results, "random", *(run("interpolation", "random", "literal", s, [150] * 600) for s in (0, 1)),
          *(extrapolation_run("extrapolation", "random", "literal", s, 150) for s in (0, 1)))
    assert "| interpolation | literal | tscl | 2 |" in report.baselines_table(results)
    assert "| literal | tscl | 3 | 2 |" in report.zero_shot_table(results)
    assert "tscl" in set(composition.load(results)["teacher"])


def test_teachers_figure_draws_one_png_per_reading(results, tmp_path):
    paths = teachers.main(results, tmp_path / "figures")
    assert [p.name for p in paths] == ["teachers_literal.png"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and paths[0].stat().st_size > 10_000
    again = teachers.main(results, tmp_path / "again")
    assert again[0].read_bytes() == paths[0].read_bytes()
