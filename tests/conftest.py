"""Shared fixtures."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # replicate.py and figures/ import from the checkout even when not installed


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


def replicate(repo: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run replicate.py as a user would, in a fresh interpreter, capturing its output."""
    return subprocess.run([sys.executable, str(repo / "replicate.py"), *args], capture_output=True, text=True,
                          cwd=repo, timeout=timeout)


@pytest.fixture
def one_thread():
    """Torch on one thread, as each worker of a run is (and as the golden values were made)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
