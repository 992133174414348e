"""Tests of curgen/analysis/representation.py, the representation study's blocks and its figure: on rows built
with known ratios, every preregistered hypothesis and mark reads what the interval rule says of them."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from curgen import catalog
from curgen.analysis import representation as study
from curgen.results import SCHEMAS, conform, csv_path, write_csv
from curgen.studies.experiments import REPRESENTATION_TEACHERS, frozen_rows, task_columns
from curgen.world import gridworld as gw

SEEDS = range(20, 30)
"""The study's ten fresh seeds: as many as a verdict needs to stand (`stats.MIN_VERDICT_SEEDS`), so the hypotheses
read decisive words."""
BASELINE = 1000


TEST_TASKS = gw.split()[1][:4].tolist()
"""The zero-shot test's tasks here: the first four of the test pair."""


def rows_with(ratios: dict[str, float], interpolation: dict[str, float] | None = None, spread: float = 0.02,
              tasks: int = 4) -> pd.DataFrame:
    """Representation-schema rows, one per zero-shot test task (the layout of zero-shot.csv and teachers.csv):
    each teacher's zero-shot cost ``ratios[teacher]`` times a baseline of 1000 on the first ``tasks`` of
    TEST_TASKS, give or take ``spread`` by seed, and its interpolation window likewise."""
    interpolation = interpolation or ratios
    rows = []
    for teacher in ratios:
        for k, seed in enumerate(SEEDS):
            jitter = spread * (k - (len(SEEDS) - 1) / 2) / len(SEEDS)
            for test, ratio, n in (("zero-shot", ratios[teacher], tasks), ("interpolation", interpolation[teacher], 1)):
                for task in (TEST_TASKS[:n] if n > 1 else [-1]):
                    cost = int(round((ratio + jitter) * BASELINE))
                    rows.append({"experiment": test, "teacher": teacher, "reading": "goal-reward", "goal_reward": 10.0,
                                 "seed": seed, "phase": "zero-shot" if test == "zero-shot" else "online",
                                 "episodes": 1 if test == "zero-shot" else 500, "episode": task if n > 1 else 1500,
                                 "task": task, "curriculum": "", "n_sources": 1, "source_steps": 0,
                                 "target_steps": cost, "cost": cost, "baseline_cost": BASELINE, "capped": 0,
                                 "baseline_capped": 0})
    return conform(pd.DataFrame(rows), SCHEMAS["representation"])


def study_rows(ratios: dict[str, float], interpolation: dict[str, float] | None = None,
               sampled: tuple[int, ...] = ()) -> pd.DataFrame:
    """`rows_with` in the study's own layout (`frozen_rows`): each frozen run's test summed, and a row per task of
    ``sampled``, the tasks of the search's sample."""
    rows = rows_with(ratios, interpolation)
    frames = [rows[rows["experiment"] == "interpolation"]]
    for _, run in rows[rows["experiment"] == "zero-shot"].groupby(["teacher", "seed"], sort=False):
        frames.append(frozen_rows(run, max_steps=10 ** 6, sampled=np.asarray(sampled)))
    return conform(pd.concat(frames, ignore_index=True), SCHEMAS["representation"])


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
    rows = study_rows(ratios, interpolation)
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


def test_the_third_mark_is_taken_on_the_searchs_tasks_alone():
    # The summed rows say 0.5 of target-only; the search's two sampled tasks, 0.7, against a per-task limit of
    # 0.4 there: a share of (1 - 0.7) / (1 - 0.4) = 50% of the saving, wholly below the mark's 80%.
    rows = study_rows(everything(blind=1.0, priors=0.5), sampled=tuple(TEST_TASKS[:2]))
    on_sample = (rows["phase"] == "sampled").to_numpy()
    assert on_sample.sum() == len(REPRESENTATION_TEACHERS + ("natural",)) * len(SEEDS) * 2
    rows.loc[on_sample, "cost"] = (rows.loc[on_sample, "cost"] * 0.7 / 0.5).round().astype(np.int64)
    search = []
    for kind, ratio in (("top-1", 0.6), ("long-4", 0.4)):
        for task in TEST_TASKS[:2]:
            search += [{"stage": "stage2", "kind": kind, "reading": "goal-reward", "task": task, "seed": seed,
                        "cost": ratio * BASELINE, "baseline_cost": BASELINE, "pair": gw.pair_name(gw.TEST_PAIR),
                        "relation": "diagonal"} for seed in range(1000, 1030)]
    mark = study.share_mark(rows, pd.DataFrame(search))
    assert mark.outcome == "missed" and "on 2 tasks" in mark.evidence and mark.evidence.split(": ")[1].startswith("50%")
    assert study.ratio(rows, "factored+symmetry+map", "zero-shot").estimate == pytest.approx(0.5, abs=1e-3)


def test_the_interpolation_ratio_is_the_last_window():
    rows = rows_with({"natural": 0.5})
    early = rows[rows["experiment"] == "interpolation"].assign(episode=0, cost=BASELINE, target_steps=BASELINE)
    both = pd.concat([early, rows], ignore_index=True)
    assert study.ratio(both, "natural", "interpolation").estimate == pytest.approx(0.5)


@pytest.fixture
def results(tmp_path):
    ratios = everything(blind=1.0, priors=0.5)
    write_csv(study_rows(ratios), csv_path(tmp_path, "representation"), SCHEMAS["representation"])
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
