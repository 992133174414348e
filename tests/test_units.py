"""A unit's cache key changes with the code that computes its rows and with nothing else: editing the report, the
analysis, the runner, a docstring, a comment or a figure's colour reuses every unit; editing the student, the
episode loop or the stored schema recomputes every unit, and editing one teacher's module recomputes the units of
the experiments that build it and no other. And the progress line's cost model ranks units as their sizes do."""

from __future__ import annotations

import shutil
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from curgen import catalog, teachers
from curgen.config import QUICK, RunConfig, override
from curgen.run.units import (
    PACKAGE,
    Unit,
    code_version,
    computing_modules,
    expected_cost,
    experiment_code,
    import_closure,
    unit_key,
)
from curgen.studies.experiments import EXPERIMENTS
from curgen.teachers.fixed import RandomCurriculum

FUTURE = "from __future__ import annotations\n"
"""A line every module has, after its docstring: code added after it is code."""


@pytest.fixture
def package(tmp_path) -> Path:
    """A copy of the curgen package to edit."""
    copy = tmp_path / "curgen"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def edit(package: Path, module: str, old: str, new: str) -> None:
    """Replace ``old`` by ``new`` once in ``module`` (a path in ``package``)."""
    path = package / module
    text = path.read_text()
    assert old in text, (module, old)
    path.write_text(text.replace(old, new, 1))


def edited(package: Path, module: str, old: str, new: str) -> str:
    """code_version of ``package`` after replacing ``old`` by ``new`` once in ``module`` (a path in it)."""
    edit(package, module, old, new)
    return code_version(package)


DEFAULT = RunConfig()


def codes(package: Path | None = None, config: RunConfig = DEFAULT) -> dict[str, str]:
    """Experiment name -> `experiment_code` of ``package`` (default: the installed one) under ``config``."""
    return {name: experiment_code(name, config, package) for name in EXPERIMENTS}


def recomputed(package: Path, module: str, old: str, new: str, config: RunConfig = DEFAULT) -> set[str]:
    """The experiments whose units' keys an edit of ``module`` in ``package`` changes."""
    before = codes(None, config)
    edit(package, module, old, new)
    return {name for name, code in codes(package, config).items() if code != before[name]}


DQN_EXPERIMENTS = {"interpolation", "extrapolation", "zero-shot", "ablation", "long-run", "sensitivity", "teachers",
                   "representation", "generalization"}
"""The experiments that build the paper's DQN or a variant of it."""


def test_the_copy_hashes_as_the_package(package):
    assert code_version(package) == code_version()


@pytest.mark.parametrize("module, old, new", [
    ("report/__init__.py", '"""', '"""An edited docstring. '),
    ("analysis/stats.py", FUTURE, FUTURE + "SOMETHING_NEW = 0.5\n"),
    ("run/runner.py", FUTURE, FUTURE + "# a comment\n"),
    ("world/student.py", '"""The tabular', '"""An edited module docstring. The tabular'),
    ("world/student.py", "    return 3  # unreachable", "    return 3  # unreachable, a comment edited"),
    ("results.py", '"""CSV schemas', '"""Edited: CSV schemas'),
    ("results.py", "def read_csv(", "def _a_reader_helper():\n    return 1\n\n\ndef read_csv("),
])
def test_what_does_not_compute_rows_changes_no_key(package, module, old, new):
    assert edited(package, module, old, new) == code_version()


@pytest.mark.parametrize("module, old, new", [
    ("world/student.py", "return 3  # unreachable", "return 2  # unreachable"),
    ("teachers/dqn.py", FUTURE, FUTURE + "SOMETHING = 1\n"),
    ("studies/experiments.py", FUTURE, FUTURE + "SOMETHING = 1\n"),
    ("config.py", FUTURE, FUTURE + "SOMETHING = 1\n"),
    ("results.py", '"steps": "i", "episodes": "i"', '"steps": "i", "episodes": "f"'),
    ("results.py", 'lineterminator="\\n"', 'lineterminator="\\r\\n"'),
])
def test_what_computes_rows_changes_the_key(package, module, old, new):
    assert edited(package, module, old, new) != code_version()


