"""The per-point verdict of a campaign: the union of every run's certified solutions.

The system has real coefficients, so the conjugate of a certified non-real box is a certified
box too: it joins the union (as rrs3bench.check.verdict pools conjugates). Certified boxes
are merged greedily (classified boxes first, then the smallest): a box that
overlaps a kept one may hold the same root and is dropped, so the kept boxes are pairwise
disjoint and hold distinct roots. A point is `verified` when 16 such boxes (the generic number
of solutions of the FKP) are kept, each certified real (conjugation-symmetric box around a real
centre) or non-real (box excluding the real space); otherwise `unverified`, with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..mechanisms.base import GENERIC_SOLUTIONS as N_SOLUTIONS
from .batch_certify import disjoint


@dataclass
class PointVerdict:
    status: str              # verified | unverified
    reason: str | None
    n_certified: int
    n_real: int | None       # certified real count (None unless verified)
    roots: np.ndarray        # (k, 18) kept box centres
    radius: np.ndarray       # (k,)
    real: np.ndarray         # (k,) certified real


def point_verdict(centre: np.ndarray, radius: np.ndarray, real: np.ndarray,
                  nonreal: np.ndarray) -> PointVerdict:
    """The verdict from the certified boxes of one point (all runs, all seeds)."""
    if centre.shape[0]:
        conj = np.flatnonzero(nonreal)
        flipped = centre[conj].copy()
        flipped[:, 9:] *= -1
        centre = np.concatenate([centre, flipped])
        radius = np.concatenate([radius, radius[conj]])
        real = np.concatenate([real, real[conj]])
        nonreal = np.concatenate([nonreal, nonreal[conj]])
    k = centre.shape[0]
    if k == 0:
        return PointVerdict("unverified", "no certified solution", 0, None,
                            np.zeros((0, 18)), np.zeros(0), np.zeros(0, dtype=bool))
    order = np.lexsort((radius, ~(real | nonreal)))
    dis = disjoint(centre, radius, centre, radius)
    mask = np.zeros(k, dtype=bool)
    for i in order:
        if dis[i, mask].all():
            mask[i] = True
    kept_a = order[mask[order]]
    return _verdict_of(centre[kept_a], radius[kept_a], real[kept_a], nonreal[kept_a])


@dataclass
class ChunkVerdicts:
    """point_verdict of many points: per point (in the order asked) status, reason,
    n_certified, n_real; the kept boxes of all of them, grouped by point in kept order."""

    status: list[str]
    reason: list[str | None]
    n_certified: list[int]
    n_real: list[int | None]
    point: np.ndarray        # (m,) the point of each kept box
    roots: np.ndarray        # (m, 18)
    radius: np.ndarray       # (m,)
    real: np.ndarray         # (m,)


def point_verdicts(points: np.ndarray, box_point: np.ndarray, centre: np.ndarray,
                   radius: np.ndarray, real: np.ndarray, nonreal: np.ndarray) -> ChunkVerdicts:
    """point_verdict for every point of `points` at once (box k belongs to point box_point[k];
    each point's boxes in the order given), with the same result. Overlapping pairs are found
    by a sweep along the coordinate that varies most, then tested in all 18 coordinates (the
    test of krawczyk.disjoint); the greedy merge runs over all points together, one rank of
    the merge order at a time."""
    points = np.asarray(points, dtype=np.int64)
    conj = np.flatnonzero(nonreal)
    flipped = centre[conj]
    flipped[:, 9:] *= -1
    grp = np.concatenate([box_point, box_point[conj]]).astype(np.int64, copy=False)
    c = np.concatenate([centre, flipped]).reshape(-1, 18)
    r = np.concatenate([radius, radius[conj]])
    re = np.concatenate([real, real[conj]]).astype(bool, copy=False)
    nr = np.concatenate([nonreal, nonreal[conj]]).astype(bool, copy=False)
    n = len(grp)
    # merge order: per point, classified first, then by radius, ties by position (np.lexsort is
    # stable): the original boxes before the conjugates
    idx = np.lexsort((r, ~(re | nr), grp))
    gi = grp[idx]
    starts = np.flatnonzero(np.r_[True, gi[1:] != gi[:-1]]) if n else idx
    rank = np.empty(n, dtype=np.int64)
    rank[idx] = np.arange(n) - np.repeat(starts, np.diff(np.r_[starts, n]))
    early, late = _overlapping_pairs(grp, c, r)
    swap = rank[early] > rank[late]
    early, late = np.where(swap, late, early), np.where(swap, early, late)
    kept = np.ones(n, dtype=bool)
    if len(late):
        rl = rank[late]
        by = np.argsort(rl, kind="stable")
        early, late, rl = early[by], late[by], rl[by]
        cut = np.flatnonzero(np.r_[True, rl[1:] != rl[:-1], True])
        for s0, s1 in zip(cut[:-1].tolist(), cut[1:].tolist(), strict=True):
            e, lt = early[s0:s1], late[s0:s1]
            kept[lt[kept[e]]] = False
    k_idx = idx[kept[idx]]
    kp = grp[k_idx]
    if np.all(points[1:] > points[:-1]):
        slot = np.searchsorted(points, kp)
    else:
        sorter = np.argsort(points, kind="stable")
        slot = sorter[np.searchsorted(points, kp, sorter=sorter)]
    m = len(points)
    n_cert = np.bincount(slot, minlength=m).tolist()
    n_real = np.bincount(slot, weights=re[k_idx], minlength=m).astype(int).tolist()
    uncl = np.bincount(slot, weights=~(re[k_idx] | nr[k_idx]), minlength=m).astype(int).tolist()
    counts = list(zip(n_cert, uncl, strict=True))
    of = {(nc, un): ("unverified", "no certified solution") if nc == 0 else _status(nc, un)
          for nc, un in set(counts)}
    st = [of[k] for k in counts]
    out = ChunkVerdicts([s for s, _ in st], [why for _, why in st], n_cert,
                        [x if s == "verified" else None for (s, _), x in zip(st, n_real,
                                                                               strict=True)],
                        kp, c[k_idx], r[k_idx], re[k_idx])
    return out


def _overlapping_pairs(grp: np.ndarray, c: np.ndarray, r: np.ndarray
                       ) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (a, b) of boxes of the same point that overlap: not disjoint by krawczyk.disjoint's
    test |c_a − c_b| > (r_a + r_b)(1 + 1e-12) in any coordinate. Candidates come from a sweep
    along one coordinate, sorted within each point: b follows a by at most r_a + the point's
    largest radius (with the same rounding, so no overlapping pair is missed). A box whose
    candidate at some offset fails has none further on (sorted, and rounding is monotone), so
    each offset looks only at the boxes that passed the one before; the candidates are then
    tested coordinate by coordinate, the widest first, each test on the pairs left (1-D
    temporaries: the (pairs, 18) ones cost more than the work)."""
    none = np.zeros(0, dtype=np.int64)
    if len(grp) < 2:
        return none, none
    spread = _reduce_rows(np.maximum, c) - _reduce_rows(np.minimum, c)     # np.ptp
    k = int(np.argmax(spread))
    s = np.argsort(c[:, k])                         # ties in any order: the pairs are the same
    s = s[np.argsort(grp[s], kind="stable")]
    gs, cs, rs = grp[s], c[s, k], r[s]
    m = len(s)
    first = np.flatnonzero(np.r_[True, gs[1:] != gs[:-1]])
    rmax = np.repeat(np.maximum.reduceat(rs, first), np.diff(np.r_[first, m]))
    bound = (rs + rmax) * (1 + 1e-12)
    aa, bb = [], []
    live = np.arange(m - 1)
    o = 1
    while len(live):
        nxt = live + o
        live = live[(gs[nxt] == gs[live]) & (cs[nxt] - cs[live] <= bound[live])]
        aa.append(s[live])
        bb.append(s[live + o])
        o += 1
        live = live[live < m - o]
    a, b = np.concatenate(aa), np.concatenate(bb)
    lim = (r[a] + r[b]) * (1 + 1e-12)
    for j in np.argsort(-spread, kind="stable").tolist():   # the widest first: most fail there
        x = c[:, j]
        keep = ~(np.abs(x[a] - x[b]) > lim)
        if not keep.all():
            a, b, lim = a[keep], b[keep], lim[keep]
    return a, b


def _reduce_rows(op: np.ufunc, x: np.ndarray, block: int = 16) -> np.ndarray:
    """op.reduce(x, axis=0) of an (n, m) array, the same values, by blocks of rows laid side by
    side (numpy reduces a tall narrow array one short row at a time)."""
    q = len(x) // block * block
    if q == 0:
        return op.reduce(x, axis=0)
    head = op.reduce(x[:q].reshape(-1, block * x.shape[1]), axis=0).reshape(block, -1)
    return op.reduce(np.concatenate([head, x[q:]]), axis=0)


def _status(n: int, unclassified: int) -> tuple[str, str | None]:
    if n == N_SOLUTIONS and unclassified == 0:
        return "verified", None
    if n > N_SOLUTIONS:
        return "unverified", f"{n} disjoint certified boxes: more than 16"
    if unclassified:
        return "unverified", (f"{unclassified} certified box(es) neither real nor excluding "
                              f"the real space")
    return "unverified", f"{n} of 16 solutions certified"


def _verdict_of(centre: np.ndarray, radius: np.ndarray, real: np.ndarray,
                nonreal: np.ndarray) -> PointVerdict:
    """The verdict of a point from its kept (pairwise disjoint) boxes, in order."""
    n = len(radius)
    status, reason = _status(n, int(np.sum(~(real | nonreal))))
    return PointVerdict(status, reason, n, int(np.sum(real)) if status == "verified" else None,
                        centre, radius, real)
