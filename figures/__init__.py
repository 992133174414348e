"""Plotting modules. Each reads CSVs from results/ and never imports the experiments, so every figure can be
redrawn from committed results alone. Every module has ``plot(df, ax or axes)`` and
``main(results_dir, figures_dir) -> list[Path]``; what they share lives in `figures.style`. Which figures an
experiment draws is declared with the experiment (`curgen.experiments.Experiment.figures`)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path


def draw(names: Iterable[str], results_dir: Path, figures_dir: Path) -> list[Path]:
    """Draw the figure modules ``names`` (modules of this package, each once, in order) from the CSVs in
    results_dir into figures_dir; returns the PNGs written. Modules are imported only when drawn: matplotlib is
    slow to import, and a run draws only what it asked for."""
    import importlib

    figures_dir = Path(figures_dir)
    figures_dir.mkdir(parents=True, exist_ok=True)
    drawn: list[Path] = []
    for name in dict.fromkeys(names):
        drawn += importlib.import_module(f"figures.{name}").main(Path(results_dir), figures_dir)
    return drawn
