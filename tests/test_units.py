"""A unit's cache key changes with the code that computes its rows and with nothing else: editing the report, the
analysis, the runner, a docstring or a comment reuses every unit; editing the student, a teacher or the stored
schema recomputes. And the progress line's cost model ranks units as their sizes do."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from curgen.config import QUICK, RunConfig, override
from curgen.run.units import PACKAGE, Unit, code_version, computing_modules, expected_cost, unit_key

FUTURE = "from __future__ import annotations\n"
"""A line every module has, after its docstring: code added after it is code."""


@pytest.fixture
def package(tmp_path) -> Path:
    """A copy of the curgen package to edit."""
    copy = tmp_path / "curgen"
    shutil.copytree(PACKAGE, copy, ignore=shutil.ignore_patterns("__pycache__"))
    return copy


def edited(package: Path, module: str, old: str, new: str) -> str:
    """code_version of ``package`` after replacing ``old`` by ``new`` once in ``module`` (a path in it)."""
    path = package / module
    text = path.read_text()
    assert old in text, (module, old)
    path.write_text(text.replace(old, new, 1))
    return code_version(package)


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


def test_editing_the_report_reuses_every_unit_and_editing_the_student_recomputes(repo, tmp_path):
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
    student = tree / "curgen" / "world" / "student.py"
    student.write_text(student.read_text() + "\nAN_ADDED_NAME = 1\n")
    assert "(1 units computed, 0 reused)" in run()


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
