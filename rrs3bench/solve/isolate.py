"""Run solvers in worker processes: a batch of cases per worker, a wall-clock timeout per case.

A backend that raises, hangs, or takes its process down (even with a hard abort) becomes a run
with status error or timeout and a message; the remaining cases of the batch go to a new worker.
Workers point their file descriptors 1 and 2 at files, so banners (phcpy prints one straight to
fd 1) never reach the toolkit's stdout; the tail of what they printed goes into failed runs.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Callable, Iterable
from dataclasses import asdict, dataclass, field
from multiprocessing.connection import Connection
from pathlib import Path
from typing import Any

from ..model.case import Case
from ..store.result import Run
from ..store.status import RunStatus

DEFAULT_TIMEOUT = 300.0
START_TIMEOUT = 120.0      # a worker's start (interpreter, numpy, SymPy, the backend's import)
TAIL = 1500


@dataclass
class Job:
    """One case for one solver: what a worker needs, all picklable."""

    case_data: dict[str, Any]
    case_file: str
    sha256: str | None
    label: str
    options: dict[str, Any] = field(default_factory=dict)
    seed: int = 1
    timeout: float = DEFAULT_TIMEOUT

    @classmethod
    def of(cls, case: Case, label: str, options: dict[str, Any] | None = None, seed: int = 1,
           timeout: float = DEFAULT_TIMEOUT) -> Job:
        return cls(case.data, case.file, case.sha256, label, dict(options or {}), seed, timeout)


# ----------------------------------------------------------------------------- the parent side

def _tail(path: str) -> str:
    try:
        with open(path, "rb") as fh:
            fh.seek(max(0, os.path.getsize(path) - TAIL))
            return fh.read().decode("utf-8", "replace")
    except OSError:
        return ""


def _death(code: int | None) -> str:
    if code is None:
        return "worker process ended"
    if code < 0:
        try:
            return f"worker process killed by {signal.Signals(-code).name}"
        except ValueError:
            return f"worker process killed by signal {-code}"
    return f"worker process exited with status {code}"


class Worker:
    """A worker process and a socket to it: forked by this process's zygote (zygote.py, the
    imports every worker needs done once), else `python -m rrs3bench.solve.worker`.

    A plain subprocess rather than multiprocessing's spawn, which would re-run the caller's main
    script in the worker."""

    def __init__(self, solver_name: str, tmpdir: str, index: int) -> None:
        from .zygote import zygote

        self.out = str(Path(tmpdir) / f"out{index}.txt")
        self.err = str(Path(tmpdir) / f"err{index}.txt")
        mine, theirs = socket.socketpair()
        z = zygote()
        forked = z.fork(solver_name, theirs.fileno(), self.out, self.err, START_TIMEOUT) if z \
            else None
        self.proc: Any = forked if forked is not None else self._spawn(solver_name, theirs)
        theirs.close()
        self.conn = Connection(mine.detach())
        self.version: str | None = None

    def _spawn(self, solver_name: str, theirs: socket.socket) -> subprocess.Popen:
        from .zygote import worker_environ

        with open(self.out, "wb") as out, open(self.err, "wb") as err:
            return subprocess.Popen(
                [sys.executable, "-m", "rrs3bench.solve.worker", solver_name, str(theirs.fileno())],
                stdin=subprocess.DEVNULL, stdout=out, stderr=err, pass_fds=(theirs.fileno(),),
                env=worker_environ(), start_new_session=True)

    def is_alive(self) -> bool:
        return self.proc.poll() is None

    def wait(self, deadline: float, cancel: threading.Event | None = None) -> tuple[str, Any]:
        """('msg', payload) | ('died', why) | ('timeout', None); KeyboardInterrupt when `cancel`
        is set (the caller's Ctrl-C, seen from another thread)."""
        while True:
            if cancel is not None and cancel.is_set():
                raise KeyboardInterrupt
            try:
                if self.conn.poll(0.02):
                    return "msg", self.conn.recv()
            except (EOFError, OSError):
                return "died", _death(self.proc.wait(5))
            if not self.is_alive():
                try:
                    if self.conn.poll(0):
                        return "msg", self.conn.recv()
                except (EOFError, OSError):
                    pass
                return "died", _death(self.proc.returncode)
            if time.monotonic() > deadline:
                return "timeout", None

    def stderr_tail(self) -> str:
        return _tail(self.err).strip()

    def kill(self) -> None:
        if self.is_alive():
            try:
                os.killpg(self.proc.pid, signal.SIGKILL)   # the worker and anything it started
            except ProcessLookupError:
                pass
        try:
            self.proc.wait(5)
        except subprocess.TimeoutExpired:
            pass
        self.conn.close()

    def stop(self) -> None:
        try:
            self.conn.send(None)
            self.proc.wait(5)
        except (OSError, subprocess.TimeoutExpired):
            pass
        self.kill()


def run_batch(solver_name: str, jobs: Iterable[Job],
              on_done: Callable[[Run], None] | None = None,
              cancel: threading.Event | None = None,
              on_start: Callable[[int], None] | None = None) -> list[Run]:
    """Solve every job with one solver, through as few workers as failures allow. `cancel`
    set (from another thread) kills the worker and raises KeyboardInterrupt here; on_start(k)
    is called as job k goes to its worker."""
    from .registry import get

    jobs = list(jobs)
    entry = get(solver_name)
    runs: list[Run] = []

    def emit(run: Run) -> None:
        runs.append(run)
        if on_done:
            on_done(run)

    why = f"unknown solver {solver_name!r}" if entry is None else entry.availability()
    if why is not None:
        for j in jobs:
            emit(Run(solver_name, j.label, RunStatus.UNAVAILABLE, why, j.seed, j.options))
        return runs
    fresh = entry.cls.fresh_worker_per_solve
    worker: Worker | None = None
    with tempfile.TemporaryDirectory(prefix="rrs3bench-") as tmp:
        try:
            for k, job in enumerate(jobs):
                t0 = time.monotonic()
                if worker is None:
                    worker = Worker(solver_name, tmp, k)
                    kind, payload = worker.wait(t0 + START_TIMEOUT, cancel)
                    if kind != "msg":
                        why = "did not start in time" if kind == "timeout" else payload
                        emit(Run(solver_name, job.label, RunStatus.ERROR,
                                 f"worker failed to start: {why}; {worker.stderr_tail()[-300:]}",
                                 job.seed, job.options, wall_s=time.monotonic() - t0))
                        worker.kill()
                        worker = None
                        continue
                    worker.version = payload[1]
                if on_start:
                    on_start(k)
                worker.conn.send(asdict(job))
                kind, payload = worker.wait(time.monotonic() + job.timeout, cancel)
                wall = time.monotonic() - t0
                if kind == "msg":
                    run = Run.from_json(payload[1])
                    run.wall_s = wall
                    emit(run)
                    if fresh:
                        worker.stop()
                        worker = None
                    continue
                if kind == "timeout":
                    msg = f"timed out after {job.timeout:g} s (worker killed)"
                    status = RunStatus.TIMEOUT
                else:
                    tail = worker.stderr_tail().splitlines()
                    msg = payload + (f"; last output: {tail[-1][:300]}" if tail else "")
                    status = RunStatus.ERROR
                worker.kill()
                emit(Run(solver_name, job.label, status, msg, job.seed, job.options,
                         worker.version, wall_s=wall))
                worker = None
        except BaseException:      # Ctrl-C or a failing callback: no wait for a busy worker
            if worker is not None:
                worker.kill()
                worker = None
            raise
        finally:
            if worker is not None:
                worker.stop()
    return runs
