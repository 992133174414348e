"""Tuning runs of the teachers on tuning seeds, 100 and above (never 0..19, the seeds reported runs use): one form
of one teacher (any name of `curgen.teachers.FORMS`, blind or with its priors), one set of hyperparameters, the
chosen runs and readings, one process. Prints one line per (reading, run) with the numbers scripts/teachers-tuning.md
records, and the teacher's wall time per CMDP episode.

    nice -n 10 python scripts/teachers_tuning.py curriculum-bandit+symmetry --set max_length=2 --seeds 100 101

``--write`` (only with no ``--set`` and the full run lengths: the kept setting, the frozen defaults) stores the
per-seed means in results/tuning.csv.gz (scripts/tuning_record.py), replacing that teacher's rows.
"""

from __future__ import annotations

import argparse
import ast
import dataclasses
import time

import numpy as np
import pandas as pd
import torch
from tuning_record import check_seeds, per_seed, write

from curgen import teachers
from curgen.analysis.selection import crossing, paired_ratio
from curgen.analysis.selection import last_episodes as _last
from curgen.config import RunConfig
from curgen.studies import experiments as ex

RUNS = ("interpolation", "extrapolation", "zero-shot")


def run_teacher(name: str, config: RunConfig, reading: str, seed: int, runs: tuple[str, ...], make) -> pd.DataFrame:
    """The ``runs`` of `curgen.studies.experiments.run_teachers` for one teacher built by ``make`` (registered under a
    tuning name, so the harness builds it as it builds every teacher)."""
    teachers.REGISTRY[f"tuning-{name}"] = make
    functions = {"interpolation": ex.run_interpolation, "extrapolation": ex.run_extrapolation,
                 "zero-shot": ex.run_frozen}
    return pd.concat([functions[run](config, reading, seed, f"tuning-{name}") for run in runs], ignore_index=True)


def summary(df: pd.DataFrame) -> dict:
    out = {}
    for (reading, run), part in df.groupby(["reading", "experiment"], sort=False):
        if run == "interpolation":
            c = crossing(part)
            r = paired_ratio(_last(part, "interpolation"))
            last = _last(part, "interpolation")
        elif run == "extrapolation":
            c = crossing(part[part["phase"] == "test"])
            last = _last(part, "extrapolation")
            r = paired_ratio(last)
        else:
            c = (None, np.nan, np.nan, np.nan)
            last = part[part["phase"] == "zero-shot"]
            r = paired_ratio(last)
        out[(reading, run)] = (r, c[0], last["n_sources"].mean())
    return out


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("teacher", choices=[label for labels in teachers.FORMS.values() for label in labels])
    parser.add_argument("--set", nargs="*", default=[], help="field=value overrides of the teacher's config")
    parser.add_argument("--seeds", nargs="*", type=int, default=[100, 101, 102, 103, 104])
    parser.add_argument("--readings", nargs="*", default=["goal-reward", "literal"])
    parser.add_argument("--runs", nargs="*", default=list(RUNS))
    parser.add_argument("--episodes", type=int, default=2000, help="interpolation episodes")
    parser.add_argument("--csv", default=None, help="write the rows here")
    parser.add_argument("--write", action="store_true",
                        help="store the kept setting's per-seed means in results/tuning.csv.gz")
    args = parser.parse_args()
    check_seeds(args.seeds)
    if args.write and (args.set or args.episodes != RunConfig().interpolation_episodes):
        raise SystemExit("--write records the kept setting only: no --set, the default --episodes")
    torch.set_num_threads(1)
    overrides = {k: ast.literal_eval(v) for k, v in (s.split("=", 1) for s in args.set)}
    config = RunConfig(interpolation_episodes=args.episodes)
    field = teachers.SETTINGS[args.teacher]  # the RunConfig field holding the teacher's hyperparameters
    hyper = dataclasses.replace(getattr(config, field), **overrides)
    config = dataclasses.replace(config, **{field: hyper})
    make = teachers.REGISTRY[args.teacher]  # reads its hyperparameters from config.<field>
    frames, seconds, episodes = [], 0.0, 0
    cpu = time.process_time()
    for reading in args.readings:
        for seed in args.seeds:
            t0 = time.perf_counter()
            frames.append(run_teacher(args.teacher, config, reading, seed, tuple(args.runs), make=make))
            seconds += time.perf_counter() - t0
            episodes += len(frames[-1])
    cpu = time.process_time() - cpu
    df = pd.concat(frames, ignore_index=True)
    if args.csv:
        df.to_csv(args.csv, index=False)
    if args.write:
        write(per_seed(df, args.teacher))
    print(f"{args.teacher} {hyper}")
    for (reading, run), (r, cross, sources) in summary(df).items():
        print(f"  {reading:11s} {run:13s} ratio {r[0]:.3f} [{r[1]:.3f}, {r[2]:.3f}]  crossing {cross}  "
              f"sources {sources:.2f}")
    print(f"  wall {seconds:.0f} s, CPU {cpu:.0f} s, {1000 * seconds / episodes:.2f} ms per CMDP episode (student "
          f"and paired baseline included)")


if __name__ == "__main__":
    main()
