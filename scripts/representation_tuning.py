"""The representation study's tuning (docs/preregistration.md, "Settings and their tuning"): every teacher of the
study, each of its learner's three settings, on tuning seeds (100..102 by default, never one below 100), zero-shot
with the train room pair TR>BL held out of the train phase and frozen on in the test pair's place
(`RunConfig.heldout_pair`), so that the test pair TL>BR is run by neither phase. Prints, per teacher, each setting's
ratio to target-only on the held-out pair [95% CI over the seeds] and the one kept (lowest ratio; the default on a
tie), and writes every setting's per-seed means to results/representation-tuning.csv.gz (scripts/tuning_record.py's
columns, run "held-out zero-shot").

    nice -n 10 python scripts/representation_tuning.py                 # the whole grid, 2 processes
    python scripts/representation_tuning.py --teachers dqn@rooms --seeds 100
"""

from __future__ import annotations

import argparse
import importlib
import json
import multiprocessing
import time
from functools import cache
from pathlib import Path

import numpy as np
import pandas as pd
import torch
from tuning_record import check_seeds, conform, ratios, write

from curgen import catalog, teachers
from curgen.config import RunConfig
from curgen.studies import experiments as ex

RECORD = Path(__file__).resolve().parent.parent / "results" / "representation-tuning.csv.gz"
"""Where every setting's per-seed means are written."""
HELDOUT = (1, 2)
"""The train room pair held out of the train phase and frozen on: TR>BL, a diagonal pair like the test pair."""
READING = "goal-reward"
RUN = "held-out zero-shot"
GRID: dict[str, tuple[tuple[str, dict], ...]] = {
    "dqn": (("default", {}), ("mask_forced", {"mask_forced": True}),
            ("mask_forced+time_aware", {"mask_forced": True, "time_aware": True})),
    "stages": (("default", {}), ("prior_precision=10", {"prior_precision": 10.0}), ("pessimism=1", {"pessimism": 1.0})),
    "pooled": (("default", {}), ("prior_precision=10", {"prior_precision": 10.0}), ("pessimism=1", {"pessimism": 1.0})),
}
"""Per learner (`curgen.catalog.LEARNERS`), its three settings as (label, overrides of the learner's config), the
default first: the grid the preregistration fixes, a like budget for every teacher."""


def learner_of(name: str) -> str:
    return name.partition("@")[0]


@cache
def paired_costs(config: RunConfig, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """The paired target-only costs of a seed's train phase and held-out test tasks, computed once per process."""
    train, _ = ex.extrapolation_tasks(config, seed)
    return (ex.baseline_costs(config, READING, seed, train),
            ex.baseline_costs(config, READING, seed, ex.zero_shot_tasks(config)))


def one(job: tuple[str, str, int]) -> dict:
    """One (teacher, setting label, seed): the frozen teacher's mean cost and mean paired target-only cost on the
    held-out pair."""
    name, label, seed = job
    torch.set_num_threads(1)
    entry = catalog.BY_NAME[name]
    overrides = dict(GRID[learner_of(name)])[label]
    module, _, factory = entry.factory.partition(":")
    make = getattr(importlib.import_module(module), factory)
    tuning = f"tuning-{name}-{label}"
    # The representation alone of its entry: the grid's settings replace the kept ones.
    teachers.REGISTRY[tuning] = lambda c, p, s: make(c, p, s, representation=entry.kwargs["representation"],
                                                     **overrides)
    config = RunConfig(heldout_pair=HELDOUT)
    started = time.perf_counter()
    rows = ex.run_frozen(config, READING, seed, tuning, paired_costs(config, seed))
    test = rows[(rows["phase"] == "zero-shot").to_numpy()]
    return {"teacher": name, "setting": label, "reading": READING, "run": RUN, "seed": seed,
            "mean_cost": float((test["source_steps"] + test["target_steps"]).mean()),
            "mean_baseline_cost": float(test["baseline_cost"].mean()), "episodes": len(test),
            "seconds": time.perf_counter() - started}


def kept(table: pd.DataFrame) -> dict[str, str]:
    """Teacher -> the label of its kept setting: the lowest ratio on the held-out pair, the default on a tie."""
    out = {}
    for name, part in table.groupby("teacher", sort=False):
        order = [label for label, _ in GRID[learner_of(name)]]
        part = part.set_index("setting").loc[order]
        out[name] = str(part["ratio"].idxmin())  # idxmin takes the first of equal minima: the default first
    return out


def main() -> None:
    names = [t.name for t in catalog.TEACHERS if t.kind == "represented"]
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--teachers", nargs="*", default=names, choices=names)
    parser.add_argument("--seeds", nargs="*", type=int, default=[100, 101, 102])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--record", type=Path, default=RECORD)
    args = parser.parse_args()
    check_seeds(args.seeds)
    jobs = [(name, label, seed) for name in args.teachers for label, _ in GRID[learner_of(name)]
            for seed in args.seeds]
    started = time.perf_counter()
    done = []
    with multiprocessing.get_context("fork").Pool(args.workers) as pool:
        for i, row in enumerate(pool.imap_unordered(one, jobs), 1):
            done.append(row)
            print(f"[{i}/{len(jobs)}] {row['teacher']} {row['setting']} seed {row['seed']}: "
                  f"{row['mean_cost'] / row['mean_baseline_cost']:.3f} ({row['seconds']:.0f} s)", flush=True)
    record = conform(pd.DataFrame(done))
    write(record, args.record)
    table = ratios(record)
    choice = kept(table)
    for row in table.itertuples():
        mark = " kept |" if choice[row.teacher] == row.setting else " |"
        print(f"| {row.teacher} | {row.setting} | {row.seeds} | {row.ratio:.3f} [{row.low:.3f}, {row.high:.3f}] |"
              + mark)
    print(json.dumps({name: dict(GRID[learner_of(name)])[label] for name, label in choice.items()}))
    print(f"wrote {args.record}; {time.perf_counter() - started:.0f} s")


if __name__ == "__main__":
    main()
