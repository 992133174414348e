"""The headline figure: drawn from the committed results, and from a small folder whose right answers are known by
hand, with teachers.csv and without; its best teacher is the study's frozen teacher of lowest ratio."""

from __future__ import annotations

import struct

import numpy as np
import pandas as pd
import pytest

from curgen.analysis import marks
from curgen.analysis.headline import best_frozen
from curgen.results import csv_path, load
from figures import headline
from tests.helpers import run, write

READINGS = ("literal", "goal-reward")


def _png_size(path) -> tuple[int, int]:
    """(width, height) in pixels, from the PNG's IHDR chunk."""
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and data[12:16] == b"IHDR"
    return struct.unpack(">II", data[16:24])


def test_it_draws_on_the_committed_results(repo, tmp_path):
    paths = headline.main(repo / "results", tmp_path)
    assert paths == [tmp_path / "headline.png"]
    width, height = _png_size(paths[0])
    assert width > 1200 and height > 600  # a page's width of panels, not an empty canvas
    assert paths[0].stat().st_size > 100_000


def _frozen(teacher: str, seeds, costs, experiment: str = "zero-shot"):
    """One frozen run per seed and reading, each of 3 test tasks of cost ``costs[i]`` (baseline 100)."""
    return [run(experiment, teacher, reading, seed, [cost] * 3, phase="zero-shot", relation="diagonal")
            for reading in READINGS for seed, cost in zip(seeds, costs, strict=True)]


@pytest.fixture
def tiny(tmp_path):
    """A results folder of two seeds: the paper's teacher and the natural curriculum on 20 interpolation episodes
    and frozen on 3 test tasks, and a teachers study on seeds 10..11 whose lowest ratio is 'b' (0.70, 'd' next at
    0.71); its runs of the paper's teacher and the natural curriculum are cheaper still, but they are the main
    runs' curricula, not the study's."""
    main_seeds, study_seeds = (0, 1), (10, 11)
    episodes = np.linspace(150, 80, 20).astype(int)
    write(tmp_path, "interpolation", *[run("interpolation", "paper", reading, seed, episodes + seed)
                                       for reading in READINGS for seed in main_seeds])
    write(tmp_path, "natural", *[run("interpolation", "natural", reading, seed, [60 + seed] * 20)
                                 for reading in READINGS for seed in main_seeds])
    write(tmp_path, "zero-shot", *_frozen("paper", main_seeds, (104, 106)), *_frozen("natural", main_seeds, (60, 62)))
    study = {"a": (88, 92), "b": (68, 72), "c": (108, 112), "d": (70, 72), "paper": (40, 42), "natural": (30, 32)}
    write(tmp_path, "teachers", *[frame for teacher, costs in study.items()
                                  for frame in _frozen(teacher, study_seeds, costs)],
          # The study's learning runs are not frozen: far cheaper, they must not be picked from.
          *[run("interpolation", "e", reading, seed, [10] * 3) for reading in READINGS for seed in study_seeds])
    return tmp_path


def test_the_best_teacher_is_the_studys_lowest_ratio(tiny):
    study = load(tiny, "teachers")
    best, tied = headline.best_teacher(study[study["reading"] == "goal-reward"])
    assert set(best["teacher"]) == {"b"} and set(best["seed"]) == {10, 11} and set(best["phase"]) == {"zero-shot"}
    assert tied == []
    goal = study[(study["reading"] == "goal-reward") & (study["experiment"] == "zero-shot")]
    ratios = [marks.study_run(goal[goal["teacher"] == t], "zero-shot")[2].estimate for t in ("b", "d", "a", "c")]
    np.testing.assert_allclose(ratios, [0.70, 0.71, 0.90, 1.10])
    # The study's frozen teachers are the candidates: neither the main runs' curricula, cheaper still, nor a
    # learning run, far cheaper.
    found = best_frozen(study[study["reading"] == "goal-reward"])
    assert found.teacher == "b" and found.tied == [] and found.ratio.estimate == pytest.approx(0.70)


