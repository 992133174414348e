"""The runner as a user meets it: resume after SIGKILL with identical bytes, damaged units recomputed, changed
settings never served from cache, Ctrl-C, strict input, the manifest, and the Dask backend."""

from __future__ import annotations

import gzip
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import time
from dataclasses import replace

import pytest

from curgen.config import QUICK, RunConfig
from curgen.results import csv_path, load
from curgen.run.units import Unit, check_unit, expected_rows, plan, unit_key, unit_path
from curgen.studies.experiments import EXPERIMENTS
from tests.conftest import replicate

QUICK_ARGS = ["--quick", "--only", "baseline,interpolation", "--no-figures", "--workers", "1"]
"""A quick run of two experiments, CSVs only, in the run's own process: these tests are about the units and their
bytes (drawing is tests/test_cli.py's and tests/test_figures.py's, the worker count's tests/test_cli.py's; a pool
of two spawned workers would cost 6 s of CPU a run beside the suite's own workers)."""


def csv_bytes(out):
    """The bytes of the CSVs of QUICK_ARGS' experiments in ``out``."""
    return {name: csv_path(out / "results", name).read_bytes() for name in ("baseline", "interpolation")}


@pytest.fixture(scope="module")
def uninterrupted(quick_run):
    """An uninterrupted run's folder: the suite's quick run, whose units include QUICK_ARGS' 8, so a rerun of
    QUICK_ARGS in a copy of it reuses them."""
    return quick_run[0]


@pytest.mark.signal
def test_sigkill_then_rerun_gives_identical_bytes(repo, tmp_path, uninterrupted):
    out = tmp_path / "killed"
    process = subprocess.Popen([sys.executable, str(repo / "replicate.py"), *QUICK_ARGS, "--out", str(out)],
                               cwd=repo, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    units = out / "results" / "units"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(units.glob("*/*.csv"))) < 2:
        time.sleep(0.02)
    process.send_signal(signal.SIGKILL)
    process.wait(timeout=30)
    done_before = len(list(units.glob("*/*.csv")))
    assert 2 <= done_before < 8, "the kill should land mid-run"
    assert not csv_path(out / "results", "interpolation").exists()
    rerun = replicate(repo, *QUICK_ARGS, "--out", str(out))
    assert rerun.returncode == 0, rerun.stderr
    assert f"{done_before} of 8 units already complete" in rerun.stderr
    assert csv_bytes(out) == csv_bytes(uninterrupted)


