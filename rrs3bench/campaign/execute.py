"""Run a campaign on Dask distributed: tasks of one chunk x one (label, seed), written to the
store as they complete, resumable.

Chunks are fixed by the campaign (`chunk` FKPs each), not by the number of workers, so a
LocalCluster and a remote scheduler build the same tasks and the same store (time columns
aside). When Dask gives up on a task (KilledWorker: a solver running in-process took its worker
down every time), the task is split in halves and resubmitted; a single FKP left is stored as an
error run. Tasks are submitted a few at a time, and nothing is held per point after its chunk is
written, so memory stays flat as the campaign grows.
"""

from __future__ import annotations

import os
import pickle
import sys
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pyarrow as pa

from ..registry import get
from ..solver import resolved_options
from .fields import EXPLICIT_COLUMNS
from .kernel import PATH_KEYS, mode_of, run_chunk_pickled
from .krawczyk import certify
from .points import Point, chunk_points, n_chunks
from .spec import Campaign
from .store import (
    CERTIFIED_SCHEMA,
    SOLUTIONS_SCHEMA,
    Store,
    points_schema,
    runs_schema,
    w_columns,
    w_of,
)
from .verdict import point_verdict

WATCHDOG_S = 30.0


@dataclass
class _Chunk:
    points: list[Point]
    pending: int = 0
    boxes: list[dict[str, np.ndarray]] = field(default_factory=list)
    max_cond: dict[int, float] = field(default_factory=dict)


@dataclass
class Summary:
    runs_done: int = 0
    by_status: dict[str, int] = field(default_factory=dict)
    tasks: int = 0
    splits: int = 0


def start_client(scheduler: str | None, workers: int | None):
    """A Client: to an existing scheduler, or to a new LocalCluster (one process per core)."""
    import logging

    import dask
    from distributed import Client, LocalCluster

    # KilledWorker is handled here (split, culprit stored as error): Dask's own log lines about
    # it would only clutter stderr.
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    if scheduler:
        return Client(scheduler, timeout="20s"), None
    n = workers or os.cpu_count() or 1
    dask.config.set({"distributed.scheduler.allowed-failures": 1,
                     "distributed.worker.daemon": False,
                     "distributed.logging.distributed": "error"})
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=40)
    cluster.rrs3bench_workers = n
    return Client(cluster), cluster


def _task(camp: Campaign, chunk: int, spec, seed: int, pts: list[Point]) -> dict[str, Any]:
    cls = get(spec.name).cls
    opts = resolved_options(cls, spec.options) if cls else dict(spec.options)
    return {"chunk": chunk, "label": spec.label, "solver": spec.name, "options": opts,
            "seed": seed, "timeout": camp.timeout,
            "mode": mode_of(spec.name, opts, spec.label in camp.in_process),
            "points": [(p.index, p.data) for p in pts]}


