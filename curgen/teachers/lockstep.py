"""Several seeds of one experiment in one process, side by side, their teachers' network arithmetic batched.

`run(fn, items)` calls ``fn(item)`` for every item (a unit: reading and seed) in a thread of its own and returns
the results in order. Code inside is the ordinary experiment code: a teacher that can be batched (the DQN,
`curgen.teachers.stacked`) sees `current()` and becomes one slot of a stack it shares with the same teacher of
the other threads. What it would compute alone (a greedy action, a gradient step) it hands to `Hub.serve` as a
request and waits; when every thread is waiting, the last one to arrive serves every pending request, one
batched call per (stack, kind) for each run of consecutive slots, and wakes the others.

Why threads: the experiments are plain sequential code (`run_frozen` freezes a teacher half way, `run_ablation`
builds six in turn); a thread per seed keeps them so. The student's kernel releases the GIL (numba's
``nogil``), so two threads' students may train at the same moment; that cannot change a result: each student
owns its Q-table, and numba's generator keeps its state per thread and is seeded inside the kernel at every
training. The worker process is pinned to one core, so its threads share that core. A request is served only
when all threads wait, in slot order, so nothing here depends on thread timing.

Why the results cannot depend on who else is in the batch: a request's result is, bit for bit, what its teacher
would compute alone (the stack's contract, tests/test_lockstep.py), and a thread's requests are served in the
order it makes them. Which other requests share a round changes only the speed.
"""

from __future__ import annotations

import threading
from collections.abc import Callable, Hashable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol, TypeVar

Item = TypeVar("Item")
Result = TypeVar("Result")

_local = threading.local()


class Server(Protocol):
    """What serves requests: a stack of teachers."""

    def serve(self, kind: Hashable, requests: list[Request]) -> None:
        """Set ``result`` of every request, all of one kind, slots consecutive and ascending."""
        ...


@dataclass(eq=False)
class Request:
    """One thread's request: its slot in the server's stack, what it hands over, and what it gets back."""

    server: Server
    kind: Hashable
    slot: int
    payload: Any
    result: Any = None
    done: bool = False


@dataclass(eq=False)
class Hub:
    """Where the threads of one `run` meet: ``size`` threads, slot i for the i-th item."""

    size: int
    _cond: threading.Condition = field(default_factory=threading.Condition)
    _running: int = 0
    _pending: list[Request] = field(default_factory=list)
    _stacks: dict = field(default_factory=dict)
    _error: BaseException | None = None

    def stack(self, key: Hashable, build: Callable[[], Any]) -> Any:
        """The stack under ``key``, built by ``build()`` the first time a thread asks for it."""
        with self._cond:
            if key not in self._stacks:
                self._stacks[key] = build()
            return self._stacks[key]

    def serve(self, server: Server, kind: Hashable, slot: int, payload: Any) -> Any:
        """Hand a request over and wait until it is served; returns its result."""
        request = Request(server, kind, slot, payload)
        with self._cond:
            self._pending.append(request)
            self._running -= 1
            self._serve_if_all_wait()
            while not request.done:
                self._cond.wait()
                if self._error is not None and not request.done:
                    raise RuntimeError("another thread's request failed") from self._error
        return request.result

    def _enter(self) -> None:
        with self._cond:
            self._running += 1

    def _leave(self) -> None:
        with self._cond:
            self._running -= 1
            self._serve_if_all_wait()

    def _serve_if_all_wait(self) -> None:
        """With the lock held: if no thread is running, serve every pending request and wake everyone."""
        if self._running > 0 or not self._pending:
            return
        pending, self._pending = self._pending, []
        groups: dict[tuple[int, Hashable], list[Request]] = {}
        for request in pending:
            groups.setdefault((id(request.server), request.kind), []).append(request)
        try:
            for (_, kind), requests in groups.items():
                requests.sort(key=lambda r: r.slot)
                for run in _consecutive(requests):
                    run[0].server.serve(kind, run)
                    for request in run:
                        request.done = True
        except BaseException as error:
            self._error = error
            raise
        finally:
            self._running += len(pending)  # every waiter wakes: served, or to raise
            self._cond.notify_all()


def _consecutive(requests: list[Request]) -> list[list[Request]]:
    """Requests sorted by slot, cut where a slot is skipped (a stack serves a contiguous range at a time)."""
    runs = [[requests[0]]]
    for request in requests[1:]:
        if request.slot == runs[-1][-1].slot + 1:
            runs[-1].append(request)
        else:
            runs.append([request])
    return runs


def current() -> tuple[Hub, int] | None:
    """(hub, slot) of the calling thread inside `run`, or None outside one."""
    hub = getattr(_local, "hub", None)
    return None if hub is None else (hub, _local.slot)


def occurrence(key: Hashable) -> int:
    """How many times the calling thread asked with ``key`` before: the k-th teacher of a kind a thread builds
    shares a stack with the k-th of every other thread."""
    counts = _local.counts
    counts[key] = counts.get(key, -1) + 1
    return counts[key]


def run(fn: Callable[[Item], Result], items: Sequence[Item]) -> list[Result]:
    """``[fn(item) for item in items]``, each call in its own thread meeting the others at a `Hub`. The first
    exception (in item order) is raised once every thread has ended."""
    hub = Hub(len(items))
    results: list[Any] = [None] * len(items)
    errors: list[BaseException | None] = [None] * len(items)

    def work(slot: int, item: Item) -> None:
        _local.hub, _local.slot, _local.counts = hub, slot, {}
        try:
            results[slot] = fn(item)
        except BaseException as error:
            errors[slot] = error
        finally:
            try:
                hub._leave()  # may serve the others' last requests
            except BaseException as error:
                errors[slot] = errors[slot] or error

    threads = [threading.Thread(target=work, args=(slot, item), daemon=True) for slot, item in enumerate(items)]
    for _ in threads:
        hub._enter()  # all counted as running before any starts, so none is served alone by mistake
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join()
    for error in errors:
        if error is not None:
            raise error
    return results
