"""numba kernel of the neighbour continuation (sweep.py): all paths of one parameter homotopy
M(τ(t)) = M0 + τ(t)·dM (τ the gamma arc), from t = 0 to t = 1 in one compiled call, each path
with its own adaptive RK4 predictor and Newton corrector (the rules of tracker.track and
compiled.newton, written out per path so that no Python runs between steps), then a Newton
polish at t = 1 to rounding level, the condition of each endpoint and the smallest distance
between two endpoints. No endgame: the targets of a sweep are regular (a path that ends
singular fails the polish, and sweep.py solves that point afresh with the complete tracker).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .compiled import _hj, _phi, _solve3, _tangent, finite, newton_step

OK = 0              # reached t = 1 and polished
FAILED = 1          # step size below h_min, too many steps, or the polish did not converge
DIVERGED = 2        # |x| beyond max_norm (heading to infinity)


@njit(cache=True)
def _correct(y, t1, m0, dm, gam, iters, tol, hb, jac, d, dx):
    """Newton at t1 on y (in place): (converged, first update)."""
    p, _ = _phi(t1, gam, True)
    good = False
    prev = 0.0
    first = np.inf
    for k in range(iters):
        _hj(y, m0, dm, p, hb, jac, False, d)
        if not _solve3(jac, hb, dx):
            return False, np.inf
        good, nrm = newton_step(y, dx, k, tol, prev)
        if k == 0:
            first = nrm
        prev = nrm
        if k > 0 and good:
            break
    return good and finite(y), first


@njit(cache=True)
def _cond(x, m0, dm, gam, hb, jac, d):
    """κ∞ of ∂H/∂x at t = 1 (through its inverse, column by column)."""
    p, _ = _phi(1.0 + 0.0j, gam, True)
    _hj(x, m0, dm, p, hb, jac, False, d)
    norm = 0.0
    for r in range(3):
        norm = max(norm, abs(jac[r, 0]) + abs(jac[r, 1]) + abs(jac[r, 2]))
    inv = np.empty((3, 3), np.complex128)
    a = np.empty((3, 3), np.complex128)
    e = np.empty(3, np.complex128)
    col = np.empty(3, np.complex128)
    for c in range(3):
        for r in range(3):
            a[r, 0] = jac[r, 0]
            a[r, 1] = jac[r, 1]
            a[r, 2] = jac[r, 2]
            e[r] = 1.0 if r == c else 0.0
        if not _solve3(a, e, col):
            return np.inf
        for r in range(3):
            inv[r, c] = col[r]
    ninv = 0.0
    for r in range(3):
        ninv = max(ninv, abs(inv[r, 0]) + abs(inv[r, 1]) + abs(inv[r, 2]))
    return norm * ninv


@njit(cache=True)
def track_arc(x0, m0, dm, gam, h_init, h_max, h_min, step_target, step_max_error, tol,
              iters, max_steps, max_norm):
    """Track x0 (P, 3) from t = 0 to 1. Returns (x (P, 3), code (P,), accepted (P,),
    rejected (P,), accuracy (P,) last polish update relative to 1 + |x|, condition (P,),
    smallest relative max-norm distance between two OK endpoints)."""
    n = x0.shape[0]
    x = x0.copy()
    code = np.full(n, FAILED, np.int64)
    acc = np.zeros(n, np.int64)
    rej = np.zeros(n, np.int64)
    accuracy = np.full(n, np.inf)
    cond = np.full(n, np.inf)
    hb = np.empty(3, np.complex128)
    jac = np.empty((3, 3), np.complex128)
    d = np.empty(3, np.complex128)
    dx = np.empty(3, np.complex128)
    k1 = np.empty(3, np.complex128)
    k2 = np.empty(3, np.complex128)
    k3 = np.empty(3, np.complex128)
    k4 = np.empty(3, np.complex128)
    y = np.empty(3, np.complex128)
    one = 1.0 + 0.0j
    for q in range(n):
        xq = x[q]
        s = 0.0
        h = h_init
        steps = 0
        while True:
            steps += 1
            if steps > max_steps:
                break
            hs = min(h, 1.0 - s)
            last = s + hs >= 1.0 - 1e-14
            t0 = s + 0.0j
            t1 = one if last else (s + hs) + 0.0j
            # RK4 predictor along dt = 1 (the real segment of t; the arc is inside τ)
            _tangent(xq, t0, one, m0, dm, gam, True, k1, hb, jac, d)
            for c in range(3):
                y[c] = xq[c] + 0.5 * hs * k1[c]
            _tangent(y, t0 + 0.5 * hs, one, m0, dm, gam, True, k2, hb, jac, d)
            for c in range(3):
                y[c] = xq[c] + 0.5 * hs * k2[c]
            _tangent(y, t0 + 0.5 * hs, one, m0, dm, gam, True, k3, hb, jac, d)
            for c in range(3):
                y[c] = xq[c] + hs * k3[c]
            _tangent(y, t0 + hs, one, m0, dm, gam, True, k4, hb, jac, d)
            for c in range(3):
                y[c] = xq[c] + hs / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c])
            good = finite(y)
            first = np.inf
            if good:
                good, first = _correct(y, t1, m0, dm, gam, iters, tol, hb, jac, d, dx)
            size = 1.0
            for c in range(3):
                size = max(size, 1.0 + abs(y[c]))
            err = first / size
            good = good and err <= step_max_error
            if err > 0.0 and np.isfinite(err):
                grow = min(max(0.8 * (step_target / err) ** 0.2, 0.6), 2.5)
            elif err == 0.0:
                grow = 2.5
            else:
                grow = 0.5
            if good:
                for c in range(3):
                    xq[c] = y[c]
                acc[q] += 1
                s = 1.0 if last else s + hs
                if size > max_norm:
                    code[q] = DIVERGED
                    break
                if last:
                    code[q] = OK
                    break
                h = min(hs * grow, h_max)
            else:
                rej[q] += 1
                h = min(hs * min(grow, 0.5), h_max)
                if h < h_min:
                    break
        if code[q] != OK:
            continue
        # polish at t = 1 to rounding level: stop when the updates stop contracting
        p1, _ = _phi(one, gam, True)
        prev = np.inf
        for k in range(6):
            _hj(xq, m0, dm, p1, hb, jac, False, d)
            if not _solve3(jac, hb, dx):
                prev = np.inf
                break
            nrm = 0.0
            big = 0.0
            for c in range(3):
                nrm = max(nrm, abs(dx[c]))
                big = max(big, abs(xq[c]))
            rel = nrm / (1.0 + big)
            if k > 0 and rel > 0.5 * prev:
                break
            for c in range(3):
                xq[c] -= dx[c]
            prev = rel
            if rel < 1e-14:
                break
        accuracy[q] = prev
        if not prev < 1e-11 or not finite(xq):
            code[q] = FAILED
            continue
        cond[q] = _cond(xq, m0, dm, gam, hb, jac, d)
    dmin = np.inf
    for a in range(n):
        if code[a] != OK:
            continue
        for b in range(a + 1, n):
            if code[b] != OK:
                continue
            dist = 0.0
            big = 0.0
            for c in range(3):
                dist = max(dist, abs(x[a, c] - x[b, c]))
                big = max(big, abs(x[a, c]), abs(x[b, c]))
            dmin = min(dmin, dist / (1.0 + big))
    return x, code, acc, rej, accuracy, cond, dmin
