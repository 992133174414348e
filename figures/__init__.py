"""Plotting modules. Each reads CSVs from results/ and never imports the experiments, so every figure can be
redrawn from committed results alone."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

# Experiment -> plotting modules drawn from its CSV (imported lazily: matplotlib is slow to import).
FIGURES: dict[str, tuple[str, ...]] = {"baseline": ("baseline",), "interpolation": ("fig1a", "fig1b"),
                                       "extrapolation": ("fig1c",), "zero-shot": ("zero_shot",),
                                       "ablation": ("ablation", "curriculum_map"), "long-run": ("long_run",),
                                       "sensitivity": ("sensitivity",)}


def draw_all(results_dir: Path, figures_dir: Path, experiments: Iterable[str] | None = None) -> list[Path]:
    """Draw the figures of ``experiments`` (default: every experiment with a figure) from
    results_dir/<experiment>.csv into figures_dir; returns the PNGs written."""
    import importlib

    figures_dir = Path(figures_dir)
    figures_dir.mkdir(parents=True, exist_ok=True)
    drawn: list[Path] = []
    for experiment in FIGURES if experiments is None else experiments:
        for name in FIGURES.get(experiment, ()):
            module = importlib.import_module(f"figures.{name}")
            drawn += module.main(Path(results_dir) / f"{experiment}.csv", figures_dir)
    return drawn
