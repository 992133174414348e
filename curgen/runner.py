"""Runs units of work, one per (experiment, reading, seed), locally over worker processes or on a Dask cluster,
and resumes where an interrupted run stopped.

- A unit's CSV is written atomically (temp file, fsync, rename) under ``results/units/``, named by a key that
  hashes everything that determines it: experiment, reading, seed, the config fields the experiment reads, and
  the code version (a hash of curgen's source). A rerun skips a unit whose file is there and valid, so a run
  with other settings or other code never reuses stale results; ``fresh`` ignores what is there.
- A unit file that is damaged (not the schema's header, not the row count its config implies, or not the
  checksum recorded when it was written) is reported in one line and recomputed, never read as data.
- An experiment's CSV is assembled from its units in a fixed order (reading, then seed), so its bytes never
  depend on the number of workers, the backend, or which units were resumed.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import platform
import signal
import subprocess
import sys
from collections.abc import Callable, Iterable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import asdict, dataclass
from datetime import UTC, datetime
from functools import cache
from pathlib import Path

from curgen.config import RunConfig
from curgen.results import ResultsError, schema_of, to_csv_bytes, write_atomic

PACKAGE = Path(__file__).resolve().parent
REPO = PACKAGE.parent

# The RunConfig fields each experiment reads, beside the student, teacher and CMDP configs (cache keys).
_EXPERIMENT_FIELDS = {
    "baseline": ("baseline_stride",),
    "natural": ("interpolation_episodes", "extrapolation_train_episodes", "extrapolation_test_episodes"),
    "random": ("interpolation_episodes", "extrapolation_train_episodes", "extrapolation_test_episodes"),
    "interpolation": ("interpolation_episodes",),
    "extrapolation": ("extrapolation_train_episodes", "extrapolation_test_episodes"),
    "zero-shot": ("extrapolation_train_episodes", "extrapolation_test_episodes", "zero_shot_tasks"),
    "ablation": ("interpolation_episodes", "extrapolation_train_episodes", "extrapolation_test_episodes"),
    "long-run": ("long_episodes",),
    "sensitivity": ("baseline_stride", "interpolation_episodes", "sensitivity_teacher_rewards"),
}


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


def seeds_of(config: RunConfig, experiment: str) -> range:
    """The seeds an experiment runs: 0..seeds-1, or fewer for the ablation, its long run and the sweep."""
    fewer = {"ablation": config.ablation_seeds, "long-run": config.ablation_seeds,
             "sensitivity": config.sensitivity_seeds}
    return range(min(fewer.get(experiment, config.seeds), config.seeds))


def readings_of(config: RunConfig, experiment: str) -> tuple[str, ...]:
    """The readings an experiment runs: the config's, or every goal reward of the sweep."""
    return tuple(config.sweep_readings) if experiment == "sensitivity" else config.readings


def plan(config: RunConfig, experiments: Iterable[str]) -> list[Unit]:
    """Every unit of ``experiments`` under ``config``, in assembly order."""
    return [Unit(e, r, s) for e in experiments for r in readings_of(config, e) for s in seeds_of(config, e)]


RESULT_MODULES = ("config", "gridworld", "student", "seeding", "cmdp", "curricula", "teacher", "experiments",
                  "results")
"""The modules of curgen whose source determines a unit's bytes (the report, statistics, runner, oracle and
Gymnasium wrapper of one task do not)."""


@cache
def code_version() -> str:
    """Hash of the source of RESULT_MODULES (name and bytes), 12 hex digits: a unit depends on nothing else."""
    digest = hashlib.sha256()
    for path in (PACKAGE / f"{name}.py" for name in RESULT_MODULES):
        digest.update(path.name.encode() + b"\0" + path.read_bytes() + b"\0")
    return digest.hexdigest()[:12]


