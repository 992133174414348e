"""Shared fixtures."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
if "PYTEST_XDIST_WORKER" in os.environ:
    # Each of the suite's workers computes on one thread, as each worker of a run does: one worker a core, each
    # with a thread pool of every core, would contend for the cores (12% of the torch-heavy tests' time on 2).
    # Set before torch or NumPy is imported, and inherited by the runs the tests start.
    os.environ.setdefault("OMP_NUM_THREADS", "1")
sys.path.insert(0, str(REPO))  # replicate.py and figures/ import from the checkout even when not installed


def pytest_sessionstart(session):
    """Under pytest-xdist, before any worker starts, numba's cache is filled (`tests.compile_kernels`), its two
    parts side by side: in a fresh clone each worker and each run a test starts would otherwise compile the same
    kernels (about 20 s of CPU a process). Once the cache is full this takes the two interpreters' start, about
    3 s. A part that fails is named here; the tests that use its kernels then show why."""
    if "PYTEST_XDIST_WORKER" in os.environ or not getattr(session.config.option, "numprocesses", None):
        return
    env = {**os.environ, "OMP_NUM_THREADS": "1"}
    parts = {part: subprocess.Popen([sys.executable, "-m", "tests.compile_kernels", part], cwd=REPO, env=env,
                                    stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
             for part in ("fixed-order", "others")}
    for part, process in parts.items():
        _, stderr = process.communicate()
        if process.returncode:
            last = stderr.strip().splitlines()[-1] if stderr.strip() else f"exit {process.returncode}"
            sys.stderr.write(f"tests/compile_kernels.py {part}: {last}\n")


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(autouse=True)
def _registry_as_built():
    """Each test ends with curgen.teachers.REGISTRY holding its built-in teachers alone: resolving a user's
    FILE.py:FACTORY adds that factory for the rest of the process (what a run's units need), and a later test on
    the same worker, such as the one that every teacher of the registry has its colour, must not see it."""
    yield
    module = sys.modules.get("curgen.teachers")
    if module is not None:
        for name in set(module.REGISTRY) - module._BUILT_IN:
            del module.REGISTRY[name]


def replicate(repo: Path, *args: str, timeout: float = 300) -> subprocess.CompletedProcess:
    """Run replicate.py as a user would, in a fresh interpreter, capturing its output."""
    return subprocess.run([sys.executable, str(repo / "replicate.py"), *args], capture_output=True, text=True,
                          cwd=repo, timeout=timeout)


@pytest.fixture
def cli_error(repo, capsys):
    """replicate.py's flags parsed in this process, for the tests of bad input: ``cli_error(*args)`` returns the
    exit code and what was written to stdout and stderr. A fresh interpreter costs about two seconds a case; the
    process's own path, one line and exit 2 without a traceback, is kept by tests/test_cli.py's subprocess
    case."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("replicate_cli", repo / "replicate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)

    def run(*args: str) -> tuple[int, str, str]:
        with pytest.raises(SystemExit) as exit:
            module.parse_args(list(args))
        out, err = capsys.readouterr()
        return exit.value.code, out, err

    return run


@pytest.fixture
def replicate_main(repo, capsys):
    """replicate.py's ``main`` run in this process, for runs that stop before computing (a missing or damaged
    CSV): ``replicate_main(*args)`` returns the exit code and what was written to stdout and stderr. The SIGTERM
    handler ``main`` installs is put back afterwards."""
    import importlib.util
    import signal

    spec = importlib.util.spec_from_file_location("replicate_main", repo / "replicate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    handler = signal.getsignal(signal.SIGTERM)

    def run(*args: str) -> tuple[int, str, str]:
        try:
            code = module.main(list(args))
        finally:
            signal.signal(signal.SIGTERM, handler)
        out, err = capsys.readouterr()
        return code, out, err

    return run


def shared_run(tmp_path_factory, name: str, *args: str) -> tuple[Path, float]:
    """(--out folder, seconds) of one `python replicate.py *args --out FOLDER` run made once for the whole
    session: under pytest-xdist the first worker to ask runs it while the others wait on a lock, then all read
    the same folder (a run's CSVs take tens of seconds to compute, twice over with two workers otherwise). A
    test that writes into it works on a copy."""
    import fcntl
    import time

    root = tmp_path_factory.getbasetemp()
    if "PYTEST_XDIST_WORKER" in os.environ:
        root = root.parent  # the workers' temp folders share this parent
    out, done = root / name, root / f"{name}.seconds"
    with open(root / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not done.exists():
            began = time.perf_counter()
            run = replicate(REPO, *args, "--out", str(out))
            assert run.returncode == 0, run.stderr
            (root / f"{name}.stderr").write_text(run.stderr)
            done.write_text(f"{time.perf_counter() - began}\n")
    return out, float(done.read_text())


@pytest.fixture(scope="session")
def quick_run(tmp_path_factory) -> tuple[Path, float]:
    """(--out folder, seconds) of one `python replicate.py --quick --workers 2` run, shared by the tests that read
    a quick run's CSVs and figures (`shared_run`)."""
    return shared_run(tmp_path_factory, "quick", "--quick", "--workers", "2")


@pytest.fixture(scope="session")
def quick_run_log(quick_run) -> str:
    """What `quick_run`'s run wrote to stderr."""
    return (quick_run[0].parent / "quick.stderr").read_text()


@pytest.fixture(scope="session")
def quick_run_one_worker(tmp_path_factory) -> Path:
    """--out folder of `python replicate.py --quick --workers 1 --no-figures`, for the tests that compare bytes
    across worker counts (`shared_run`)."""
    return shared_run(tmp_path_factory, "quick-1", "--quick", "--workers", "1", "--no-figures")[0]


@pytest.fixture
def one_thread():
    """Torch on one thread, as each worker of a run is (and as the golden values were made)."""
    import torch

    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
