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
from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from operator import itemgetter
from typing import Any

import numpy as np
import pyarrow as pa

from ..check.batch_certify import certify
from ..check.point_verdict import point_verdicts
from ..solve.registry import get
from ..solve.solver import PATH_KEYS, resolved_options
from ..store.parquet import (
    CERTIFIED_SCHEMA,
    SOLUTIONS_SCHEMA,
    Store,
    points_schema,
    runs_schema,
    w_columns,
    w_of,
)
from .fields import explicit_columns
from .kernel import mode_of, run_chunk_pickled
from .points import ChunkPoints, chunk_table, n_chunks
from .spec import Campaign

WATCHDOG_S = 30.0


@dataclass
class _Chunk:
    points: ChunkPoints
    pending: int = 0
    boxes: list[dict[str, np.ndarray]] = field(default_factory=list)
    conds: list[tuple[np.ndarray, np.ndarray]] = field(default_factory=list)


@dataclass
class Summary:
    runs_done: int = 0
    by_status: dict[str, int] = field(default_factory=dict)
    tasks: int = 0
    splits: int = 0


def start_client(scheduler: str | None, workers: int | None):
    """A Client: to an existing scheduler, or to a new LocalCluster (one process per core)."""
    import logging
    import warnings

    import dask
    from distributed import Client, LocalCluster

    # KilledWorker is handled here (split, culprit stored as error): Dask's own log lines about
    # it would only clutter stderr.
    logging.getLogger("distributed").setLevel(logging.CRITICAL)
    # the scheduler's small HTTP server (not the dashboard) takes another port when 8787 is
    # taken, and says so
    warnings.filterwarnings("ignore", message="Port .* is already in use")
    if scheduler:
        return Client(scheduler, timeout="20s"), None
    n = workers or os.cpu_count() or 1
    # forkserver: the worker processes fork from one server process that imported Dask once
    # (spawn re-imports everything in each worker); unlike fork, the server does not inherit
    # this process's threads. The event-loop watchdog of each server (scheduler and client
    # here, nannies and workers) ticks every 20 ms by default, and each worker samples its
    # stacks every 10 ms for the dashboard's profiles (there is no dashboard): a 1 s tick and no
    # profiler cut an idle cluster's CPU to a third (docs/benchmarks.md § Campaigns)
    dask.config.set({"distributed.scheduler.allowed-failures": 1,
                     "distributed.worker.daemon": False,
                     "distributed.worker.multiprocessing-method": "forkserver",
                     "distributed.logging.distributed": "error",
                     "distributed.admin.tick.interval": "1s",
                     "distributed.worker.profile.enabled": False})
    cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                           dashboard_address=None, silence_logs=40)
    cluster.rrs3bench_workers = n
    return Client(cluster), cluster


def _task_heads(camp: Campaign) -> dict[str, dict[str, Any]]:
    """Per label, the task fields every chunk shares (the registry is read once)."""
    out = {}
    for spec in camp.specs:
        entry = get(spec.name)
        cls = entry.cls if entry else None
        opts = resolved_options(cls, spec.options) if cls else dict(spec.options)
        out[spec.label] = {"label": spec.label, "solver": spec.name, "options": opts,
                           "timeout": camp.timeout,
                           "mode": mode_of(spec.name, opts, spec.label in camp.in_process)}
    return out


def _task(head: dict[str, Any], chunk: int, seed: int, pts: ChunkPoints, which: np.ndarray
          ) -> dict[str, Any]:
    """The task of the chunk's points at positions `which`."""
    lo, data = pts.lo, pts.data
    return dict(head, chunk=chunk, seed=seed,
                points=[(lo + k, data[k]) for k in which.tolist()])


