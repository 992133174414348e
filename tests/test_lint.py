"""The code stays `ruff check` clean (configured in pyproject.toml)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest


def test_ruff_clean(repo):
    ruff = shutil.which("ruff", path=str(Path(sys.executable).parent)) or shutil.which("ruff")
    if ruff is None:
        pytest.skip("ruff is not installed (it comes with the test extra: pip install -e '.[test]')")
    run = subprocess.run([ruff, "check", "--no-cache", "."], cwd=repo, capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
