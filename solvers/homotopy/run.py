"""All paths of one homotopy from t = 0 to t = 1: track to the endgame zone, try to finish
directly, send the paths that cannot (failed, ill-conditioned, or heading to infinity) through
the Cauchy endgame, classify every path."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from .corrector import newton
from .endgame import cauchy
from .homotopy import Homotopy
from .path_result import PathCode, PathResults
from .tracker import TrackOptions, TrackResult, track

#: |X0|/|X| below this at t = 1 - r (projective tracking): the path may have jumped onto the
#: solutions at infinity of the homotopy (eco10's: 5e-23). For t < 1 the gamma trick keeps
#: every path finite, and most paths bound for infinity at t = 1 are still at |X0|/|X| ~ r^s
#: there with a small s (not all: eco-5's total-degree start)
JUMPED_H = 1e-12


def run_paths(hom: Homotopy, starts: np.ndarray, opts: TrackOptions, *,
              endgame_radius: float = 0.05, cond_max: float = 1e10,
              to_affine: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]] | None = None,
              infinity_tol: float = 1e-8, infinity_guess: float = 1e-2,
              infinity_singular: float = 1e-4, endgame: bool = True) -> PathResults:
    """to_affine(X) → (affine points, relative size of the homogenising coordinate) for
    projective tracking; None for affine tracking (divergence: |x| > opts.max_norm). In
    projective tracking a singular end with |X0|/|X| below infinity_singular (10× that with
    winding > 1) counts at infinity."""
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
    if to_affine is not None and endgame_radius > 0:
        _track_jumped_again(hom, starts, a, endgame_radius, opts, to_affine)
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
        cond = _cond(hx) if live.size else np.zeros(0)
    cond = np.where(np.isfinite(cond), cond, np.inf)
    # converged, or the last update already at rounding level (then the contraction test of
    # the corrector only sees noise)
    settled = fin.last <= 1e-11 * (1.0 + np.max(np.abs(fin.x), axis=1, initial=0.0))
    direct = b.ok & (fin.converged | settled) & (cond < cond_max)
    winding = np.zeros(p, int)
    used_eg = np.zeros(p, bool)
    # paths counted at infinity that may end on a large finite root: (path, point, 1 − t)
    maybe_finite: list[tuple[int, np.ndarray, float]] = []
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
    if endgame and eg.size and to_affine is not None:
        # projective tracking: a path whose |X0|/|X| falls geometrically as 1 − t shrinks
        # along the real segment heads to infinity; the Cauchy loops (most of a solve's time
        # for such paths, which rarely close) are not needed to say so
        gone, last, at = _heading_to_infinity(hom, a.x[eg], endgame_radius, opts, to_affine)
        if gone.any():
            used_eg[eg[gone]] = True
            code[eg[gone]] = PathCode.AT_INFINITY
            for k in eg[gone]:
                reason[k] = "|X0|/|X| falls geometrically as t → 1: heading to infinity"
            maybe_finite += list(zip(eg[gone], last[gone], at[gone], strict=True))
            eg = eg[~gone]
    if endgame and eg.size:
        used_eg[eg] = True
        decided = None if to_affine is None else (lambda e: to_affine(e)[1] < infinity_tol)

        def solves(e: np.ndarray) -> np.ndarray:
            with np.errstate(all="ignore"):
                hv, _ = hom.evaluate_h(e, np.ones(e.shape[0], complex))
                return np.max(np.abs(hv), axis=1) <= 1e-6 * (1 + np.max(np.abs(e), axis=1))

        def near_infinity(e: np.ndarray) -> np.ndarray:
            if to_affine is None:
                return np.zeros(e.shape[0], bool)
            with np.errstate(all="ignore"):
                return to_affine(e)[1] < infinity_guess

        def accept(e: np.ndarray) -> np.ndarray:
            """Estimates that solve the target, or lie near infinity."""
            return solves(e) | near_infinity(e)

        def regular(e: np.ndarray) -> np.ndarray:
            """Estimates that solve the target closely, away from infinity."""
            with np.errstate(all="ignore"):
                hv, _ = hom.evaluate_h(e, np.ones(e.shape[0], complex))
                close = np.max(np.abs(hv), axis=1) <= 1e-8 * (1 + np.max(np.abs(e), axis=1))
            return close & ~near_infinity(e)

        def finite_bound(e: np.ndarray, now: np.ndarray | None = None) -> np.ndarray:
            """Paths not seen heading to infinity (worth another radius or another try): the
            homogenising coordinate not small, and (given the base points one radius further
            in) not shrinking."""
            with np.errstate(all="ignore"):
                h = to_affine(e)[1]
                if now is None:
                    return h >= infinity_guess
                h_now = to_affine(now)[1]
                return (h_now >= infinity_guess) & (h_now >= 0.9 * h)

        # projective tracking: more rounds, so that the circles can shrink below a branch
        # point close to t = 1 (0.05 · 0.25⁹ ≈ 2e-7)
        r = cauchy(hom, a.x[eg], endgame_radius, opts, decided=decided, accept=accept,
                   regular=regular, rounds=6 if to_affine is None else 10,
                   retry=None if to_affine is None else finite_bound, max_misses=3)
        if to_affine is not None:
            # a branch point close to t = 1 and near the real segment defeats the inward moves
            # along that segment: once more, from a smaller radius (fewer branch points inside
            # the circle to pass on the way round), with loops based on the ray t = 1 + i·r
            # (paths whose |X0|/|X| halves on the way in, 1 − t from 0.05 to 0.05/64, are
            # heading to infinity: not again)
            last = np.where(np.all(np.isfinite(r.x), axis=1)[:, None], r.x, xend[eg])
            again = np.flatnonzero(~r.converged & finite_bound(last))
            rt = endgame_radius / 64
            mv = track(hom, a.x[eg[again]], (1 - endgame_radius) * one[again],
                       (1 - rt) * one[again], opts)
            with np.errstate(all="ignore"):
                h_in = to_affine(mv.x)[1]
                go = mv.ok & (h_in >= infinity_guess) & (h_in >= 0.5 * to_affine(
                    a.x[eg[again]])[1])
            again = again[go]
            if again.size:
                r2 = cauchy(hom, mv.x[go], rt, opts, decided=decided, accept=accept,
                            regular=regular, rounds=8, retry=finite_bound, turn=-np.pi / 2)
                won = again[r2.converged]
                for fld in ("x", "winding", "converged", "failed"):
                    getattr(r, fld)[won] = getattr(r2, fld)[r2.converged]
        tracked_end = xend.copy()       # where the tracking to t = 1 got
        xend[eg] = np.where(np.isfinite(r.x), r.x, xend[eg])
        winding[eg] = r.winding
        if to_affine is not None:
            # a regular endpoint (winding 1) from the endgame: Newton at t = 1 to full accuracy
            reg = eg[(r.winding == 1) & np.all(np.isfinite(r.x), axis=1)]
            if reg.size:
                pol = newton(hom, xend[reg], one[reg], 4, 1e-12)
                keep = np.all(np.isfinite(pol.x), axis=1) & (pol.last <= pol.first)
                xend[reg[keep]] = pol.x[keep]
                # Newton does not settle: not a regular root (a jumped or unfinished loop)
                lost = reg[~(pol.converged | (pol.last <= 1e-11 * (1 + np.max(
                    np.abs(pol.x), axis=1))))]
                winding[lost] = 0
                for k in lost:
                    reason[k] = "endgame: winding 1 but Newton at t = 1 does not converge"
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
        condition = _cond(hx)
    accuracy = np.full(p, np.nan)
    accuracy[live] = fin.last / (1.0 + np.max(np.abs(fin.x), axis=1))
    if to_affine is not None:
        xa, h0 = to_affine(xend)
        with np.errstate(all="ignore"):
            h0_tracked = to_affine(tracked_end)[1] if endgame and eg.size else h0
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
            if h0[k] < infinity_guess or (to_affine is not None
                                          and h0_tracked[k] < infinity_guess):
                code[k] = PathCode.AT_INFINITY
                h_far = h0[k] if to_affine is None else min(h0[k], h0_tracked[k])
                reason[k] = (f"endgame did not close; |X0|/|X| = {h_far:.1e} at the end, "
                             f"counted at infinity")
                maybe_finite.append((k, a.x[k], endgame_radius))
            else:
                code[k] = PathCode.FAILED
        elif res[k] > 1e-6 * (1 + np.max(np.abs(xend[k]))):
            # the endgame's estimate does not satisfy the system: no solution here; at
            # infinity if the estimate or (projective) the tracking's end is far out
            far = h0[k] < infinity_guess or (to_affine is not None
                                             and h0_tracked[k] < infinity_guess)
            code[k] = PathCode.AT_INFINITY if far else PathCode.FAILED
            reason[k] = "; ".join(filter(None, [reason[k], f"endgame estimate has residual "
                                                             f"{res[k]:.1e}"]))
        elif to_affine is not None and ((winding[k] > 1 and h0[k] < 10 * infinity_singular)
                                        or (condition[k] > cond_max
                                            and h0[k] < infinity_singular)):
            if winding[k] == 1 and accuracy[k] <= 1e-14 and res[k] <= 1e-13:
                # Newton at t = 1 settled to rounding level away from X0 = 0: a finite root
                # so large (i1: |x| ~ 1e5-3e7) that the chart calls it ill-conditioned; a
                # root at infinity would draw Newton to X0 = 0 itself
                code[k] = PathCode.SINGULAR
                reason[k] = (f"a large root: Newton settles at |X0|/|X| = {h0[k]:.1e} "
                             f"(condition on the chart {condition[k]:.1e})")
                continue
            # singular and this far out on the chart: a path still on its way to infinity
            code[k] = PathCode.AT_INFINITY
            reason[k] = f"singular end with |X0|/|X| = {h0[k]:.1e}, counted at infinity"
        elif winding[k] > 1 or condition[k] > cond_max:
            code[k] = PathCode.SINGULAR
        else:
            code[k] = PathCode.SUCCESS
    if maybe_finite and to_affine is not None and endgame:
        # a large finite root (|x| ~ 1e4: |X0|/|X| ~ 1e-4, the chart's condition ~1e10) looks
        # like a root at infinity to both tests above (discret3s): |X0|/|X| levels off only
        # closer to t = 1, and the endgame's loops need not close. Such a path, tracked on to
        # t = 1 and ending on a regular root not found by another path, is that root. (Not
        # without the endgame: a quick pass wanting only the regular roots it reaches.)
        idx = np.array([k for k, _, _ in maybe_finite])
        root, xr = _settles_at_a_new_root(
            hom, np.array([x for _, x, _ in maybe_finite]),
            np.array([r for _, _, r in maybe_finite]), opts,
            cond_max, to_affine, xa[code == PathCode.SUCCESS])
        if root.any():
            k = idx[root]
            xend[k] = xr[root]
            code[k] = PathCode.SUCCESS
            winding[k] = 1
            for j in k:
                reason[j] = f"{reason[j]}; but the path tracks on to a regular root at t = 1"
            hk, hxk = hom.evaluate_h(xend[k], one[k])
            with np.errstate(all="ignore"):
                res[k] = np.max(np.abs(hk), axis=1)
                condition[k] = _cond(hxk)
            xa[k] = to_affine(xend[k])[0]
    for k in range(p):
        if code[k] == PathCode.FAILED and not reason[k]:
            reason[k] = "did not reach t = 1"
    return PathResults(xa, code, reason, acc, rej, accuracy, res, condition, winding, used_eg)


def _track_jumped_again(hom: Homotopy, starts: np.ndarray, a: TrackResult, r: float,
                        opts: TrackOptions,
                        to_affine: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]
                        ) -> None:
    """Paths of `a` (tracked to t = 1 - r) that reached the solutions at infinity on the way
    (|X0|/|X| < JUMPED_H): tracked again from their starts with steps a hundred times more
    careful, `a` updated in place. One still there goes on to be classified: it may be a path
    to infinity of a high order (eco-5's total-degree start has some), or one that jumped
    again (the polyhedral start retries it when it fails)."""
    with np.errstate(all="ignore"):
        jumped = a.ok & ~a.diverged & (to_affine(a.x)[1] < JUMPED_H)
    idx = np.flatnonzero(jumped)
    if not idx.size:
        return
    careful = replace(opts, step_target=opts.step_target / 100,
                      step_max_error=opts.step_max_error / 10, h_max=min(opts.h_max, 0.05),
                      max_steps=max(10 * opts.max_steps, 20000))
    one = np.ones(idx.size, complex)
    b = track(hom, starts[idx], 0 * one, (1 - r) * one, careful)
    a.x[idx] = b.x
    a.ok[idx] = b.ok
    a.diverged[idx] = b.diverged
    a.accepted[idx] += b.accepted
    a.rejected[idx] += b.rejected
    for j, k in enumerate(idx):
        a.reason[k] = b.reason[j]


def _cond(a: np.ndarray) -> np.ndarray:
    """κ₂ of each matrix of a stack; inf where a matrix has non-finite entries (a path that
    broke down), which would make the SVD raise "did not converge" for the whole stack."""
    out = np.full(a.shape[0], np.inf)
    good = np.all(np.isfinite(a), axis=(1, 2))
    if good.any():
        out[good] = np.linalg.cond(a[good])
    return out


def _heading_to_infinity(hom: Homotopy, x: np.ndarray, r0: float, opts: TrackOptions,
                         to_affine: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
                         shrink: float = 0.25, steps: int = 9, ratio: float = 0.92,
                         drift: float = 0.05) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Paths at t = 1 − r0 (points x) that head to infinity, told without Cauchy loops.
    Near t = 1 a path's |X0|/|X| behaves like h* + a·(1 − t)^s (s > 0): h* = 0 at infinity,
    where h shrinks by the same factor shrink^s at every radius; h* > 0 at a finite endpoint,
    where the factor climbs towards 1. Tracked in along the real segment to
    1 − r0·shrink^k (k = 1 … steps), a path counts at infinity once h fell by at least
    `ratio` at three radii in a row with factors that did not climb by more than `drift`.
    Returns that mask, each path's last point and its 1 − t there."""
    one = np.ones(x.shape[0], complex)
    with np.errstate(all="ignore"):
        hs = [to_affine(x)[1]]
    live = np.isfinite(hs[0])
    gone = np.zeros(x.shape[0], bool)
    cur = np.array(x, dtype=complex)
    at = np.full(x.shape[0], r0)        # each path's 1 − t at cur
    r = r0
    for k in range(steps):
        idx = np.flatnonzero(live & ~gone)
        if not idx.size:
            break
        h_new = np.full(x.shape[0], np.nan)
        res = track(hom, cur[idx], (1 - r) * one[idx], (1 - shrink * r) * one[idx], opts)
        cur[idx] = res.x
        at[idx] = shrink * r
        with np.errstate(all="ignore"):
            h_new[idx] = to_affine(res.x)[1]
        live[idx] = res.ok & ~res.diverged & np.isfinite(h_new[idx])
        hs.append(h_new)
        r *= shrink
        if k >= 2:
            with np.errstate(all="ignore"):
                f = np.array(hs[-4:])
                q = f[1:] / f[:-1]
                steady = np.all(q < ratio, axis=0) & (q[2] <= q[1] + drift) & (
                    q[1] <= q[0] + drift)
            gone |= live & steady
    return gone, cur, at


def _settles_at_a_new_root(hom: Homotopy, x: np.ndarray, r: np.ndarray, opts: TrackOptions,
                           cond_max: float,
                           to_affine: Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]],
                           known: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Which of the points x (at t = 1 − r) track on to t = 1 and end, after Newton, on a
    regular root (settled, solving the target, condition below cond_max for its size, not at
    infinity) distinct from the affine roots `known` and from each other; the end points."""
    one = np.ones(x.shape[0], complex)
    tr = track(hom, x, 1 - r.astype(complex), one, opts)
    fin = newton(hom, tr.x, one, 4, 1e-10)
    with np.errstate(all="ignore"):
        hv, hx = hom.evaluate_h(fin.x, one)
        cond = _cond(hx)
        aff, h0 = to_affine(fin.x)
        size = 1.0 + np.max(np.abs(fin.x), axis=1)
        # condition 1e8-1e9 on the chart: Newton's contraction test sees noise, so the last
        # update and the residual decide
        settled = fin.converged | (fin.last <= 1e-8 * size)
        solves = np.max(np.abs(hv), axis=1) <= 1e-10 * size
    # the chart's condition grows with the root's size (~1e10 at |x| ~ 8000 for a root of
    # condition 1e8 in the case's coordinates): cond_max scaled by 1/h0
    ok = tr.ok & ~tr.diverged & settled & solves & (cond * h0 < cond_max) & (h0 > 1e-6) & \
        np.all(np.isfinite(aff), axis=1)
    seen = [np.asarray(v) for v in known]
    for k in np.flatnonzero(ok):
        scale = 1.0 + np.max(np.abs(aff[k]))
        if any(np.max(np.abs(aff[k] - v)) <= 1e-8 * scale for v in seen):
            ok[k] = False
        else:
            seen.append(aff[k])
    return ok, fin.x
