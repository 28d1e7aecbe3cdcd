"""One task of a campaign, run inside a Dask worker: one chunk of FKPs for one (label, seed).

Three modes:
- batch: the solver's own `solve_batch` (rrs3bench.solve.solver.Solver), in this process,
  when its class implements it and `batch_applies` to the label's options (sylvester's float
  path, the homotopy's neighbour continuation); the solver keeps each FKP within the
  campaign's timeout (rrs3bench.solve.watchdog);
- isolated (the default for every other solver): rrs3bench.solve.isolate's worker processes, so a
  solver that raises, hangs or aborts becomes an error or timeout run for that FKP only;
- in_process (campaign key `in_process`): the solver runs in the Dask worker itself; a crash
  takes the worker down, Dask reports KilledWorker and the executor splits the chunk.
Every mode's candidates are then measured, de-duplicated and certified vectorised over the
chunk. The result is plain lists and arrays (picklable); the main process writes the store.
"""

from __future__ import annotations

import time
import traceback
from typing import Any

import numpy as np

from ..check.batch_certify import certify
from ..model.batched import BatchProblem, Geometry, measure, point_arrays
from ..solve.registry import get
from ..solve.solver import PATH_KEYS, BatchRun
from ..solve.watchdog import call_with_timeout
from ..store.status import RunStatus
from ..tolerance import DISTINCT_TOL


def mode_of(solver: str, options: dict[str, Any], in_process: bool) -> str:
    """The mode of a label: batch when the solver's class has solve_batch for these options
    (Solver.batch_applies), else in_process when the campaign asks, else isolated."""
    entry = get(solver)
    if entry is not None and entry.cls is not None and entry.cls.batch_applies(options,
                                                                                in_process):
        return "batch"
    return "in_process" if in_process else "isolated"


def _run_row(point: int, status: str, message: str | None = None, time_s: float | None = None,
             paths: dict | None = None) -> dict[str, Any]:
    """A run's row of the store (its status checked: a RunStatus word)."""
    row: dict[str, Any] = {"point": point, "status": str(RunStatus(status)), "message": message,
                           "time_s": time_s, "n_solutions": None, "n_real": None}
    for k in PATH_KEYS:
        row[f"paths_{k}"] = (paths or {}).get(k)
    return row


def _solve_batch(task: dict[str, Any], problems: BatchProblem
                 ) -> tuple[list[dict], list[np.ndarray | None]]:
    """The chunk through the solver's solve_batch; its timeout runs worded as the other modes'
    (in the Dask worker)."""
    solver = get(task["solver"]).cls()
    solver.warm_up_batch()      # once per process, outside the batch's time (numba's start)
    limit = task["timeout"]
    runs = solver.solve_batch(problems, dict(task["options"]), task["seed"], limit)
    rows, raws = [], []
    for p, r in zip(problems.ids, runs, strict=True):
        if r.status == RunStatus.TIMEOUT:
            rows.append(_timeout_row(p, limit, r.stuck, r.message))
        else:
            rows.append(_run_row(p, r.status, r.message, r.time_s, r.paths))
        raws.append(_candidates(r))
    return rows, raws


def _candidates(r: BatchRun) -> np.ndarray | None:
    if r.status != RunStatus.OK:
        return None
    return (np.asarray(r.w, dtype=complex).reshape(-1, 9) if r.w is not None
            else np.zeros((0, 9), dtype=complex))


def _timeout_row(p: int, limit: float, stuck: bool, why: str | None = None) -> dict[str, Any]:
    msg = f"timed out after {limit:g} s (in the Dask worker"
    msg += "; still running in a daemon thread)" if stuck else "; interrupted)"
    return _run_row(p, RunStatus.TIMEOUT, msg + (f"; {why}" if why else ""))


def _solve_in_process(task: dict[str, Any]) -> tuple[list[dict], list[np.ndarray | None]]:
    """Each FKP by the solver in this Dask worker, within the campaign's timeout (watchdog.py:
    past it the solve is interrupted and the FKP is a timeout run)."""
    from rrs3bench.model.case import case_from_data
    from rrs3bench.model.problem import build_system

    cls = get(task["solver"]).cls
    limit = task["timeout"]
    rows, raws = [], []

    def one(p: int, data: dict[str, Any]):
        case = case_from_data(data, file=f"point {p}")
        return cls().solve(build_system(case), case, dict(task["options"]), task["seed"])

    for p, data in task["points"]:
        t0 = time.perf_counter()
        res = call_with_timeout(lambda p=p, data=data: one(p, data), limit)
        if res.status == RunStatus.TIMEOUT:
            rows.append(_timeout_row(p, limit, res.stuck))
            raws.append(None)
        elif res.status == RunStatus.ERROR:
            exc = res.error
            rows.append(_run_row(p, RunStatus.ERROR, f"{type(exc).__name__}: {exc}",
                                 time.perf_counter() - t0))
            raws.append(None)
        else:
            out = res.value
            w = (np.array([np.asarray(r.w, dtype=complex).reshape(9) for r in out.solutions])
                 if out.solutions else np.zeros((0, 9), dtype=complex))
            rows.append(_run_row(p, RunStatus.OK, out.message, time.perf_counter() - t0,
                                 out.paths.to_json() if out.paths else None))
            raws.append(w)
    return rows, raws


