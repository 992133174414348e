"""Where units run: in this process, over local worker processes, or on a Dask distributed cluster. Every
backend calls `compute` on each unit and hands its CSV bytes to ``finish`` in this process, which writes them,
so workers need no shared disk and results never depend on the backend.

A local worker ends with its parent: on Linux the kernel sends it SIGTERM when the parent dies (prctl
PDEATHSIG); elsewhere a watchdog thread notices that it was re-parented. So a parent stopped by SIGKILL, or by
SIGTERM before its handler runs, leaves no worker computing for nobody.
"""

from __future__ import annotations

import contextlib
import ctypes
import multiprocessing
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait

from curgen import teachers
from curgen.config import RunConfig
from curgen.results import ResultsError, conform, stored, to_csv_bytes
from curgen.run.units import Unit, batches, schema_of, unit_key
from curgen.studies.experiments import EXPERIMENTS
from curgen.teachers import lockstep

Finish = Callable[[Unit, bytes], None]


def compute(batch: tuple[Unit, ...], config: RunConfig) -> list[tuple[Unit, bytes]]:
    """CSV bytes of each unit of a batch (`curgen.run.units.batches`; runs in a worker process, local or on a
    cluster): one unit alone, or several side by side (`curgen.teachers.lockstep.run`), which gives the same
    bytes."""
    teachers.resolve(config.policy)  # a user's teacher file is loaded in every worker that runs it
    experiment = EXPERIMENTS[batch[0].experiment]

    def one(unit: Unit):
        return experiment.run(config, unit.reading, unit.seed)

    frames = [one(batch[0])] if len(batch) == 1 else lockstep.run(one, batch)
    columns = stored(schema_of(experiment.name))
    return [(unit, to_csv_bytes(conform(df, columns))) for unit, df in zip(batch, frames, strict=True)]


def run_here(todo: list[Unit], config: RunConfig, finish: Finish) -> None:
    """Run units one after another in this process."""
    keep_freed_memory()
    for batch in batches(todo, config, workers=1):
        for done in compute(batch, config):
            finish(*done)


def _end_with_parent(parent: int) -> None:
    """Worker initializer: ignore Ctrl-C and end when process ``parent`` (the run's, passed in: a worker may
    start after its parent already died) is gone."""
    # Ctrl-C goes to the whole process group; the parent alone decides how to stop.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    if os.getppid() != parent:  # orphaned before this ran
        os._exit(1)
    if sys.platform.startswith("linux"):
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


def keep_freed_memory() -> bool:
    """Ask glibc's malloc to keep the memory a process frees instead of handing it back to the kernel; returns
    whether it could (glibc only).

    Why: by default, a freed block above the (dynamic) mmap threshold is unmapped and the top of a heap above
    the trim threshold is returned, and touching that memory again costs a page fault per 4 KiB. The stacked
    tensors of ten teachers (1-2 MB each, `curgen.teachers.lockstep`) crossed those thresholds on every gradient step:
    a 400-episode interpolation on 2 workers took about fifty times the page faults and ten times the system time
    it takes with these settings."""
    try:
        libc = ctypes.CDLL("libc.so.6")
    except OSError:
        return False
    m_trim_threshold, m_mmap_threshold = -1, -3
    largest_mmap_threshold = 32 << 20  # glibc refuses more on 64-bit systems
    return bool(libc.mallopt(m_mmap_threshold, largest_mmap_threshold) and libc.mallopt(m_trim_threshold, 1 << 30))


def _start_worker(parent: int, started, workers: int) -> None:
    """Worker initializer: `_end_with_parent`, then, when there are no more workers than usable cores, pin
    this worker to a core of its own (the i-th started takes the i-th core). Pinned, the threads of units run
    side by side (`curgen.teachers.lockstep`) stay on one core and keep its caches warm: unpinned, the scheduler moves
    them between cores and a batched gradient step took 45% longer."""
    _end_with_parent(parent)
    keep_freed_memory()
    with started.get_lock():
        index = started.value
        started.value += 1
    cores = sorted(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else []
    if 1 < workers <= len(cores):
        os.sched_setaffinity(0, {cores[index % len(cores)]})


@contextlib.contextmanager
def _signals_held() -> Iterator[None]:
    """Hold SIGINT and SIGTERM until the block ends, then act on the first one that came, with the handler it
    would have met (in the main thread only; elsewhere Python delivers no signals).

    Why: `ProcessPoolExecutor.submit` spawns the workers, writing each its start-up data down a pipe. A
    handler that raises in the middle of that write (replicate.py's SIGTERM handler does) leaves a child
    reading a truncated pickle, and its traceback lands on the user's terminal."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught: list[tuple[int, object]] = []
    held = (signal.SIGINT, signal.SIGTERM)
    previous = {signum: signal.signal(signum, lambda signum, frame: caught.append((signum, frame)))
                for signum in held}
    try:
        yield
    finally:
        for signum, handler in previous.items():
            signal.signal(signum, handler)
        if caught:
            signum, frame = caught[0]
            handler = previous[signum]
            if callable(handler):
                handler(signum, frame)
            elif handler == signal.SIG_DFL:
                signal.raise_signal(signum)


def run_on_pool(todo: list[Unit], config: RunConfig, workers: int, finish: Finish) -> None:
    """Run units over ``workers`` local processes. If anything interrupts (Ctrl-C, SIGTERM turned into an
    exception by the caller, a failing unit), the workers are terminated at once, not after their units."""
    # spawn, not fork: the parent may hold torch's or numba's threads, which a forked child would inherit in
    # an undefined state.
    context = multiprocessing.get_context("spawn")
    before = set(multiprocessing.active_children())
    pool = ProcessPoolExecutor(max_workers=workers, mp_context=context, initializer=_start_worker,
                               initargs=(os.getpid(), context.Value("i", 0), workers))
    try:
        with _signals_held():  # the submissions spawn the workers (_signals_held says why)
            pending: set[Future] = {pool.submit(compute, batch, config)
                                    for batch in batches(todo, config, workers)}
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for future in finished:
                for done in future.result():
                    finish(*done)
    except BaseException:
        for process in set(multiprocessing.active_children()) - before:
            process.terminate()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


CONNECT_TIMEOUT = "10s"
"""How long `run_on_cluster` tries to reach the scheduler before it gives up with one line."""


def run_on_cluster(todo: list[Unit], config: RunConfig, address: str, finish: Finish) -> None:
    """Run units on a Dask distributed cluster; results come back to this process, which writes them."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ResultsError("--cluster needs the cluster extra: pip install -e '.[cluster]'") from None
    try:
        client = Client(address, timeout=CONNECT_TIMEOUT)
    except OSError as error:
        raise ResultsError(f"--cluster {address!r}: cannot reach a Dask scheduler there ({error})") from None
    with client:
        # pure=False: two units are never the same task, and Dask must not cache a result by its arguments.
        workers = max(1, sum(client.nthreads().values()))
        futures = [client.submit(compute, batch, config, pure=False, key=f"curgen-{batch[0].experiment}-"
                                 f"{batch[0].reading}-{batch[0].seed}-{unit_key(batch[0], config)}-{len(batch)}")
                   for batch in batches(todo, config, workers)]
        try:
            for future in as_completed(futures):
                for done in future.result():
                    finish(*done)
        except BaseException:
            client.cancel(futures)
            raise


def usable_cores() -> int:
    """The cores this process may use."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
