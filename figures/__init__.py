"""Plotting modules. Each reads CSVs from results/ and never imports the experiments, so every figure can be
redrawn from committed results alone. Every module has ``plot(df, ax or axes)`` and
``main(results_dir, figures_dir) -> list[Path]``; what they share lives in `figures.style`. Which figures an
experiment draws is declared with the experiment (`curgen.studies.experiments.Experiment.figures`)."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from pathlib import Path

from curgen.results import MissingResults


def draw(names: Iterable[str], results_dir: Path, figures_dir: Path,
         on_missing: Callable[[str, MissingResults], None] | None = None) -> list[Path]:
    """Draw the figure modules ``names`` (modules of this package, each once, in order) from the CSVs in
    results_dir into figures_dir; returns the PNGs written. Modules are imported only when drawn: matplotlib is
    slow to import, and a run draws only what it asked for.

    A module whose CSVs are not all there raises `curgen.results.MissingResults`; with ``on_missing``, it is
    skipped instead and ``on_missing(name, error)`` told (the ablation's figure, say, also needs the main
    runs' CSVs, which a ``--only ablation --out DIR`` run does not write)."""
    import importlib

    figures_dir = Path(figures_dir)
    figures_dir.mkdir(parents=True, exist_ok=True)
    drawn: list[Path] = []
    for name in dict.fromkeys(names):
        try:
            drawn += importlib.import_module(f"figures.{name}").main(Path(results_dir), figures_dir)
        except MissingResults as missing:
            if on_missing is None:
                raise
            on_missing(name, missing)
    return drawn