def test_a_new_module_is_hashed_unless_it_presents(package):
    (package / "world" / "new_thing.py").write_text("X = 1\n")
    assert package / "world" / "new_thing.py" in computing_modules(package)
    assert code_version(package) != code_version()
    (package / "world" / "new_thing.py").unlink()
    (package / "report" / "new_table.py").write_text("X = 1\n")
    assert code_version(package) == code_version()


@pytest.mark.e2e
def test_editing_the_report_reuses_every_unit_and_editing_the_world_recomputes(repo, tmp_path):
    tree = tmp_path / "repo"
    for name in ("curgen", "figures"):  # with __pycache__: numba's cached kernels spare each run a compilation
        shutil.copytree(repo / name, tree / name)
    shutil.copy(repo / "replicate.py", tree / "replicate.py")

    def run() -> str:
        done = subprocess.run([sys.executable, str(tree / "replicate.py"), "--quick", "--only", "baseline", "--seeds",
                               "1", "--readings", "literal", "--no-figures", "--out", str(tmp_path / "out")],
                              capture_output=True, text=True, cwd=tree, timeout=300)
        assert done.returncode == 0, done.stderr
        return done.stderr

    assert "(1 units computed, 0 reused)" in run()
    with open(tree / "curgen" / "report" / "tables.py", "a") as f:
        f.write("\n# a comment appended to the report\n")
    assert "(0 units computed, 1 reused)" in run()
    # The grid, not the student's module: an edit to a module with a numba kernel would recompile it (its cache is
    # keyed by its file), seconds that say nothing about the unit's key.
    world = tree / "curgen" / "world" / "gridworld.py"
    world.write_text(world.read_text() + "\nAN_ADDED_NAME = 1\n")
    assert "(1 units computed, 0 reused)" in run()


def test_each_experiment_hashes_the_copy_as_the_package(package):
    assert codes(package) == codes()
    assert len(set(codes().values())) > 5  # the experiments' closures differ


@pytest.mark.parametrize("module, old, new, changed", [
    ("teachers/tscl.py", FUTURE, FUTURE + "SOMETHING = 1\n", {"teachers", "generalization"}),
    ("teachers/tscl.py", '"""TSCL (', '"""An edited docstring. TSCL (', set()),
    ("teachers/tscl.py", FUTURE, FUTURE + "# a comment\n", set()),
    ("teachers/bandit.py", FUTURE, FUTURE + "SOMETHING = 1\n", {"teachers", "representation", "generalization"}),
    ("teachers/stacked.py", FUTURE, FUTURE + "SOMETHING = 1\n", DQN_EXPERIMENTS),
    ("teachers/lockstep.py", FUTURE, FUTURE + "SOMETHING = 1\n", DQN_EXPERIMENTS),
    ("teachers/fixed.py", FUTURE, FUTURE + "SOMETHING = 1\n", set(EXPERIMENTS)),
    ("world/student.py", "return 3  # unreachable", "return 2  # unreachable", set(EXPERIMENTS)),
    ("world/student.py", '"""The tabular', '"""An edited module docstring. The tabular', set()),
    ("cmdp.py", FUTURE, FUTURE + "SOMETHING = 1\n", set(EXPERIMENTS)),
    ("config.py", FUTURE, FUTURE + "SOMETHING = 1\n", set(EXPERIMENTS)),
    ("results.py", '"steps": "i", "episodes": "i"', '"steps": "i", "episodes": "f"', set(EXPERIMENTS)),
    ("results.py", "def read_csv(", "def _a_reader_helper():\n    return 1\n\n\ndef read_csv(", set()),
    ("catalog.py", '"#ff7f0e"', '"#ff7f00"', set()),
    ("catalog.py", '{"mask_forced": True}, settings', '{"mask_forced": False}, settings', {"zero-shot", "ablation"}),
    ("report/tables.py", FUTURE, FUTURE + "SOMETHING = 1\n", set()),
])
def test_an_edit_recomputes_the_experiments_whose_code_it_touches(package, module, old, new, changed):
    """Editing a teacher's code recomputes the experiments that build it (TSCL: the teachers study and the
    generalization curve; not the baseline, the search, the natural curriculum or the paper's interpolation);
    editing what every experiment runs recomputes all; editing prose, a colour or the report recomputes none."""
    assert recomputed(package, module, old, new) == changed


