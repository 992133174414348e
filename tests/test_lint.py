"""The code stays `ruff check` clean and its import contracts hold (`lint-imports`, configured in
pyproject.toml): the layers, the forbidden imports, and no module importing itself through others, function-local
imports included (import-linter's acyclic_siblings contract)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest


def _tool(name: str) -> str:
    found = shutil.which(name, path=str(Path(sys.executable).parent)) or shutil.which(name)
    if found is None:
        pytest.skip(f"{name} is not installed (it comes with the test extra: pip install -e '.[test]')")
    return found


def test_ruff_clean(repo):
    run = subprocess.run([_tool("ruff"), "check", "--no-cache", "."], cwd=repo, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_layers_hold(repo):
    run = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=repo, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr


def test_the_acyclic_contract_finds_a_cycle_through_a_function_local_import(tmp_path):
    """pyproject.toml's acyclic_siblings contract stands for 'no module imports itself through others': on a
    package whose two modules import each other, one of them inside a function, it fails."""
    package = tmp_path / "loop"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("import loop.b\n")
    (package / "b.py").write_text("def f():\n    import loop.a\n")
    (tmp_path / "pyproject.toml").write_text('[tool.importlinter]\nroot_packages = ["loop"]\n\n'
                                             '[[tool.importlinter.contracts]]\nname = "acyclic"\n'
                                             'type = "acyclic_siblings"\nancestors = ["loop"]\n')
    env = {**os.environ, "PYTHONPATH": str(tmp_path)}
    run = subprocess.run([_tool("lint-imports"), "--no-cache"], cwd=tmp_path, capture_output=True, text=True,
                         env=env)
    assert run.returncode != 0 and "BROKEN" in run.stdout, run.stdout + run.stderr
