"""``--teacher`` through every experiment that runs teachers, and only through those: a teacher run alone
(`RunConfig.only_teacher`) in the zero-shot test, the teachers study and the generalization curve has, row for
row, the rows it has in the full study, so a user's teacher pairs with the committed rows of every other teacher
(same targets, seeds and paired target-only costs); the experiments with DQN variants of their own refuse it in
one line; and a teacher file reaches the teachers study end to end."""

from __future__ import annotations

import re
from dataclasses import replace

import pandas as pd
import pytest

from curgen.config import QUICK, RunConfig
from curgen.results import load
from curgen.run.units import Unit, batches, unit_key, unit_settings
from curgen.studies import experiments as ex
from tests.conftest import replicate
from tests.test_own_teacher import readme_section

TINY = replace(RunConfig(), interpolation_episodes=4, extrapolation_train_episodes=3, extrapolation_test_episodes=2,
               zero_shot_tasks=4, generalization_lengths=(3, 5),
               teacher=replace(RunConfig().teacher, learning_starts=8))
"""Every phase of every test in a few episodes; the DQNs past learning_starts, so their updates are paired too."""
SEED = ex.TEACHERS_FIRST_SEED
PAIRED = ["experiment", "reading", "seed", "episode", "phase", "task", "baseline_cost"]
"""What a row of one teacher shares with the row of any other teacher of the same test: its target and its paired
target-only cost."""



@pytest.fixture(scope="module", autouse=True)
def _one_thread():
    """Torch on one thread, as each worker of a run is, for the module's shared runs too (set up before them)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)


def alone(config: RunConfig, name: str) -> RunConfig:
    return replace(config, only_teacher=name)


def of(rows: pd.DataFrame, teacher: str) -> pd.DataFrame:
    return rows[rows["teacher"] == teacher].reset_index(drop=True)


@pytest.fixture(scope="module")
def study() -> pd.DataFrame:
    return ex.run_teachers(TINY, "goal-reward", SEED)


@pytest.fixture(scope="module")
def zero_shot() -> pd.DataFrame:
    return ex.run_zero_shot(TINY, "literal", SEED)


@pytest.fixture(scope="module")
def curve() -> pd.DataFrame:
    return ex.run_generalization(TINY, "goal-reward", SEED)


@pytest.fixture
def own_teacher(repo, tmp_path) -> str:
    """README's example teacher, written to a file of its own: its FILE.py:FACTORY."""
    code = re.search(r"```python\n(# my_teacher\.py\n.*?)```", readme_section(repo), re.DOTALL).group(1)
    (tmp_path / "my_teacher.py").write_text(code)
    return f"{tmp_path / 'my_teacher.py'}:dynamic_or_not"


@pytest.mark.parametrize("teacher", ["paper", "curriculum-bandit+symmetry", "natural"])
def test_a_teacher_alone_in_the_teachers_study_has_its_rows_of_the_full_study(study, teacher):
    """A learned teacher's interpolation, extrapolation and frozen zero-shot rows, and the natural curriculum's,
    equal to the last bit their rows of the full study, in their order: run alone, a teacher computes its own
    paired target-only costs, which are those the full study shares."""
    config = alone(TINY, teacher)
    rows = ex.run_teachers(config, "goal-reward", SEED)
    assert rows.equals(of(study, teacher))
    assert len(rows) == ex.EXPERIMENTS["teachers"].rows(config, "goal-reward")
    assert list(dict.fromkeys(rows["experiment"])) == ["interpolation", "extrapolation", "zero-shot"]


@pytest.mark.parametrize(("experiment", "reading", "teacher"), [
    ("zero-shot", "literal", "mask-forced"), ("zero-shot", "literal", "random"),
    ("generalization", "goal-reward", "paper-tuned"), ("generalization", "goal-reward", "natural"),
])
def test_a_teacher_alone_in_zero_shot_or_on_the_curve_has_its_rows_of_the_full_run(request, experiment, reading,
                                                                                   teacher):
    full = request.getfixturevalue({"zero-shot": "zero_shot", "generalization": "curve"}[experiment])
    config = alone(TINY, teacher)
    rows = ex.EXPERIMENTS[experiment].run(config, reading, SEED)
    assert rows.equals(of(full, teacher))
    assert len(rows) == ex.EXPERIMENTS[experiment].rows(config, reading)


