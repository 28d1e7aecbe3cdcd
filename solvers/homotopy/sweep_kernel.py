"""numba kernel of the neighbour continuation (sweep.py): all paths of one parameter homotopy
M(τ(t)) = M0 + τ(t)·dM (τ the gamma arc), from t = 0 to t = 1 in one compiled call, each path
with its own adaptive RK4 predictor and Newton corrector (the step rules of tracker.track and
compiled.newton, written out per path so that no Python runs between steps; the coefficients
M(τ(t)) are formed once per t, not once per term as in compiled._hj), then a Newton polish at
t = 1 to rounding level and the smallest distance between two endpoints. No endgame: the
targets of a sweep are regular (a path that ends singular fails the polish, and sweep.py
solves that point afresh with the complete tracker).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .compiled import _phi, _solve3, finite, newton_step
from .path_result import PathCode

# The path codes as plain ints, which numba reads as constants (the values of PathCode):
OK = int(PathCode.SUCCESS)            # reached t = 1 and polished
FAILED = int(PathCode.FAILED)         # step size below h_min, too many steps, or no polish
DIVERGED = int(PathCode.AT_INFINITY)  # |x| beyond max_norm (heading to infinity)


@njit(cache=True)
def _coef(m0, dm, p, c):
    """c = m0 + p·dm (3, 3, 3)."""
    for k in range(3):
        for a in range(3):
            for b in range(3):
                c[k, a, b] = m0[k, a, b] + p * dm[k, a, b]


@njit(cache=True)
def _vj(x, c, h, jac, want_jac):
    """Values h (3,) and, if want_jac, the Jacobian (3, 3) of Σ_ab c[k, a, b] t_i^a t_j^b
    (equation k couples t_k and t_{k+1}), by Horner in t_i then t_j (evaluator.biquadratic)."""
    for k in range(3):
        i = k
        j = (k + 1) % 3
        a = x[i]
        b = x[j]
        r0 = c[k, 0, 0] + (c[k, 1, 0] + c[k, 2, 0] * a) * a
        r1 = c[k, 0, 1] + (c[k, 1, 1] + c[k, 2, 1] * a) * a
        r2 = c[k, 0, 2] + (c[k, 1, 2] + c[k, 2, 2] * a) * a
        h[k] = r0 + (r1 + r2 * b) * b
        if want_jac:
            s0 = c[k, 1, 0] + 2.0 * c[k, 2, 0] * a
            s1 = c[k, 1, 1] + 2.0 * c[k, 2, 1] * a
            s2 = c[k, 1, 2] + 2.0 * c[k, 2, 2] * a
            for col in range(3):
                jac[k, col] = 0.0
            jac[k, i] = s0 + (s1 + s2 * b) * b
            jac[k, j] = r1 + 2.0 * r2 * b


@njit(cache=True)
def _tangent(x, t, dm, m0, gam, out, c, h, jac, d):
    """dx/dt at (x, t) into out: −H_x⁻¹ dτ/dt · dM(x)."""
    p, dp = _phi(t, gam, True)
    _coef(m0, dm, p, c)
    _vj(x, c, h, jac, True)
    _vj(x, dm, d, jac, False)
    for k in range(3):
        d[k] = -dp * d[k]
    if not _solve3(jac, d, out):
        for k in range(3):
            out[k] = np.nan


@njit(cache=True)
def _correct(y, t1, m0, dm, gam, iters, tol, c, h, jac, dx):
    """Newton at t1 on y (in place): (converged, first update)."""
    p, _ = _phi(t1, gam, True)
    _coef(m0, dm, p, c)
    good = False
    prev = 0.0
    first = np.inf
    for k in range(iters):
        _vj(y, c, h, jac, True)
        if not _solve3(jac, h, dx):
            return False, np.inf
        good, nrm = newton_step(y, dx, k, tol, prev)
        if k == 0:
            first = nrm
        prev = nrm
        if k > 0 and good:
            break
    return good and finite(y), first


@njit(cache=True)
def track_arc(x0, m0, dm, gam, h_init, h_max, h_min, step_target, step_max_error, tol,
              iters, max_steps, max_norm):
    """Track x0 (P, 3) from t = 0 to 1. Returns (x (P, 3), code (P,), accepted (P,),
    rejected (P,), accuracy (P,) the last polish update relative to 1 + |x|, smallest
    relative max-norm distance between two OK endpoints)."""
    n = x0.shape[0]
    x = x0.copy()
    code = np.full(n, FAILED, np.int64)
    acc = np.zeros(n, np.int64)
    rej = np.zeros(n, np.int64)
    accuracy = np.full(n, np.inf)
    c = np.empty((3, 3, 3), np.complex128)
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
            # RK4 predictor along the real segment of t (the arc is inside τ)
            _tangent(xq, t0, dm, m0, gam, k1, c, hb, jac, d)
            for i in range(3):
                y[i] = xq[i] + 0.5 * hs * k1[i]
            _tangent(y, t0 + 0.5 * hs, dm, m0, gam, k2, c, hb, jac, d)
            for i in range(3):
                y[i] = xq[i] + 0.5 * hs * k2[i]
            _tangent(y, t0 + 0.5 * hs, dm, m0, gam, k3, c, hb, jac, d)
            for i in range(3):
                y[i] = xq[i] + hs * k3[i]
            _tangent(y, t0 + hs, dm, m0, gam, k4, c, hb, jac, d)
            for i in range(3):
                y[i] = xq[i] + hs / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            good = finite(y)
            first = np.inf
            if good:
                good, first = _correct(y, t1, m0, dm, gam, iters, tol, c, hb, jac, dx)
            size = 1.0
            for i in range(3):
                size = max(size, 1.0 + abs(y[i]))
            err = first / size
            good = good and err <= step_max_error
            if err > 0.0 and np.isfinite(err):
                grow = min(max(0.8 * (step_target / err) ** 0.2, 0.6), 2.5)
            elif err == 0.0:
                grow = 2.5
            else:
                grow = 0.5
            if good:
                for i in range(3):
                    xq[i] = y[i]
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
        _coef(m0, dm, p1, c)
        prev = np.inf
        for k in range(6):
            _vj(xq, c, hb, jac, True)
            if not _solve3(jac, hb, dx):
                prev = np.inf
                break
            nrm = 0.0
            big = 0.0
            for i in range(3):
                nrm = max(nrm, abs(dx[i]))
                big = max(big, abs(xq[i]))
            rel = nrm / (1.0 + big)
            if k > 0 and rel > 0.5 * prev:
                break
            for i in range(3):
                xq[i] -= dx[i]
            prev = rel
            if rel < 1e-14:
                break
        accuracy[q] = prev
        if not prev < 1e-11 or not finite(xq):
            code[q] = FAILED
    dmin = np.inf
    for a in range(n):
        if code[a] != OK:
            continue
        for b in range(a + 1, n):
            if code[b] != OK:
                continue
            dist = 0.0
            big = 0.0
            for i in range(3):
                dist = max(dist, abs(x[a, i] - x[b, i]))
                big = max(big, abs(x[a, i]), abs(x[b, i]))
            dmin = min(dmin, dist / (1.0 + big))
    return x, code, acc, rej, accuracy, dmin
