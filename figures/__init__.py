"""Plotting modules. Each reads CSVs from results/ and never imports the experiments, so every figure can be
redrawn from committed results alone. Every module has ``plot(df, ax or axes)``,
``main(results_dir, figures_dir) -> list[Path]`` and ``READS``, the experiments whose CSVs main reads; what they
share lives in `figures.style`. Which run draws which figure is declared here (`DRAWN_BY`, `for_experiments`):
the experiments name no figure."""

from __future__ import annotations

import importlib
from collections.abc import Callable, Iterable
from pathlib import Path

from curgen.results import MissingResults

DRAWN_BY: dict[str, str | tuple[str, ...]] = {
    "baseline": "baseline",
    "fig1a": "interpolation",
    "fig1b": "interpolation",
    "fig1c": "extrapolation",
    "zero_shot": "zero-shot",
    "ablation": "ablation",
    "curriculum_map": "ablation",
    "long_run": "long-run",
    "sensitivity": "sensitivity",
    "teachers": "teachers",
    "search": "search",
    "generalization": "generalization",
    "representation": "representation",
    "headline": ("zero-shot", "teachers"),
}
"""Figure module -> the experiment whose run draws it, in drawing order within an experiment, or the experiments
any of whose runs does. A figure may read other experiments' CSVs too (its ``READS``), and is skipped when they are
missing (`draw`'s ``on_missing``); Figure 1(a) is drawn with interpolation, the first run on the grid, although it
reads no CSV. The headline figure is drawn by the runs of the frozen tests it sets beside the paper's curves, the
zero-shot test's and the teachers study's (the teachers study gaining a teacher must redraw it), not by the
paper's experiments: a run of those alone, into an empty --out, has no zero-shot CSV for it. Kept here rather
than beside each module's READS so that choosing the figures imports no figure module (matplotlib is slow to
import)."""


def drawn_by(name: str) -> tuple[str, ...]:
    """The experiments whose runs draw figure module ``name`` (`DRAWN_BY`)."""
    by = DRAWN_BY[name]
    return (by,) if isinstance(by, str) else by


def for_experiments(experiments: Iterable[str]) -> list[str]:
    """The figure modules a run of ``experiments`` draws, in order: for each experiment in the given order, the
    figures it draws (`DRAWN_BY`), each figure once, where it is first drawn."""
    return list(dict.fromkeys(name for experiment in experiments for name in DRAWN_BY
                              if experiment in drawn_by(name)))


def draw(names: Iterable[str], results_dir: Path, figures_dir: Path,
         on_missing: Callable[[str, MissingResults], None] | None = None) -> list[Path]:
    """Draw the figure modules ``names`` (modules of this package, each once, in order) from the CSVs in
    results_dir into figures_dir; returns the PNGs written. Modules are imported only when drawn: matplotlib is
    slow to import, and a run draws only what it asked for.

    A module whose CSVs are not all there raises `curgen.results.MissingResults`; with ``on_missing``, it is
    skipped instead and ``on_missing(name, error)`` told (the ablation's figure, say, also needs the main
    runs' CSVs, which a ``--only ablation --out DIR`` run does not write)."""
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
