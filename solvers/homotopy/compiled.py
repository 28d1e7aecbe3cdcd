"""numba kernels for the half-angle coefficient homotopy: one compiled call does an RK4 step or
the Newton corrector for every path (the arithmetic of evaluator.biquadratic and
homotopy.CoefficientHomotopy, written out per path, with a pivoted 3×3 solve). The numpy path
stays the reference and the fallback when numba is missing. Kernels are cached on disk
(numba's cache=True in __pycache__): the first process ever compiles them (seconds), later
processes load them on the first solve (a fraction of a second, inside that solve's time).
"""

from __future__ import annotations

import numpy as np
from numba import njit

_I = (0, 1, 2)
_J = (1, 2, 0)


@njit(cache=True)
def _phi(t, gam, arc):
    if arc:
        den = 1.0 + (gam - 1.0) * t
        return gam * t / den, gam / (den * den)
    return t, 1.0 + 0.0j


@njit(cache=True)
def _hj(x, m0, dm, p, h, jac, want_d, d):
    """H, ∂H/∂x at x for coefficients m0 + p·dm; and, if want_d, the values d of dm."""
    for k in range(3):
        i = k
        j = (k + 1) % 3
        a = x[i]
        b = x[j]
        a2 = a * a
        r0 = (m0[k, 0, 0] + p * dm[k, 0, 0]) + (m0[k, 1, 0] + p * dm[k, 1, 0]) * a \
            + (m0[k, 2, 0] + p * dm[k, 2, 0]) * a2
        r1 = (m0[k, 0, 1] + p * dm[k, 0, 1]) + (m0[k, 1, 1] + p * dm[k, 1, 1]) * a \
            + (m0[k, 2, 1] + p * dm[k, 2, 1]) * a2
        r2 = (m0[k, 0, 2] + p * dm[k, 0, 2]) + (m0[k, 1, 2] + p * dm[k, 1, 2]) * a \
            + (m0[k, 2, 2] + p * dm[k, 2, 2]) * a2
        s0 = (m0[k, 1, 0] + p * dm[k, 1, 0]) + 2.0 * (m0[k, 2, 0] + p * dm[k, 2, 0]) * a
        s1 = (m0[k, 1, 1] + p * dm[k, 1, 1]) + 2.0 * (m0[k, 2, 1] + p * dm[k, 2, 1]) * a
        s2 = (m0[k, 1, 2] + p * dm[k, 1, 2]) + 2.0 * (m0[k, 2, 2] + p * dm[k, 2, 2]) * a
        h[k] = r0 + (r1 + r2 * b) * b
        for c in range(3):
            jac[k, c] = 0.0
        jac[k, i] = s0 + (s1 + s2 * b) * b
        jac[k, j] = r1 + 2.0 * r2 * b
        if want_d:
            q0 = dm[k, 0, 0] + (dm[k, 1, 0] + dm[k, 2, 0] * a) * a
            q1 = dm[k, 0, 1] + (dm[k, 1, 1] + dm[k, 2, 1] * a) * a
            q2 = dm[k, 0, 2] + (dm[k, 1, 2] + dm[k, 2, 2] * a) * a
            d[k] = q0 + (q1 + q2 * b) * b


@njit(cache=True)
def _solve3(a, b, out):
    """out = a⁻¹ b (3×3, partial pivoting, a and b overwritten); False if singular."""
    for col in range(3):
        piv = col
        best = abs(a[col, col])
        for r in range(col + 1, 3):
            if abs(a[r, col]) > best:
                best = abs(a[r, col])
                piv = r
        if best == 0.0:
            return False
        if piv != col:
            for c in range(3):
                tmp = a[col, c]
                a[col, c] = a[piv, c]
                a[piv, c] = tmp
            tmp = b[col]
            b[col] = b[piv]
            b[piv] = tmp
        for r in range(col + 1, 3):
            f = a[r, col] / a[col, col]
            for c in range(col, 3):
                a[r, c] -= f * a[col, c]
            b[r] -= f * b[col]
    for r in range(2, -1, -1):
        s = b[r]
        for c in range(r + 1, 3):
            s -= a[r, c] * out[c]
        out[r] = s / a[r, r]
    return True