_POOL: dict[str, Any] = {}       # solver name -> a live rrs3bench.solve.isolate worker, reused


def _worker_for(solver: str):
    """This Dask worker's isolate worker for a solver (started once, reused across chunks: a
    start costs about a second, a first solve some more)."""
    import tempfile

    from rrs3bench.solve.isolate import START_TIMEOUT, Worker

    w = _POOL.get(solver)
    if w is not None and w.is_alive():
        return w, None
    tmp = _POOL.setdefault("_tmp", tempfile.mkdtemp(prefix="rrs3bench-campaign-"))
    _POOL["_n"] = _POOL.get("_n", 0) + 1
    w = Worker(solver, tmp, _POOL["_n"])
    kind, payload = w.wait(time.monotonic() + START_TIMEOUT)
    if kind != "msg":
        why = "did not start in time" if kind == "timeout" else payload
        w.kill()
        return None, f"worker failed to start: {why}; {w.stderr_tail()[-300:]}"
    w.version = payload[1]
    _POOL[solver] = w
    return w, None


def _solve_isolated(task: dict[str, Any]) -> tuple[list[dict], list[np.ndarray | None]]:
    """Each FKP through an isolate worker process (kept between chunks): an exception, a hang
    past the timeout or a dead process becomes that FKP's error or timeout run."""
    from dataclasses import asdict

    from rrs3bench.solve.isolate import Job
    from rrs3bench.store.result import Run

    entry = get(task["solver"])
    why = f"unknown solver {task['solver']!r}" if entry is None else entry.availability()
    rows: list[dict] = []
    raws: list[np.ndarray | None] = []
    if why is not None:
        return [_run_row(p, RunStatus.UNAVAILABLE, why) for p, _ in task["points"]], \
            [None] * len(task["points"])
    fresh = entry.cls.fresh_worker_per_solve
    for p, data in task["points"]:
        job = Job(data, f"point {p}", None, task["label"], dict(task["options"]), task["seed"],
                  task["timeout"])
        t0 = time.monotonic()
        worker, err = _worker_for(task["solver"])
        if worker is None:
            rows.append(_run_row(p, RunStatus.ERROR, err))
            raws.append(None)
            continue
        worker.conn.send(asdict(job))
        kind, payload = worker.wait(time.monotonic() + job.timeout)
        if kind == "msg":
            run = Run.from_json(payload[1])
            rows.append(_run_row(p, run.status, run.message, run.time_s, run.paths))
            raws.append(np.array([s.w for s in run.solutions], dtype=complex).reshape(-1, 9)
                        if run.status == RunStatus.OK else None)
            if fresh:
                worker.stop()
                _POOL.pop(task["solver"], None)
            continue
        if kind == "timeout":
            status, msg = RunStatus.TIMEOUT, f"timed out after {job.timeout:g} s (worker killed)"
        else:
            tail = worker.stderr_tail().splitlines()
            status = RunStatus.ERROR
            msg = payload + (f"; last output: {tail[-1][:300]}" if tail else "")
        worker.kill()
        _POOL.pop(task["solver"], None)
        rows.append(_run_row(p, status, msg, None))
        raws.append(None)
        del t0
    return rows, raws


def _distinct(g: Geometry, w: np.ndarray, res: np.ndarray) -> np.ndarray:
    """Indices of the distinct rows of one run's candidates (best residual kept)."""
    order = np.argsort(res, kind="stable")
    kept: list[int] = []
    tol = DISTINCT_TOL * g.scale[0] if len(g.scale) else 0.0
    d = np.max(np.abs(w[:, None, :] - w[None, :, :]), axis=2)
    np.fill_diagonal(d, np.inf)
    if not np.any(d <= tol):        # the usual case: nothing to merge
        return order
    for k in order:
        if not kept or np.all(np.max(np.abs(w[kept] - w[k]), axis=1) > tol):
            kept.append(int(k))
    return np.array(kept, dtype=int)


