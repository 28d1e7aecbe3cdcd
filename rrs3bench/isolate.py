"""Run solvers in worker processes: a batch of cases per worker, a wall-clock timeout per case.

A backend that raises, hangs, or takes its process down (even with a hard abort) becomes a run
with status error or timeout and a message; the remaining cases of the batch go to a new worker.
Workers point their file descriptors 1 and 2 at files, so banners (phcpy prints one straight to
fd 1) never reach the toolkit's stdout; the tail of what they printed goes into failed runs.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import tempfile
import time
import traceback
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .case import Case
from .result import Run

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


# ----------------------------------------------------------------------------- the worker side

def _worker(conn: Any, solver_name: str, out_path: str, err_path: str) -> None:
    """Worker process main: load the solver, then solve jobs until told to stop."""
    for fd, path in ((1, out_path), (2, err_path)):
        f = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND)
        os.dup2(f, fd)
        os.close(f)
    from .registry import get

    entry = get(solver_name)
    solver = entry.cls()
    try:
        version = solver.version()
    except Exception as exc:
        version = f"unknown ({type(exc).__name__})"
    conn.send(("ready", version))
    while True:
        job = conn.recv()
        if job is None:
            return
        conn.send(("done", _solve_one(solver, solver_name, version, job, out_path)))


def _solve_one(solver: Any, name: str, version: str | None, job: Job, out_path: str
               ) -> dict[str, Any]:
    from .case import case_from_data
    from .finalize import finalize
    from .problem import build_system
    from .solver import NotApplicable

    base = dict(solver=name, label=job.label, seed=job.seed, options=job.options, version=version)
    out_mark = os.path.getsize(out_path)
    try:
        case = case_from_data(job.case_data, job.case_file, job.sha256)
        t_setup = time.perf_counter()
        system = build_system(case)
        setup_s = time.perf_counter() - t_setup
        t0 = time.perf_counter()
        out = solver.solve(system, case, dict(job.options), job.seed)
        time_s = time.perf_counter() - t0
        sols, dups, removed = finalize(system, case, out.solutions)
        info = dict(out.info)
        info["setup_s"] = setup_s
        run = Run(status="ok", message=out.message, time_s=time_s,
                  paths=out.paths.to_json() if out.paths else None, solutions=sols,
                  seed_note=out.seed_note, duplicates=dups, removed=out.removed + removed,
                  info=info, **base)
        if out.seed is None:
            run.seed = None
    except NotApplicable as exc:
        run = Run(status="not_applicable", message=str(exc), **base)
    except Exception as exc:
        tb = traceback.format_exc(limit=8)
        run = Run(status="error", message=f"{type(exc).__name__}: {exc}",
                  info={"traceback": tb, "output": _tail(out_path, out_mark)}, **base)
    return run.to_json()


# ----------------------------------------------------------------------------- the parent side

def _tail(path: str, start: int = 0) -> str:
    try:
        with open(path, "rb") as fh:
            fh.seek(max(start, os.path.getsize(path) - TAIL))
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


class _Worker:
    def __init__(self, solver_name: str, tmpdir: str, index: int) -> None:
        ctx = mp.get_context("spawn")
        self.out = str(Path(tmpdir) / f"out{index}.txt")
        self.err = str(Path(tmpdir) / f"err{index}.txt")
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker, args=(child, solver_name, self.out, self.err),
                                daemon=True)
        self.proc.start()
        child.close()
        self.version: str | None = None

    def wait(self, deadline: float) -> tuple[str, Any]:
        """('msg', payload) | ('died', why) | ('timeout', None)."""
        while True:
            try:
                if self.conn.poll(0.02):
                    return "msg", self.conn.recv()
            except (EOFError, OSError):
                self.proc.join(5)
                return "died", _death(self.proc.exitcode)
            if not self.proc.is_alive():
                try:
                    if self.conn.poll(0):
                        return "msg", self.conn.recv()
                except (EOFError, OSError):
                    pass
                return "died", _death(self.proc.exitcode)
            if time.monotonic() > deadline:
                return "timeout", None

    def stderr_tail(self) -> str:
        return _tail(self.err).strip()

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(5)
        self.conn.close()

    def stop(self) -> None:
        try:
            self.conn.send(None)
            self.proc.join(5)
        except (OSError, BrokenPipeError):
            pass
        self.kill()


def run_batch(solver_name: str, jobs: Iterable[Job],
              on_done: Callable[[Run], None] | None = None) -> list[Run]:
    """Solve every job with one solver, through as few workers as failures allow."""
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
            emit(Run(solver_name, j.label, "unavailable", why, j.seed, j.options))
        return runs
    fresh = entry.cls.fresh_worker_per_solve
    worker: _Worker | None = None
    with tempfile.TemporaryDirectory(prefix="rrs3bench-") as tmp:
        try:
            for k, job in enumerate(jobs):
                t0 = time.monotonic()
                if worker is None:
                    worker = _Worker(solver_name, tmp, k)
                    kind, payload = worker.wait(t0 + START_TIMEOUT)
                    if kind != "msg":
                        why = "did not start in time" if kind == "timeout" else payload
                        emit(Run(solver_name, job.label, "error",
                                 f"worker failed to start: {why}; {worker.stderr_tail()[-300:]}",
                                 job.seed, job.options, wall_s=time.monotonic() - t0))
                        worker.kill()
                        worker = None
                        continue
                    worker.version = payload[1]
                worker.conn.send(job)
                kind, payload = worker.wait(time.monotonic() + job.timeout)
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
                    status = "timeout"
                else:
                    tail = worker.stderr_tail().splitlines()
                    msg = payload + (f"; last output: {tail[-1][:300]}" if tail else "")
                    status = "error"
                worker.kill()
                emit(Run(solver_name, job.label, status, msg, job.seed, job.options,
                         worker.version, wall_s=wall))
                worker = None
        finally:
            if worker is not None:
                worker.stop()
    return runs
