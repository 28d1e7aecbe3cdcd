"""Worker process main: `python -m rrs3bench.solve.worker SOLVER FD`.

Loads one solver, says it is ready (with the solver's version), then solves jobs received over the
socket FD until told to stop. Its stdout and stderr are files the parent chose (isolate.py), so a
backend's banner never reaches the toolkit's output.
"""

from __future__ import annotations

import os
import sys
import time
import traceback
from multiprocessing.connection import Connection
from typing import Any

from ..store.result import Run
from ..store.status import RunStatus


def main(solver_name: str, fd: int) -> None:
    conn = Connection(fd)
    from .registry import get

    entry = get(solver_name)
    solver = entry.cls()
    try:
        version = solver.version()
    except Exception as exc:
        version = f"unknown ({type(exc).__name__})"
    conn.send(("ready", version))
    warm: float | None = None        # seconds of solver.warm_up(), on the first job only
    while True:
        job = conn.recv()
        if job is None:
            return
        if warm is None:
            warm = _warm_up(solver)
            conn.send(("done", _solve_one(solver, solver_name, version, job, warm)))
        else:
            conn.send(("done", _solve_one(solver, solver_name, version, job)))


def _warm_up(solver: Any) -> float:
    """Run the solver's one-time warm-up; an exception here resurfaces in the first solve."""
    t0 = time.perf_counter()
    try:
        solver.warm_up()
    except Exception:       # noqa: BLE001 - the solve that follows reports the real error
        pass
    return time.perf_counter() - t0


def _solve_one(solver: Any, name: str, version: str | None, job: dict[str, Any],
               warm_up_s: float | None = None) -> dict[str, Any]:
    """One job (an isolate.Job as a dict) to a Run as JSON; exceptions become status error.
    `warm_up_s`: the worker's warm-up before this (first) job, counted in `info.setup_s`."""
    from ..model.case import case_from_data
    from ..model.conditioning import Frame
    from ..model.problem import build_system
    from .finalize import finalize
    from .solver import NotApplicable

    base = dict(solver=name, label=job["label"], seed=job["seed"], options=job["options"],
                version=version)
    sys.stdout.flush()
    out_mark = os.lseek(1, 0, os.SEEK_CUR) if os.path.isfile("/proc/self/fd/1") else 0
    try:
        case = case_from_data(job["case_data"], job["case_file"], job["sha256"])
        t_setup = time.perf_counter()
        frame = Frame.of(case)        # the solver sees the case in its local frame
        system = build_system(frame.local_case)
        setup_s = time.perf_counter() - t_setup
        t0 = time.perf_counter()
        out = solver.solve(system, frame.local_case, dict(job["options"]), job["seed"])
        time_s = time.perf_counter() - t0
        sols, dups, removed = finalize(system, frame, out.solutions)
        info = dict(out.info)
        info["setup_s"] = setup_s + (warm_up_s or 0.0)
        if warm_up_s is not None:
            info["warm_up_s"] = warm_up_s
        run = Run(status=RunStatus.OK, message=out.message, time_s=time_s,
                  paths=out.paths.to_json() if out.paths else None, solutions=sols,
                  seed_note=out.seed_note, duplicates=dups, removed=out.removed + removed,
                  info=info, univariate_degree=out.univariate_degree, **base)
        if out.seed is None:
            run.seed = None
    except NotApplicable as exc:
        run = Run(status=RunStatus.NOT_APPLICABLE, message=str(exc), **base)
    except Exception as exc:
        tb = traceback.format_exc(limit=8)
        run = Run(status=RunStatus.ERROR, message=f"{type(exc).__name__}: {exc}",
                  info={"traceback": tb, "output": _stdout_since(out_mark)}, **base)
    return run.to_json()


def _stdout_since(mark: int, limit: int = 1500) -> str:
    """What this process wrote to its stdout file since `mark` (the last `limit` bytes)."""
    try:
        sys.stdout.flush()
        end = os.lseek(1, 0, os.SEEK_CUR)
        start = max(mark, end - limit)
        return os.pread(1, end - start, start).decode("utf-8", "replace")
    except OSError:
        return ""


if __name__ == "__main__":
    main(sys.argv[1], int(sys.argv[2]))
