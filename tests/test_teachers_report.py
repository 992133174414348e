"""The teachers from the literature in the report and their figure, on small results folders whose answers are
known by hand: the marks set for them, the tables they join, the figure's contract."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen.analysis import composition, limits, marks, stats
from curgen.analysis.stats import Crossing, Interval
from curgen.report import tables as report
from figures import teachers
from tests.helpers import extrapolation_run, few, rows, run, write

BY_300 = Crossing(250, 200.0, 290.0, 0.0, 10)
LATE = Crossing(450, 400.0, 500.0, 0.0, 10)
WIDE = Crossing(250, 200.0, 900.0, 0.0, 10)


@pytest.mark.parametrize(("ratio", "cross", "expected"), [
    (Interval(0.5, 0.45, 0.55), BY_300, "met"),  # the interval's top at the mark
    (Interval(0.5, 0.45, 0.55), LATE, "missed"),  # crosses too late
    (Interval(0.5, 0.45, 0.55), WIDE, "inconclusive"),  # the crossing may be late
    (Interval(0.5, 0.45, 0.55), None, "missed"),  # never crosses
    (Interval(0.6, 0.56, 0.65), BY_300, "missed"),  # above 0.55
    (Interval(0.55, 0.5, 0.6), BY_300, "inconclusive"),  # straddles 0.55
])
def test_the_interpolation_mark(ratio, cross, expected):
    """The interpolation mark (at most 0.55, below target-only by episode 300), ten seeds as the study has: each
    word as it is; from five, a decisive one is descriptive."""
    highest, latest = marks.MARKS["interpolation"]
    assert stats.mark(ratio._replace(seeds=10), highest, cross, latest) == expected
    five = stats.mark(ratio._replace(seeds=5), highest, cross and cross._replace(seeds=5), latest)
    assert five == (few(expected, 5) if expected in ("met", "missed") else expected)


def teacher_rows(name: str, seed: int, cost: int, frozen: bool = True) -> list[pd.DataFrame]:
    """One teacher's three tests: interpolation (600 episodes), extrapolation, zero-shot (train + frozen; the
    frozen episodes alone for a curriculum that does not learn)."""
    train = [run("zero-shot", name, "literal", seed, [100] * 2, phase="train")] if frozen else []
    return [run("interpolation", name, "literal", seed, [cost] * 600),
            extrapolation_run("extrapolation", name, "literal", seed, cost), *train,
            run("zero-shot", name, "literal", seed, [cost] * 3, phase="zero-shot", tasks=np.arange(1000, 1003))]


@pytest.fixture
def results(tmp_path):
    """Baselines cost 100 everywhere. The teachers study, seeds 10 and 11: tscl 80 and 70, tscl+symmetry+model 60,
    the paper's teacher 120, natural 90. The main runs, seeds 0 and 1: the paper's teacher 130, natural 95, which
    the teachers table must not mix in."""
    study = [frame for seed, cost in ((10, 80), (11, 70)) for frame in teacher_rows("tscl", seed, cost)]
    study += [frame for seed in (10, 11) for frame in (*teacher_rows("tscl+symmetry+model", seed, 60),
                                                       *teacher_rows("paper", seed, 120),
                                                       *teacher_rows("natural", seed, 90, frozen=False))]
    write(tmp_path, "teachers", *study)
    write(tmp_path, "interpolation", *(run("interpolation", "paper", "literal", s, [130] * 600) for s in (0, 1)))
    write(tmp_path, "extrapolation", *(extrapolation_run("extrapolation", "paper", "literal", s, 130) for s in (0, 1)))
    write(tmp_path, "natural", *(run("interpolation", "natural", "literal", s, [95] * 600) for s in (0, 1)),
          *(extrapolation_run("extrapolation", "natural", "literal", s, 95) for s in (0, 1)))
    write(tmp_path, "zero-shot", *(run("zero-shot", t, "literal", s, [c] * 3, phase="zero-shot",
                                       tasks=np.arange(1000, 1003))
                                   for t, c in (("paper", 110), ("natural", 95)) for s in (0, 1)))
    return tmp_path


def test_teachers_table_reads_the_study_alone_with_what_each_form_is_handed(results):
    got = {(r[1], r[2]): tuple(r[3:10]) for r in rows(report.teachers_table(results))}
    assert [key[1] for key in got if key[0] == "interpolation"] == ["paper", "tscl", "tscl+symmetry+model",
                                                                   "natural"]  # registry order
    # tscl: 80 and 70 over baselines of 100, cheaper from episode 0: ratio 0.75, its interval [0.7, 0.8]; against
    # the study's natural curriculum (90) on the same seeds, 0.8/0.9 and 0.7/0.9.
    # Two seeds: every decisive word is descriptive.
    assert got[("interpolation", "tscl")] == ("nothing", "2", "0 [0, 0]", "0.750 [0.700, 0.800]", few("holds"),
                                              f"0.833 [0.778, 0.889], 2 of 2 seeds: {few('cheaper')}", "-")
    assert got[("interpolation", "tscl+symmetry+model")][:1] + got[("interpolation", "tscl+symmetry+model")][3:5] \
        == ("symmetry + model", "0.600 [0.600, 0.600]", few("holds"))
    # The study's own runs of the paper's teacher and the natural curriculum (120, 90), not the main runs' (130, 95).
    assert got[("interpolation", "paper")][3:5] == ("1.200 [1.200, 1.200]", few("does not hold"))
    assert got[("extrapolation", "natural")][0] == "design"
    assert got[("extrapolation", "natural")][3:] == ("0.900 [0.900, 0.900]", few("holds"), "-", "-")
    assert got[("zero-shot", "tscl")][2:] == ("-", "0.750 [0.700, 0.800]", few("holds"),
                                             f"0.833 [0.778, 0.889], 2 of 2 seeds: {few('cheaper')}", "-")
    assert got[("zero-shot", "paper")][3:5] == ("1.200 [1.200, 1.200]", few("does not hold"))
    assert got[("zero-shot", "natural")][3] == "0.900 [0.900, 0.900]"


def test_the_study_stays_out_of_the_main_runs_tables_but_joins_the_composition(results):
    """The baselines and zero-shot tables compare curricula on the main runs' seeds, so the study (other seeds)
    is not in them; the composition table adds its teachers, and never its own paper or natural rows."""
    write(results, "ablation", run("interpolation", "goal-blind", "literal", 0, [100] * 600),
          extrapolation_run("extrapolation", "goal-blind", "literal", 0, 100))
    write(results, "random", *(run("interpolation", "random", "literal", s, [150] * 600) for s in (0, 1)),
          *(extrapolation_run("extrapolation", "random", "literal", s, 150) for s in (0, 1)))
    assert "tscl" not in report.baselines_table(results)
    # each curriculum against the paper's teacher (130) on its own seeds: natural 95, random 150
    against = {(r[0], r[2]): r[-1] for r in rows(report.baselines_table(results))}
    assert against[("interpolation", "natural")] == f"0.731 [0.731, 0.731], 2 of 2 seeds: {few('cheaper')}"
    assert against[("extrapolation", "random")] == f"1.154 [1.154, 1.154], 0 of 2 seeds: {few('costlier')}"
    assert against[("interpolation", "paper")] == "-"
    assert "tscl" not in report.zero_shot_table(results)
    assert "| literal | paper | 3 | 2 |" in report.zero_shot_table(results)
    joined = composition.load(results)
    assert "tscl" in set(joined["teacher"])
    assert set(joined.loc[joined["teacher"].isin(["paper", "natural"]), "seed"]) == {0, 1}


def test_teachers_figure_draws_one_png_per_reading(results, tmp_path):
    paths = teachers.main(results, tmp_path / "figures")
    assert [p.name for p in paths] == ["teachers_literal.png"]
    assert paths[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and paths[0].stat().st_size > 10_000
    again = teachers.main(results, tmp_path / "again")
    assert again[0].read_bytes() == paths[0].read_bytes()


def test_a_teacher_of_a_file_of_its_own_is_not_stated_and_never_blind():
    assert report.handed_text("dynamic_or_not") == "not stated"
    assert report.handed_text("curriculum-bandit") == "nothing"
    assert report.handed_text("factored+symmetry+map") == "symmetry + map"
    assert report.ROSTER.blind(["dynamic_or_not", "tscl", "natural"]) == ["tscl"]


def test_a_fixed_curriculum_is_held_to_the_rooms_level_reference_and_a_learned_teacher_to_the_per_task_limit():
    assert report.ROSTER.yardstick("natural") == report.ROSTER.yardstick("random") == limits.ROOMS_REFERENCE
    assert report.ROSTER.yardstick("tscl") == report.ROSTER.yardstick("dynamic_or_not") == limits.YARDSTICK
    assert report.ROSTER.yardstick() == limits.YARDSTICK


def test_the_study_table_asks_the_analysis_once_and_only_writes(repo):
    """`marks.study_rows` gives every row of the teachers table with its numbers and judgements; the table writes
    one line per row, in that order, and the natural curriculum is not compared with itself. The table is read from
    paper.md's block, which tests/test_paper.py holds equal to `teachers_table`'s render, so that the study's
    rows are computed once here."""
    from curgen.analysis import limits
    from curgen.analysis.marks import study_rows
    from curgen.report.blocks import blocks
    from curgen.report.tables import ROSTER
    from curgen.results import load

    found = study_rows(load(repo / "results", "teachers"), limits.load_optional(repo / "results"), ROSTER)
    lines = [line for line in blocks((repo / "paper.md").read_text())["teachers"].splitlines()
             if line.startswith("| ")][1:]
    assert [(r.reading, r.run, r.teacher) for r in found] == [tuple(line.split(" | ")[:3]) for line in
                                                              (line.removeprefix("| ") for line in lines)]
    assert all((r.against_natural is None) == (r.teacher == "natural") for r in found)
    assert all(r.judgement is not None for r in found)  # the committed search covers both readings