def run_campaign(camp: Campaign, store: Store, client, progress: bool = True,
                 in_flight: int | None = None, cluster=None) -> Summary:
    """Every missing (point, label, seed) of the campaign, through the client, into the store."""
    from distributed import wait
    from distributed.scheduler import KilledWorker

    done = store.done_runs()
    # sorted, distinct (np.unique would import numpy.ma: 0.1 s)
    done_points = np.array(sorted({p for p, _, _ in done}), dtype=np.int64)
    have_points = set(store.parts("points"))
    field_cols = camp.field_columns
    rschema = runs_schema(field_cols)
    pschema = points_schema(field_cols, explicit_columns(camp.kind))
    chunks: dict[int, _Chunk] = {}
    heads = _task_heads(camp)
    summary = Summary()
    bars = _bars(camp, done, progress)
    # without a terminal (a log, CI, a notebook's subprocess): a line per finished chunk
    lines = progress and not bars
    n_total = n_chunks(camp)
    nworkers = max(1, len(client.scheduler_info().get("workers", {})))
    limit = in_flight or max(4, 3 * nworkers)

    def tasks() -> Iterator[dict[str, Any]]:
        for c in range(n_chunks(camp)):
            pts = chunk_table(camp, c)
            ch = _Chunk(pts)
            index = pts.index
            first_done = int(np.searchsorted(done_points, pts.lo))
            resumed = (first_done < len(done_points)
                       and int(done_points[first_done]) < pts.lo + len(pts))
            todo = []
            for spec in camp.specs:
                runs = pts.valid & camp.runs_points(spec.label, index)
                for seed in camp.seeds:
                    mine = np.flatnonzero(runs)
                    if resumed:
                        mine = np.array([k for k in mine.tolist()
                                         if (pts.lo + k, spec.label, seed) not in done],
                                        dtype=np.int64)
                    if len(mine):
                        todo.append(_task(heads[spec.label], c, seed, pts, mine))
            if not todo and c in have_points:
                continue
            ch.pending = len(todo)
            chunks[c] = ch
            if resumed:
                _reload(store, camp, ch)    # runs stored by an earlier, interrupted run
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

    store.start_writer()
    try:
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
                    if lines:
                        _chunk_line(camp, t["chunk"], n_total, len(ch.points), summary)
            refill()
    finally:
        store.flush()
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
    rows = result["runs"]
    n = len(rows)
    cols: dict[str, Any] = {k: list(map(itemgetter(k), rows)) for k in _ROW_KEYS}
    pos = np.array(cols["point"], dtype=np.int64) - ch.points.lo
    values = ch.points.values[pos]
    for j, c in enumerate(camp.field_columns):
        cols[c] = values[:, j]
    cols["label"] = pa.repeat(pa.scalar(t["label"], pa.string()), n)
    cols["solver"] = pa.repeat(pa.scalar(t["solver"], pa.string()), n)
    cols["seed"] = np.full(n, t["seed"], dtype=np.int64)
    for st, k in Counter(cols["status"]).items():
        summary.by_status[st] = summary.by_status.get(st, 0) + k
    runs = pa.table(cols, schema=rschema)
    sol = result["solutions"]
    stab = None
    if len(sol["point"]):
        pts = np.asarray(sol["point"], dtype=np.int64)
        m = len(pts)
        data = {"point": pts, "label": pa.repeat(pa.scalar(t["label"], pa.string()), m),
                "seed": np.full(m, t["seed"], dtype=np.int64), "index": _index_within(pts),
                **w_columns(sol["w"]),
                "real": sol["real"], "residual": sol["residual"],
                "condition": sol["condition"], "certified": sol["certified"],
                "certified_real": sol["certified_real"],
                "certified_nonreal": sol["certified_nonreal"], "box_radius": sol["box_radius"]}
        stab = pa.table(data, schema=SOLUTIONS_SCHEMA)
        c = np.asarray(sol["certified"], dtype=bool)
        pick = (lambda x: x) if c.all() else (lambda x: x[c])
        ch.boxes.append({"point": pick(pts), "centre": pick(sol["box_centre"]),
                         "radius": pick(sol["box_radius"]), "real": pick(sol["certified_real"]),
                         "nonreal": pick(sol["certified_nonreal"]),
                         "key": _run_key(camp, t["label"], t["seed"])})
        ch.conds.append((pts, sol["condition"]))
    store.write_task(runs, stab)
    summary.runs_done += n
    bar = bars.get(t["label"])
    if bar is not None:
        bar.update(n)