def test_a_tie_for_the_lowest_ratio_is_named(tiny):
    study = load(tiny, "teachers")
    study.loc[study["teacher"] == "d", "cost"] = study.loc[study["teacher"] == "b", "cost"].to_numpy()
    best, tied = headline.best_teacher(study[study["reading"] == "literal"])
    # The first in the CSV's order is drawn, and the other named as tied with it.
    assert set(best["teacher"]) == {"b"} and tied == ["d"]
    # Among equals the rule picks the first of the teachers it is given: the CSV's order here, the registry's in
    # the headline table.
    frozen = study[(study["reading"] == "literal") & (study["experiment"] == "zero-shot")]
    found = marks.closest(frozen, "zero-shot", ["d", "b"])
    assert (found.teacher, found.tied) == ("d", ["b"])


def test_the_dots_are_the_paired_ratios_of_their_groups(tiny):
    study = load(tiny, "teachers")
    best, _ = headline.best_teacher(study[study["reading"] == "literal"])
    main_runs = load(tiny, "zero-shot")
    table = headline.zero_shot_table(main_runs[main_runs["reading"] == "literal"], best, "paper")
    assert list(table["teacher"]) == ["paper", "natural", "b"]
    assert list(table["group"]) == ["main runs\nseeds 0, 1", "main runs\nseeds 0, 1",
                                    "best of the\nteachers study\nseeds 10, 11"]
    np.testing.assert_allclose(table["ratio"], [1.05, 0.61, 0.70])
    assert (table["low"] <= table["ratio"]).all() and (table["ratio"] <= table["high"]).all()


def test_the_rerun_on_fresh_seeds_is_a_group_of_the_same_three(tiny):
    study = load(tiny, "teachers")
    best, _ = headline.best_teacher(study[study["reading"] == "literal"])
    main_runs = load(tiny, "zero-shot")
    fresh = pd.DataFrame([{"experiment": "zero-shot", "teacher": teacher, "reading": "literal", "seed": seed,
                           "phase": "zero-shot", "episodes": 3, "cost": 3 * cost, "baseline_cost": 300}
                          for teacher, cost in (("paper", 99), ("natural", 60), ("b", 66), ("other", 10))
                          for seed in (20, 21)])
    table = headline.zero_shot_table(main_runs[main_runs["reading"] == "literal"], best, "paper", fresh)
    assert list(table["teacher"]) == ["paper", "natural", "b", "paper", "natural", "b"]
    assert list(table["group"][3:]) == ["rerun on\nfresh seeds\nseeds 20, 21"] * 3
    np.testing.assert_allclose(table["ratio"][3:], [0.99, 0.60, 0.66])


def test_it_draws_without_the_optional_csvs(tiny, tmp_path):
    with_study = headline.main(tiny, tmp_path / "with")
    assert _png_size(with_study[0])[0] > 1200
    csv_path(tiny, "teachers").unlink()  # and there is no search.csv: no limits to draw
    without = headline.main(tiny, tmp_path / "without")
    assert [p.name for p in without] == ["headline.png"] and without[0].stat().st_size > 50_000
    assert without[0].read_bytes() != with_study[0].read_bytes()


def test_the_interpolation_panel_draws_the_best_teachers_own_run(tiny):
    """The study's best (picked on its frozen episodes, as the zero-shot panel picks it) is drawn in the
    interpolation panel too, from its own interpolation run on the study's seeds; a teacher with no such run
    (the tiny study's best, 'b', learns nowhere) adds no curve, and no other teacher of the study is drawn."""
    study = load(tiny, "teachers")
    learning = [run("interpolation", "b", reading, seed, [90] * 20) for reading in READINGS for seed in (10, 11)]
    with_run = pd.concat([study, *learning], ignore_index=True)
    interpolation, natural, zero_shot = (load(tiny, name) for name in ("interpolation", "natural", "zero-shot"))

    def curve_labels(rows):
        axes = headline.plot(interpolation, natural=natural, zero_shot=zero_shot, study=rows)
        labels = [[line.get_label() for line in ax.get_lines() if not line.get_label().startswith("_")]
                  for ax in axes[:, 0]]
        headline.plt.close(axes[0][0].figure)
        return labels

    best = headline.BEST_LABEL.format(name="b") + ", seeds 10, 11"
    assert all(best in labels for labels in curve_labels(with_run))
    assert all(not any("teachers study" in label for label in labels) for labels in curve_labels(study))
    assert all(not any(" e," in label or ": e" in label for label in labels) for labels in curve_labels(with_run))
