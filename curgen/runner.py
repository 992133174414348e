"""Runs units of work, one per (experiment, reading, seed), over local worker processes.

Each unit's CSV is written atomically on its own; an experiment's CSV is then assembled from its units in a
fixed order (reading, then seed), so the bytes never depend on the number of workers or the order in which
units finish.
"""

from __future__ import annotations

import multiprocessing
import os
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from curgen.config import RunConfig
from curgen.results import read_csv, schema_of, to_csv_bytes, write_atomic


@dataclass(frozen=True, order=True)
class Unit:
    """One unit of work: an experiment under one reading and seed."""

    experiment: str
    reading: str
    seed: int

    @property
    def label(self) -> str:
        return f"{self.experiment} {self.reading} seed {self.seed}"


def plan(config: RunConfig, experiments: Iterable[str]) -> list[Unit]:
    """Every unit of ``experiments`` under ``config``, in assembly order."""
    return [Unit(e, r, s) for e in experiments for r in config.readings for s in range(config.seeds)]


def unit_path(results_dir: Path, unit: Unit) -> Path:
    """Where a unit's CSV lives."""
    return Path(results_dir) / "units" / unit.experiment / f"{unit.reading}-seed{unit.seed}.csv"


def compute(unit: Unit, config: RunConfig) -> bytes:
    """CSV bytes of one unit (runs in a worker process)."""
    # One thread per worker: the workers are the parallelism, and torch's own threads would fight them.
    import torch

    from curgen.experiments import RUNNERS
    from curgen.results import conform

    torch.set_num_threads(1)
    df = RUNNERS[unit.experiment](config, unit.reading, unit.seed)
    return to_csv_bytes(conform(df, schema_of(unit.experiment)))


def _run_and_write(unit: Unit, config: RunConfig, path: Path) -> Unit:
    write_atomic(path, compute(unit, config))
    return unit


def run_units(units: list[Unit], config: RunConfig, results_dir: Path, workers: int,
              report: Callable[[Unit, int, int], None] | None = None) -> None:
    """Compute every unit into its own CSV under ``results_dir``/units, ``workers`` at a time."""
    done = 0
    if workers == 1:
        for unit in units:
            _run_and_write(unit, config, unit_path(results_dir, unit))
            done += 1
            if report:
                report(unit, done, len(units))
        return
    # spawn, not fork: the parent may hold torch's or numba's threads, which a forked child would inherit
    # in an undefined state.
    context = multiprocessing.get_context("spawn")
    with ProcessPoolExecutor(max_workers=workers, mp_context=context) as pool:
        pending: set[Future] = {pool.submit(_run_and_write, u, config, unit_path(results_dir, u)) for u in units}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                unit = future.result()
                done += 1
                if report:
                    report(unit, done, len(units))


def assemble(units: list[Unit], results_dir: Path) -> dict[str, Path]:
    """Concatenate each experiment's unit CSVs, in plan order, into ``results_dir``/<experiment>.csv."""
    by_experiment: dict[str, list[Unit]] = {}
    for unit in units:
        by_experiment.setdefault(unit.experiment, []).append(unit)
    written = {}
    for experiment, members in by_experiment.items():
        schema = schema_of(experiment)
        parts = [read_csv(unit_path(results_dir, u), schema) for u in members]
        path = Path(results_dir) / f"{experiment}.csv"
        write_atomic(path, to_csv_bytes(pd.concat(parts, ignore_index=True)))
        written[experiment] = path
    return written


def default_workers() -> int:
    """All cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def print_progress(unit: Unit, done: int, total: int) -> None:
    """One line per finished unit, on stderr."""
    print(f"[{done}/{total}] {unit.label} done", file=sys.stderr, flush=True)
