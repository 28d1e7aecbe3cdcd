"""One task of a campaign, run inside a Dask worker: one chunk of FKPs for one (label, seed).

Four modes:
- batched: sylvester's float path, in this process, no SymPy: the float kernel per FKP, then
  residual, condition, real flags, de-duplication and certificates vectorised over the chunk;
- continuation (homotopy with its default start and tracker settings): the chunk's FKPs in
  order, each from its predecessor by the parameter homotopy (solvers/homotopy/sweep.py), in
  this process, no SymPy; post-processing as for batched;
- isolated (the default for every other solver): rrs3bench.solve.isolate's worker processes, so a
  solver that raises, hangs or aborts becomes an error or timeout run for that FKP only;
- in_process (campaign key `in_process`): the solver runs in the Dask worker itself; a crash
  takes the worker down, Dask reports KilledWorker and the executor splits the chunk.
The result is plain lists and arrays (picklable); the main process writes the store.
"""

from __future__ import annotations

import time
import traceback
from typing import Any

import numpy as np

from ..check.batch_certify import certify
from ..model.batched import (
    Geometry,
    MechanismCase,
    PointArrays,
    measure,
    point_arrays,
)
from ..solve.solver import PATH_KEYS
from ..tolerance import DISTINCT_TOL
from .watchdog import call_with_timeout


def mode_of(solver: str, options: dict[str, Any], in_process: bool) -> str:
    if solver == "sylvester" and options.get("method") == "float":
        return "batched"
    if in_process:
        return "in_process"
    if solver == "homotopy" and _continues(options):
        return "continuation"
    return "isolated"


def _continues(options: dict[str, Any]) -> bool:
    """homotopy runs by neighbour continuation unless its options ask otherwise: campaign =
    isolated, another start, or tracker settings other than the defaults (those tune the
    single-case solver)."""
    from solvers.homotopy import HomotopySolver

    if options.get("campaign", "continuation") != "continuation":
        return False
    if options.get("start", "auto") not in ("auto", "structured"):
        return False
    return all(options.get(k, o.default) == o.default for k, o in HomotopySolver.options.items()
               if k not in ("campaign", "start"))


def _run_row(point: int, status: str, message: str | None = None, time_s: float | None = None,
             paths: dict | None = None) -> dict[str, Any]:
    row: dict[str, Any] = {"point": point, "status": status, "message": message,
                           "time_s": time_s, "n_solutions": None, "n_real": None}
    for k in PATH_KEYS:
        row[f"paths_{k}"] = (paths or {}).get(k)
    return row


def _solve_batched(task: dict[str, Any], arrays: PointArrays
                   ) -> tuple[list[dict], list[np.ndarray | None]]:
    """sylvester's float path over the whole chunk at once (solvers/sylvester/batched.py); the
    FKPs it declines go to the exact path one by one, as SylvesterSolver does. time_s of a
    batched FKP is its share of the batch. Time limits: the batch gets timeout × FKPs; past
    that, each FKP is solved alone within `timeout` (float path, then exact if declined), and
    so is each exact fallback: an FKP over its limit is a timeout run."""
    from solvers.sylvester import ORDERS
    from solvers.sylvester.batched import solve_fast_batch, warm_up

    warm_up()       # once per process, outside the batch's time: numba's start (~0.5 s)
    opts = task["options"]
    var = ORDERS.index(opts.get("order", "t1"))
    n, limit = len(task["points"]), task["timeout"]
    t0 = time.perf_counter()
    out = call_with_timeout(lambda: solve_fast_batch(arrays, var, task["seed"]), limit * n)
    if out.status == "timeout":
        return _solve_alone(task, arrays, var, f"the batch of {n} took more than "
                                               f"{limit * n:g} s")
    if out.status == "ok":
        fast = out.value
    else:
        exc = out.error
        fast = [(None, f"batched float path raised {type(exc).__name__}: {exc}")] * n
    share = (time.perf_counter() - t0) / max(1, n)
    rows, raws = [], []
    for (p, data), (w, why) in zip(task["points"], fast, strict=True):
        if w is not None:
            rows.append(_run_row(p, "ok", why, share))     # why: a rescue's note, or None
            raws.append(w)
            continue
        row, w = _exact_within(p, data, var, opts, task["seed"], why, limit)
        if row["time_s"] is not None:
            row["time_s"] += share
        rows.append(row)
        raws.append(w)
    return rows, raws


