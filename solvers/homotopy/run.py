"""All paths of one homotopy from t = 0 to t = 1: track to the endgame zone, try to finish
directly, send the paths that cannot (failed, ill-conditioned, or heading to infinity) through
the Cauchy endgame, classify every path."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from .corrector import newton
from .endgame import cauchy
from .homotopy import Homotopy
from .path_result import PathCode, PathResults
from .tracker import TrackOptions, TrackResult, track


def run_paths(hom: Homotopy, starts: np.ndarray, opts: TrackOptions, *,
              endgame_radius: float = 0.05, cond_max: float = 1e10,
              to_affine: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
              infinity_tol: float = 1e-8, infinity_guess: float = 1e-2,
              endgame: bool = True) -> PathResults:
    """to_affine(X) → (affine points, relative size of the homogenising coordinate) for
    projective tracking; None for affine tracking (divergence: |x| > opts.max_norm)."""
    p = starts.shape[0]
    one = np.ones(p, complex)
    code = np.full(p, int(PathCode.FAILED))
    reason: list[str | None] = [None] * p
    if endgame_radius > 0:
        a = track(hom, starts, 0 * one, (1 - endgame_radius) * one, opts)
    else:       # no endgame zone: straight to t = 1 (short parameter moves)
        endgame = False
        z = np.zeros(p, int)
        a = TrackResult(np.array(starts, dtype=complex), np.ones(p, bool), np.zeros(p, bool),
                        z, z.copy(), [None] * p)
    acc, rej = a.accepted.copy(), a.rejected.copy()
    for k in range(p):
        reason[k] = a.reason[k]
    code[a.diverged] = PathCode.AT_INFINITY
    live = np.flatnonzero(a.ok & ~a.diverged)
    b = track(hom, a.x[live], (1 - endgame_radius) * one[live] if endgame_radius > 0
              else 0 * one[live], one[live], opts)
    acc[live] += b.accepted
    rej[live] += b.rejected
    xend = a.x.copy()
    xend[live] = b.x
    fin = newton(hom, xend[live], one[live], 3, 1e-10)      # numpy reference evaluator
    xend[live] = fin.x
    _, hx = hom.evaluate_h(xend[live], one[live])
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(hx) if live.size else np.zeros(0)
    cond = np.where(np.isfinite(cond), cond, np.inf)
    # converged, or the last update already at rounding level (then the contraction test of
    # the corrector only sees noise)
    settled = fin.last <= 1e-11 * (1.0 + np.max(np.abs(fin.x), axis=1, initial=0.0))
    direct = b.ok & (fin.converged | settled) & (cond < cond_max)
    winding = np.zeros(p, int)
    used_eg = np.zeros(p, bool)
    near_inf = np.zeros(live.size, bool)
    if to_affine is not None and live.size:
        _, h0 = to_affine(xend[live])
        near_inf = h0 < 1e-6
    direct &= ~near_inf
    code[live[direct]] = PathCode.SUCCESS
    winding[live[direct]] = 1
    eg = live[~direct]
    if b.diverged.any():
        code[live[b.diverged]] = PathCode.AT_INFINITY
        eg = np.setdiff1d(eg, live[b.diverged])
    if endgame and eg.size:
        used_eg[eg] = True
        decided = None if to_affine is None else (lambda e: to_affine(e)[1] < infinity_tol)
        r = cauchy(hom, a.x[eg], endgame_radius, opts, decided=decided)
        xend[eg] = np.where(np.isfinite(r.x), r.x, xend[eg])
        winding[eg] = r.winding
        for j, k in enumerate(eg):
            if r.failed[j] or not np.all(np.isfinite(r.x[j])):
                reason[k] = reason[k] or "endgame: tracking around t = 1 failed"
    elif eg.size:
        for k in eg:
            reason[k] = reason[k] or "ill-conditioned or unfinished at t = 1 (no endgame)"
    # final measures at t = 1
    h, hx = hom.evaluate_h(xend, one)
    with np.errstate(all="ignore"):
        res = np.max(np.abs(h), axis=1)
        condition = np.linalg.cond(hx)
    accuracy = np.full(p, np.nan)
    accuracy[live] = fin.last / (1.0 + np.max(np.abs(fin.x), axis=1))
    if to_affine is not None:
        xa, h0 = to_affine(xend)
    else:
        xa = xend
        h0 = 1.0 / (1.0 + np.max(np.abs(xend), axis=1))
    for k in eg:
        if not np.all(np.isfinite(xend[k])):
            code[k] = PathCode.FAILED
            continue
        if h0[k] < infinity_tol or (to_affine is None and 1 / h0[k] > opts.max_norm):
            code[k] = PathCode.AT_INFINITY
        elif winding[k] == 0:
            # the endgame could not close its loops (winding above its limit, or tracking
            # failed on the circle): heading to infinity if the chart says so, else failed
            if h0[k] < infinity_guess:
                code[k] = PathCode.AT_INFINITY
                reason[k] = (f"endgame did not close; |X0|/|X| = {h0[k]:.1e} at the end, "
                             f"counted at infinity")
            else:
                code[k] = PathCode.FAILED
        elif res[k] > 1e-6 * (1 + np.max(np.abs(xend[k]))):
            # the endgame's estimate does not satisfy the system: no solution here
            code[k] = PathCode.AT_INFINITY if h0[k] < infinity_guess else PathCode.FAILED
            reason[k] = (reason[k] or "") + f"; endgame estimate has residual {res[k]:.1e}"
        elif winding[k] > 1 or condition[k] > cond_max:
            code[k] = PathCode.SINGULAR
        else:
            code[k] = PathCode.SUCCESS
    for k in range(p):
        if code[k] == PathCode.FAILED and not reason[k]:
            reason[k] = "did not reach t = 1"
    return PathResults(xa, code, reason, acc, rej, accuracy, res, condition, winding, used_eg)
