"""Runs a plan of units and assembles the experiments' CSVs; resumes where an interrupted run stopped.

The jobs around it live in their own modules: `curgen.run.units` (the plan, unit keys, integrity of unit files),
`curgen.run.backends` (this process, local worker processes, Dask) and `curgen.run.provenance` (the manifest).

- A unit's CSV is written atomically under ``results/units/``, named by its key; a rerun skips a unit whose file
  is there and valid, and ``fresh`` ignores what is there.
- An experiment's CSV is assembled from its units in plan order (reading, then seed), so its bytes never depend
  on the number of workers, the backend, or which units were resumed.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable
from pathlib import Path

from tqdm import tqdm

from curgen.config import RunConfig
from curgen.results import ResultsError, csv_path, gzip_bytes, write_atomic
from curgen.run import backends
from curgen.run.provenance import RunSummary, utc_now
from curgen.run.units import Unit, check_unit, expected_cost, remove_stale_temporaries, unit_path, write_unit


def run_units(units: list[Unit], config: RunConfig, results_dir: Path, workers: int, fresh: bool = False,
              cluster: str | None = None, report: Callable[[str], None] | None = None) -> RunSummary:
    """Compute every unit not already complete into its own CSV under ``results_dir``/units.

    workers: local worker processes (1: in this process; ignored with ``cluster``, a Dask scheduler address).
    report: receives one line per event (a damaged file, a unit done with the elapsed time and an estimate of
    the time left); on a terminal, a progress bar on stderr shows the same.
    """
    say = report or (lambda line: None)
    summary = RunSummary(started=utc_now())
    remove_stale_temporaries(results_dir)
    todo = []
    for unit in units:
        path = unit_path(results_dir, unit, config)
        if not fresh and path.exists():
            problem = check_unit(path, unit, config)
            if problem is None:
                summary.reused.append(unit)
                continue
            summary.damaged.append(unit)
            say(f"damaged unit file, recomputing: {problem}")
        todo.append(unit)
    if summary.reused:
        say(f"{len(summary.reused)} of {len(units)} units already complete in {Path(results_dir) / 'units'}")
    began = time.monotonic()
    bar = tqdm(total=len(units), initial=len(summary.reused), unit="unit", file=sys.stderr, leave=False,
               disable=report is None or not sys.stderr.isatty(), dynamic_ncols=True)

    # Units differ in size by a factor of a hundred (a baseline seed against a teacher's run): the time left is
    # the elapsed time scaled by the expected cost still to compute over the cost computed so far.
    cost = {unit: expected_cost(unit, config) for unit in todo}
    total = sum(cost.values())
    remaining = [total]

    def finish(unit: Unit, data: bytes) -> None:
        write_unit(unit_path(results_dir, unit, config), data)
        summary.computed.append(unit)
        bar.update(1)
        elapsed = time.monotonic() - began
        remaining[0] -= cost[unit]
        done_cost = total - remaining[0]
        left = elapsed / done_cost * max(remaining[0], 0.0) if done_cost > 0 else 0.0
        done = len(summary.reused) + len(summary.computed)  # a disabled bar does not count
        line = (f"[{done}/{len(units)}] {unit.label} done; elapsed {tqdm.format_interval(elapsed)}, "
                f"about {tqdm.format_interval(left)} left")
        if bar.disable:
            say(line)
        else:
            with tqdm.external_write_mode(file=sys.stderr):
                say(line)

    try:
        if not todo:
            pass
        elif cluster is not None:
            backends.run_on_cluster(todo, config, cluster, finish)
        elif workers == 1:
            backends.run_here(todo, config, finish)
        else:
            backends.run_on_pool(todo, config, workers, finish)
    finally:
        bar.close()
    summary.finished = utc_now()
    return summary


def assemble(units: list[Unit], config: RunConfig, results_dir: Path) -> dict[str, Path]:
    """Concatenate each experiment's unit CSVs, in plan order, into ``results_dir``/<experiment>.csv.gz. Each
    unit file was written by the same `curgen.results.to_csv_bytes`, so the bodies are joined under one
    header, then compressed deterministically."""
    by_experiment: dict[str, list[Unit]] = {}
    for unit in units:
        by_experiment.setdefault(unit.experiment, []).append(unit)
    written = {}
    for experiment, members in by_experiment.items():
        parts = [unit_path(results_dir, u, config).read_bytes() for u in members]
        header = parts[0].split(b"\n", 1)[0] + b"\n"
        if any(not p.startswith(header) for p in parts):
            raise ResultsError(f"{experiment}: unit files disagree on the header; rerun with --fresh")
        path = csv_path(results_dir, experiment)
        write_atomic(path, gzip_bytes(header + b"".join(p[len(header):] for p in parts)))
        written[experiment] = path
    return written


def print_line(line: str) -> None:
    """Progress on stderr, flushed."""
    print(line, file=sys.stderr, flush=True)
