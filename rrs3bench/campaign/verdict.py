"""The per-point verdict of a campaign: the union of every run's certified solutions.

The system has real coefficients, so the conjugate of a certified non-real box is a certified
box too: it joins the union (as rrs3bench.verdict pools conjugates). Certified boxes are merged
greedily (classified boxes first, then the smallest): a box that
overlaps a kept one may hold the same root and is dropped, so the kept boxes are pairwise
disjoint and hold distinct roots. A point is `verified` when 16 such boxes (the generic number
of solutions of the FKP) are kept, each certified real (conjugation-symmetric box around a real
centre) or non-real (box excluding the real space); otherwise `unverified`, with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .krawczyk import disjoint

N_SOLUTIONS = 16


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


#: Bound on the elements of one batch's (points, boxes, boxes, 18) overlap array.
_BATCH_ELEMENTS = 1_000_000


def point_verdicts(points: np.ndarray, box_point: np.ndarray, centre: np.ndarray,
                   radius: np.ndarray, real: np.ndarray,
                   nonreal: np.ndarray) -> list[PointVerdict]:
    """point_verdict for every point of `points` at once, from the boxes of all of them (box k
    belongs to point box_point[k]; each point's boxes in the order given). The same verdicts as
    one point_verdict call per point, with the greedy merge run over a batch of points at a
    time (padded to the largest number of boxes)."""
    out: dict[int, PointVerdict] = {}
    empty = PointVerdict("unverified", "no certified solution", 0, None,
                         np.zeros((0, 18)), np.zeros(0), np.zeros(0, dtype=bool))
    if box_point.size == 0:
        return [empty for _ in points]
    # each point's boxes, then the conjugates of its non-real ones, as point_verdict does
    conj = np.flatnonzero(nonreal)
    flipped = centre[conj].copy()
    flipped[:, 9:] *= -1
    grp = np.concatenate([box_point, box_point[conj]])
    c = np.concatenate([centre, flipped])
    r = np.concatenate([radius, radius[conj]])
    re = np.concatenate([real, real[conj]])
    nr = np.concatenate([nonreal, nonreal[conj]])
    tail = np.concatenate([np.zeros(len(box_point), bool), np.ones(len(conj), bool)])
    # within a point: the original boxes in their order, then the conjugates in theirs; sorted
    # classified first, then by radius (ties by that position), as np.lexsort in point_verdict
    pos = np.lexsort((np.arange(len(grp)), tail, grp))
    idx = pos[np.lexsort((r[pos], ~(re[pos] | nr[pos]), grp[pos]))]   # stable: ties keep pos
    g_sorted = grp[idx]
    starts = np.flatnonzero(np.r_[True, g_sorted[1:] != g_sorted[:-1]])
    counts = np.diff(np.r_[starts, len(idx)])
    uniq = g_sorted[starts]
    rank = np.arange(len(idx)) - np.repeat(starts, counts)
    k_max = int(counts.max())
    per = max(1, _BATCH_ELEMENTS // (k_max * k_max * 18))
    for b0 in range(0, len(uniq), per):
        b1 = min(b0 + per, len(uniq))
        sel = slice(int(starts[b0]), int(starts[b1 - 1] + counts[b1 - 1]))
        rows = np.repeat(np.arange(b1 - b0), counts[b0:b1])
        cols = rank[sel]
        kk = int(counts[b0:b1].max())
        cb = np.zeros((b1 - b0, kk, 18))
        rb = np.zeros((b1 - b0, kk))
        valid = np.zeros((b1 - b0, kk), dtype=bool)
        cb[rows, cols] = c[idx[sel]]
        rb[rows, cols] = r[idx[sel]]
        valid[rows, cols] = True
        gap = np.abs(cb[:, :, None, :] - cb[:, None, :, :])
        dis = np.any(gap > (rb[:, :, None] + rb[:, None, :])[..., None] * (1 + 1e-12), axis=3)
        mask = np.zeros_like(valid)
        for j in range(kk):
            mask[:, j] = valid[:, j] & np.all(dis[:, j, :] | ~mask, axis=1)
        for q in range(b1 - b0):
            s0, n = int(starts[b0 + q]), int(counts[b0 + q])
            keep = idx[s0:s0 + n][mask[q, :n]]
            out[int(uniq[b0 + q])] = _verdict_of(c[keep], r[keep], re[keep], nr[keep])
    return [out.get(int(p), empty) for p in points]


def _verdict_of(centre: np.ndarray, radius: np.ndarray, real: np.ndarray,
                nonreal: np.ndarray) -> PointVerdict:
    """The verdict of a point from its kept (pairwise disjoint) boxes, in order."""
    n_real = int(np.sum(real))
    unclassified = int(np.sum(~(real | nonreal)))
    n = len(radius)
    if n == N_SOLUTIONS and unclassified == 0:
        status, reason = "verified", None
    elif n > N_SOLUTIONS:
        status, reason = "unverified", f"{n} disjoint certified boxes: more than 16"
    elif unclassified:
        status, reason = "unverified", (f"{unclassified} certified box(es) neither real nor "
                                        f"excluding the real space")
    else:
        status, reason = "unverified", f"{n} of 16 solutions certified"
    return PointVerdict(status, reason, n, n_real if status == "verified" else None,
                        centre, radius, real)