def _solve_continuation(task: dict[str, Any]) -> tuple[list[dict], list[np.ndarray | None]]:
    """homotopy along the chunk: the first FKP from scratch, each next one from its
    predecessor's 16 solutions, re-solved from scratch (and the run's message says why)
    whenever a path fails, two endpoints meet or fewer than 16 arrive. Gammas and turns come
    from default_rng([seed, first point of the task]), named in the first run's message.
    Time limits as for batched: the sweep gets timeout × FKPs; past that, each FKP is solved
    alone from scratch within `timeout` (an FKP over it is a timeout run)."""
    from solvers.homotopy.sweep import Geometries, sweep, warm_up

    warm_up()       # once per process, outside the first FKP's time: numba's start (~0.4 s)
    pts = task["points"]
    n, limit = len(pts), task["timeout"]
    seed = [int(task["seed"]), int(pts[0][0])]
    out = call_with_timeout(lambda: sweep(Geometries.of([d for _, d in pts]), seed), limit * n)
    if out.status == "error":
        raise out.error
    if out.status == "timeout":
        return _continue_alone(task, f"the chunk of {n} took more than {limit * n:g} s")
    rows, raws = [], []
    for (p, _), r in zip(pts, out.value, strict=True):
        if r.error is not None:
            rows.append(_run_row(p, "error", r.error, r.time_s))
            raws.append(None)
            continue
        msg = r.message
        if p == pts[0][0]:
            msg = f"{msg}; gammas and turns from numpy default_rng({seed})"
        rows.append(_run_row(p, "ok", msg, r.time_s, r.paths))
        raws.append(r.w)
    return rows, raws


def _continue_alone(task: dict[str, Any], why_alone: str
                    ) -> tuple[list[dict], list[np.ndarray | None]]:
    """Each FKP of a sweep that overran its limit solved from scratch on its own (gammas from
    default_rng([seed, point])), within the campaign's timeout."""
    from solvers.homotopy.sweep import Geometries, sweep

    limit = task["timeout"]
    rows, raws = [], []
    for p, data in task["points"]:
        seed = [int(task["seed"]), int(p)]
        out = call_with_timeout(lambda d=data, s=seed: sweep(Geometries.of([d]), s)[0], limit)
        if out.status == "timeout":
            rows.append(_timeout_row(p, limit, out.stuck, why_alone))
            raws.append(None)
        elif out.status == "error" or out.value.error is not None:
            why = (f"{type(out.error).__name__}: {out.error}" if out.status == "error"
                   else out.value.error)
            rows.append(_run_row(p, "error", f"{why}; solved alone: {why_alone}"))
            raws.append(None)
        else:
            r = out.value
            rows.append(_run_row(p, "ok", f"{r.message}; gammas and turns from numpy "
                                          f"default_rng({seed}); solved alone: {why_alone}",
                                 r.time_s, r.paths))
            raws.append(r.w)
    return rows, raws


