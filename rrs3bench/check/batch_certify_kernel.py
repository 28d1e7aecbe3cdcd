"""numba kernels of the campaign certificates (batch_certify.py): Newton refinement and the Krawczyk
bound of the closure system, one solution at a time inside one compiled loop over all rows.

A numpy formulation walks (n, 9, 9) complex temporaries through memory; here every row's
9×9 work stays in registers and L1. Each row does what batch_certify.py's
docstring describes; the linear algebra is Gaussian elimination with partial pivoting (an
exactly zero pivot means a singular J: no step, no certificate). Y = J⁻¹ is only an approximate
inverse used as an exact matrix, so its own rounding needs no bound; every other quantity is
bounded with the rounding terms below and rounded outward with nextafter. Compiled once and
cached on disk (numba's cache=True in __pycache__).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from ..mechanisms.base import PAIRS

EPS = np.finfo(float).eps
GAMMA = 64 * EPS           # generous bound of the relative rounding error of each evaluation
MAX_RADIUS = 1e-8          # relative to the scale, as rrs3bench.check.certify
N_RADII = 10
NEAR_REAL = 1e-6
NEWTON_STEPS = 3
_PAIRS = np.array(PAIRS, dtype=np.int64)
#: |ΔJ| ≤ D·r entrywise on the box x̃ ± r: row sums of D (0 on the limb-plane rows, 2·3 on the
#: leg rows, 4·6 on the side rows), doubled for the real form.
_DROW = np.array([0.0, 0.0, 0.0, 12.0, 12.0, 12.0, 48.0, 48.0, 48.0])


@njit(cache=True)
def _up(x: float) -> float:
    return np.nextafter(x, np.inf)


@njit(cache=True)
def _residual(a, u, b, l2, s, c, out) -> None:
    """f(c) of one row into out (9,): the order of rrs3bench.model.problem.closure_equations."""
    zero = 0.0 * c[0]           # 0 of c's type: the kernels run on complex and on real rows
    for i in range(3):
        lin = zero
        leg = zero
        for k in range(3):
            lin += (c[3 * i + k] - a[i, k]) * u[i, k]
            d = c[3 * i + k] - b[i, k]
            leg += d * d
        out[i] = lin
        out[3 + i] = leg - l2[i] ** 2
    for p in range(3):
        i, j = _PAIRS[p, 0], _PAIRS[p, 1]
        side = zero
        for k in range(3):
            e = c[3 * i + k] - c[3 * j + k]
            side += e * e
        out[6 + p] = side - s[p] ** 2


@njit(cache=True)
def _residual_bound(a, u, b, l2, s, c, out) -> None:
    """f on absolute values (every term's size): the rounding error of _residual is below a
    small multiple of eps times this."""
    for i in range(3):
        lin = 0.0
        leg = 0.0
        for k in range(3):
            x = abs(c[3 * i + k])
            lin += (x + abs(a[i, k])) * abs(u[i, k])
            d = x + abs(b[i, k])
            leg += d * d
        out[i] = lin
        out[3 + i] = leg + l2[i] ** 2
    for p in range(3):
        i, j = _PAIRS[p, 0], _PAIRS[p, 1]
        side = 0.0
        for k in range(3):
            e = abs(c[3 * i + k]) + abs(c[3 * j + k])
            side += e * e
        out[6 + p] = side + s[p] ** 2


@njit(cache=True)
def _jacobian(u, b, c, jac) -> None:
    jac[:, :] = 0
    for i in range(3):
        for k in range(3):
            jac[i, 3 * i + k] = u[i, k]
            jac[3 + i, 3 * i + k] = 2 * (c[3 * i + k] - b[i, k])
    for p in range(3):
        i, j = _PAIRS[p, 0], _PAIRS[p, 1]
        for k in range(3):
            e = 2 * (c[3 * i + k] - c[3 * j + k])
            jac[6 + p, 3 * i + k] = e
            jac[6 + p, 3 * j + k] = -e


@njit(cache=True)
def _max_abs(v) -> float:
    m = 0.0
    for k in range(v.shape[0]):
        x = abs(v[k])
        if not x <= m:          # also carries a NaN through
            m = x
    return m


@njit(cache=True)
def _finite(m) -> bool:
    for x in m.ravel():
        if not (np.isfinite(x.real) and np.isfinite(x.imag)):
            return False
    return True


@njit(cache=True)
def _solve(a, x) -> bool:
    """x ← A⁻¹ x (x (9, k)) by Gaussian elimination with partial pivoting, overwriting a;
    False when a pivot is exactly zero (A singular)."""
    n = a.shape[0]
    for col in range(n):
        piv, best = col, abs(a[col, col])
        for r in range(col + 1, n):
            v = abs(a[r, col])
            if v > best:
                piv, best = r, v
        if best == 0.0:
            return False
        if piv != col:
            for k in range(n):
                a[col, k], a[piv, k] = a[piv, k], a[col, k]
            for k in range(x.shape[1]):
                x[col, k], x[piv, k] = x[piv, k], x[col, k]
        inv = 1.0 / a[col, col]
        for r in range(col + 1, n):
            m = a[r, col] * inv
            if m != 0:
                for k in range(col + 1, n):
                    a[r, k] -= m * a[col, k]
                for k in range(x.shape[1]):
                    x[r, k] -= m * x[col, k]
    for col in range(n - 1, -1, -1):
        inv = 1.0 / a[col, col]
        for k in range(x.shape[1]):
            acc = x[col, k]
            for j in range(col + 1, n):
                acc -= a[col, j] * x[j, k]
            x[col, k] = acc * inv
    return True


@njit(cache=True)
def _newton(a, u, b, l2, s, x, steps, f, cand, jac, step) -> None:
    """A few Newton steps on x (in place); a step is kept only when the residual's max norm
    drops (the first refused step ends the refinement). f, cand (9,), jac (9, 9), step (9, 1):
    scratch."""
    _residual(a, u, b, l2, s, x, f)
    r = _max_abs(f)
    for _ in range(steps):
        _jacobian(u, b, x, jac)
        if not _finite(jac):
            return
        step[:, 0] = f
        if not _solve(jac, step):
            return
        for k in range(9):
            cand[k] = x[k] - step[k, 0]
        _residual(a, u, b, l2, s, cand, f)
        rc = _max_abs(f)
        if not (np.isfinite(rc) and rc < r):
            return
        x[:] = cand
        r = rc


@njit(cache=True)
def _abs_apply(yr, yi, v, out) -> None:
    """|Y_R| v for the real form [[Yr, -Yi], [Yi, Yr]] of a complex Y (yr, yi = |Re Y|, |Im Y|),
    v (18,)."""
    for i in range(9):
        top = 0.0
        bottom = 0.0
        for j in range(9):
            top += yr[i, j] * v[j] + yi[i, j] * v[9 + j]
            bottom += yi[i, j] * v[j] + yr[i, j] * v[9 + j]
        out[i] = top
        out[9 + i] = bottom


@njit(cache=True)
def _bound_radius(a, u, b, l2, s, scale, x, w, f, jac, lu, y, rb, yr, yi, v) -> float:
    """The smallest radius of the ladder whose box x ± r passes the Krawczyk test (the box also
    holds w), NaN if none: |K(X) − x| ≤ c0 + r c1 + r² c2 < r in every real coordinate.
    The arguments after w are scratch: f (9,), jac, lu, y (9, 9) complex, rb (9,), yr, yi
    (9, 9) and v (10, 18) real."""
    _residual(a, u, b, l2, s, x, f)
    _residual_bound(a, u, b, l2, s, x, rb)
    _jacobian(u, b, x, jac)
    if not _finite(jac):
        return np.nan
    lu[:, :] = jac
    y[:, :] = 0
    for k in range(9):
        y[k, k] = 1.0
    if not _solve(lu, y) or not _finite(y):
        return np.nan
    for i in range(9):
        for j in range(9):
            yr[i, j] = abs(y[i, j].real)
            yi[i, j] = abs(y[i, j].imag)
    ef, fabs, yf, t1, t2, c0, c1, c2, jrow, drow = (v[0], v[1], v[2], v[3], v[4], v[5], v[6],
                                                    v[7], v[8], v[9])
    for i in range(9):
        e = _up(GAMMA * rb[i])
        ef[i] = e
        ef[9 + i] = e
        fabs[i] = abs(f[i].real)
        fabs[9 + i] = abs(f[i].imag)
        acc = 0.0 * y[i, 0]
        for j in range(9):
            acc += y[i, j] * f[j]
        yf[i] = acc.real
        yf[9 + i] = acc.imag
    _abs_apply(yr, yi, fabs, t1)
    _abs_apply(yr, yi, ef, t2)
    delta = 0.0
    for k in range(18):
        c0[k] = abs(yf[k]) + GAMMA * t1[k] + t2[k]
        if not abs(yf[k]) <= delta:
            delta = abs(yf[k])
    mrow = rb           # rb is not needed any more
    for i in range(9):
        acc = 0.0
        jr = 0.0
        for j in range(9):
            m = 0.0 * y[i, 0]
            for k in range(9):          # J has 4 non-zeros a column: skip the exact zeros
                if jac[k, j] != 0:
                    m -= y[i, k] * jac[k, j]
            if i == j:
                m += 1.0
            acc += abs(m.real) + abs(m.imag)
            jr += abs(jac[i, j].real) + abs(jac[i, j].imag)
        mrow[i] = acc
        jrow[i] = jr
        jrow[9 + i] = jr
    _abs_apply(yr, yi, jrow, t1)
    for k in range(18):
        c1[k] = mrow[k % 9] + (GAMMA + 4 * EPS) * t1[k] + GAMMA * 18
    for i in range(9):
        drow[i] = _DROW[i]
        drow[9 + i] = _DROW[i]
    _abs_apply(yr, yi, drow, c2)
    inflate = 1 + 4 * GAMMA
    for k in range(18):
        c0[k] = _up(_up(c0[k] * inflate) + 1e-300)
        c1[k] = _up(_up(c1[k] * inflate) + 1e-300)
        c2[k] = _up(_up(c2[k] * inflate) + 1e-300)
    off = 0.0
    big = 0.0
    for k in range(9):
        d = x[k] - w[k]
        off = max(off, abs(d.real), abs(d.imag))
        big = max(big, abs(x[k]))
    r = max(max(8 * delta, 2 * off), 1e-14 * max(scale, big))
    for _ in range(N_RADII):
        if not r <= MAX_RADIUS * scale:         # a radius only grows: past it, done
            return np.nan
        passed = True
        for k in range(18):
            bound = _up(_up(c0[k] + _up(r * c1[k])) + _up(r * _up(r * c2[k])))
            if not bound < r:
                passed = False
                break
        if passed:
            return r
        r *= 16.0
    return np.nan


@njit(cache=True)
def certify_rows(a, u, b, l2, s, scale, w, centre, radius, real) -> None:
    """Per row k: refine w[k] (Newton), then certify — first a real centre when the refined
    point is within NEAR_REAL·scale of the reals (in real arithmetic: the same numbers as
    complex arithmetic with zero imaginary parts, a quarter of the work), else the complex one.
    Fills centre (n, 9), radius (NaN: no certificate) and real."""
    c = (np.empty(9, np.complex128), np.empty(9, np.complex128),
         np.empty((9, 9), np.complex128), np.empty((9, 9), np.complex128),
         np.empty((9, 9), np.complex128), np.empty((9, 1), np.complex128))
    r = (np.empty(9), np.empty(9), np.empty((9, 9)), np.empty((9, 9)), np.empty((9, 9)),
         np.empty((9, 1)))
    xr = np.empty(9)
    rb = np.empty(9)
    yr = np.empty((9, 9))
    yi = np.empty((9, 9))
    v = np.empty((10, 18))
    for n in range(w.shape[0]):
        wk = w[n]
        x = centre[n]
        if not _finite(wk):
            x[:] = 0
            continue
        x[:] = wk
        _newton(a[n], u[n], b[n], l2[n], s[n], x, NEWTON_STEPS, c[0], c[1], c[2], c[5])
        im = 0.0
        for k in range(9):
            im = max(im, abs(x[k].imag))
        if im <= NEAR_REAL * scale[n]:
            for k in range(9):
                xr[k] = x[k].real
            _newton(a[n], u[n], b[n], l2[n], s[n], xr, NEWTON_STEPS, r[0], r[1], r[2], r[5])
            rr = _bound_radius(a[n], u[n], b[n], l2[n], s[n], scale[n], xr, wk, r[0], r[2],
                               r[3], r[4], rb, yr, yi, v)
            if np.isfinite(rr):
                radius[n] = rr
                x[:] = xr
                real[n] = True
                continue
        radius[n] = _bound_radius(a[n], u[n], b[n], l2[n], s[n], scale[n], x, wk, c[0], c[2],
                                  c[3], c[4], rb, yr, yi, v)
