"""What a campaign report shows, computed once from a store for both the Markdown report and the
HTML page: each point's inputs and verdict, each label's runs at each point with the certified
roots they missed and the solutions no certified root matches (verified points only), and each
label's totals."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..tolerance import DISTINCT_TOL
from .tables import StoreData, certified_roots, grouped_solutions, load_store, match_roots


@dataclass
class LabelAtPoint:
    """One label's runs at one point (one per seed) and how they compare with the certified
    roots. `missed` and `spurious` are the most over the seeds, counted on ok runs at a
    verified point only; None where no such run exists (the label did not run there, its runs
    failed, or the point is not verified)."""

    runs: list[dict] = field(default_factory=list)
    missed: int | None = None
    spurious: int | None = None

    @property
    def judged(self) -> bool:
        """Whether an ok run was compared with a verified point's certified roots."""
        return self.missed is not None


@dataclass
class LabelTotals:
    """One label's totals over the store (the per-solver table)."""

    runs: int = 0
    status: dict[str, int] = field(default_factory=dict)
    solutions: int = 0
    missed: int = 0
    roots: int = 0              # certified roots of the verified points it ran on (ok runs)
    spurious: int = 0
    solutions_verified: int = 0  # its solutions at verified points
    times: list[float] = field(default_factory=list)


@dataclass
class Summary:
    """A store digested for reporting; per-point lists are in point order."""

    store: str
    data: StoreData
    point_ids: list[int]
    fields: list[str]
    values: dict[str, np.ndarray]
    status: list[str]
    reason: list[str | None]
    verdict: list[str | None]
    verdict_reason: list[str | None]
    n_real: list[int | None]
    n_certified: list[int | None]
    max_condition: list[float | None]
    labels: list[str]
    at: dict[str, dict[int, LabelAtPoint]]
    totals: dict[str, LabelTotals]
    seed_signatures: dict[tuple[str, int], dict[int, tuple]]
    counts_at: dict[int, set]            # point -> {(n_solutions, n_real)} of its ok runs
    runs_left_out: int                   # runs of points whose chunk is not finished

    @property
    def manifest(self) -> dict:
        return self.data.manifest

    def index(self, point: int) -> int:
        """The position of a point in the per-point lists."""
        return self._index[point]

    def __post_init__(self) -> None:
        self._index = {p: k for k, p in enumerate(self.point_ids)}

    def runs_at(self, label: str, point: int) -> list[dict]:
        """The label's runs at the point, by seed (none where it did not run)."""
        lp = self.at.get(label, {}).get(point)
        return lp.runs if lp is not None else []

    def disagreements(self) -> list[int]:
        """Points where ok runs differ in their (solutions, real) counts, or a run missed a
        certified root."""
        out = {p for p, s in self.counts_at.items() if len(s) > 1}
        out |= {p for d in self.at.values() for p, lp in d.items() if lp.missed}
        return sorted(out)


def summarise(store: str | Path) -> Summary:
    """Read a store and compare every ok run with its point's certified roots."""
    data = load_store(store)
    man = data.manifest
    pts = data.points
    point_ids = pts["point"].to_pylist()
    fields = list(man.get("fields", []))
    values = {f: np.array(pts[f].to_pylist(), dtype=float) for f in fields}
    verdict = pts["verdict"].to_pylist()
    verified = {p for p, v in zip(point_ids, verdict, strict=True) if v == "verified"}
    scale, origin = data.scale(), data.origin()
    roots = certified_roots(data.certified)
    sols = grouped_solutions(data.solutions)
    known = set(point_ids)
    all_runs = data.runs.to_pylist()
    runs = sorted((r for r in all_runs if r["point"] in known),
                  key=lambda r: (r["point"], r["seed"]))
    labels = list(man.get("labels", {}))
    at: dict[str, dict[int, LabelAtPoint]] = {lab: {} for lab in labels}
    totals = {lab: LabelTotals() for lab in labels}
    sig: dict[tuple[str, int], dict[int, tuple]] = {}
    counts_at: dict[int, set] = {}
    empty = np.zeros((0, 9), dtype=complex)
    for r in runs:
        lab, p = r["label"], r["point"]
        if lab not in at:
            labels.append(lab)
            at[lab], totals[lab] = {}, LabelTotals()
        lp = at[lab].setdefault(p, LabelAtPoint())
        lp.runs.append({k: r.get(k) for k in ("seed", "status", "message", "n_solutions",
                                              "n_real")})
        d = totals[lab]
        d.runs += 1
        d.status[r["status"]] = d.status.get(r["status"], 0) + 1
        if r["status"] != "ok":
            continue
        d.solutions += r["n_solutions"] or 0
        if r["time_s"] is not None:
            d.times.append(r["time_s"])
        counts_at.setdefault(p, set()).add((r["n_solutions"], r["n_real"]))
        w = sols.get((p, lab, r["seed"]), empty)
        if p in verified:
            rw, _ = roots.get(p, (empty, None))
            found, genuine = match_roots(rw, w, scale[p], DISTINCT_TOL, origin=origin[p])
            miss, spur = int(np.sum(~found)), int(np.sum(~genuine))
            d.missed += miss
            d.roots += len(rw)
            d.spurious += spur
            d.solutions_verified += len(w)
            lp.missed = max(miss, lp.missed or 0)
            lp.spurious = max(spur, lp.spurious or 0)
            sig.setdefault((lab, p), {})[r["seed"]] = tuple(np.flatnonzero(found)) + (spur,)
        else:
            n_re = int(np.sum(np.abs(w.imag).max(axis=1) <= 1e-8 * scale[p])) if len(w) else 0
            sig.setdefault((lab, p), {})[r["seed"]] = (len(w), n_re)
    return Summary(
        store=Path(store).as_posix(), data=data, point_ids=point_ids, fields=fields,
        values=values, status=pts["status"].to_pylist(), reason=pts["reason"].to_pylist(),
        verdict=verdict, verdict_reason=pts["verdict_reason"].to_pylist(),
        n_real=pts["n_real"].to_pylist(), n_certified=pts["n_certified"].to_pylist(),
        max_condition=pts["max_condition"].to_pylist(), labels=labels, at=at, totals=totals,
        seed_signatures=sig, counts_at=counts_at, runs_left_out=len(all_runs) - len(runs))