def _distinct_all(g: Geometry, w: np.ndarray, res: np.ndarray, pts: np.ndarray,
                  first: np.ndarray, counts: np.ndarray) -> np.ndarray:
    """_distinct over every run of a chunk: rows first[k] .. first[k] + counts[k] - 1 are point
    k's candidates. The pairwise test is one padded array; a run with a pair closer than the
    tolerance is merged by _distinct itself."""
    n_p, k_max = len(first), int(counts.max())
    rank = np.arange(len(pts)) - np.repeat(first, counts)
    slot = np.repeat(np.arange(n_p), counts)
    pad = np.full((n_p, k_max, 9), np.nan + 0j)
    pad[slot, rank] = w
    d = np.max(np.abs(pad[:, :, None, :] - pad[:, None, :, :]), axis=3)
    d[:, np.arange(k_max), np.arange(k_max)] = np.inf
    tol = DISTINCT_TOL * g.scale[first]
    close = np.any(d <= tol[:, None, None], axis=(1, 2))
    keep = np.ones(len(pts), dtype=bool)
    for k in np.flatnonzero(close):
        idx = np.arange(first[k], first[k] + counts[k])
        mine = np.zeros(len(idx), dtype=bool)
        mine[_distinct(g.take(idx), w[idx], res[idx])] = True
        keep[idx] = mine
    return np.flatnonzero(keep)


def run_chunk_pickled(payload: bytes) -> dict[str, Any]:
    """run_chunk on a pickled task: Dask then ships one bytes object instead of walking the
    task's nested point data looking for dependencies."""
    import pickle

    return run_chunk(pickle.loads(payload))


_MALLOC_TUNED: list[bool] = []


def tune_malloc() -> None:
    """Once per process: let glibc keep freed memory up to a bound instead of returning it at
    once. Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which also fixes the
    mmap threshold at 128 KiB: every chunk-sized numpy temporary (megabytes) is then a fresh
    mmap, page-faulted and zeroed by the kernel, several times the system time of fixed
    thresholds of 32 MiB (mmap) and 64 MiB (trim), which keep memory bounded and flat
    (docs/benchmarks.md § Campaigns)."""
    if _MALLOC_TUNED:
        return
    _MALLOC_TUNED.append(True)
    try:
        import ctypes

        libc = ctypes.CDLL("libc.so.6")
        libc.mallopt(-3, 32 << 20)       # M_MMAP_THRESHOLD
        libc.mallopt(-1, 64 << 20)       # M_TRIM_THRESHOLD
    except (OSError, AttributeError):    # not glibc: nothing to tune
        pass


def run_chunk(task: dict[str, Any]) -> dict[str, Any]:
    """Solve the task's points; finalize and certify all their solutions at once."""
    tune_malloc()
    t0 = time.perf_counter()
    mode = task["mode"]
    datas = [d for _, d in task["points"]]
    arrays = point_arrays(datas)
    try:
        if mode == "batch":
            rows, raws = _solve_batch(task, BatchProblem([p for p, _ in task["points"]], datas,
                                                         arrays))
        else:
            solve = {"isolated": _solve_isolated, "in_process": _solve_in_process}[mode]
            rows, raws = solve(task)
    except Exception:
        msg = "chunk failed: " + traceback.format_exc(limit=3).strip().splitlines()[-1]
        rows = [_run_row(p, RunStatus.ERROR, msg) for p, _ in task["points"]]
        raws = [None] * len(rows)
    slot, ws = [], []
    for k, w in enumerate(raws):
        if w is None:
            continue
        w = w[np.all(np.isfinite(w), axis=1)] if w.size else w.reshape(0, 9)
        slot.append(np.full(len(w), k))
        ws.append(w)
    sol: dict[str, Any] = {"point": np.zeros(0, dtype=np.int64)}
    if ws and sum(len(w) for w in ws):
        w_all = np.concatenate(ws)
        slot_a = np.concatenate(slot)
        point_ids = np.array([p for p, _ in task["points"]], dtype=np.int64)
        pts_a = point_ids[slot_a]
        g = arrays.geometry().take(slot_a)
        res, cond, real = measure(g, w_all)
        first = np.flatnonzero(np.r_[True, slot_a[1:] != slot_a[:-1]])
        counts = np.diff(np.r_[first, len(slot_a)])
        keep = _distinct_all(g, w_all, res, pts_a, first, counts)
        keep = keep[np.lexsort((res[keep], ~real[keep], pts_a[keep]))]
        w_k = w_all[keep]
        w_k = np.where(real[keep][:, None], w_k.real + 0j, w_k)
        g_k = g.take(keep)
        cert = certify(g_k, w_k)
        sol = {"point": pts_a[keep], "w": w_k, "real": real[keep], "residual": res[keep],
               "condition": cond[keep], "certified": cert.certified,
               "certified_real": cert.real, "certified_nonreal": cert.nonreal,
               "box_radius": cert.radius, "box_centre": cert.boxes()}
        n_sol = np.bincount(slot_a[keep], minlength=len(rows))
        n_real = np.bincount(slot_a[keep], weights=real[keep], minlength=len(rows))
        for k, row in enumerate(rows):
            if row["status"] == RunStatus.OK:
                row["n_solutions"] = int(n_sol[k])
                row["n_real"] = int(n_real[k])
    else:
        for row in rows:
            if row["status"] == RunStatus.OK:
                row["n_solutions"], row["n_real"] = 0, 0
    return {"chunk": task["chunk"], "label": task["label"], "seed": task["seed"],
            "runs": rows, "solutions": sol, "task_s": time.perf_counter() - t0}
