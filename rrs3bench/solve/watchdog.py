"""A time limit for work done in this process: a solver's solve_batch and the campaign's
in_process mode, inside a Dask worker.

Dask runs a task in a thread of its worker, where signals (SIGALRM) cannot reach, so the work
runs in a helper thread and the task's thread waits for it with a deadline. Past the deadline
the helper gets an asynchronous `Overtime` exception (PyThreadState_SetAsyncExc), which stops
Python code at its next bytecode; the caller returns `timeout` either way, after a short grace
period. A helper blocked inside one C call (a sleep, a native library that never returns) cannot
be stopped that way: it is abandoned as a daemon thread and the campaign goes on — isolated
mode, which kills a process, is the mode for solvers that hang in native code.

One helper thread is kept and reused (a new thread per call would make glibc hand out new
malloc arenas, and the worker's memory would grow with the campaign); a new one replaces a
helper that is abandoned.
"""

from __future__ import annotations

import ctypes
import queue
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..store.status import RunStatus

#: Seconds the caller waits, after the deadline, for an interrupted helper to stop.
GRACE_S = 1.0


class Overtime(BaseException):
    """Raised inside a helper thread past its deadline (a BaseException, so that a solver's
    `except Exception` does not swallow it)."""


@dataclass
class Outcome:
    status: RunStatus               # OK | ERROR | TIMEOUT
    value: Any = None
    error: BaseException | None = None
    stuck: bool = False             # timeout, and the helper did not stop within the grace


@dataclass
class _Job:
    fn: Callable[[], Any]
    done: threading.Event = field(default_factory=threading.Event)
    result: dict[str, Any] = field(default_factory=dict)


class _Helper:
    """A daemon thread that runs jobs one at a time."""

    def __init__(self) -> None:
        self.jobs: queue.SimpleQueue[_Job] = queue.SimpleQueue()
        self.thread = threading.Thread(target=self._run, name="rrs3bench-timed", daemon=True)
        self.thread.start()

    def _run(self) -> None:
        while True:
            try:
                job = self.jobs.get()
                try:
                    job.result["value"] = job.fn()
                except Overtime:
                    job.result["overtime"] = True
                except BaseException as exc:        # handed to the caller
                    job.result["error"] = exc
                finally:
                    job.done.set()
            except Overtime:        # an interruption that came after its job had finished
                continue


_HELPER: list[_Helper] = []
_LOCK = threading.Lock()


def _helper() -> _Helper:
    with _LOCK:
        if not _HELPER:
            _HELPER.append(_Helper())
        return _HELPER[0]


def call_with_timeout(fn: Callable[[], Any], timeout: float,
                      grace: float = GRACE_S) -> Outcome:
    """Run fn() in the helper thread; its Outcome within `timeout` seconds (plus, when it has
    to be interrupted, a grace period of at most `grace` and at most `timeout`). A result that
    arrives after the deadline is a timeout too, as in isolated mode."""
    helper = _helper()
    job = _Job(fn)
    t0 = time.monotonic()
    helper.jobs.put(job)
    if not job.done.wait(timeout):
        _interrupt(helper.thread)
        if not job.done.wait(min(grace, timeout)):
            with _LOCK:             # abandon it: the next call gets a new helper
                if _HELPER and _HELPER[0] is helper:
                    _HELPER.clear()
            return Outcome(RunStatus.TIMEOUT, stuck=True)
        _clear(helper.thread)       # not raised yet: it must not hit the next job
        return Outcome(RunStatus.TIMEOUT)
    if time.monotonic() - t0 > timeout:
        return Outcome(RunStatus.TIMEOUT)
    if "error" in job.result:
        return Outcome(RunStatus.ERROR, error=job.result["error"])
    if job.result.get("overtime"):
        return Outcome(RunStatus.TIMEOUT)
    return Outcome(RunStatus.OK, job.result.get("value"))


def _clear(th: threading.Thread) -> None:
    """Withdraw an Overtime not raised yet in thread th."""
    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(th.ident), None)


def _interrupt(th: threading.Thread) -> None:
    """Raise Overtime in thread th at its next bytecode."""
    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(th.ident),
                                               ctypes.py_object(Overtime))
