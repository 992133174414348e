"""Time the search study: ``python -m curgen.studies.search [--readings ...] [--quick] [--out FILE]`` runs it for
the given readings, one after another, prints wall and CPU time and student steps per second, and can write the
frames."""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import pandas as pd

from curgen.config import QUICK_SEARCH, READINGS, RunConfig, SearchConfig
from curgen.results import to_csv_bytes, write_atomic
from curgen.studies.search.study import study


@dataclass(frozen=True)
class Timing:
    """Wall time and student steps of one reading's study."""

    reading: str
    seconds: float
    cpu_seconds: float
    steps: int
    rows: int

    def __str__(self) -> str:
        # CPU time beside wall time: on a shared machine the wall time also counts other people's processes.
        return (f"search, {self.reading}: {self.rows} rows, {self.seconds:.1f} s wall, {self.cpu_seconds:.1f} s CPU, "
                f"{self.steps:,} student steps, {self.steps / self.cpu_seconds / 1e6:.2f} M steps per CPU second")


def main(argv: list[str] | None = None) -> int:
    """Run the study for the given readings, one after another, print its time and student steps per second, and
    write the frames (readings in order) to ``--out``."""
    parser = argparse.ArgumentParser(description="Run the search study and time it.")
    parser.add_argument("--readings", default="goal-reward", help=f"comma-separated, from {list(READINGS)}")
    parser.add_argument("--quick", action="store_true", help="the tiny QUICK_SEARCH version")
    parser.add_argument("--out", type=Path, help="write the CSV here")
    args = parser.parse_args(argv)
    readings = args.readings.split(",")
    unknown = [r for r in readings if r not in READINGS]
    if unknown:
        print(f"curgen.studies.search: error: readings {unknown} are unknown: choose from {list(READINGS)}",
              file=sys.stderr)
        return 2
    search = QUICK_SEARCH if args.quick else SearchConfig()
    frames = []
    for reading in readings:
        began, cpu = time.perf_counter(), time.process_time()
        df, steps = study(RunConfig(), reading, 0, search)
        print(Timing(reading, time.perf_counter() - began, time.process_time() - cpu, steps, len(df)), flush=True)
        frames.append(df)
    if args.out:
        write_atomic(args.out, to_csv_bytes(pd.concat(frames, ignore_index=True)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
