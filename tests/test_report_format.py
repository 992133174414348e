"""How the report writes crossings and what each block ends with, on answers known by hand: a crossing that never
happens has no interval, extrapolation's counts from its test phase, a curriculum that does not learn has none,
and a block's footnote is its command."""

from __future__ import annotations

import json

import numpy as np
import pytest

from curgen.analysis.stats import Crossing
from curgen.report import blocks, claims, compare, tables
from curgen.report.format import crossing_cell, crossing_text, resample_share
from tests.helpers import extrapolation_run, few, rows, run, write

LATE = np.where(np.arange(1300) < 700, 200, 50)
"""Twice the baseline of 100 until episode 700, half after: its 50-episode average stays below from episode 733."""


@pytest.mark.parametrize(("share", "expected"), [
    (0.0, "0%"), (0.001, "<1%"), (0.004, "<1%"), (0.12, "12%"), (0.996, ">99%"), (1.0, "100%")])
def test_a_share_of_resamples_never_rounds_to_none_or_all(share, expected):
    assert resample_share(share) == expected


@pytest.mark.parametrize(("c", "origin", "expected"), [
    (Crossing(None, 900, 999, 0.98), 0, "never (in 98% of resamples)"),  # the 2% that cross give no interval
    (Crossing(None, np.nan, np.nan, 1.0), 0, "never (in 100% of resamples)"),
    (Crossing(None, 1998, 1999, 0.9995), 0, "never (in >99% of resamples)"),
    (Crossing(300, 250, 400, 0.0), 0, "300 [250, 400]"),
    (Crossing(300, 250, 400, 0.12), 0, "300 [250, 400] (no crossing in 12% of resamples)"),
    (Crossing(1790, 1555, 1938, 0.001), 0, "1790 [1555, 1938] (no crossing in <1% of resamples)"),
    (Crossing(200, 200, 240, 0.0), 200, "0 [0, 40]"),  # extrapolation: from the test phase's first episode
    (Crossing(7, np.nan, np.nan, 0.0), 0, "7"),  # one seed: no interval
])
def test_crossing_text(c, origin, expected):
    assert crossing_text(c, origin) == expected


def test_a_crossing_cell_counts_from_the_measured_rows_and_is_blank_without_a_learning_curve():
    c = Crossing(202, 200, 234, 0.0)
    test_phase = run("extrapolation", "tscl", "literal", 0, [90] * 4, phase="test", first_episode=200)
    assert crossing_cell(c, test_phase) == "2 [0, 34]"
    assert crossing_cell(c, test_phase.assign(teacher="natural")) == "-"  # does not learn
    assert crossing_cell(c, test_phase.assign(teacher="random")) == "-"
    assert crossing_cell(None, test_phase) == "-"  # a frozen run


@pytest.fixture
def main_runs(tmp_path):
    """The main runs on seeds 0 and 1, baselines 100. Interpolation: literal costs 120 throughout (never crosses),
    goal-reward LATE (crosses at episode 733). Extrapolation: 300 in the 2 train episodes, then 90 from the test
    phase's first episode (episode 2), both readings. The natural curriculum 90 and random 150 throughout, on
    both runs; the goal-blind variant 100 on seed 0."""
    write(tmp_path, "interpolation", *(run("interpolation", "paper", "literal", s, [120] * 1300) for s in (0, 1)),
          *(run("interpolation", "paper", "goal-reward", s, LATE) for s in (0, 1)))
    write(tmp_path, "extrapolation", *(extrapolation_run("extrapolation", "paper", r, s, 90, train_cost=300)
                                       for r in ("literal", "goal-reward") for s in (0, 1)))
    for name, cost in (("natural", 90), ("random", 150)):
        write(tmp_path, name, *(run("interpolation", name, "literal", s, [cost] * 1300) for s in (0, 1)),
              *(extrapolation_run("extrapolation", name, "literal", s, cost, train_cost=300) for s in (0, 1)))
    write(tmp_path, "ablation", run("interpolation", "goal-blind", "literal", 0, [100] * 1300),
          extrapolation_run("extrapolation", "goal-blind", "literal", 0, 100))
    return tmp_path


def test_claims_count_extrapolation_from_its_test_phase_and_never_has_no_interval(main_runs):
    table = tables.claims_table(main_runs)
    assert "(extrapolation: episode of the test phase, 0 its first)" in table.splitlines()[0]
    got = {(r[0], r[1]): (r[4], r[6]) for r in rows(table)}
    assert got == {("interpolation", "literal"): ("never (in 100% of resamples)", few("does not hold")),
                   ("interpolation", "goal-reward"): ("733 [733, 733]", few("does not hold")),  # after 600
                   ("extrapolation", "literal"): ("0 [0, 0]", few("holds")),  # episode 2 of the run
                   ("extrapolation", "goal-reward"): ("0 [0, 0]", few("holds"))}