@njit(cache=True)
def _tangent(x, t, dt, m0, dm, gam, arc, out, h, jac, d):
    p, dp = _phi(t, gam, arc)
    _hj(x, m0, dm, p, h, jac, True, d)
    for k in range(3):
        d[k] = -dp * d[k] * dt
    ok = _solve3(jac, d, out)
    if not ok:
        for k in range(3):
            out[k] = np.nan
    return ok


@njit(cache=True)
def rk4(x, t0, dt, hs, m0, dm, gam, arc):
    """RK4 predictor for every path: x (P, 3), t0, dt (P,) complex, hs (P,) real."""
    n = x.shape[0]
    out = np.empty_like(x)
    h = np.empty(3, np.complex128)
    jac = np.empty((3, 3), np.complex128)
    d = np.empty(3, np.complex128)
    k1 = np.empty(3, np.complex128)
    k2 = np.empty(3, np.complex128)
    k3 = np.empty(3, np.complex128)
    k4 = np.empty(3, np.complex128)
    y = np.empty(3, np.complex128)
    for q in range(n):
        hh = hs[q]
        _tangent(x[q], t0[q], dt[q], m0, dm, gam, arc, k1, h, jac, d)
        for c in range(3):
            y[c] = x[q, c] + 0.5 * hh * k1[c]
        _tangent(y, t0[q] + 0.5 * hh * dt[q], dt[q], m0, dm, gam, arc, k2, h, jac, d)
        for c in range(3):
            y[c] = x[q, c] + 0.5 * hh * k2[c]
        _tangent(y, t0[q] + 0.5 * hh * dt[q], dt[q], m0, dm, gam, arc, k3, h, jac, d)
        for c in range(3):
            y[c] = x[q, c] + hh * k3[c]
        _tangent(y, t0[q] + hh * dt[q], dt[q], m0, dm, gam, arc, k4, h, jac, d)
        for c in range(3):
            out[q, c] = x[q, c] + hh / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c])
    return out


@njit(cache=True)
def newton_step(xq, dx, k, tol, prev):
    """x ← x − dx for one point (in place): the step's size and whether corrector.newton's rule
    accepts it (the first step below tol·(1 + |x|), later ones also contracting, or any below
    1e-14·(1 + |x|)). Shared by both modules' Newton kernels."""
    nrm = 0.0
    big = 0.0
    for c in range(xq.shape[0]):
        xq[c] -= dx[c]
        nrm = max(nrm, abs(dx[c]))
        big = max(big, abs(xq[c]))
    scale = 1.0 + big
    if k == 0:
        return nrm < tol * scale, nrm
    return (nrm < tol * scale and nrm <= 0.5 * prev + 1e-300) or nrm < 1e-14 * scale, nrm


@njit(cache=True)
def finite(xq):
    for c in range(xq.shape[0]):
        if not np.isfinite(xq[c].real) or not np.isfinite(xq[c].imag):
            return False
    return True


@njit(cache=True)
def newton(x, t, m0, dm, gam, arc, iters, tol):
    """Newton corrector for every path, same rule as corrector.newton."""
    n = x.shape[0]
    xo = x.copy()
    first = np.zeros(n)
    last = np.zeros(n)
    ok = np.zeros(n, np.bool_)
    h = np.empty(3, np.complex128)
    jac = np.empty((3, 3), np.complex128)
    d = np.empty(3, np.complex128)
    dx = np.empty(3, np.complex128)
    for q in range(n):
        p, _ = _phi(t[q], gam, arc)
        good = False
        prev = 0.0
        for k in range(iters):
            _hj(xo[q], m0, dm, p, h, jac, False, d)
            if not _solve3(jac, h, dx):
                good = False
                for c in range(3):
                    xo[q, c] = np.nan
                break
            good, nrm = newton_step(xo[q], dx, k, tol, prev)
            if k == 0:
                first[q] = nrm
            prev = nrm
            last[q] = nrm
            if k > 0 and good:
                break
        ok[q] = good and finite(xo[q])
    return xo, first, last, ok