@pytest.mark.e2e
def test_truncated_unit_is_recomputed(repo, tmp_path, uninterrupted):
    out = tmp_path / "damaged"
    shutil.copytree(uninterrupted, out)
    victim = unit_path(out / "results", Unit("interpolation", "literal", 1), QUICK)
    text = victim.read_bytes()
    victim.write_bytes(text[: len(text) // 2])
    rerun = replicate(repo, *QUICK_ARGS, "--out", str(out))
    assert rerun.returncode == 0, rerun.stderr
    assert "damaged unit file, recomputing" in rerun.stderr and victim.name in rerun.stderr
    assert "(1 units computed, 7 reused)" in rerun.stderr
    assert victim.read_bytes() == text
    assert csv_bytes(out) == csv_bytes(uninterrupted)


@pytest.mark.e2e
def test_changed_setting_is_not_served_from_cache(repo, tmp_path, uninterrupted):
    out = tmp_path / "changed"
    shutil.copytree(uninterrupted, out)
    rerun = replicate(repo, *QUICK_ARGS, "--interpolation-episodes", "13", "--out", str(out))
    assert rerun.returncode == 0, rerun.stderr
    assert "(4 units computed, 4 reused)" in rerun.stderr  # the baseline does not read that setting
    assert len(load(out / "results", "interpolation")) == 2 * 2 * 13


@pytest.mark.e2e
def test_fresh_recomputes_everything(repo, tmp_path, uninterrupted):
    out = tmp_path / "fresh"
    shutil.copytree(uninterrupted, out)
    rerun = replicate(repo, *QUICK_ARGS, "--fresh", "--out", str(out))
    assert rerun.returncode == 0 and "(8 units computed, 0 reused)" in rerun.stderr
    assert csv_bytes(out) == csv_bytes(uninterrupted)


def test_keys_change_with_what_determines_a_unit():
    unit = Unit("interpolation", "literal", 0)
    key = unit_key(unit, QUICK)
    assert unit_key(unit, QUICK) == key
    assert unit_key(Unit("interpolation", "literal", 1), QUICK) != key
    assert unit_key(Unit("interpolation", "goal-reward", 0), QUICK) != key
    assert unit_key(unit, replace(QUICK, teacher=replace(QUICK.teacher, lr=1e-3))) != key
    assert unit_key(unit, replace(QUICK, seeds=7)) == key  # the seed count is not part of one seed's unit


@pytest.mark.e2e
def test_check_unit(tmp_path, uninterrupted):
    unit = plan(QUICK, ["baseline"])[0]
    path = unit_path(uninterrupted / "results", unit, QUICK)
    assert check_unit(path, unit, QUICK) is None
    assert "rows, expected" in check_unit(path, Unit("baseline", "literal", 0), replace(QUICK, baseline_stride=98))
    assert "file not found" in check_unit(tmp_path / "nope.csv", unit, QUICK)
    copy = tmp_path / path.name
    data = bytearray(path.read_bytes())
    data[-5] = ord("7") if data[-5] != ord("7") else ord("8")  # one digit changed, same shape
    copy.write_bytes(bytes(data))
    shutil.copy(str(path) + ".sha256", str(copy) + ".sha256")
    assert "checksum" in check_unit(copy, unit, QUICK)
    (tmp_path / (path.name + ".sha256")).unlink()
    assert "file not found" in check_unit(copy, unit, QUICK)


@pytest.mark.signal
def test_ctrl_c_stops_cleanly(repo, tmp_path):
    out = tmp_path / "interrupted"
    # A suite started in the background of a non-interactive shell (`nohup ... &`) runs with SIGINT ignored, and
    # a child inherits that: Python then installs no Ctrl-C handler. The run must meet Ctrl-C as a user's does.
    process, _ = start_long_run(repo, out, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    time.sleep(1.0)  # into the units, which take about 20 s each (a signal while the workers start: the next test)
    process.send_signal(signal.SIGINT)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 130, stderr
    assert "interrupted" in stderr and "run the same command again to resume" in stderr
    assert "Traceback" not in stderr
    assert not list((out / "results").glob("units/*/.*.tmp"))
    assert not list((out / "results").glob("*.csv.gz"))  # stopped before any experiment's CSV was assembled


def children_of(pid: int) -> set[int]:
    """PIDs of the live child processes of ``pid`` (Linux /proc)."""
    found = set()
    for task in os.listdir(f"/proc/{pid}/task"):
        with open(f"/proc/{pid}/task/{task}/children") as f:
            found |= {int(c) for c in f.read().split()}
    return found


def cmdline(pid: int) -> str:
    try:
        with open(f"/proc/{pid}/cmdline") as f:
            return f.read()
    except FileNotFoundError:
        return ""


def alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split(") ")[1][0] != "Z"  # a zombie has ended; only its exit status is left
    except FileNotFoundError:
        return False


def start_long_run(repo, out, preexec_fn=None):
    """A run of two workers on four units long enough to be stopped mid-run, once its workers are computing."""
    process = subprocess.Popen([sys.executable, str(repo / "replicate.py"), "--quick", "--only", "interpolation",
                                "--interpolation-episodes", "400", "--workers", "2", "--out", str(out)], cwd=repo,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, preexec_fn=preexec_fn)
    deadline = time.monotonic() + 120
    workers: set[int] = set()
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.1)
        workers = {c for c in children_of(process.pid) if "spawn_main" in cmdline(c)}
    assert len(workers) == 2, "the run should have started its two workers"
    return process, children_of(process.pid)


class _Stopped(Exception):
    pass


def test_a_signal_while_the_workers_spawn_waits_for_the_block_to_end():
    """`backends._signals_held`: a SIGTERM inside the block reaches its handler only after the block, once;
    the handler in place before is back afterwards."""
    from curgen.run.backends import _signals_held

    def stop(signum, frame):
        raise _Stopped

    previous = signal.signal(signal.SIGTERM, stop)
    reached_end = False
    try:
        with pytest.raises(_Stopped), _signals_held():
            os.kill(os.getpid(), signal.SIGTERM)
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(0.05)  # Python runs handlers between bytecodes: give it the chance
            reached_end = True
        assert reached_end and signal.getsignal(signal.SIGTERM) is stop
    finally:
        signal.signal(signal.SIGTERM, previous)


@pytest.mark.signal
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_sigterm_ends_the_workers_and_says_how_to_resume(repo, tmp_path):
    process, children = start_long_run(repo, tmp_path / "terminated")
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 143, stderr
    assert "terminated" in stderr and "run the same command again to resume" in stderr and "Traceback" not in stderr
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(alive(c) for c in children):
        time.sleep(0.1)
    assert not [c for c in children if alive(c)], "a worker or the resource tracker outlived the run"


@pytest.mark.signal
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
def test_a_worker_ends_by_itself_when_its_parent_dies(repo, tmp_path):
    process, children = start_long_run(repo, tmp_path / "orphaned")
    process.kill()  # SIGKILL: the parent can do nothing; the workers must notice on their own
    process.communicate(timeout=60)
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(alive(c) for c in children):
        time.sleep(0.1)
    assert not [c for c in children if alive(c)], "a worker kept computing for a dead parent"


@pytest.mark.e2e
def test_manifest(uninterrupted):
    manifest = json.loads((uninterrupted / "results" / "manifest.json").read_text())
    entry = manifest["experiments"]["interpolation"]
    assert entry["seeds"] == [0, 1] and entry["readings"] == ["literal", "goal-reward"]
    assert {"torch", "numba", "numpy", "pandas", "matplotlib", "python"} <= set(entry["versions"])
    assert entry["config"]["interpolation_episodes"] == QUICK.interpolation_episodes
    assert entry["machine"]["cpu_count"] == os.cpu_count()
    assert entry["machine"]["torch_cpu_capability"] and "cpu_model" in entry["machine"]
    assert entry["started"] <= entry["finished"] and "git_commit" in entry and "git_dirty" in entry
    assert len(entry["units"]) == 4


@pytest.mark.parametrize(("args", "message"), [
    (["--only", "nope"], "unknown name"),
    (["--only", ""], "unknown name"),
    (["--only", "baseline,,natural"], "unknown name"),
    (["--readings", "strict"], "unknown name"),
    (["--readings", "literal,"], "unknown name"),
    (["--seeds", "0"], "positive integer"),
    (["--seeds", "-2"], "positive integer"),
    (["--seeds", "2.5"], "not an integer"),
    (["--seeds", "ten"], "not an integer"),
    (["--workers", "0"], "positive integer"),
    (["--workers", "-1"], "positive integer"),
    (["--interpolation-episodes", "0"], "positive integer"),
    (["--train-episodes", "x"], "not an integer"),
    (["--test-episodes", "-5"], "positive integer"),
    (["--cluster", ""], "scheduler address"),
    (["--figures-only", "--fresh"], "cannot be combined"),
    (["--figures-only", "--no-figures"], "cannot be combined"),
    (["--quick", "--bogus"], "unrecognized arguments"),
    (["--seeds"], "expected one argument"),
    (["--seeds", "99999999999999999999"], "up to 1,000"),
    (["--interpolation-episodes", "100001"], "up to 100,000"),
    (["--workers", "100000"], "up to 256"),
    (["--teacher", "nobody"], "is unknown"),
])
def test_bad_input_one_line_exit_2_nothing_touched(cli_error, tmp_path, args, message):
    out = tmp_path / "out"
    (out / "results").mkdir(parents=True)
    sentinel = out / "results" / "baseline.csv"
    sentinel.write_text("keep me")
    code, stdout, stderr = cli_error(*args, "--out", str(out))
    assert code == 2 and stdout == "", stderr
    assert len(stderr.strip().splitlines()) == 1 and message in stderr, stderr
    assert stderr.startswith("replicate.py: error: ")
    assert sentinel.read_text() == "keep me" and sorted(p.name for p in out.rglob("*")) == ["baseline.csv",
                                                                                            "results"]


def test_out_not_writable(cli_error, tmp_path):
    if os.geteuid() == 0:
        # root writes anywhere; a folder under a file stands in for an unwritable place
        blocker = tmp_path / "file"
        blocker.write_text("x")
        code, _, stderr = cli_error("--quick", "--out", str(blocker / "sub"))
        assert code == 2 and "not writable" in stderr and len(stderr.splitlines()) == 1
    else:
        locked = tmp_path / "locked"
        locked.mkdir(mode=0o500)
        code, _, stderr = cli_error("--quick", "--out", str(locked / "sub"))
        assert code == 2 and "not writable" in stderr


@pytest.mark.parametrize("out", ["/proc/nonexistent/x", "/dev/null/x"])
def test_out_that_cannot_be_created(cli_error, out):
    code, _, stderr = cli_error("--quick", "--out", out)
    assert code == 2 and len(stderr.strip().splitlines()) == 1 and out in stderr, stderr


@pytest.mark.e2e
def test_more_workers_than_help_are_capped_in_one_line(repo, tmp_path):
    from curgen.run.backends import usable_cores

    run = replicate(repo, "--quick", "--only", "baseline", "--readings", "literal", "--workers", "64", "--no-figures",
                    "--out", str(tmp_path))
    assert run.returncode == 0, run.stderr
    units = 2  # one reading x two seeds
    capped = min(usable_cores(), units)
    assert f"--workers 64 capped at {capped}" in run.stderr and f"on {capped} worker(s)" in run.stderr


def test_report_write_to_a_bad_path_is_one_line(tmp_path, capsys):
    from curgen.report.cli import main

    for path in ("/nonexistent/paper.md", str(tmp_path)):
        assert main(["--write", path]) == 2
        stderr = capsys.readouterr().err
        assert len(stderr.strip().splitlines()) == 1 and path in stderr, stderr


@pytest.mark.e2e
def test_figures_only_on_damaged_csv(replicate_main, tmp_path, uninterrupted):
    out = tmp_path / "figs"
    shutil.copytree(uninterrupted, out)
    damaged = b"experiment,reading\ninterpolation,literal\n"
    csv_path(out / "results", "interpolation").write_bytes(gzip.compress(damaged))
    code, _, stderr = replicate_main("--figures-only", "--out", str(out))
    assert code == 2 and "interpolation.csv" in stderr and "schema" in stderr
    assert len(stderr.strip().splitlines()) == 1


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.mark.cluster
def test_dask_cluster_gives_the_same_bytes(repo, tmp_path, uninterrupted):
    pytest.importorskip("distributed", reason="the cluster extra is not installed: pip install -e '.[cluster]'")
    port = _free_port()
    address = f"tcp://127.0.0.1:{port}"
    # The scheduler unpickles the task graph and the workers run it: both must import curgen from this checkout.
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(repo), os.environ.get("PYTHONPATH", "")])}
    bindir = os.path.dirname(sys.executable)
    processes = [subprocess.Popen([os.path.join(bindir, "dask"), "scheduler", "--host", "127.0.0.1", "--port",
                                   str(port), "--no-dashboard"], env=env, cwd=repo, stdout=subprocess.DEVNULL,
                                  stderr=subprocess.DEVNULL)]
    try:
        for _ in range(2):
            processes.append(subprocess.Popen([os.path.join(bindir, "dask"), "worker", address, "--nworkers", "1",
                                               "--nthreads", "1", "--no-dashboard", "--host", "127.0.0.1"],
                                              env=env, cwd=repo, stdout=subprocess.DEVNULL,
                                              stderr=subprocess.DEVNULL))
        from distributed import Client

        with Client(address, timeout="60s") as client:
            client.wait_for_workers(2, timeout=120)
        out = tmp_path / "cluster"
        run = replicate(repo, *QUICK_ARGS[:-2], "--cluster", address, "--out", str(out))
        assert run.returncode == 0, run.stderr
        assert f"Dask scheduler {address}" in run.stderr
        assert csv_bytes(out) == csv_bytes(uninterrupted)
    finally:
        for process in reversed(processes):
            process.terminate()
        for process in processes:
            process.wait(timeout=30)


