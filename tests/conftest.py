"""Shared fixtures."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))  # replicate.py and figures/ import from the checkout even when not installed


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO
