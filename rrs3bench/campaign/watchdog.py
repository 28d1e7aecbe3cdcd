"""A time limit for work done inside a Dask worker (batched and in_process modes).

Dask runs a task in a thread of its worker, where signals (SIGALRM) cannot reach, so the work
runs in a helper thread and the task's thread waits for it with a deadline. Past the deadline
the helper gets an asynchronous `Overtime` exception (PyThreadState_SetAsyncExc), which stops
Python code at its next bytecode; the caller returns `timeout` either way, after a short grace
period. A helper blocked inside one C call (a sleep, a native library that never returns) cannot
be stopped that way: it is left behind as a daemon thread and the campaign goes on — isolated
mode, which kills a process, is the mode for solvers that hang in native code.
"""

from __future__ import annotations

import ctypes
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

#: Seconds the caller waits, after the deadline, for an interrupted helper to stop.
GRACE_S = 1.0


class Overtime(BaseException):
    """Raised inside a helper thread past its deadline (a BaseException, so that a solver's
    `except Exception` does not swallow it)."""


@dataclass
class Outcome:
    status: str                     # ok | error | timeout
    value: Any = None
    error: BaseException | None = None
    stuck: bool = False             # timeout, and the helper did not stop within the grace


def call_with_timeout(fn: Callable[[], Any], timeout: float,
                      grace: float = GRACE_S) -> Outcome:
    """Run fn() in a helper thread; its Outcome within `timeout` seconds (plus, when it has to
    be interrupted, a grace period of at most `grace` and at most `timeout`)."""
    box: dict[str, Any] = {}

    def target() -> None:
        try:
            box["value"] = fn()
        except Overtime:
            box["overtime"] = True
        except BaseException as exc:        # handed to the caller
            box["error"] = exc

    th = threading.Thread(target=target, name="rrs3bench-timed", daemon=True)
    t0 = time.monotonic()
    th.start()
    th.join(timeout)
    if th.is_alive():
        _interrupt(th)
        th.join(min(grace, timeout))
        return Outcome("timeout", stuck=th.is_alive())
    if time.monotonic() - t0 > timeout:
        # done, but after its deadline (a thread can finish its work before the caller gets
        # the GIL back to look at the clock): late is a timeout, as in isolated mode
        return Outcome("timeout")
    if "error" in box:
        return Outcome("error", error=box["error"])
    if box.get("overtime"):
        return Outcome("timeout")
    return Outcome("ok", box.get("value"))


def _interrupt(th: threading.Thread) -> None:
    """Raise Overtime in thread th at its next bytecode."""
    ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(th.ident),
                                               ctypes.py_object(Overtime))
