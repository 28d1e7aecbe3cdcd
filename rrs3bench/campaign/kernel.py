"""One task of a campaign, run inside a Dask worker: one chunk of FKPs for one (label, seed).

Four modes:
- batched: sylvester's float path, in this process, no SymPy: the float kernel per FKP, then
  residual, condition, real flags, de-duplication and certificates vectorised over the chunk;
- continuation (homotopy with its default start and tracker settings): the chunk's FKPs in
  order, each from its predecessor by the parameter homotopy (solvers/homotopy/sweep.py), in
  this process, no SymPy; post-processing as for batched;
- isolated (the default for every other solver): rrs3bench.isolate's worker processes, so a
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

from .closure import DISTINCT_TOL, Geometry, MechanismCase, geometry_of, measure
from .krawczyk import certify

PATH_KEYS = ("tracked", "success", "at_infinity", "singular", "failed")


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


def _solve_batched(task: dict[str, Any]) -> tuple[list[dict], list[np.ndarray | None]]:
    """sylvester's float path over the whole chunk at once (solvers/sylvester/batched.py); the
    FKPs it declines go to the exact path one by one, as SylvesterSolver does. time_s of a
    batched FKP is its share of the batch."""
    from solvers.sylvester import ORDERS
    from solvers.sylvester.batched import solve_fast_batch
    from solvers.sylvester.exact import solve_exact

    opts = task["options"]
    var = ORDERS.index(opts.get("order", "t1"))
    cases = [MechanismCase(data) for _, data in task["points"]]
    t0 = time.perf_counter()
    try:
        fast = solve_fast_batch([c.mechanism for c in cases], var, task["seed"])
    except Exception as exc:
        fast = [(None, f"batched float path raised {type(exc).__name__}: {exc}")] * len(cases)
    share = (time.perf_counter() - t0) / max(1, len(cases))
    rows, raws = [], []
    for (p, _), case, (w, why) in zip(task["points"], cases, fast, strict=True):
        if w is not None:
            rows.append(_run_row(p, "ok", None, share))
            raws.append(w)
            continue
        t1 = time.perf_counter()
        try:
            out = solve_exact(None, case, var, opts.get("backend", "flint"), task["seed"])
            w = (np.array([np.asarray(r.w, dtype=complex).reshape(9) for r in out.solutions])
                 if out.solutions else np.zeros((0, 9), dtype=complex))
            msg = "; ".join(x for x in (f"fast path fell back to exact: {why}", out.message)
                            if x)
            rows.append(_run_row(p, "ok", msg, share + time.perf_counter() - t1))
            raws.append(w)
        except Exception as exc:
            rows.append(_run_row(p, "error", f"{type(exc).__name__}: {exc}",
                                 share + time.perf_counter() - t1))
            raws.append(None)
    return rows, raws


def _solve_continuation(task: dict[str, Any]) -> tuple[list[dict], list[np.ndarray | None]]:
    """homotopy along the chunk: the first FKP from scratch, each next one from its
    predecessor's 16 solutions, re-solved from scratch (and the run's message says why)
    whenever a path fails, two endpoints meet or fewer than 16 arrive. Gammas and turns come
    from default_rng([seed, first point of the task]), named in the first run's message."""
    from solvers.homotopy.sweep import Geometries, sweep, warm_up

    warm_up()       # once per process, outside the first FKP's time: numba's start (~0.4 s)
    pts = task["points"]
    seed = [int(task["seed"]), int(pts[0][0])]
    rows, raws = [], []
    for (p, _), r in zip(pts, sweep(Geometries.of([d for _, d in pts]), seed), strict=True):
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


