"""Provenance of a run: results/manifest.json records, per experiment, the command, git commit and whether the
tree was dirty, the code version, package versions, the resolved config, the seeds, each unit's key, start and
end times, the backend and the machine: its CPU model and the instruction-set choices of torch, MKL and LLVM
(`curgen.run.machine`), on which the teacher's numbers depend bit for bit; and what each teacher it ran is
handed beyond the protocol (`handed`), which the report reads back (`curgen.analysis.added.priors`)."""

from __future__ import annotations

import json
import os
import platform
import subprocess
from dataclasses import asdict, dataclass, field
from datetime import UTC, datetime
from pathlib import Path

from curgen import catalog, teachers
from curgen.config import RunConfig
from curgen.results import write_atomic
from curgen.run.machine import machine_info
from curgen.run.units import Unit, code_version, unit_key
from curgen.studies.experiments import EXPERIMENTS

REPO = Path(__file__).resolve().parents[2]


@dataclass
class RunSummary:
    """What a run did: units computed, reused from a previous run, or recomputed because damaged."""

    computed: list[Unit] = field(default_factory=list)
    reused: list[Unit] = field(default_factory=list)
    damaged: list[Unit] = field(default_factory=list)
    started: str = ""
    finished: str = ""


def utc_now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _git(*args: str) -> str | None:
    try:
        run = subprocess.run(["git", *args], cwd=REPO, capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return run.stdout.strip() if run.returncode == 0 else None


def _versions() -> dict[str, str]:
    from importlib.metadata import PackageNotFoundError, version

    found = {"python": platform.python_version()}
    for name in ("curgen", "torch", "numba", "numpy", "pandas", "matplotlib", "gymnasium", "distributed"):
        try:
            found[name] = version(name)
        except PackageNotFoundError:
            continue
    return found


def handed(experiment: str, config: RunConfig) -> dict[str, list[str] | None]:
    """Each teacher ``experiment`` runs under ``config`` (`Experiment.teachers`), by its results label -> what it is
    handed beyond the protocol, in the words and order of `curgen.catalog.PRIORS`: a built-in teacher's from the
    catalog ([] for a blind one), a teacher of a file of its own from its factory's ``handed`` attribute (checked
    by `curgen.teachers.load`), None where the file does not say."""
    found: dict[str, list[str] | None] = {}
    for spec in EXPERIMENTS[experiment].teachers(config):
        name = teachers.resolve(spec)
        declared = (catalog.BY_NAME[name].handed if name in catalog.BY_NAME
                    else getattr(teachers.REGISTRY[name], "handed", None))
        found[name] = None if declared is None else [p for p in catalog.PRIORS if p in declared]
    return found


def write_manifest(results_dir: Path, config: RunConfig, units: list[Unit], summary: RunSummary,
                   argv: list[str], backend: str) -> Path:
    """Record a run's provenance in results_dir/manifest.json, one entry per experiment it ran (entries of
    experiments this run did not touch are kept)."""
    path = Path(results_dir) / "manifest.json"
    try:
        manifest = json.loads(path.read_text()) if path.exists() else {}
    except (json.JSONDecodeError, UnicodeDecodeError):
        manifest = {}
    experiments = manifest.get("experiments", {}) if isinstance(manifest, dict) else {}
    commit = _git("rev-parse", "HEAD")
    # Dirty means changed code or config; the run's own outputs (results/, figures/) do not count.
    status = _git("status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)results",
                  ":(exclude)figures")
    run = {
        "command": " ".join(["python", "replicate.py", *argv]),
        "git_commit": commit, "git_dirty": None if status is None else bool(status),
        "code_version": code_version(), "versions": _versions(),
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform(),
                    **machine_info(torch_facts=any(EXPERIMENTS[u.experiment].torch for u in units))},
        "backend": backend, "started": summary.started, "finished": summary.finished,
        "config": json.loads(json.dumps(asdict(config))),
    }
    reused = set(summary.reused)
    for experiment in dict.fromkeys(u.experiment for u in units):
        members = [u for u in units if u.experiment == experiment]
        experiments[experiment] = {
            **run, "readings": list(dict.fromkeys(u.reading for u in members)),
            "seeds": sorted({u.seed for u in members}), "handed": handed(experiment, config),
            "units": [{"reading": u.reading, "seed": u.seed, "key": unit_key(u, config), "reused": u in reused}
                      for u in members],
        }
    write_atomic(path, (json.dumps({"experiments": experiments}, indent=1, sort_keys=True) + "\n").encode())
    return path
