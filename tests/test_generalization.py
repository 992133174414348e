"""The generalization study (curgen.studies.experiments.run_generalization) on a tiny budget: its rows, that its
shortest train phase is the zero-shot test itself, that it stays out of --all, and its figure."""

from __future__ import annotations

import shutil
from dataclasses import replace

import pandas as pd
import pytest

from curgen.config import RunConfig
from curgen.results import SCHEMAS, conform, csv_path, load, write_csv
from curgen.studies import experiments as ex
from figures import generalization as figure

TINY = replace(RunConfig(), extrapolation_train_episodes=3, extrapolation_test_episodes=2, zero_shot_tasks=4,
               generalization_lengths=(3, 5), teacher=replace(RunConfig().teacher, learning_starts=8))
SEED = ex.TEACHERS_FIRST_SEED


@pytest.fixture(scope="module")
def rows() -> pd.DataFrame:
    return ex.run_generalization(TINY, "goal-reward", SEED)


def test_every_teacher_after_every_train_length_and_the_natural_curriculum_once(rows):
    assert len(rows) == ex.EXPERIMENTS["generalization"].rows(TINY, "goal-reward")
    assert len(rows) == len(ex.GENERALIZATION_TEACHERS) * 2 + 1
    assert list(rows["teacher"]) == [*(t for t in ex.GENERALIZATION_TEACHERS for _ in range(2)), "natural"]
    assert list(rows["train_episodes"]) == [*TINY.generalization_lengths * len(ex.GENERALIZATION_TEACHERS), 0]
    assert set(rows["episodes"]) == {TINY.zero_shot_tasks}
    assert (rows["cost"] == rows["source_steps"] + rows["target_steps"]).all()
    conform(rows, SCHEMAS["generalization"])  # every column of its schema


@pytest.mark.parametrize("teacher", ["paper", "curriculum-bandit", "factored+symmetry+map"])
def test_the_shortest_train_phase_is_the_zero_shot_test_itself(rows, teacher):
    """At N = extrapolation_train_episodes a teacher plans and trains as `run_frozen` does: the same curricula,
    steps and paired costs on every test task, so its row sums `run_frozen`'s zero-shot episodes."""
    from curgen.analysis.selection import paired_ratio, summed_ratio

    frozen = ex.run_frozen(TINY, "goal-reward", SEED, teacher)
    frozen = frozen[frozen["phase"] == "zero-shot"]
    max_steps = TINY.student_for("goal-reward").max_steps
    mine = rows[(rows["teacher"] == teacher) & (rows["train_episodes"] == 3)]
    assert mine.drop(columns=["teacher", "reading", "goal_reward", "seed", "train_episodes"]).to_dict("records") \
        == [ex.episode_sums(frozen, max_steps)]
    assert summed_ratio(mine).estimate == paired_ratio(frozen).estimate  # one seed: no interval


def test_a_row_sums_its_episodes_by_hand():
    episodes = pd.DataFrame({"n_sources": [2, 5], "source_steps": [10, 30], "target_steps": [4, 6], "cost": [14, 36],
                             "baseline_cost": [20, 100], "capped": [False, True]})
    assert ex.episode_sums(episodes, max_steps=100) == {
        "episodes": 2, "n_sources": 7, "source_steps": 40, "target_steps": 10, "cost": 50, "baseline_cost": 120,
        "capped": 1, "baseline_capped": 1}


def test_it_runs_with_only_and_not_with_all(tmp_path):
    import replicate

    out = ["--out", str(tmp_path)]  # parsing makes the folders of --out
    assert "generalization" not in replicate.parse_args(["--all", *out]).only
    assert replicate.parse_args(["--only", "generalization", *out]).only == ["generalization"]
    assert ex.EXPERIMENTS["generalization"].readings(RunConfig()) == ("goal-reward",)
    assert list(ex.EXPERIMENTS["generalization"].seeds(RunConfig())) == list(range(SEED, SEED + 5))


def test_lengths_must_increase():
    with pytest.raises(ValueError, match="must increase"):
        RunConfig(generalization_lengths=(500, 200))


def test_the_figure_draws_one_png_per_reading_with_the_limits(rows, repo, tmp_path):
    results = tmp_path / "results"
    results.mkdir()
    write_csv(rows, csv_path(results, "generalization"), SCHEMAS["generalization"])
    shutil.copy(csv_path(repo / "results", "search"), csv_path(results, "search"))
    back = load(results, "generalization")
    assert back.equals(conform(rows, SCHEMAS["generalization"]).astype(back.dtypes.to_dict()))
    paths = figure.main(results, tmp_path / "figures")
    assert [p.name for p in paths] == ["generalization_goal-reward.png"] and paths[0].stat().st_size > 10_000
    table = figure.curve(rows)
    assert len(table) == len(ex.GENERALIZATION_TEACHERS) * 2 + 1
    natural = rows[rows["teacher"] == "natural"]
    assert table["ratio"].iloc[-1] == natural["cost"].sum() / natural["baseline_cost"].sum()  # one seed


@pytest.mark.e2e
def test_its_run_line_names_the_readings_its_units_run(repo, tmp_path):
    """--readings is the paper's experiments'; the study runs its own (goal-reward), and the first line says so."""
    from tests.conftest import replicate

    run = replicate(repo, "--quick", "--only", "generalization", "--no-figures", "--workers", "1", "--out",
                    str(tmp_path))
    assert run.returncode == 0, run.stderr
    assert "(generalization; readings goal-reward; seeds 10)" in run.stderr.splitlines()[0]
    assert set(load(tmp_path / "results", "generalization")["reading"]) == {"goal-reward"}