def test_a_users_teacher_pairs_row_for_row_with_every_teacher_of_the_study(study, zero_shot, curve, own_teacher):
    """README's example teacher, run alone, is labelled by its factory and on the targets, seeds and paired costs
    of every other teacher of each test: the columns of PAIRED equal theirs row for row."""
    config = alone(TINY, own_teacher)
    for experiment, full, reading, others in (
            ("teachers", study, "goal-reward", (*ex.STUDY_TEACHERS, "natural")),
            ("zero-shot", zero_shot, "literal", ex.ZERO_SHOT_TEACHERS)):  # the fixed ones have no train phase
        rows = ex.EXPERIMENTS[experiment].run(config, reading, SEED)
        assert set(rows["teacher"]) == {"dynamic_or_not"}
        assert len(rows) == ex.EXPERIMENTS[experiment].rows(config, reading)
        assert rows["curriculum"].isin(["T", "D T"]).all()
        for other in others:
            pd.testing.assert_frame_equal(rows[PAIRED], of(full, other)[PAIRED])
    rows = ex.run_generalization(config, "goal-reward", SEED)
    assert list(rows["train_episodes"]) == list(TINY.generalization_lengths)
    pd.testing.assert_frame_equal(rows[["train_episodes", "episodes", "baseline_cost", "baseline_capped"]],
                                  of(curve, "paper")[["train_episodes", "episodes", "baseline_cost",
                                                      "baseline_capped"]])


def test_the_teachers_an_experiment_builds_follow_only_teacher():
    assert ex.EXPERIMENTS["teachers"].teachers(alone(TINY, "tscl")) == ("tscl",)
    assert ex.EXPERIMENTS["zero-shot"].teachers(alone(TINY, "natural")) == ("natural",)
    assert ex.EXPERIMENTS["teachers"].teachers(TINY) == (*ex.STUDY_TEACHERS, "natural")
    assert ex.EXPERIMENTS["zero-shot"].teachers(TINY) == (*ex.ZERO_SHOT_TEACHERS, *ex.ZERO_SHOT_FIXED)
    assert ex.EXPERIMENTS["generalization"].teachers(TINY) == (*ex.GENERALIZATION_TEACHERS, "natural")
    with pytest.raises(ValueError, match="only_teacher = '' is not allowed"):
        alone(TINY, "")


# --------------------------------------------------------------------------------------------------------
# Which experiments take a teacher


TAKERS = ("interpolation", "extrapolation", "zero-shot", "teachers", "representation", "generalization")
REFUSERS = ("ablation", "long-run", "sensitivity")


def test_each_experiment_declares_whether_it_takes_a_teacher():
    """Every experiment that takes one reads the field holding it; every other either builds no learned teacher
    or refuses one."""
    config = RunConfig()
    assert tuple(n for n, e in ex.EXPERIMENTS.items() if e.takes_teacher) == TAKERS
    assert tuple(n for n, e in ex.EXPERIMENTS.items() if e.refuses_teacher(config)) == REFUSERS
    for name, experiment in ex.EXPERIMENTS.items():
        if experiment.takes_teacher:
            assert {"policy", "only_teacher"} & set(experiment.fields), name
        else:
            assert "only_teacher" not in experiment.fields and "policy" not in experiment.fields, name


def test_only_teacher_keys_the_studies_that_take_it_and_nothing_else(own_teacher):
    """At None the field is out of every key (a run without --teacher keeps its keys); set, it keys the three
    studies that read it, and a built-in teacher's settings or a file's bytes key them too."""
    for config in (RunConfig(), QUICK):
        for name, experiment in ex.EXPERIMENTS.items():
            unit = Unit(name, experiment.readings(config)[0], experiment.seeds(config)[0])
            assert "only_teacher" not in unit_settings(unit, config)
            changed = unit_key(unit, alone(config, "paper")) != unit_key(unit, config)
            assert changed == (name in ("zero-shot", "teachers", "representation", "generalization")), name
    unit = Unit("zero-shot", "literal", 0)
    assert unit_settings(unit, alone(QUICK, "tscl"))["tscl"] == unit_settings(Unit("teachers", "literal", 10),
                                                                           QUICK)["tscl"]
    assert "tscl" not in unit_settings(unit, QUICK)
    assert "only_teacher_source" in unit_settings(unit, alone(QUICK, own_teacher))


