"""`campaign diff STORE_A STORE_B [--tol X]`: the same FKPs in two stores, compared.

Runs are keyed on the point's explicit geometry and inputs (so the two campaign files may name
their fields differently, or differ in a solver's version or options), its label and seed. For
runs ok in both, a solution of A with none of B within tol·scale (max-norm) is lost, one of B
with none of A new; a lost one with a new one within 1000·tol·scale is counted as moved instead.
Exit 0 same, 1 lost/new/moved solutions or changed statuses, 2 bad input or no common points.
"""

from __future__ import annotations

import sys

import numpy as np

from ..campaign.tables import grouped_solutions, load_store, match
from ..errors import InputError
from ..store.status import RunStatus

MOVE_FACTOR = 1000.0


def _keys(data) -> dict[int, tuple]:
    p = data.points
    cols = [p[c].to_pylist() for c in data.explicit_columns]
    out = {}
    for k, pt in enumerate(p["point"].to_pylist()):
        if p["status"][k].as_py() == "valid":
            out[pt] = tuple(float(f"{c[k]:.12g}") for c in cols)
    return out


def diff_stores(path_a: str, path_b: str, tol: float, out=sys.stdout) -> int:
    a, b = load_store(path_a), load_store(path_b)
    if a.kind != b.kind:
        raise InputError(path_b, "kind", f"a {b.kind} campaign, {path_a} is a {a.kind} one: "
                                         f"no point in common")
    ka, kb = _keys(a), _keys(b)
    inv_b = {v: p for p, v in kb.items()}
    common = {pa_: inv_b[v] for pa_, v in ka.items() if v in inv_b}
    if not common:
        raise InputError(path_b, "points", f"no point in common with {path_a}")
    scale = a.scale()
    runs_b = {}
    for r in b.runs.to_pylist():
        runs_b[(r["point"], r["label"], r["seed"])] = r
    sols_a, sols_b = grouped_solutions(a.solutions), grouped_solutions(b.solutions)
    empty = np.zeros((0, 9), dtype=complex)
    counts = {"compared": 0, "lost": 0, "new": 0, "moved": 0, "status": 0}
    examples: list[str] = []
    for r in a.runs.to_pylist():
        pb = common.get(r["point"])
        if pb is None:
            continue
        rb = runs_b.get((pb, r["label"], r["seed"]))
        if rb is None:
            continue
        counts["compared"] += 1
        where = f"point {r['point']} (B: {pb}) {r['label']} seed {r['seed']}"
        if r["status"] != rb["status"]:
            counts["status"] += 1
            examples.append(f"{where}: status {r['status']} -> {rb['status']}")
            continue
        if r["status"] != RunStatus.OK:
            continue
        wa = sols_a.get((r["point"], r["label"], r["seed"]), empty)
        wb = sols_b.get((pb, r["label"], r["seed"]), empty)
        t = tol * scale[r["point"]]
        in_b, in_a = match(wa, wb, t)
        lost, new = wa[~in_b], wb[~in_a]
        moved = 0
        if len(lost) and len(new):
            near_b, _ = match(lost, new, MOVE_FACTOR * t)
            moved = int(np.sum(near_b))
        nl, nn = len(lost) - moved, len(new) - moved
        counts["lost"] += nl
        counts["new"] += nn
        counts["moved"] += moved
        if nl or nn or moved:
            examples.append(f"{where}: {nl} lost, {nn} new, {moved} moved "
                            f"({len(wa)} -> {len(wb)} solutions)")
    if counts["compared"] == 0:
        raise InputError(path_b, "runs", f"no (point, label, seed) in common with {path_a}")
    print(f"{len(common)} common points, {counts['compared']} runs compared (tol {tol:g}·scale): "
          f"{counts['lost']} solutions lost, {counts['new']} new, {counts['moved']} moved, "
          f"{counts['status']} status changes", file=out)
    for line in examples[:50]:
        print("  " + line, file=out)
    if len(examples) > 50:
        print(f"  ... and {len(examples) - 50} more", file=out)
    changed = counts["lost"] + counts["new"] + counts["moved"] + counts["status"]
    return 1 if changed else 0
