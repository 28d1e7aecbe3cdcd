"""numba kernels for the multi-projective homotopy of any square system (multihomogeneous.py):
one compiled call does an RK4 step or the Newton corrector for every path.

The target is a list of terms (equation, coefficient, exponents over X), the start a product of
linear forms per equation, the charts linear rows; H = γ(1 − t)G + tF with the chart rows,
∂H/∂X by the product rule with prefix and suffix products (no division, exact zeros are fine),
and an N×N complex solve with partial pivoting. The numpy evaluator
(MultiProjectiveHomotopy.evaluate) stays the reference; tests compare the two.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .compiled import finite, newton_step


@njit(cache=True)
def _work(n_eq, nv, fmax):
    """Scratch arrays of _eval, allocated once per kernel call (not once per evaluation)."""
    return (np.zeros(n_eq, np.complex128), np.zeros((n_eq, nv), np.complex128),
            np.empty(nv + 1, np.complex128), np.empty(nv + 1, np.complex128),
            np.empty(nv, np.complex128), np.empty(fmax, np.complex128),
            np.empty(fmax + 1, np.complex128), np.empty(fmax + 1, np.complex128))


@njit(cache=True)
def _eval(x, t, teq, tcoef, texp, forms, nforms, chart, gam, h, hx, ht, want_t, work):
    """H (N,), ∂H/∂X (N, N) and, if want_t, ∂H/∂t (N,) at one point x (N,)."""
    n_eq = forms.shape[0]
    nv = x.shape[0]
    m = chart.shape[0]
    f, jf, pre, suf, fac, lv, lpre, lsuf = work
    f[:] = 0.0
    jf[:, :] = 0.0
    for q in range(teq.shape[0]):
        i = teq[q]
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
        c = tcoef[q]
        f[i] += c * pre[nv]
        for v in range(nv):
            e = texp[q, v]
            if e > 0:
                d = e + 0.0j
                for _ in range(e - 1):
                    d *= x[v]
                jf[i, v] += c * pre[v] * d * suf[v + 1]
    s = gam * (1.0 - t)
    for i in range(n_eq):
        nf = nforms[i]
        for k in range(nf):
            acc = 0.0 + 0.0j
            for v in range(nv):
                acc += forms[i, k, v] * x[v]
            lv[k] = acc
        lpre[0] = 1.0
        for k in range(nf):
            lpre[k + 1] = lpre[k] * lv[k]
        lsuf[nf] = 1.0
        for k in range(nf - 1, -1, -1):
            lsuf[k] = lsuf[k + 1] * lv[k]
        g = lpre[nf]
        h[i] = s * g + t * f[i]
        for v in range(nv):
            dg = 0.0 + 0.0j
            for k in range(nf):
                dg += lpre[k] * lsuf[k + 1] * forms[i, k, v]
            hx[i, v] = s * dg + t * jf[i, v]
        if want_t:
            ht[i] = f[i] - gam * g
    for j in range(m):
        acc = 0.0 + 0.0j
        for v in range(nv):
            acc += chart[j, v] * x[v]
            hx[n_eq + j, v] = chart[j, v]
        h[n_eq + j] = acc - 1.0
        if want_t:
            ht[n_eq + j] = 0.0


@njit(cache=True)
def _solve(a, b, out):
    """out = a⁻¹ b (partial pivoting; a and b overwritten); False if singular."""
    n = a.shape[0]
    for col in range(n):
        piv = col
        best = abs(a[col, col])
        for r in range(col + 1, n):
            if abs(a[r, col]) > best:
                best = abs(a[r, col])
                piv = r
        if best == 0.0:
            return False
        if piv != col:
            for c in range(n):
                tmp = a[col, c]
                a[col, c] = a[piv, c]
                a[piv, c] = tmp
            tmp = b[col]
            b[col] = b[piv]
            b[piv] = tmp
        for r in range(col + 1, n):
            fct = a[r, col] / a[col, col]
            for c in range(col, n):
                a[r, c] -= fct * a[col, c]
            b[r] -= fct * b[col]
    for r in range(n - 1, -1, -1):
        acc = b[r]
        for c in range(r + 1, n):
            acc -= a[r, c] * out[c]
        out[r] = acc / a[r, r]
    return True


@njit(cache=True)
def _tangent(x, t, dt, teq, tcoef, texp, forms, nforms, chart, gam, out, h, hx, ht, work):
    _eval(x, t, teq, tcoef, texp, forms, nforms, chart, gam, h, hx, ht, True, work)
    for k in range(x.shape[0]):
        ht[k] = -ht[k] * dt
    if not _solve(hx, ht, out):
        for k in range(x.shape[0]):
            out[k] = np.nan
        return False
    return True


@njit(cache=True)
def rk4(x, t0, dt, hs, teq, tcoef, texp, forms, nforms, chart, gam):
    """RK4 predictor for every path: x (P, N), t0, dt (P,) complex, hs (P,) real."""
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
    work = _work(forms.shape[0], nv, forms.shape[1])
    for q in range(n_pts):
        hh = hs[q]
        _tangent(x[q], t0[q], dt[q], teq, tcoef, texp, forms, nforms, chart, gam, k1, h, hx, ht,
                 work)
        for c in range(nv):
            y[c] = x[q, c] + 0.5 * hh * k1[c]
        _tangent(y, t0[q] + 0.5 * hh * dt[q], dt[q], teq, tcoef, texp, forms, nforms, chart,
                 gam, k2, h, hx, ht, work)
        for c in range(nv):
            y[c] = x[q, c] + 0.5 * hh * k2[c]
        _tangent(y, t0[q] + 0.5 * hh * dt[q], dt[q], teq, tcoef, texp, forms, nforms, chart,
                 gam, k3, h, hx, ht, work)
        for c in range(nv):
            y[c] = x[q, c] + hh * k3[c]
        _tangent(y, t0[q] + hh * dt[q], dt[q], teq, tcoef, texp, forms, nforms, chart, gam,
                 k4, h, hx, ht, work)
        for c in range(nv):
            out[q, c] = x[q, c] + hh / 6.0 * (k1[c] + 2.0 * k2[c] + 2.0 * k3[c] + k4[c])
    return out


@njit(cache=True)
def newton(x, t, teq, tcoef, texp, forms, nforms, chart, gam, iters, tol):
    """Newton corrector for every path, the rule of corrector.newton."""
    n_pts, nv = x.shape
    xo = x.copy()
    first = np.zeros(n_pts)
    last = np.zeros(n_pts)
    ok = np.zeros(n_pts, np.bool_)
    h = np.empty(nv, np.complex128)
    hx = np.empty((nv, nv), np.complex128)
    ht = np.empty(nv, np.complex128)
    dx = np.empty(nv, np.complex128)
    work = _work(forms.shape[0], nv, forms.shape[1])
    for q in range(n_pts):
        good = False
        prev = 0.0
        for k in range(iters):
            _eval(xo[q], t[q], teq, tcoef, texp, forms, nforms, chart, gam, h, hx, ht, False,
                  work)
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
    """The compiled RK4 and Newton of one MultiProjectiveHomotopy (its data as flat arrays)."""

    def __init__(self, hom) -> None:
        f = hom.f
        rows, cols = np.nonzero(f.coeffs)
        self.teq = rows.astype(np.int64)
        self.tcoef = f.coeffs[rows, cols].astype(np.complex128)
        self.texp = np.ascontiguousarray(f.exponents[cols], dtype=np.int64)
        nf = np.array([len(a) for a in hom.g.forms], dtype=np.int64)
        forms = np.zeros((len(nf), int(nf.max()), hom.n), dtype=np.complex128)
        for i, a in enumerate(hom.g.forms):
            forms[i, :len(a)] = a
        self.forms, self.nforms = forms, nf
        self.chart = np.ascontiguousarray(hom.chart, dtype=np.complex128)
        self.gamma = complex(hom.gamma)

    def rk4(self, x, t0, dt, hs):
        return rk4(np.ascontiguousarray(x), t0.astype(np.complex128), dt.astype(np.complex128),
                   hs.astype(np.float64), self.teq, self.tcoef, self.texp, self.forms,
                   self.nforms, self.chart, self.gamma)

    def newton(self, x, t, iters, tol):
        return newton(np.ascontiguousarray(x), t.astype(np.complex128), self.teq, self.tcoef,
                      self.texp, self.forms, self.nforms, self.chart, self.gamma, int(iters),
                      float(tol))
