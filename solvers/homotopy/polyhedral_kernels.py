"""numba kernels of polyhedral_homotopy.TermHomotopy: one compiled call does an RK4 step or the
Newton corrector for every path. H_i = sum_q k_q(t) X^(e_q) over the terms of equation i, then
the chart rows; k_q(t) = (1 − t) a_q + t b_q (mode 0, the parameter homotopy) or
a_q exp(Re t · L[round(Im t), q]) (mode 1, the toric homotopies of all cells). ∂H/∂X by the
product rule with prefix and suffix products (exact zeros are fine). TermHomotopy.evaluate
(numpy) stays the reference; tests compare the two.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .compiled import finite, newton_step
from .compiled_general import _solve


@njit(cache=True)
def _eval(x, t, teq, texp, a, b, lev, mode, chart, h, hx, ht, want_t, fac, pre, suf):
    n_eq = h.shape[0] - chart.shape[0]
    nv = x.shape[0]
    for i in range(h.shape[0]):
        h[i] = 0.0
        ht[i] = 0.0
        for v in range(nv):
            hx[i, v] = 0.0
    tr = t.real
    j = int(np.rint(t.imag)) if mode == 1 else 0
    for q in range(teq.shape[0]):
        i = teq[q]
        if mode == 0:
            k = (1.0 - t) * a[q] + t * b[q]
            dk = b[q] - a[q]
        else:
            lq = lev[j, q]
            k = a[q] * np.exp(tr * lq)
            dk = k * lq
        for v in range(nv):
            e = texp[q, v]
            p = 1.0 + 0.0j
            for _ in range(e):
                p *= x[v]
            fac[v] = p
        pre[0] = 1.0
        for v in range(nv):
            pre[v + 1] = pre[v] * fac[v]
        suf[nv] = 1.0
        for v in range(nv - 1, -1, -1):
            suf[v] = suf[v + 1] * fac[v]
        mono = pre[nv]
        h[i] += k * mono
        if want_t:
            ht[i] += dk * mono
        for v in range(nv):
            e = texp[q, v]
            if e > 0:
                d = e + 0.0j
                for _ in range(e - 1):
                    d *= x[v]
                hx[i, v] += k * pre[v] * d * suf[v + 1]
    for r in range(chart.shape[0]):
        acc = 0.0 + 0.0j
        for v in range(nv):
            acc += chart[r, v] * x[v]
            hx[n_eq + r, v] = chart[r, v]
        h[n_eq + r] = acc - 1.0


@njit(cache=True)
def _tangent(x, t, dt, teq, texp, a, b, lev, mode, chart, out, h, hx, ht, fac, pre, suf):
    _eval(x, t, teq, texp, a, b, lev, mode, chart, h, hx, ht, True, fac, pre, suf)
    for k in range(x.shape[0]):
        ht[k] = -ht[k] * dt
    if not _solve(hx, ht, out):
        for k in range(x.shape[0]):
            out[k] = np.nan


@njit(cache=True)
def rk4(x, t0, dt, hs, teq, texp, a, b, lev, mode, chart):
    n_pts, nv = x.shape
    out = np.empty_like(x)
    h = np.empty(nv, np.complex128)
    hx = np.empty((nv, nv), np.complex128)
    ht = np.empty(nv, np.complex128)
    k1 = np.empty(nv, np.complex128)
    k2 = np.empty(nv, np.complex128)
    k3 = np.empty(nv, np.complex128)
    k4 = np.empty(nv, np.complex128)
    y = np.empty(nv, np.complex128)
    fac = np.empty(nv, np.complex128)
    pre = np.empty(nv + 1, np.complex128)
    suf = np.empty(nv + 1, np.complex128)
    for q in range(n_pts):
        hh = hs[q]
        _tangent(x[q], t0[q], dt[q], teq, texp, a, b, lev, mode, chart, k1, h, hx, ht, fac,
                 pre, suf)
        for c in range(nv):
            y[c] = x[q, c] + 0.5 * hh * k1[c]
        _tangent(y, t0[q] + 0.5 * hh * dt[q], dt[q], teq, texp, a, b, lev, mode, chart, k2, h,
                 hx, ht, fac, pre, suf)
        for c in range(nv):
            y[c] = x[q, c] + 0.5 * hh * k2[c]
        _tangent(y, t0[q] + 0.5 * hh * dt[q], dt[q], teq, texp, a, b, lev, mode, chart, k3, h,
                 hx, ht, fac, pre, suf)
        for c in range(nv):
            y[c] = x[q, c] + hh * k3[c]
        _tangent(y, t0[q] + hh * dt[q], dt[q], teq, texp, a, b, lev, mode, chart, k4, h, hx,
                 ht, fac, pre, suf)
        for c in range(nv):
            out[q, c] = x[q, c] + hh / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c])
    return out


@njit(cache=True)
def newton(x, t, teq, texp, a, b, lev, mode, chart, iters, tol):
    n_pts, nv = x.shape
    xo = x.copy()
    first = np.zeros(n_pts)
    last = np.zeros(n_pts)
    ok = np.zeros(n_pts, np.bool_)
    h = np.empty(nv, np.complex128)
    hx = np.empty((nv, nv), np.complex128)
    ht = np.empty(nv, np.complex128)
    dx = np.empty(nv, np.complex128)
    fac = np.empty(nv, np.complex128)
    pre = np.empty(nv + 1, np.complex128)
    suf = np.empty(nv + 1, np.complex128)
    for q in range(n_pts):
        good = False
        prev = 0.0
        for k in range(iters):
            _eval(xo[q], t[q], teq, texp, a, b, lev, mode, chart, h, hx, ht, False, fac, pre,
                  suf)
            if not _solve(hx, h, dx):
                good = False
                for c in range(nv):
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


class Kernels:
    """The compiled RK4 and Newton of one TermHomotopy."""

    def __init__(self, hom) -> None:
        self.args = (hom.teq, hom.texp, hom.a,
                     hom.b if hom.mode == "linear" else np.zeros(len(hom.a), np.complex128),
                     np.zeros((1, 1)) if hom.mode == "linear"
                     else np.ascontiguousarray(hom.b, dtype=np.float64),
                     0 if hom.mode == "linear" else 1, hom.chart)

    def rk4(self, x, t0, dt, hs):
        return rk4(np.ascontiguousarray(x), t0.astype(np.complex128), dt.astype(np.complex128),
                   hs.astype(np.float64), *self.args)

    def newton(self, x, t, iters, tol):
        return newton(np.ascontiguousarray(x), t.astype(np.complex128), *self.args, int(iters),
                      float(tol))