def unit_settings(unit: Unit, config: RunConfig) -> dict:
    """Everything that determines a unit's CSV, as plain JSON-able data."""
    return {"experiment": unit.experiment, "reading": unit.reading, "seed": unit.seed,
            "student": asdict(config.student_for(unit.reading)), "teacher": asdict(config.teacher),
            "cmdp": asdict(config.cmdp), **{f: getattr(config, f) for f in _EXPERIMENT_FIELDS[unit.experiment]},
            "code": code_version()}


def unit_key(unit: Unit, config: RunConfig) -> str:
    """16 hex digits hashing `unit_settings`."""
    text = json.dumps(unit_settings(unit, config), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def unit_path(results_dir: Path, unit: Unit, config: RunConfig) -> Path:
    """Where a unit's CSV lives: results_dir/units/<experiment>/<reading>-seed<seed>-<key>.csv."""
    return (Path(results_dir) / "units" / unit.experiment
            / f"{unit.reading}-seed{unit.seed}-{unit_key(unit, config)}.csv")


def expected_rows(unit: Unit, config: RunConfig) -> int:
    """Rows a complete CSV of ``unit`` has."""
    from curgen.experiments import ABLATION, ZERO_SHOT_TEACHERS
    from curgen.gridworld import TASKS

    n_tasks = len(TASKS)
    extrapolation = config.extrapolation_train_episodes + config.extrapolation_test_episodes
    zero_shot = (len(ZERO_SHOT_TEACHERS) * (config.extrapolation_train_episodes + config.zero_shot_tasks)
                 + 2 * config.zero_shot_tasks)
    both = config.interpolation_episodes + extrapolation
    baseline = -(-n_tasks // config.baseline_stride)
    if unit.experiment == "sensitivity":
        teacher = config.student_for(unit.reading).goal_reward in config.sensitivity_teacher_rewards
        return 2 * baseline + (config.interpolation_episodes if teacher else 0)
    return {"baseline": baseline, "natural": both, "random": both,
            "interpolation": config.interpolation_episodes, "extrapolation": extrapolation,
            "zero-shot": zero_shot, "ablation": len(ABLATION) * both, "long-run": config.long_episodes,
            }[unit.experiment]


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
    header = ",".join(schema_of(unit.experiment)).encode() + b"\n"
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


def compute(unit: Unit, config: RunConfig) -> tuple[Unit, bytes]:
    """CSV bytes of one unit (runs in a worker process, local or on a cluster)."""
    # One thread per worker: the workers are the parallelism, and torch's own threads would fight them.
    import torch

    from curgen.experiments import RUNNERS
    from curgen.results import conform

    torch.set_num_threads(1)
    df = RUNNERS[unit.experiment](config, unit.reading, unit.seed)
    return unit, to_csv_bytes(conform(df, schema_of(unit.experiment)))


def _ignore_sigint() -> None:
    # Ctrl-C goes to the whole process group; the parent alone decides how to stop.
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@dataclass
class RunSummary:
    """What a run did: units computed, reused from a previous run, or recomputed because damaged."""

    computed: list[Unit]
    reused: list[Unit]
    damaged: list[Unit]
    started: str
    finished: str = ""


def _utc_now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def run_units(units: list[Unit], config: RunConfig, results_dir: Path, workers: int, fresh: bool = False,
              cluster: str | None = None, report: Callable[[str], None] | None = None) -> RunSummary:
    """Compute every unit not already complete into its own CSV under ``results_dir``/units.

    workers: local worker processes (ignored with ``cluster``, a Dask scheduler address). report: receives
    one progress line per event.
    """
    say = report or (lambda line: None)
    summary = RunSummary([], [], [], _utc_now())
    _remove_stale_temporaries(results_dir)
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
    done = len(summary.reused)

    def finish(unit: Unit, data: bytes) -> None:
        nonlocal done
        write_unit(unit_path(results_dir, unit, config), data)
        summary.computed.append(unit)
        done += 1
        say(f"[{done}/{len(units)}] {unit.label} done")

    if not todo:
        pass
    elif cluster is not None:
        _run_on_cluster(todo, config, cluster, finish)
    elif workers == 1:
        for unit in todo:
            finish(*compute(unit, config))
    else:
        _run_on_pool(todo, config, workers, finish)
    summary.finished = _utc_now()
    return summary


def _run_on_pool(todo: list[Unit], config: RunConfig, workers: int, finish) -> None:
    # spawn, not fork: the parent may hold torch's or numba's threads, which a forked child would inherit in
    # an undefined state.
    context = multiprocessing.get_context("spawn")
    pool = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=context, initializer=_ignore_sigint)
    try:
        pending: set[Future] = {pool.submit(compute, unit, config) for unit in todo}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                finish(*future.result())
    except BaseException:
        # Interrupted (Ctrl-C) or a unit failed: end the workers now rather than after their current unit.
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def _run_on_cluster(todo: list[Unit], config: RunConfig, address: str, finish) -> None:
    """Run units on a Dask distributed cluster; results come back to this process, which writes them."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ResultsError("--cluster needs the cluster extra: pip install -e '.[cluster]'") from None
    try:
        client = Client(address, timeout="10s")
    except OSError as error:
        raise ResultsError(f"--cluster {address!r}: cannot reach a Dask scheduler there ({error})") from None
    with client:
        # pure=False: two units are never the same task, and Dask must not cache a result by its arguments.
        futures = [client.submit(compute, unit, config, pure=False, key=f"curgen-{unit.experiment}-"
                                 f"{unit.reading}-{unit.seed}-{unit_key(unit, config)}") for unit in todo]
        try:
            for future in as_completed(futures):
                finish(*future.result())
        except BaseException:
            client.cancel(futures)
            raise


def _remove_stale_temporaries(results_dir: Path) -> None:
    """Delete temp files a killed run left behind (write_atomic names them .<name>.*.tmp)."""
    units = Path(results_dir) / "units"
    if units.is_dir():
        for tmp in units.glob("*/.*.tmp"):
            tmp.unlink(missing_ok=True)


def assemble(units: list[Unit], config: RunConfig, results_dir: Path) -> dict[str, Path]:
    """Concatenate each experiment's unit CSVs, in plan order, into ``results_dir``/<experiment>.csv. Each
    unit file was written by the same `to_csv_bytes`, so the bodies are joined under one header."""
    by_experiment: dict[str, list[Unit]] = {}
    for unit in units:
        by_experiment.setdefault(unit.experiment, []).append(unit)
    written = {}
    for experiment, members in by_experiment.items():
        parts = [unit_path(results_dir, u, config).read_bytes() for u in members]
        header = parts[0].split(b"\n", 1)[0] + b"\n"
        if any(not p.startswith(header) for p in parts):
            raise ResultsError(f"{experiment}: unit files disagree on the header; rerun with --fresh")
        path = Path(results_dir) / f"{experiment}.csv"
        write_atomic(path, header + b"".join(p[len(header):] for p in parts))
        written[experiment] = path
    return written


def default_workers() -> int:
    """All cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


# --- provenance ---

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


def write_manifest(results_dir: Path, config: RunConfig, units: list[Unit], summary: RunSummary,
                   argv: list[str], workers: int, cluster: str | None) -> Path:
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
        "machine": {"cpu_count": os.cpu_count(), "platform": platform.platform()},
        "backend": f"dask {cluster}" if cluster else f"local, {workers} worker(s)",
        "started": summary.started, "finished": summary.finished,
        "config": json.loads(json.dumps(asdict(config))),
    }
    reused = set(summary.reused)
    for experiment in dict.fromkeys(u.experiment for u in units):
        members = [u for u in units if u.experiment == experiment]
        experiments[experiment] = {
            **run, "readings": list(dict.fromkeys(u.reading for u in members)),
            "seeds": sorted({u.seed for u in members}),
            "units": [{"reading": u.reading, "seed": u.seed, "key": unit_key(u, config), "reused": u in reused}
                      for u in members],
        }
    write_atomic(path, (json.dumps({"experiments": experiments}, indent=1, sort_keys=True) + "\n").encode())
    return path


def print_line(line: str) -> None:
    """Progress on stderr, flushed."""
    print(line, file=sys.stderr, flush=True)