def _index_within(pts: np.ndarray) -> np.ndarray:
    """Each row's place among the consecutive rows of its point (0, 1, ...)."""
    first = np.flatnonzero(np.r_[True, pts[1:] != pts[:-1]])
    return np.arange(len(pts)) - np.repeat(first, np.diff(np.r_[first, len(pts)]))


_BOX_KEYS = ("point", "centre", "radius", "real", "nonreal")


def _chunk_boxes(ch: _Chunk) -> dict[str, np.ndarray]:
    """The certified boxes of the chunk's runs in run order (_run_key; stable). A task's boxes
    are one run (`key`), so its block moves whole; reloaded ones carry a run per box."""
    if not ch.boxes:
        return {"point": np.zeros(0, np.int64), "centre": np.zeros((0, 18)),
                "radius": np.zeros(0), "real": np.zeros(0, bool), "nonreal": np.zeros(0, bool)}
    if all("key" in x for x in ch.boxes):
        blocks = sorted(ch.boxes, key=itemgetter("key"))
        return {k: np.concatenate([x[k] for x in blocks]) for k in _BOX_KEYS}
    b = {k: np.concatenate([x[k] for x in ch.boxes]) for k in _BOX_KEYS}
    run = np.concatenate([x["run"] if "key" not in x else
                          np.full((len(x["point"]), 2), x["key"], dtype=np.int64)
                          for x in ch.boxes])
    order = np.lexsort((run[:, 1], run[:, 0]))
    return {k: v[order] for k, v in b.items()}


_ROW_KEYS = ("point", "status", "message", "time_s", "n_solutions", "n_real",
             *(f"paths_{k}" for k in PATH_KEYS))


def _run_key(camp: Campaign, label: str, seed: int) -> tuple[int, int]:
    """A run's place in the campaign (label, then seed, in file order): the verdict takes the
    boxes in this order, whatever order the tasks finished in."""
    labels = [s.label for s in camp.specs]
    return (labels.index(label) if label in labels else len(labels),
            camp.seeds.index(seed) if seed in camp.seeds else len(camp.seeds))


def _reload(store: Store, camp: Campaign, ch: _Chunk) -> None:
    """Certified boxes of runs an earlier campaign run stored for this chunk (recomputed from
    the stored solutions: a resumed chunk's verdict covers every run)."""
    from ..model.batched import geometry_of

    lo, hi = ch.points.lo, ch.points.lo + len(ch.points) - 1
    t = store.read("solutions", None, [("point", ">=", lo), ("point", "<=", hi)])
    if t.num_rows == 0:
        return
    pts = t["point"].to_numpy()
    g = geometry_of([ch.points.data[k] for k in (pts - lo).tolist()])
    cert = certify(g, w_of(t))
    c = cert.certified
    keys = {(lab, seed): _run_key(camp, lab, seed) for lab in set(t["label"].to_pylist())
            for seed in set(t["seed"].to_pylist())}
    run = np.array([keys[k] for k in zip(t["label"].to_pylist(), t["seed"].to_pylist(),
                                         strict=True)], dtype=np.int64).reshape(-1, 2)
    ch.boxes.append({"point": pts[c], "centre": cert.boxes()[c], "radius": cert.radius[c],
                     "real": cert.real[c], "nonreal": cert.nonreal[c], "run": run[c]})
    ch.conds.append((pts, t["condition"].to_numpy(zero_copy_only=False)))


