"""The committed per-seed record of the tuning runs: results/tuning.csv.gz, one row per (teacher, setting, reading,
run, seed) with the mean cost and the mean paired target-only cost over the episodes that run's ratio is taken on
(`curgen.analysis.selection`: interpolation's last 500, extrapolation's last 500 test episodes, zero-shot's 625
frozen ones) and how many episodes those are. A teacher's ratio on its tuning seeds is then the ratio of the
seeds' mean costs to their mean baseline costs (`selection.paired_ratio`), and its interval the same bootstrap.

Only a teacher's kept setting (its frozen default, setting "kept") is recorded, by ``--write`` of
scripts/teachers_tuning.py and scripts/dqn_tuning.py; each write replaces that teacher's rows and leaves the
others'. Run alone, this script prints each (teacher, reading, run) of the record with its seeds and its ratio
[95% CI], the columns that the table "Rerun of the kept settings" in scripts/teachers-tuning.md takes from it:

    python scripts/tuning_record.py
"""

from __future__ import annotations

import argparse
import io
from pathlib import Path

import pandas as pd

from curgen.analysis.selection import paired_ratio, ratio_rows
from curgen.results import gzip_bytes, to_csv_bytes, write_atomic

RECORD = Path(__file__).resolve().parent.parent / "results" / "tuning.csv.gz"
"""Where the record lives."""
COLUMNS = {"teacher": str, "setting": str, "reading": str, "run": str, "seed": "int64", "mean_cost": "float64",
           "mean_baseline_cost": "float64", "episodes": "int64"}
"""The record's columns, in order, and their types."""
KEYS = ["teacher", "setting", "reading", "run", "seed"]
"""What one row is of; the record is sorted by these."""
FIRST_TUNING_SEED = 100
"""Seeds below this are reported (0..9 the paper's runs, 10..19 the teachers study): no tuning run may use them."""


def check_seeds(seeds: list[int]) -> None:
    """Refuse any seed below FIRST_TUNING_SEED, and no seeds at all."""
    if not seeds or min(seeds) < FIRST_TUNING_SEED:
        raise SystemExit(f"tuning runs use seeds from {FIRST_TUNING_SEED} on: seeds 0..19 are the reported runs'")


def per_seed(df: pd.DataFrame, teacher: str, setting: str = "kept") -> pd.DataFrame:
    """The record's rows of the curriculum rows ``df`` of one teacher (any readings, runs and seeds): per (reading,
    run, seed), the mean cost and mean baseline cost over the episodes the run's ratio is taken on."""
    frames = []
    for (reading, run), part in df.groupby(["reading", "experiment"], sort=True):
        rows = ratio_rows(part, run)
        means = rows.groupby("seed").agg(mean_cost=("cost", "mean"), mean_baseline_cost=("baseline_cost", "mean"),
                                         episodes=("cost", "size")).reset_index()
        frames.append(means.assign(teacher=teacher, setting=setting, reading=reading, run=run))
    return conform(pd.concat(frames, ignore_index=True))


def conform(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with exactly the record's columns, typed, sorted by KEYS."""
    return df[list(COLUMNS)].astype(COLUMNS).sort_values(KEYS, ignore_index=True)


def read(path: Path = RECORD) -> pd.DataFrame:
    """The record (empty if there is none yet)."""
    if not Path(path).exists():
        return conform(pd.DataFrame({c: pd.Series(dtype=t) for c, t in COLUMNS.items()}))
    return conform(pd.read_csv(path))


def write(rows: pd.DataFrame, path: Path = RECORD) -> None:
    """Replace the record's rows of the teachers in ``rows`` by ``rows``, atomically; the bytes depend only on the
    rows (sorted, gzip without a time stamp)."""
    old = read(path)
    kept = old[~old["teacher"].isin(set(rows["teacher"]))]
    new = conform(pd.concat([kept, rows], ignore_index=True) if len(kept) else rows)
    if new.duplicated(KEYS).any():
        raise ValueError("the record would hold two rows of one (teacher, setting, reading, run, seed)")
    write_atomic(path, gzip_bytes(to_csv_bytes(new)))


def ratios(record: pd.DataFrame) -> pd.DataFrame:
    """Per (teacher, setting, reading, run): the seeds, and the paired ratio with its 95% interval over them."""
    out = []
    for (teacher, setting, reading, run), part in record.groupby(["teacher", "setting", "reading", "run"],
                                                                sort=False):
        means = part.rename(columns={"mean_cost": "cost", "mean_baseline_cost": "baseline_cost"})
        r = paired_ratio(means)
        seeds = sorted(part["seed"])
        out.append({"teacher": teacher, "setting": setting, "reading": reading, "run": run,
                    "seeds": f"{seeds[0]}..{seeds[-1]}" if seeds == list(range(seeds[0], seeds[-1] + 1))
                    else " ".join(map(str, seeds)), "ratio": r[0], "low": r[1], "high": r[2]})
    return pd.DataFrame(out)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--record", type=Path, default=RECORD)
    args = parser.parse_args()
    out = io.StringIO()
    for row in ratios(read(args.record)).itertuples():
        out.write(f"| {row.teacher} | {row.reading} | {row.run} | {row.seeds} | "
                  f"{row.ratio:.3f} [{row.low:.3f}, {row.high:.3f}] |\n")
    print(out.getvalue(), end="")


if __name__ == "__main__":
    main()