def _solve_alone(task: dict[str, Any], arrays: PointArrays, var: int, why_alone: str
                 ) -> tuple[list[dict], list[np.ndarray | None]]:
    """Each FKP of a batch that overran its limit on its own, within the campaign's timeout."""
    from solvers.sylvester.batched import solve_fast_batch

    limit, seed, opts = task["timeout"], task["seed"], task["options"]
    rows, raws = [], []
    for k, (p, data) in enumerate(task["points"]):
        t0 = time.perf_counter()
        out = call_with_timeout(lambda k=k: solve_fast_batch(arrays.take([k]), var, seed)[0],
                                limit)
        if out.status == "timeout":
            rows.append(_timeout_row(p, limit, out.stuck, why_alone))
            raws.append(None)
            continue
        w, why = out.value if out.status == "ok" else (None, f"float path raised "
                                                             f"{type(out.error).__name__}")
        if w is not None:
            msg = "; ".join(x for x in (why, f"solved alone: {why_alone}") if x)
            rows.append(_run_row(p, "ok", msg, time.perf_counter() - t0))
            raws.append(w)
            continue
        row, w = _exact_within(p, data, var, opts, seed, why,
                               max(1e-9, limit - (time.perf_counter() - t0)))
        rows.append(row)
        raws.append(w)
    return rows, raws


def _timeout_row(p: int, limit: float, stuck: bool, why: str | None = None) -> dict[str, Any]:
    msg = f"timed out after {limit:g} s (in the Dask worker"
    msg += "; still running in a daemon thread)" if stuck else "; interrupted)"
    return _run_row(p, "timeout", msg + (f"; {why}" if why else ""))


def _exact_within(p: int, data: dict[str, Any], var: int, opts: dict[str, Any], seed: int,
                  why: str | None, limit: float) -> tuple[dict, np.ndarray | None]:
    """_solve_exact_one within `limit` seconds (else a timeout run)."""
    out = call_with_timeout(lambda: _solve_exact_one(p, data, var, opts, seed, why), limit)
    if out.status == "ok":
        return out.value
    if out.status == "timeout":
        return _timeout_row(p, limit, out.stuck, f"exact path after: {why}"), None
    return _run_row(p, "error", f"{type(out.error).__name__}: {out.error}"), None


def _solve_exact_one(p: int, data: dict[str, Any], var: int, opts: dict[str, Any], seed: int,
                     why: str | None) -> tuple[dict, np.ndarray | None]:
    """One FKP the float path declined, by sylvester's exact path."""
    from solvers.sylvester.exact import solve_exact

    t1 = time.perf_counter()
    try:
        out = solve_exact(None, MechanismCase(data), var, opts.get("backend", "flint"), seed)
        w = (np.array([np.asarray(r.w, dtype=complex).reshape(9) for r in out.solutions])
             if out.solutions else np.zeros((0, 9), dtype=complex))
        msg = "; ".join(x for x in (f"fast path fell back to exact: {why}", out.message) if x)
        return _run_row(p, "ok", msg, time.perf_counter() - t1), w
    except Exception as exc:
        return _run_row(p, "error", f"{type(exc).__name__}: {exc}",
                        time.perf_counter() - t1), None


def _solve_in_process(task: dict[str, Any]) -> tuple[list[dict], list[np.ndarray | None]]:
    """Each FKP by the solver in this Dask worker, within the campaign's timeout (watchdog.py:
    past it the solve is interrupted and the FKP is a timeout run)."""
    from rrs3bench.model.case import case_from_data
    from rrs3bench.model.problem import build_system
    from rrs3bench.solve.registry import get

    cls = get(task["solver"]).cls
    limit = task["timeout"]
    rows, raws = [], []

    def one(p: int, data: dict[str, Any]):
        case = case_from_data(data, file=f"point {p}")
        return cls().solve(build_system(case), case, dict(task["options"]), task["seed"])

    for p, data in task["points"]:
        t0 = time.perf_counter()
        res = call_with_timeout(lambda p=p, data=data: one(p, data), limit)
        if res.status == "timeout":
            rows.append(_timeout_row(p, limit, res.stuck))
            raws.append(None)
        elif res.status == "error":
            exc = res.error
            rows.append(_run_row(p, "error", f"{type(exc).__name__}: {exc}",
                                 time.perf_counter() - t0))
            raws.append(None)
        else:
            out = res.value
            w = (np.array([np.asarray(r.w, dtype=complex).reshape(9) for r in out.solutions])
                 if out.solutions else np.zeros((0, 9), dtype=complex))
            rows.append(_run_row(p, "ok", out.message, time.perf_counter() - t0,
                                 out.paths.to_json() if out.paths else None))
            raws.append(w)
    return rows, raws