def _max_condition(ch: _Chunk) -> tuple[np.ndarray, np.ndarray]:
    """Per point that has one, the largest finite condition number of its solutions (all
    runs): (points, values)."""
    none = np.zeros(0, dtype=np.int64), np.zeros(0)
    if not ch.conds:
        return none
    pts = np.concatenate([p for p, _ in ch.conds])
    cond = np.concatenate([np.asarray(c, dtype=float) for _, c in ch.conds])
    ok = np.isfinite(cond) & (cond > 0)
    pts, cond = pts[ok], cond[ok]
    if not len(pts):
        return none
    order = np.argsort(pts, kind="stable")
    pts, cond = pts[order], cond[order]
    first = np.flatnonzero(np.r_[True, pts[1:] != pts[:-1]])
    return pts[first], np.maximum.reduceat(cond, first)


def _on_valid(valid: np.ndarray, values: Any, type_: pa.DataType) -> pa.Array:
    """A column of the chunk's points: `values` on the valid points (in order), null on the
    others."""
    if valid.all():
        return pa.array(values, type_)
    out = np.full(len(valid), None, dtype=object)
    out[valid] = values if not isinstance(values, np.ndarray) else values.tolist()
    return pa.array(out, type_)


def _finish_chunk(store: Store, camp: Campaign, c: int, ch: _Chunk, pschema: pa.Schema) -> None:
    pts = ch.points
    valid = pts.valid
    cols: dict[str, Any] = {"point": pts.index}
    for j, k in enumerate(camp.field_columns):
        cols[k] = pts.values[:, j]
    for j, k in enumerate(explicit_columns(camp.kind)):
        if k in pschema.names and k not in camp.field_columns:
            cols[k] = pa.array(pts.explicit[:, j], pa.float64(), mask=~valid)
    cols["status"] = np.where(valid, "valid", "invalid").tolist()
    cols["reason"] = pts.reason
    b = _chunk_boxes(ch)
    v = point_verdicts(pts.index[valid], b["point"], b["centre"], b["radius"], b["real"],
                       b["nonreal"])
    cols["verdict"] = _on_valid(valid, v.status, pa.string())
    cols["verdict_reason"] = _on_valid(valid, v.reason, pa.string())
    cols["n_certified"] = _on_valid(valid, v.n_certified, pa.int64())
    cols["n_real"] = _on_valid(valid, v.n_real, pa.int64())
    mp, mv = _max_condition(ch)
    has = np.zeros(len(pts), dtype=bool)
    cond = np.zeros(len(pts))
    pos = mp - pts.lo
    has[pos], cond[pos] = True, mv
    cols["max_condition"] = pa.array(cond, pa.float64(), mask=~(has & valid))
    ctab = pa.table({"point": v.point, "index": _index_within(v.point),
                     **w_columns(v.roots[:, :9] + 1j * v.roots[:, 9:]),
                     "real": v.real, "box_radius": v.radius}, schema=CERTIFIED_SCHEMA)
    store.write_chunk(c, pa.table(cols, schema=pschema), ctab)


def _chunk_line(camp: Campaign, chunk: int, n_total: int, n_points: int,
                summary: Summary) -> None:
    """`campaign NAME: chunk 3/20 done (500 points); runs made: ok 1500, timeout 2`."""
    counts = ", ".join(f"{k} {v}" for k, v in sorted(summary.by_status.items()))
    print(f"campaign {camp.name}: chunk {chunk + 1}/{n_total} done ({n_points} points); "
          f"runs made: {counts or 'none'}", file=sys.stderr, flush=True)


def _bars(camp: Campaign, done: set, progress: bool) -> dict:
    if not progress or not sys.stderr.isatty():
        return {}
    from tqdm import tqdm

    out = {}
    for k, spec in enumerate(camp.specs):
        total = int(np.sum(camp.runs_points(spec.label, np.arange(camp.n_points))))
        total *= len(camp.seeds)
        have = sum(1 for (_, lab, _) in done if lab == spec.label)
        out[spec.label] = tqdm(total=total, initial=have, desc=spec.label, unit="FKP",
                               position=k, dynamic_ncols=True, file=sys.stderr)
    return out