def _solve_in_process(task: dict[str, Any]) -> tuple[list[dict], list[np.ndarray | None]]:
    from rrs3bench.case import case_from_data
    from rrs3bench.problem import build_system
    from rrs3bench.registry import get

    cls = get(task["solver"]).cls
    rows, raws = [], []
    for p, data in task["points"]:
        t0 = time.perf_counter()
        try:
            case = case_from_data(data, file=f"point {p}")
            out = cls().solve(build_system(case), case, dict(task["options"]), task["seed"])
            w = (np.array([np.asarray(r.w, dtype=complex).reshape(9) for r in out.solutions])
                 if out.solutions else np.zeros((0, 9), dtype=complex))
            rows.append(_run_row(p, "ok", out.message, time.perf_counter() - t0,
                                 out.paths.to_json() if out.paths else None))
            raws.append(w)
        except Exception as exc:
            rows.append(_run_row(p, "error", f"{type(exc).__name__}: {exc}",
                                 time.perf_counter() - t0))
            raws.append(None)
    return rows, raws


_POOL: dict[str, Any] = {}       # solver name -> a live rrs3bench.isolate worker, reused


def _worker_for(solver: str):
    """This Dask worker's isolate worker for a solver (started once, reused across chunks: a
    start costs about a second, a first solve some more)."""
    import tempfile

    from rrs3bench.isolate import START_TIMEOUT, _Worker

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

    from rrs3bench.isolate import Job
    from rrs3bench.registry import get
    from rrs3bench.result import Run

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


def run_chunk_pickled(payload: bytes) -> dict[str, Any]:
    """run_chunk on a pickled task: Dask then ships one bytes object instead of walking the
    task's nested point data looking for dependencies."""
    import pickle

    return run_chunk(pickle.loads(payload))


def run_chunk(task: dict[str, Any]) -> dict[str, Any]:
    """Solve the task's points; finalize and certify all their solutions at once."""
    t0 = time.perf_counter()
    mode = task["mode"]
    try:
        solve = {"batched": _solve_batched, "isolated": _solve_isolated,
                 "in_process": _solve_in_process, "continuation": _solve_continuation}[mode]
        rows, raws = solve(task)
    except Exception:
        msg = "chunk failed: " + traceback.format_exc(limit=3).strip().splitlines()[-1]
        rows = [_run_row(p, "error", msg) for p, _ in task["points"]]
        raws = [None] * len(rows)
    datas = dict(task["points"])
    pts, ws = [], []
    for row, w in zip(rows, raws, strict=True):
        if w is None:
            continue
        w = w[np.all(np.isfinite(w), axis=1)] if w.size else w.reshape(0, 9)
        pts.extend([row["point"]] * len(w))
        ws.append(w)
    sol: dict[str, Any] = {"point": np.zeros(0, dtype=np.int64)}
    if pts:
        w_all = np.concatenate(ws)
        pts_a = np.array(pts, dtype=np.int64)
        uniq = sorted(set(pts))
        g_u = geometry_of([datas[p] for p in uniq])
        g = g_u.take(np.searchsorted(uniq, pts_a))
        res, cond, real = measure(g, w_all)
        keep = []
        for p in uniq:
            idx = np.flatnonzero(pts_a == p)
            keep.extend(idx[_distinct(g.take(idx), w_all[idx], res[idx])].tolist())
        keep = np.array(sorted(keep, key=lambda k: (pts_a[k], not real[k], res[k])), dtype=int)
        w_k = w_all[keep]
        w_k = np.where(real[keep][:, None], w_k.real + 0j, w_k)
        g_k = g.take(keep)
        cert = certify(g_k, w_k)
        sol = {"point": pts_a[keep], "w": w_k, "real": real[keep], "residual": res[keep],
               "condition": cond[keep], "certified": cert.certified,
               "certified_real": cert.real, "certified_nonreal": cert.nonreal,
               "box_radius": cert.radius, "box_centre": cert.boxes()}
        for row in rows:
            if row["status"] == "ok":
                mine = sol["point"] == row["point"]
                row["n_solutions"] = int(np.sum(mine))
                row["n_real"] = int(np.sum(sol["real"][mine]))
    return {"chunk": task["chunk"], "label": task["label"], "seed": task["seed"],
            "runs": rows, "solutions": sol, "task_s": time.perf_counter() - t0}