@pytest.mark.cluster
def test_unreachable_cluster(replicate_main, tmp_path, monkeypatch):
    """In this process, with the scheduler's connect timeout cut from its 10 s: the same line and exit code."""
    pytest.importorskip("distributed", reason="the cluster extra is not installed: pip install -e '.[cluster]'")
    from curgen.run import backends

    monkeypatch.setattr(backends, "CONNECT_TIMEOUT", "1s")
    code, _, stderr = replicate_main("--quick", "--only", "baseline", "--no-figures", "--cluster",
                                     f"tcp://127.0.0.1:{_free_port()}", "--out", str(tmp_path))
    assert code == 2 and "cannot reach a Dask scheduler" in stderr
    assert len(stderr.strip().splitlines()) == 2, stderr  # the "running ..." line, then the error


def test_plan_of_the_studies():
    units = plan(QUICK, ["long-run", "sensitivity"])
    assert [u.reading for u in units if u.experiment == "long-run"] == list(QUICK.readings)
    sweep = [u for u in units if u.experiment == "sensitivity"]
    assert [(u.reading, u.seed) for u in sweep] == [("R=0", 0), ("R=10", 0)]
    assert len({unit_key(u, QUICK) for u in sweep}) == 2
    # Natural and random stored as one row of sums per room relation (the tasks at stride 99 have all three), the
    # teacher's episodes one row each.
    assert expected_rows(sweep[0], QUICK) == 2 * 3 + QUICK.interpolation_episodes  # the teacher runs at R = 0
    assert expected_rows(sweep[1], QUICK) == 2 * 3
    assert expected_rows(Unit("long-run", "literal", 0), QUICK) == QUICK.long_episodes
    assert EXPERIMENTS["sensitivity"].seeds(RunConfig()) == range(3)
    assert EXPERIMENTS["long-run"].seeds(RunConfig()) == range(5)
    assert EXPERIMENTS["long-run"].seeds(replace(RunConfig(), seeds=2)) == range(2)
    assert unit_key(Unit("sensitivity", "R=0", 0), replace(QUICK, sensitivity_teacher_rewards=())) != \
        unit_key(sweep[0], QUICK)
