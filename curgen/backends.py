"""Where units run: in this process, over local worker processes, or on a Dask distributed cluster. Every
backend calls `compute` on each unit and hands its CSV bytes to ``finish`` in this process, which writes them,
so workers need no shared disk and results never depend on the backend.

A local worker ends with its parent: on Linux the kernel sends it SIGTERM when the parent dies (prctl
PDEATHSIG); elsewhere a watchdog thread notices that it was re-parented. So a parent stopped by SIGKILL, or by
SIGTERM before its handler runs, leaves no worker computing for nobody.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

from curgen.config import RunConfig
from curgen.results import ResultsError, to_csv_bytes
from curgen.units import Unit, schema_of, unit_key

Finish = Callable[[Unit, bytes], None]


def compute(unit: Unit, config: RunConfig) -> tuple[Unit, bytes]:
    """CSV bytes of one unit (runs in a worker process, local or on a cluster)."""
    from curgen import teachers
    from curgen.experiments import EXPERIMENTS
    from curgen.results import conform, stored

    teachers.resolve(config.policy)  # a user's teacher file is loaded in every worker that runs it
    df = EXPERIMENTS[unit.experiment].run(config, unit.reading, unit.seed)
    return unit, to_csv_bytes(conform(df, stored(schema_of(unit.experiment))))


def run_here(todo: list[Unit], config: RunConfig, finish: Finish) -> None:
    """Run units one after another in this process."""
    for unit in todo:
        finish(*compute(unit, config))


def _end_with_parent(parent: int) -> None:
    """Worker initializer: ignore Ctrl-C and end when process ``parent`` (the run's, passed in: a worker may
    start after its parent already died) is gone."""
    # Ctrl-C goes to the whole process group; the parent alone decides how to stop.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if os.getppid() != parent:  # orphaned before this ran
        os._exit(1)
    if sys.platform.startswith("linux"):
        import ctypes

        pr_set_pdeathsig = 1
        ctypes.CDLL(None, use_errno=True).prctl(pr_set_pdeathsig, signal.SIGTERM)
        if os.getppid() != parent:  # the parent died before prctl took effect
            os._exit(1)
        return

    def watch() -> None:
        while os.getppid() == parent:
            threading.Event().wait(1.0)
        os._exit(1)

    threading.Thread(target=watch, daemon=True).start()


def run_on_pool(todo: list[Unit], config: RunConfig, workers: int, finish: Finish) -> None:
    """Run units over ``workers`` local processes. If anything interrupts (Ctrl-C, SIGTERM turned into an
    exception by the caller, a failing unit), the workers are terminated at once, not after their units."""
    # spawn, not fork: the parent may hold torch's or numba's threads, which a forked child would inherit in
    # an undefined state.
    context = multiprocessing.get_context("spawn")
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_end_with_parent,
                               initargs=(os.getpid(),))
    try:
        pending: set[Future] = {pool.submit(compute, unit, config) for unit in todo}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                finish(*future.result())
    except BaseException:
        for process in set(multiprocessing.active_children()) - before:
            process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def run_on_cluster(todo: list[Unit], config: RunConfig, address: str, finish: Finish) -> None:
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


def usable_cores() -> int:
    """The cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