def test_curricula_that_do_not_learn_have_no_crossing(main_runs):
    got = {(r[0], r[2]): r[4] for r in rows(tables.baselines_table(main_runs)) if r[1] == "literal"}
    assert got == {("interpolation", "paper"): "never (in 100% of resamples)",
                   ("interpolation", "goal-blind"): "never (in 100% of resamples)",  # level with target-only
                   ("interpolation", "natural"): "-", ("interpolation", "random"): "-",
                   ("extrapolation", "paper"): "0 [0, 0]", ("extrapolation", "goal-blind"): "never (in 100% of "
                   "resamples)", ("extrapolation", "natural"): "-", ("extrapolation", "random"): "-"}
    natural = rows(claims.natural_crossing_table(main_runs))
    assert [(r[0], r[3], r[-1]) for r in natural] == [("interpolation", "-", few("holds")),
                                                      ("extrapolation", "-", few("holds"))]


def test_a_fixed_curriculums_verdict_asks_no_crossing(tmp_path):
    """The natural curriculum at LATE in the teachers study: half the baseline over the last 500 episodes, its
    moving average below only from episode 733, after the crossing limit of 600. It does not learn, so its
    verdict is its ratio's alone ("holds"), and its crossing cell is blank; a learned teacher at LATE is asked
    the crossing, which every resample makes at 733 ("does not hold")."""
    write(tmp_path, "teachers", *(run("interpolation", t, "goal-reward", s, LATE) for t in ("natural", "tscl")
                                  for s in (10, 11)))
    got = {r[2]: (r[5], r[7]) for r in rows(tables.teachers_table(tmp_path))}
    assert got == {"tscl": ("733 [733, 733]", few("does not hold")), "natural": ("-", few("holds"))}


def test_compare_names_extrapolations_crossing_as_of_the_test_phase(main_runs):
    got = {(r[0], r[1], r[2]): r[3:] for r in rows(compare.compare(main_runs, main_runs))}
    assert got[("extrapolation", "literal", "crossing episode of the test phase (0 its first)")] == [
        "0 [0, 0]", "0 [0, 0]", "yes"]
    assert got[("interpolation", "goal-reward", "crossing episode")] == ["733 [733, 733]", "733 [733, 733]", "yes"]
    assert got[("interpolation", "literal", "crossing episode")] == ["never (in 100% of resamples)"] * 2 + ["yes"]


def test_a_block_ends_with_its_command_and_the_runs_block_says_where_its_runs_come_from(tmp_path):
    """Two experiments of one invocation share a row of the runs block, their units summed (3 each, 1 each
    reused: 4 computed, 2 reused); the DQN's arithmetic is named where a run has a DQN teacher (interpolation, the
    paper's), torch's in a manifest from before `TeacherConfig.arithmetic`; the footnote names no commit or
    code."""
    one = {"command": "python replicate.py", "backend": "processes", "code_version": "c1",
           "machine": {"cpu_model": "CPU A"}, "config": {"teacher": {"arithmetic": "fixed-order"}},
           "started": "2026-01-02T03:00:00", "finished": "2026-01-02T04:30:00",
           "git_commit": "0123456789abcdef", "units": [{"reused": False}, {"reused": True}, {}]}
    other = {**one, "command": "python replicate.py --only search", "code_version": "c2", "machine": {},
             "config": {"teacher": {}}, "units": []}
    before = {**other, "command": "python replicate.py --only zero-shot"}
    (tmp_path / "manifest.json").write_text(json.dumps(
        {"experiments": {"natural": one, "interpolation": one, "search": other, "zero-shot": before}}))
    table = tables.runs_table(tmp_path)
    assert rows(table) == [
        ["natural, interpolation", "`python replicate.py`", "processes", "c1", "CPU A", "fixed-order",
         "2026-01-02T03:00:00", "90.0 min", "4, 2"],
        ["search", "`python replicate.py --only search`", "processes", "c2", "not recorded", "-",
         "2026-01-02T03:00:00", "90.0 min", "0, 0"],
        ["zero-shot", "`python replicate.py --only zero-shot`", "processes", "c2", "not recorded", "torch",
         "2026-01-02T03:00:00", "90.0 min", "0, 0"]]
    assert blocks.render("runs", tmp_path) == f"{table}\n\n<sub>`python -m curgen.report runs`</sub>\n"
