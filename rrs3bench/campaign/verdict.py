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
    n_real = int(np.sum(real[kept_a]))
    unclassified = int(np.sum(~(real[kept_a] | nonreal[kept_a])))
    n = len(kept_a)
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
                        centre[kept_a], radius[kept_a], real[kept_a])