_POOL: dict[str, Any] = {}       # solver name -> a live rrs3bench.solve.isolate worker, reused


def _worker_for(solver: str):
    """This Dask worker's isolate worker for a solver (started once, reused across chunks: a
    start costs about a second, a first solve some more)."""
    import tempfile

    from rrs3bench.solve.isolate import START_TIMEOUT, _Worker

    w = _POOL.get(solver)
    if w is not None and w.is_alive():
        return w, None
    tmp = _POOL.setdefault("_tmp", tempfile.mkdtemp(prefix="rrs3bench-campaign-"))
    _POOL["_n"] = _POOL.get("_n", 0) + 1
    w = _Worker(solver, tmp, _POOL["_n"])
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
    from rrs3bench.solve.registry import get
    from rrs3bench.store.result import Run

    entry = get(task["solver"])
    why = f"unknown solver {task['solver']!r}" if entry is None else entry.availability()
    rows: list[dict] = []
    raws: list[np.ndarray | None] = []
    if why is not None:
        return [_run_row(p, "unavailable", why) for p, _ in task["points"]], \
            [None] * len(task["points"])
    fresh = entry.cls.fresh_worker_per_solve
    for p, data in task["points"]:
        job = Job(data, f"point {p}", None, task["label"], dict(task["options"]), task["seed"],
                  task["timeout"])
        t0 = time.monotonic()
        worker, err = _worker_for(task["solver"])
        if worker is None:
            rows.append(_run_row(p, "error", err))
            raws.append(None)
            continue
        worker.conn.send(asdict(job))
        kind, payload = worker.wait(time.monotonic() + job.timeout)
        if kind == "msg":
            run = Run.from_json(payload[1])
            rows.append(_run_row(p, run.status, run.message, run.time_s, run.paths))
            raws.append(np.array([s.w for s in run.solutions], dtype=complex).reshape(-1, 9)
                        if run.status == "ok" else None)
            if fresh:
                worker.stop()
                _POOL.pop(task["solver"], None)
            continue
        if kind == "timeout":
            status, msg = "timeout", f"timed out after {job.timeout:g} s (worker killed)"
        else:
            tail = worker.stderr_tail().splitlines()
            status, msg = "error", payload + (f"; last output: {tail[-1][:300]}" if tail else "")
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
    mmap, page-faulted and zeroed by the kernel: 1.4-1.7 s of system time per worker on 5,000
    FKPs of the default grid, 0.3 s with fixed thresholds of 32 MiB (mmap) and 64 MiB (trim),
    which keep memory bounded and flat."""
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
    arrays = point_arrays([d for _, d in task["points"]])
    try:
        if mode == "batched":
            rows, raws = _solve_batched(task, arrays)
        else:
            solve = {"isolated": _solve_isolated, "in_process": _solve_in_process,
                     "continuation": _solve_continuation}[mode]
            rows, raws = solve(task)
    except Exception:
        msg = "chunk failed: " + traceback.format_exc(limit=3).strip().splitlines()[-1]
        rows = [_run_row(p, "error", msg) for p, _ in task["points"]]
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
            if row["status"] == "ok":
                row["n_solutions"] = int(n_sol[k])
                row["n_real"] = int(n_real[k])
    else:
        for row in rows:
            if row["status"] == "ok":
                row["n_solutions"], row["n_real"] = 0, 0
    return {"chunk": task["chunk"], "label": task["label"], "seed": task["seed"],
            "runs": rows, "solutions": sol, "task_s": time.perf_counter() - t0}