def test_the_policy_experiments_follow_the_policy(package):
    tscl = RunConfig(policy="tscl")
    assert recomputed(package, "teachers/tscl.py", FUTURE, FUTURE + "SOMETHING = 1\n", tscl) \
        == {"interpolation", "extrapolation", "teachers", "generalization"}


def test_a_users_teacher_file_is_keyed_by_the_modules_it_imports(package, tmp_path):
    own = tmp_path / "mine.py"
    own.write_text("from curgen.teachers import tscl\n\n\ndef mine(config, planned_episodes, seed):\n"
                   "    return tscl.make(config, planned_episodes, seed)\n")
    config = RunConfig(policy=f"{own}:mine")
    assert recomputed(package, "teachers/tscl.py", FUTURE, FUTURE + "SOMETHING = 1\n", config) \
        == {"interpolation", "extrapolation", "teachers", "generalization"}


def test_the_closure_follows_function_local_imports_and_not_the_registrys_strings(package):
    new_thing = package / "world" / "new_thing.py"
    new_thing.write_text("def f():\n    from curgen.teachers import linalg\n")
    assert {"curgen.teachers", "curgen.teachers.linalg"} <= set(import_closure([new_thing], package))
    registry = set(import_closure(["curgen.teachers"]))
    assert registry.isdisjoint(entry.module for entry in catalog.TEACHERS)  # its factories are named by strings


def test_each_experiment_declares_the_teachers_it_builds(monkeypatch):
    """`Experiment.teachers` is what its function builds (each teacher replaced by a random curriculum, so the
    experiments run in seconds): a teacher left out would leave its code out of the experiment's key."""
    built = []

    def make(name, config, planned_episodes, seed):
        built.append(name)
        return RandomCurriculum(seed, label=name)

    monkeypatch.setattr(teachers, "make", make)
    for name, experiment in EXPERIMENTS.items():
        if name == "search":  # it builds no teacher, and is minutes long even at --quick's sizes
            assert experiment.teachers(QUICK) == ()
            continue
        built.clear()
        experiment.run(QUICK, experiment.readings(QUICK)[0], experiment.seeds(QUICK)[0])
        assert set(built) == set(experiment.teachers(QUICK)), name
    for only in ("paper", "natural"):  # a study that takes a teacher builds it alone
        config = replace(QUICK, only_teacher=only)
        for name, experiment in EXPERIMENTS.items():
            if "only_teacher" in experiment.fields:
                built.clear()
                experiment.run(config, experiment.readings(config)[0], experiment.seeds(config)[0])
                assert built and set(built) == set(experiment.teachers(config)) == {only}, (name, only)


def test_expected_cost_ranks_units_as_their_sizes():
    config = RunConfig()
    cost = {name: expected_cost(Unit(name, "literal", 0), config)
            for name in ("baseline", "natural", "interpolation", "teachers", "search")}
    assert cost["natural"] < cost["interpolation"] < cost["teachers"] < cost["search"]
    # The canonical run's times: a search unit took about 2.8 times a teachers-study unit's.
    assert 2 < cost["search"] / cost["teachers"] < 4
    assert cost["baseline"] < cost["interpolation"]
    assert expected_cost(Unit("interpolation", "literal", 0), QUICK) < cost["interpolation"]


def test_a_literature_teacher_as_the_policy_keys_its_own_settings():
    unit = Unit("interpolation", "literal", 0)
    bandit = RunConfig(policy="curriculum-bandit")
    assert unit_key(unit, bandit) != unit_key(unit, override(bandit, "bandit.pessimism", "2"))
    assert unit_key(unit, RunConfig()) == unit_key(unit, override(RunConfig(), "bandit.pessimism", "2"))
    assert unit_key(unit, RunConfig()) != unit_key(unit, bandit)
