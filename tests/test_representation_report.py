"""Tests of curgen/analysis/representation.py, the representation study's blocks and its figure: on rows built
with known ratios, every preregistered hypothesis and mark reads what the interval rule says of them."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen import catalog
from curgen.analysis import representation as study
from curgen.results import SCHEMAS, conform, csv_path, write_csv
from curgen.studies.experiments import REPRESENTATION_TEACHERS, task_columns
from curgen.world import gridworld as gw

SEEDS = range(20, 26)
BASELINE = 1000


def rows_with(ratios: dict[str, float], interpolation: dict[str, float] | None = None, spread: float = 0.02,
              tasks: int = 4) -> pd.DataFrame:
    """Representation-schema rows: each teacher's zero-shot cost ``ratios[teacher]`` times a baseline of 1000 on
    ``tasks`` tasks, give or take ``spread`` by seed, and its interpolation window likewise."""
    interpolation = interpolation or ratios
    rows = []
    for teacher in ratios:
        for k, seed in enumerate(SEEDS):
            jitter = spread * (k - (len(SEEDS) - 1) / 2) / len(SEEDS)
            for test, ratio, n in (("zero-shot", ratios[teacher], tasks), ("interpolation", interpolation[teacher], 1)):
                for task in range(n):
                    cost = int(round((ratio + jitter) * BASELINE))
                    rows.append({"experiment": test, "teacher": teacher, "reading": "goal-reward", "goal_reward": 10.0,
                                 "seed": seed, "phase": "zero-shot" if test == "zero-shot" else "online",
                                 "episodes": 1 if test == "zero-shot" else 500, "episode": task if n > 1 else 1500,
                                 "task": task if n > 1 else -1, "curriculum": "", "n_sources": 1, "source_steps": 0,
                                 "target_steps": cost, "cost": cost, "baseline_cost": BASELINE, "capped": 0,
                                 "baseline_capped": 0})
    return conform(pd.DataFrame(rows), SCHEMAS["representation"])


def original_rows(ratios: dict[str, float]) -> dict[str, pd.DataFrame]:
    """zero-shot.csv's and teachers.csv's goal-reward zero-shot rows of the headline's curricula at these ratios."""
    frames = {}
    for experiment in ("zero-shot", "teachers"):
        names = {t: label for t, (e, label) in study.ORIGINAL.items() if e == experiment}
        if experiment == "teachers":  # the teachers study ran the natural curriculum beside its teachers
            names["natural"] = "natural"
        found = rows_with({label: ratios[t] for t, label in names.items()})
        found = found[found["experiment"] == "zero-shot"]
        frames[experiment] = found.assign(phase="zero-shot")
    return frames


def everything(blind: float, priors: float, natural: float = 0.6) -> dict[str, float]:
    ratios = {t: (priors if catalog.BY_NAME[t].handed else blind) for t in REPRESENTATION_TEACHERS}
    return {**ratios, "natural": natural}


def outcomes(ratios, original=None, interpolation=None) -> dict[str, str]:
    rows = rows_with(ratios, interpolation)
    found = study.judged(rows, original_rows(original or ratios), None)
    return {j.label: j.outcome for j in found}


def test_blind_teachers_at_one_and_teachers_with_priors_below_natural():
    got = outcomes(everything(blind=1.0, priors=0.5))
    assert got["H1"] == "supported" and got["mark 1"] == "inconclusive"  # the blind at 1, their intervals reach it
    assert got["H2"] == "supported" and got["H3"] == "supported" and got["mark 2"] == "met"
    assert got["H4"] == "supported" and got["H6"] == "supported"
    assert got["mark 3"] == "inconclusive"  # no search study here


def test_a_blind_teacher_below_one_refutes_the_first_and_meets_the_first_mark():
    ratios = everything(blind=1.0, priors=0.5)
    ratios["pooled@rooms"] = 0.8
    got = outcomes(ratios)
    assert got["H1"] == "refuted" and got["mark 1"] == "met" and got["H4"] == "refuted"


def test_teachers_with_priors_above_one_refute_the_second_and_the_third():
    got = outcomes(everything(blind=1.0, priors=1.2, natural=0.6))
    assert got["H2"] == "refuted" and got["H3"] == "refuted" and got["mark 2"] == "missed"


def test_interpolation_blind_below_the_map_refutes_the_fifth():
    ratios = everything(blind=1.0, priors=0.5)
    interpolation = dict(ratios)
    interpolation["dqn@rooms"] = 0.3
    assert outcomes(ratios, interpolation=interpolation)["H5"] == "refuted"
    assert outcomes(ratios)["H5"] == "supported"


def test_a_headline_verdict_that_changes_refutes_the_sixth():
    ratios = everything(blind=1.0, priors=0.5)
    before = dict(ratios, **{"factored+symmetry+map": 1.3})
    assert outcomes(ratios, original=before)["H6"] == "refuted"


def test_the_interpolation_ratio_is_the_last_window():
    rows = rows_with({"natural": 0.5})
    early = rows[rows["experiment"] == "interpolation"].assign(episode=0, cost=BASELINE, target_steps=BASELINE)
    both = pd.concat([early, rows], ignore_index=True)
    assert study.ratio(both, "natural", "interpolation").estimate == pytest.approx(0.5)


@pytest.fixture
def results(tmp_path):
    ratios = everything(blind=1.0, priors=0.5)
    write_csv(rows_with(ratios), csv_path(tmp_path, "representation"), SCHEMAS["representation"])
    for experiment, frame in original_rows(ratios).items():
        curriculum = frame.assign(**task_columns(gw.split()[1][0]), curriculum="T", epsilon=0.0, capped=False)
        write_csv(curriculum, csv_path(tmp_path, experiment), SCHEMAS["curriculum"])
    coverage = pd.DataFrame([{"reading": "goal-reward", "representation": name, "handed": "+".join(handed),
                              "dim": 4, "train_tasks": 9275, "test_tasks": 625, "typical": 0.1, "equal": 0.0,
                              "near": 0.5} for name, handed in catalog.REPRESENTED.items()])
    write_csv(coverage, csv_path(tmp_path, "in-distribution"), SCHEMAS["in-distribution"])
    return tmp_path


def test_the_blocks_and_the_figure_draw_from_the_csvs(results, tmp_path):
    from curgen.report import representation as report
    from figures import representation as figure

    table = report.representation_table(results)
    assert table.count("\n| `") == len(catalog.REPRESENTED) and "0.500 [" in table and ": holds" in table
    assert "0% / 50%" in table
    versus = report.representation_natural_table(results)
    assert versus.count("\n| `") == len(catalog.REPRESENTED)
    hypotheses = report.hypotheses_table(results)
    assert [line.split(" | ")[0] for line in hypotheses.splitlines()[2:]] == [
        f"| {label}" for label in ("H1", "H2", "H3", "H4", "H5", "H6", "mark 1", "mark 2", "mark 3")]
    paths = figure.main(results, tmp_path / "figures")
    assert [p.name for p in paths] == ["representation.png"] and np.fromfile(paths[0], dtype=np.uint8).size > 1000