def test_a_users_teacher_file_never_runs_side_by_side(own_teacher):
    config = alone(replace(QUICK, teachers_seeds=2, seeds=2), own_teacher)
    units = [Unit("teachers", "literal", seed) for seed in (10, 11)]
    assert batches(units, config, workers=1) == [(units[0],), (units[1],)]
    assert batches(units, replace(config, only_teacher="paper"), workers=1) == [tuple(units)]


# --------------------------------------------------------------------------------------------------------
# The command line


@pytest.mark.parametrize(("only", "named"), [
    (["--only", "ablation"], "ablation runs learned teachers of its own"),
    (["--only", "teachers,long-run,sensitivity"], "long-run, sensitivity run learned teachers of their own"),
    (["--all"], "--all runs long-run, sensitivity, which run learned teachers of their own"),
])
def test_an_experiment_with_teachers_of_its_own_refuses_teacher_in_one_line(cli_error, tmp_path, only, named):
    code, _, stderr = cli_error("--teacher", "paper", *only, "--out", str(tmp_path / "o"))
    assert code == 2 and len(stderr.strip().splitlines()) == 1
    assert named in stderr and "take --teacher are interpolation, extrapolation, zero-shot, teachers, " \
                               "representation, generalization" in stderr
    assert not (tmp_path / "o").exists()


def test_only_teacher_is_set_by_teacher_alone(cli_error, tmp_path):
    code, _, stderr = cli_error("--set", "only_teacher=paper", "--out", str(tmp_path / "o"))
    assert code == 2 and "set the teacher with --teacher" in stderr


def test_teacher_reaches_the_studies_and_the_others_run_beside_it(tmp_path):
    import replicate as cli

    args = cli.parse_args(["--teacher", "tscl", "--only", "baseline,natural,random,search,zero-shot,teachers",
                           "--out", str(tmp_path)])
    config = cli.build_config(args)
    assert config.policy == config.only_teacher == "tscl"
    assert cli.build_config(cli.parse_args(["--out", str(tmp_path)])).only_teacher is None


def test_the_help_names_the_experiments_that_take_a_teacher(cli_error):
    code, out, _ = cli_error("--help")

    def bare(text: str) -> str:  # argparse wraps the help, at hyphens too
        return "".join(text.split())

    assert code == 0
    assert bare("for the experiments that take one: interpolation, extrapolation, zero-shot, teachers, "
                "representation, generalization") in bare(out)
    assert bare("ablation, long-run, sensitivity run DQN variants of their own and refuse it") in bare(out)


@pytest.mark.e2e
def test_a_teacher_file_reaches_the_teachers_study_end_to_end(repo, own_teacher, tmp_path):
    out = tmp_path / "my-run"
    run = replicate(repo, "--teacher", own_teacher, "--only", "teachers", "--quick", "--workers", "1", "--out",
                    str(out))
    assert run.returncode == 0, run.stderr
    rows = load(out / "results", "teachers")
    assert set(rows["teacher"]) == {"dynamic_or_not"}
    assert list(dict.fromkeys(rows["experiment"])) == ["interpolation", "extrapolation", "zero-shot"]
    assert set(rows["seed"]) == {ex.TEACHERS_FIRST_SEED} and set(rows["reading"]) == set(QUICK.readings)
    per_unit = ex.EXPERIMENTS["teachers"].rows(alone(QUICK, own_teacher), "literal")
    assert len(rows) == len(QUICK.readings) * per_unit == len(QUICK.readings) * (
        QUICK.interpolation_episodes + QUICK.extrapolation_train_episodes + QUICK.extrapolation_test_episodes
        + QUICK.zero_shot_tasks)
