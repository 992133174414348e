"""Tuning runs of the paper's DQN teacher on tuning seeds (never the reported ones): one set of `TeacherConfig`
overrides, the goal-reward reading, interpolation and zero-shot, the seeds side by side in one process
(`curgen.teachers.lockstep`, as the runner batches them). Prints the paired ratios with their intervals and the
crossing, the numbers scripts/teachers-tuning.md records, and writes the rows to ``--csv`` if given.

    nice -n 10 python scripts/dqn_tuning.py --set lr=1e-3 --core 0

The paper's values stay its teacher's defaults; what wins here becomes the labelled variant ``paper-tuned``.
``--write`` (only with the overrides of ``paper-tuned``, `curgen.teachers.PAPER_TUNED`, and the full run lengths)
stores the per-seed means in results/tuning.csv.gz (scripts/tuning_record.py) as teacher ``paper-tuned``:

    nice -n 10 python scripts/dqn_tuning.py --set mask_forced=True --write
"""

from __future__ import annotations

import argparse
import ast
import os
import time

import pandas as pd
import torch
from tuning_record import check_seeds, per_seed, write

from curgen import teachers
from curgen.analysis.selection import crossing, last_episodes, paired_ratio
from curgen.config import RunConfig
from curgen.studies import experiments as ex
from curgen.teachers import lockstep


def run_seed(config: RunConfig, reading: str, seed: int, runs: tuple[str, ...]) -> pd.DataFrame:
    """The ``runs`` of the tuning teacher for one seed, through the experiments' own run functions."""
    frames = []
    if "interpolation" in runs:
        frames.append(ex.run_interpolation(config, reading, seed, "tuning-paper"))
    if "zero-shot" in runs:
        frames.append(ex.run_frozen(config, reading, seed, "tuning-paper"))
    return pd.concat(frames, ignore_index=True)


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--set", nargs="*", default=[], help="field=value overrides of TeacherConfig")
    parser.add_argument("--seeds", nargs="*", type=int, default=[100, 101, 102, 103, 104])
    parser.add_argument("--reading", default="goal-reward")
    parser.add_argument("--runs", nargs="*", default=["interpolation", "zero-shot"])
    parser.add_argument("--core", type=int, default=None, help="pin this process to one core")
    parser.add_argument("--csv", default=None, help="write the rows here")
    parser.add_argument("--episodes", type=int, default=RunConfig().interpolation_episodes,
                        help="interpolation episodes (fewer only to try the script)")
    parser.add_argument("--write", action="store_true",
                        help="store paper-tuned's per-seed means in results/tuning.csv.gz")
    args = parser.parse_args()
    check_seeds(args.seeds)
    if args.core is not None:
        os.sched_setaffinity(0, {args.core})
    torch.set_num_threads(1)
    overrides = {k: ast.literal_eval(v) for k, v in (s.split("=", 1) for s in args.set)}
    if args.write and (overrides != teachers.PAPER_TUNED or args.episodes != RunConfig().interpolation_episodes):
        raise SystemExit(f"--write records paper-tuned only: --set exactly {teachers.PAPER_TUNED}, the default "
                         "--episodes")
    teachers.REGISTRY["tuning-paper"] = teachers.dqn(**overrides)
    config = RunConfig(interpolation_episodes=args.episodes)
    t0, cpu = time.perf_counter(), time.process_time()
    frames = lockstep.run(lambda seed: run_seed(config, args.reading, seed, tuple(args.runs)), args.seeds)
    seconds, cpu = time.perf_counter() - t0, time.process_time() - cpu
    df = pd.concat(frames, ignore_index=True)
    if args.csv:
        df.to_csv(args.csv, index=False)
    if args.write:
        write(per_seed(df, "paper-tuned"))
    print(f"paper DQN {overrides or 'defaults'}, {args.reading}, seeds {args.seeds}")
    if "interpolation" in args.runs:
        part = df[df["experiment"] == "interpolation"]
        last = last_episodes(part, "interpolation")
        r, c = paired_ratio(last), crossing(part)
        print(f"  interpolation  ratio {r[0]:.3f} [{r[1]:.3f}, {r[2]:.3f}]  crossing {c[0]}  "
              f"sources {last['n_sources'].mean():.2f}")
    if "zero-shot" in args.runs:
        part = df[df["phase"] == "zero-shot"]
        r = paired_ratio(part)
        print(f"  zero-shot      ratio {r[0]:.3f} [{r[1]:.3f}, {r[2]:.3f}]  sources {part['n_sources'].mean():.2f}")
    print(f"  wall {seconds:.0f} s, CPU {cpu:.0f} s")


if __name__ == "__main__":
    main()