def run_campaign(camp: Campaign, store: Store, client, progress: bool = True,
                 in_flight: int | None = None, cluster=None) -> Summary:
    """Every missing (point, label, seed) of the campaign, through the client, into the store."""
    from distributed import wait
    from distributed.scheduler import KilledWorker

    done = store.done_runs()
    done_points = {p for p, _, _ in done}
    have_points = set(store.parts("points"))
    field_cols = camp.field_columns
    rschema = runs_schema(field_cols)
    pschema = points_schema(field_cols)
    chunks: dict[int, _Chunk] = {}
    summary = Summary()
    bars = _bars(camp, done, progress)
    nworkers = max(1, len(client.scheduler_info().get("workers", {})))
    limit = in_flight or max(4, 3 * nworkers)

    def tasks() -> Iterator[dict[str, Any]]:
        for c in range(n_chunks(camp)):
            pts = chunk_points(camp, c)
            ch = _Chunk(pts)
            todo = []
            for spec in camp.specs:
                for seed in camp.seeds:
                    mine = [p for p in pts if p.status == "valid"
                            and camp.runs_point(spec.label, p.index)
                            and (p.index, spec.label, seed) not in done]
                    if mine:
                        todo.append(_task(camp, c, spec, seed, mine))
            if not todo and c in have_points:
                continue
            ch.pending = len(todo)
            chunks[c] = ch
            if any(p.index in done_points for p in pts):
                _reload(store, ch)          # runs stored by an earlier, interrupted campaign run
            if not todo:
                _finish_chunk(store, camp, c, ch, pschema)
                del chunks[c]
            yield from todo

    gen = tasks()
    pending: dict[Any, dict[str, Any]] = {}

    def submit(t: dict[str, Any]) -> None:
        fut = client.submit(run_chunk_pickled, pickle.dumps(t), pure=False, retries=0)
        pending[fut] = t
        summary.tasks += 1

    def refill() -> None:
        for nt in gen:
            submit(nt)
            if len(pending) >= limit:
                break

    refill()
    while pending:
        try:
            finished, _ = wait(list(pending), timeout=WATCHDOG_S, return_when="FIRST_COMPLETED")
        except TimeoutError:
            _heal(client, cluster)
            continue
        for fut in finished:
            t = pending.pop(fut)
            try:
                result = fut.result()
            except KilledWorker:
                if len(t["points"]) > 1 or not t.get("last_try"):
                    # split; a single FKP gets one more try alone before it is the culprit (a
                    # task that only shared a worker with the culprit would die with it)
                    summary.splits += 1
                    parts = ([t["points"][:len(t["points"]) // 2],
                              t["points"][len(t["points"]) // 2:]]
                             if len(t["points"]) > 1 else [t["points"]])
                    chunks[t["chunk"]].pending += len(parts) - 1
                    for part in parts:
                        submit(dict(t, points=part, last_try=len(part) == 1))
                    continue
                result = _culprit(t)
            except Exception as exc:        # anything else Dask raises: the task's FKPs fail
                result = _culprit(t, f"task failed in Dask: {type(exc).__name__}: {exc}")
            fut.release()
            _store_result(store, camp, chunks[t["chunk"]], t, result, rschema, summary, bars)
            ch = chunks[t["chunk"]]
            ch.pending -= 1
            if ch.pending == 0:
                _finish_chunk(store, camp, t["chunk"], ch, pschema)
                del chunks[t["chunk"]]
        refill()
    for b in bars.values():
        b.close()
    return summary


def _heal(client, cluster) -> None:
    """Nothing finished for a while: when our own LocalCluster has lost every worker (their
    nannies can give up after repeated crashes), start them again."""
    if cluster is None:
        return
    if not client.scheduler_info().get("workers"):
        cluster.scale(getattr(cluster, "rrs3bench_workers", 1))


def _culprit(t: dict[str, Any], why: str | None = None) -> dict[str, Any]:
    from .kernel import _run_row

    msg = why or ("the FKP took its Dask worker down every time it ran "
                  "(KilledWorker after the scheduler's retries)")
    return {"chunk": t["chunk"], "label": t["label"], "seed": t["seed"],
            "runs": [_run_row(p, "error", msg) for p, _ in t["points"]],
            "solutions": {"point": np.zeros(0, dtype=np.int64)}}


def _store_result(store: Store, camp: Campaign, ch: _Chunk, t: dict, result: dict,
                  rschema: pa.Schema, summary: Summary, bars: dict) -> None:
    by_index = {p.index: p for p in ch.points}
    rows = result["runs"]
    cols: dict[str, list] = {n: [] for n in rschema.names}
    for r in rows:
        p = by_index[r["point"]]
        for c in camp.field_columns:
            cols[c].append(p.values[c])
        cols["label"].append(t["label"])
        cols["solver"].append(t["solver"])
        cols["seed"].append(t["seed"])
        for k in ("point", "status", "message", "time_s", "n_solutions", "n_real"):
            cols[k].append(r[k])
        for k in PATH_KEYS:
            cols[f"paths_{k}"].append(r[f"paths_{k}"])
        summary.by_status[r["status"]] = summary.by_status.get(r["status"], 0) + 1
    runs = pa.table(cols, schema=rschema)
    sol = result["solutions"]
    stab = None
    if len(sol["point"]):
        pts = sol["point"]
        index = np.zeros(len(pts), dtype=np.int64)
        for k in range(1, len(pts)):
            index[k] = index[k - 1] + 1 if pts[k] == pts[k - 1] else 0
        data = {"point": pts, "label": [t["label"]] * len(pts),
                "seed": np.full(len(pts), t["seed"]), "index": index, **w_columns(sol["w"]),
                "real": sol["real"], "residual": sol["residual"],
                "condition": sol["condition"], "certified": sol["certified"],
                "certified_real": sol["certified_real"],
                "certified_nonreal": sol["certified_nonreal"], "box_radius": sol["box_radius"]}
        stab = pa.table(data, schema=SOLUTIONS_SCHEMA)
        c = sol["certified"]
        ch.boxes.append({"point": pts[c], "centre": sol["box_centre"][c],
                         "radius": sol["box_radius"][c], "real": sol["certified_real"][c],
                         "nonreal": sol["certified_nonreal"][c]})
        for p, cond in zip(pts.tolist(), sol["condition"].tolist(), strict=True):
            if np.isfinite(cond) and cond > ch.max_cond.get(p, 0.0):
                ch.max_cond[p] = cond
    store.write_task(runs, stab)
    summary.runs_done += len(rows)
    bar = bars.get(t["label"])
    if bar is not None:
        bar.update(len(rows))


def _reload(store: Store, ch: _Chunk) -> None:
    """Certified boxes of runs an earlier campaign run stored for this chunk (recomputed from
    the stored solutions: a resumed chunk's verdict covers every run)."""
    from .closure import geometry_of

    lo, hi = ch.points[0].index, ch.points[-1].index
    t = store.read("solutions", None, [("point", ">=", lo), ("point", "<=", hi)])
    if t.num_rows == 0:
        return
    pts = t["point"].to_numpy()
    by_index = {p.index: p for p in ch.points}
    g = geometry_of([by_index[int(p)].data for p in pts])
    cert = certify(g, w_of(t))
    c = cert.certified
    ch.boxes.append({"point": pts[c], "centre": cert.boxes()[c], "radius": cert.radius[c],
                     "real": cert.real[c], "nonreal": cert.nonreal[c]})
    for p, cond in zip(pts.tolist(), t["condition"].to_numpy().tolist(), strict=True):
        if np.isfinite(cond) and cond > ch.max_cond.get(p, 0.0):
            ch.max_cond[p] = cond


def _finish_chunk(store: Store, camp: Campaign, c: int, ch: _Chunk, pschema: pa.Schema) -> None:
    boxes = {k: np.concatenate([b[k] for b in ch.boxes]) if ch.boxes else None
             for k in ("point", "centre", "radius", "real", "nonreal")}
    cols: dict[str, list] = {n: [] for n in pschema.names}
    cert: dict[str, list] = {"point": [], "index": [], "w": [], "real": [], "box_radius": []}
    for p in ch.points:
        cols["point"].append(p.index)
        for k in camp.field_columns:
            cols[k].append(p.values[k])
        explicit = dict(zip(EXPLICIT_COLUMNS, p.explicit or [None] * len(EXPLICIT_COLUMNS),
                            strict=True))
        for k in EXPLICIT_COLUMNS:
            if k in cols and k not in camp.field_columns:
                cols[k].append(explicit[k])
        cols["status"].append(p.status)
        cols["reason"].append(p.reason)
        if p.status != "valid":
            for k in ("verdict", "verdict_reason", "n_certified", "n_real", "max_condition"):
                cols[k].append(None)
            continue
        if boxes["point"] is not None:
            m = boxes["point"] == p.index
            v = point_verdict(boxes["centre"][m], boxes["radius"][m], boxes["real"][m],
                              boxes["nonreal"][m])
        else:
            v = point_verdict(np.zeros((0, 18)), np.zeros(0), np.zeros(0, bool),
                              np.zeros(0, bool))
        cols["verdict"].append(v.status)
        cols["verdict_reason"].append(v.reason)
        cols["n_certified"].append(v.n_certified)
        cols["n_real"].append(v.n_real)
        cols["max_condition"].append(ch.max_cond.get(p.index))
        for k in range(len(v.radius)):
            cert["point"].append(p.index)
            cert["index"].append(k)
            cert["w"].append(v.roots[k, :9] + 1j * v.roots[k, 9:])
            cert["real"].append(bool(v.real[k]))
            cert["box_radius"].append(float(v.radius[k]))
    w = np.array(cert["w"]).reshape(-1, 9)
    ctab = pa.table({"point": cert["point"], "index": cert["index"], **w_columns(w),
                     "real": cert["real"], "box_radius": cert["box_radius"]},
                    schema=CERTIFIED_SCHEMA)
    store.write_chunk(c, pa.table(cols, schema=pschema), ctab)


def _bars(camp: Campaign, done: set, progress: bool) -> dict:
    if not progress or not sys.stderr.isatty():
        return {}
    from tqdm import tqdm

    out = {}
    for k, spec in enumerate(camp.specs):
        total = sum(1 for p in range(camp.n_points) if camp.runs_point(spec.label, p))
        total *= len(camp.seeds)
        have = sum(1 for (_, lab, _) in done if lab == spec.label)
        out[spec.label] = tqdm(total=total, initial=have, desc=spec.label, unit="FKP",
                               position=k, dynamic_ncols=True, file=sys.stderr)
    return out
