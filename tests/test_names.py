"""Every module, name and repository path that the docs name exists: each ``curgen.X`` (a module, or a name in
one) and each path such as ``tests/test_units.py`` or ``figures/fig1b.py`` in the README, paper.md, and the
docstrings and comments of the code. A renamed module cannot leave a pointer to nowhere behind."""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
DOCUMENTS = ("README.md", "paper.md", "scripts/teachers-tuning.md", "docs/running.md", "docs/engineering.md",
             "docs/reproducibility.md", "docs/engineering-notes.md")
CODE = ("curgen", "figures", "tests", "scripts")
DOTTED = re.compile(r"(?<![\w./-])curgen(?:\.[A-Za-z_]\w*)+")
PATH = re.compile(r"(?<![\w./-])(?:curgen|tests|figures|scripts|results|\.ci)/[\w./*<>-]*[\w*>]")
ENV_ID = re.compile(r"-v\d+$")
"""A Gymnasium id such as curgen/Curriculum-v0 reads like a path and is not one."""
GENERATED = ("results/units",)
"""Paths a run writes and git ignores: named in the docs, absent from a fresh clone."""


def sources() -> list[Path]:
    files = [REPO / name for name in DOCUMENTS]
    files += [path for folder in CODE for path in sorted((REPO / folder).rglob("*.py"))]
    # This file names stale modules and paths on purpose, to show the scan catches them.
    return [path for path in files if path.is_file() and path != Path(__file__).resolve()]


def names_in(path: Path) -> tuple[set[str], set[str]]:
    text = path.read_text()
    return set(DOTTED.findall(text)), {p for p in PATH.findall(text) if not ENV_ID.search(p)}


def resolves(dotted: str) -> bool:
    """Whether ``dotted`` is a module, or a module followed by attribute names that exist."""
    parts = dotted.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            target = importlib.import_module(".".join(parts[:cut]))
        except ModuleNotFoundError:
            continue
        for attribute in parts[cut:]:
            if not hasattr(target, attribute):
                return False
            target = getattr(target, attribute)
        return True
    return False


def exists(path: str) -> bool:
    if path.startswith(GENERATED):
        return True
    if "<" in path:  # a pattern such as results/<experiment>.csv.gz: its folder must exist
        path = path[:path.index("<")].rsplit("/", 1)[0]
    return any(REPO.glob(path)) if "*" in path else (REPO / path).exists()


@pytest.mark.parametrize("path", sources(), ids=lambda p: str(p.relative_to(REPO)))
def test_every_named_module_and_path_exists(path):
    dotted, paths = names_in(path)
    missing = sorted(name for name in dotted if not resolves(name.rstrip(".")))
    missing += sorted(p for p in paths if not exists(p.rstrip(".")))
    assert not missing, f"{path.relative_to(REPO)} names what does not exist: {missing}"


def test_the_scan_finds_names_and_catches_a_stale_one():
    assert resolves("curgen.world.gridworld.TASKS") and resolves("curgen.cmdp")
    assert not resolves("curgen.curricula") and not resolves("curgen.world.gridworld.NO_SUCH_NAME")
    assert exists("tests/test_names.py") and exists("figures/*.py") and exists("results/<experiment>.csv.gz")
    assert not exists("tests/test_teacher.py")
    dotted, paths = names_in(Path(__file__))
    assert "curgen.world.gridworld.TASKS" in dotted and "tests/test_units.py" in paths
