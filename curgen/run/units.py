"""Units of work, one per (experiment, reading, seed): the plan, the cache key of each, and the integrity of
its file.

- A unit's key hashes everything that determines its CSV: experiment, reading, seed, the student, teacher and
  CMDP configs, the RunConfig fields the experiment reads (`Experiment.fields`), and the code version, a hash of
  every source file of the curgen package (and of a user's teacher file, if the unit runs one). So a run with
  other settings or other code never reuses stale results.
- A unit file is valid only with the schema's header, the row count its config implies and the SHA-256
  recorded beside it when it was written; anything else is reported in one line and recomputed.
"""

from __future__ import annotations

import hashlib
import json
from collections import Counter
from dataclasses import asdict, dataclass, is_dataclass
from functools import cache
from pathlib import Path

from curgen.config import RunConfig
from curgen.results import SCHEMAS, stored, write_atomic
from curgen.studies.experiments import EXPERIMENTS

PACKAGE = Path(__file__).resolve().parents[1]


@dataclass(frozen=True, order=True)
class Unit:
    """One unit of work: an experiment under one reading (for the sensitivity sweep, one goal reward) and
    seed."""

    experiment: str
    reading: str
    seed: int

    @property
    def label(self) -> str:
        return f"{self.experiment} {self.reading} seed {self.seed}"


def plan(config: RunConfig, experiments) -> list[Unit]:
    """Every unit of ``experiments`` (names in EXPERIMENTS) under ``config``, in assembly order: experiment,
    then reading, then seed."""
    return [Unit(name, reading, seed) for name in experiments
            for reading in EXPERIMENTS[name].readings(config) for seed in EXPERIMENTS[name].seeds(config)]


MAX_LOCKSTEP = 5
"""Most units run side by side in one process. A 400-episode interpolation of 20 units on 2 workers took
50.6 s one unit at a time, and 41.6, 40.0 and 43.3 s with at most 3, 5 and 10 side by side (issue 14): past a
few, the stacked tensors no longer fit the caches, and each added unit costs 16 MB of replay buffer."""


def batches(todo: list[Unit], config: RunConfig, workers: int) -> list[tuple[Unit, ...]]:
    """``todo`` cut into what one worker computes at a time: the units of one (experiment, reading) of a
    `curgen.studies.experiments.Experiment.lockstep` experiment together (`curgen.teachers.lockstep.run`), in as few batches of
    consecutive seeds as keep ``workers`` busy and none above MAX_LOCKSTEP; every other unit alone. Batches
    side by side first (they are the long ones), each in plan order. A user's teacher file never runs side by
    side: nothing promises that its code is safe in threads."""
    groups: dict[tuple[str, str], list[Unit]] = {}
    single = []
    for unit in todo:
        experiment = EXPERIMENTS[unit.experiment]
        own_teacher = "policy" in experiment.fields and ":" in config.policy
        if experiment.lockstep and not own_teacher:
            groups.setdefault((unit.experiment, unit.reading), []).append(unit)
        else:
            single.append((unit,))
    per_experiment = Counter(experiment for experiment, _ in groups)
    together = []
    for (experiment, _), units in groups.items():
        parts = max(-(-len(units) // MAX_LOCKSTEP), -(-workers // per_experiment[experiment]))
        parts = min(parts, len(units))
        size, extra = divmod(len(units), parts)
        start = 0
        for part in range(parts):
            end = start + size + (part < extra)
            together.append(tuple(units[start:end]))
            start = end
    return together + single


@cache
def code_version() -> str:
    """Hash of every ``.py`` file of the curgen package (relative path and bytes), 12 hex digits. The whole
    package, not a chosen list: a module nobody remembered to list can never serve stale units."""
    digest = hashlib.sha256()
    for path in sorted(PACKAGE.rglob("*.py")):
        digest.update(path.relative_to(PACKAGE).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:12]


def unit_settings(unit: Unit, config: RunConfig) -> dict:
    """Everything that determines a unit's CSV, as plain JSON-able data."""
    experiment = EXPERIMENTS[unit.experiment]
    settings = {"experiment": unit.experiment, "reading": unit.reading, "seed": unit.seed,
                "student": asdict(config.student_for(unit.reading)), "teacher": asdict(config.teacher),
                "cmdp": asdict(config.cmdp), **{f: _plain(getattr(config, f)) for f in experiment.fields},
                "code": code_version()}
    if "policy" in experiment.fields and ":" in config.policy:
        from curgen.teachers import source_hash

        settings["policy_source"] = source_hash(Path(config.policy.rpartition(":")[0]))
    return settings


def _plain(value):
    return asdict(value) if is_dataclass(value) else value


def unit_key(unit: Unit, config: RunConfig) -> str:
    """16 hex digits hashing `unit_settings`."""
    text = json.dumps(unit_settings(unit, config), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def unit_path(results_dir: Path, unit: Unit, config: RunConfig) -> Path:
    """Where a unit's CSV lives: results_dir/units/<experiment>/<reading>-seed<seed>-<key>.csv, its stored
    columns uncompressed (the run's working files; the experiment's .csv.gz is assembled from them)."""
    return (Path(results_dir) / "units" / unit.experiment
            / f"{unit.reading}-seed{unit.seed}-{unit_key(unit, config)}.csv")


def expected_rows(unit: Unit, config: RunConfig) -> int:
    """Rows a complete CSV of ``unit`` has."""
    return EXPERIMENTS[unit.experiment].rows(config, unit.reading)


def schema_of(experiment: str) -> dict[str, str]:
    """Schema of the CSV of ``experiment``."""
    return SCHEMAS[EXPERIMENTS[experiment].schema]


def _checksum_path(path: Path) -> Path:
    return path.with_name(path.name + ".sha256")


def check_unit(path: Path, unit: Unit, config: RunConfig) -> str | None:
    """None if ``path`` holds a complete, undamaged CSV of ``unit``; else the problem, in one line.

    Complete: the schema's header, one line per expected row, and the SHA-256 recorded beside it when it was
    written (so any damaged byte is caught, not only truncation), all checked on the bytes, without parsing.
    """
    try:
        data = path.read_bytes()
        recorded = _checksum_path(path).read_text().strip()
    except FileNotFoundError as error:
        return f"{error.filename}: file not found"
    header = ",".join(stored(schema_of(unit.experiment))).encode() + b"\n"
    if not data.startswith(header):
        return f"{path}: the header does not match the schema of {unit.experiment}"
    rows = data.count(b"\n") - 1
    if rows != expected_rows(unit, config) or not data.endswith(b"\n"):
        return f"{path}: {rows} complete rows, expected {expected_rows(unit, config)}"
    if hashlib.sha256(data).hexdigest() != recorded:
        return f"{path}: the content does not match its recorded checksum"
    return None


def write_unit(path: Path, data: bytes) -> None:
    """Write a unit's CSV and then its checksum, each atomically: a unit is complete only when both are. The
    checksum needs no fsync of its own: losing it in a crash only makes the unit be recomputed."""
    _checksum_path(path).unlink(missing_ok=True)
    write_atomic(path, data)
    write_atomic(_checksum_path(path), (hashlib.sha256(data).hexdigest() + "\n").encode(), durable=False)


def remove_stale_temporaries(results_dir: Path) -> None:
    """Delete temp files a killed run left behind (write_atomic names them .<name>.*.tmp)."""
    units = Path(results_dir) / "units"
    if units.is_dir():
        for tmp in units.glob("*/.*.tmp"):
            tmp.unlink(missing_ok=True)
