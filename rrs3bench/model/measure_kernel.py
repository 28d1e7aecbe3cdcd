"""numba kernel of the per-solution measures of a campaign chunk (batched.measure): condition
κ₂ of the 9×9 Jacobian and real flag, one row at a time inside one compiled loop (the residual
stays numpy's: it is a cancellation, and numpy's complex products round differently).

numpy's batched SVD costs several times more a row (docs/benchmarks.md). Here κ₂ = sqrt(λmax /
λmin) of the Gram matrix JᴴJ (built from J's sparsity, J first scaled by a power of two so
nothing over- or underflows): a Householder reduction to a real symmetric tridiagonal T, then
each extreme eigenvalue by Laguerre's iteration on det(T − x I) from a Gershgorin bound
(monotone and cubically convergent for a real-rooted polynomial: 3-5 steps). Rows whose w is
exactly real run in real arithmetic.
Squaring costs accuracy: λmin carries an absolute error of a small multiple of eps·λmax, i.e.
a relative error of about eps·κ² in κ (measured: ≤ 1.7 eps·κ² on the default grid), so above
KAPPA_MAX (there ≤ 4e-10) σmin is 1 / ‖J⁻¹‖₂ instead: the same Gram route on X = J⁻¹ from
Gaussian elimination, whose normwise error ~eps·κ is an SVD's (measured ≤ 1e-10 against
numpy up to κ 5e6). Rows estimated above KAPPA_INVERSE, or whose iteration does not settle,
are flagged for numpy's SVD (batched.measure redoes them). Compiled once and cached on disk
(numba's cache=True in __pycache__); warm.py compiles it at `make setup`.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ..mechanisms.base import PAIRS
from ..tolerance import REAL_TOL

EPS = np.finfo(float).eps
#: up to this κ (estimated from the Gram matrix) κ comes from the Gram matrix's eigenvalues,
#: up to KAPPA_INVERSE from J⁻¹'s largest singular value, beyond from numpy's SVD
KAPPA_MAX = 1e3
KAPPA_INVERSE = 1e6
LAGUERRE_ITERATIONS = 40
_PAIRS = np.array(PAIRS, dtype=np.int64)


@njit(cache=True)
def _jacobian_rows(u, b, c, rows) -> bool:
    """The nonzero entries of J (batched.jacobian) into rows (9, 6): rows 0-5 hold their
    3 entries (columns 3i..3i+2 of block i), rows 6-8 (pair i, j) the 3 entries e of block i
    (block j holds -e). False if an entry is not finite."""
    for i in range(3):
        for k in range(3):
            rows[i, k] = u[i, k]
            rows[3 + i, k] = 2 * (c[3 * i + k] - b[i, k])
    for p in range(3):
        i, j = _PAIRS[p, 0], _PAIRS[p, 1]
        for k in range(3):
            rows[6 + p, k] = 2 * (c[3 * i + k] - c[3 * j + k])
    for r in range(9):
        for k in range(3):
            x = rows[r, k]
            if not (np.isfinite(x.real) and np.isfinite(x.imag)):
                return False
    return True


@njit(cache=True)
def _gram(rows, g) -> None:
    """g ← JᴴJ from the nonzero entries of J, J scaled by a power of two near 1/max|J_ij|
    (κ does not change; the Gram entries stay near 1)."""
    big = 0.0
    for r in range(9):
        for k in range(3):
            big = max(big, abs(rows[r, k].real), abs(rows[r, k].imag))
    f = math.ldexp(1.0, -math.frexp(big)[1]) if big > 0 else 1.0
    for r in range(9):
        for k in range(3):
            rows[r, k] *= f
    g[:, :] = 0
    for i in range(3):           # rows 0-5: one block each
        for p in range(3):
            for q in range(3):
                g[3 * i + p, 3 * i + q] += (np.conj(rows[i, p]) * rows[i, q]
                                            + np.conj(rows[3 + i, p]) * rows[3 + i, q])
    for pr in range(3):          # rows 6-8: e on block i, -e on block j
        i, j = _PAIRS[pr, 0], _PAIRS[pr, 1]
        for p in range(3):
            for q in range(3):
                x = np.conj(rows[6 + pr, p]) * rows[6 + pr, q]
                g[3 * i + p, 3 * i + q] += x
                g[3 * j + p, 3 * j + q] += x
                g[3 * i + p, 3 * j + q] -= x
                g[3 * j + p, 3 * i + q] -= x


@njit(cache=True)
def _tridiagonal(g, v, p, d, e) -> None:
    """Householder reduction of the Hermitian g (its lower triangle read and overwritten) to a
    real symmetric tridiagonal matrix of the same eigenvalues: diagonal d, off-diagonal e (e[k]
    couples k, k+1; e[n-1] = 0). v, p: scratch vectors of g's type."""
    n = g.shape[0]
    for k in range(n - 2):
        x0 = g[k + 1, k]
        ax0 = abs(x0)
        tail = 0.0
        for i in range(k + 2, n):
            tail += g[i, k].real ** 2 + g[i, k].imag ** 2
        if tail == 0.0:
            e[k] = ax0          # already tridiagonal in this column (up to a phase)
            continue
        xn = math.sqrt(ax0 * ax0 + tail)
        e[k] = xn
        alpha = -(x0 / ax0) * xn if ax0 > 0 else -xn + 0 * x0
        h = 0.0
        for i in range(k + 1, n):
            v[i] = g[i, k]
        v[k + 1] -= alpha
        for i in range(k + 1, n):
            h += v[i].real ** 2 + v[i].imag ** 2
        tau = 2.0 / h
        for i in range(k + 1, n):       # p = τ g v from g's lower triangle
            p[i] = 0.0 * x0
        for j in range(k + 1, n):
            vj = v[j]
            acc = g[j, j].real * vj
            for i in range(j + 1, n):
                gij = g[i, j]
                p[i] += gij * vj
                acc += np.conj(gij) * v[i]
            p[j] += acc
        vp = 0.0 * x0
        for i in range(k + 1, n):
            p[i] *= tau
            vp += np.conj(v[i]) * p[i]
        kk = 0.5 * tau * vp.real
        for i in range(k + 1, n):
            p[i] -= kk * v[i]
        for i in range(k + 1, n):       # g -= v pᴴ + p vᴴ, lower triangle
            vi = v[i]
            pi = p[i]
            for j in range(k + 1, i + 1):
                g[i, j] -= vi * np.conj(p[j]) + pi * np.conj(v[j])
    for k in range(n):
        d[k] = g[k, k].real
    e[n - 2] = abs(g[n - 1, n - 2])
    e[n - 1] = 0.0


@njit(cache=True)
def _laguerre(d, e2, x, down) -> float:
    """The extreme eigenvalue of the symmetric tridiagonal (diagonal d, squared off-diagonal
    e2) beyond x: Laguerre's iteration on det(T - x I) (its three-term recurrence), which from
    outside the spectrum of a real-rooted polynomial moves monotonically (towards the largest
    root if down, else the smallest) and converges cubically. NaN if it does not settle."""
    n = d.shape[0]
    for _ in range(LAGUERRE_ITERATIONS):
        p0, p1 = 1.0, d[0] - x          # p_{k-2}, p_{k-1}
        q0, q1 = 0.0, -1.0              # first derivatives
        r0, r1 = 0.0, 0.0               # second derivatives
        for k in range(1, n):
            t = d[k] - x
            p2 = t * p1 - e2[k - 1] * p0
            q2 = t * q1 - p1 - e2[k - 1] * q0
            r2 = t * r1 - 2.0 * q1 - e2[k - 1] * r0
            p0, p1, q0, q1, r0, r1 = p1, p2, q1, q2, r1, r2
        if p1 == 0.0:
            return x
        h = (n - 1) * ((n - 1) * q1 * q1 - n * p1 * r1)
        den = q1 + math.copysign(math.sqrt(max(h, 0.0)), q1)
        step = n * p1 / den
        if not np.isfinite(step):
            return np.nan
        if (step <= 0.0) if down else (step >= 0.0):
            return x                    # past the root: rounding noise
        x -= step
        if abs(step) <= 2 * EPS * abs(x):
            return x
    return np.nan


@njit(cache=True)
def _extremes(g, v, p, d, e, want_min) -> tuple[float, float]:
    """(λmax, λmin) of the Hermitian g (lower triangle, overwritten); λmin NaN unless
    want_min."""
    _tridiagonal(g, v, p, d, e)
    lo = d[0]
    hi = d[0]
    for k in range(9):          # Gershgorin: the spectrum lies in [lo, hi]
        off = e[k] + (e[k - 1] if k else 0.0)
        lo = min(lo, d[k] - off)
        hi = max(hi, d[k] + off)
    for k in range(9):
        e[k] = e[k] * e[k]
    lmax = _laguerre(d, e, hi, True)
    return lmax, _laguerre(d, e, lo, False) if want_min else np.nan


@njit(cache=True)
def _full(rows, jac) -> None:
    """The 9×9 J of its nonzero entries rows (_jacobian_rows)."""
    jac[:, :] = 0
    for i in range(3):
        for k in range(3):
            jac[i, 3 * i + k] = rows[i, k]
            jac[3 + i, 3 * i + k] = rows[3 + i, k]
    for pr in range(3):
        i, j = _PAIRS[pr, 0], _PAIRS[pr, 1]
        for k in range(3):
            jac[6 + pr, 3 * i + k] = rows[6 + pr, k]
            jac[6 + pr, 3 * j + k] = -rows[6 + pr, k]


@njit(cache=True)
def _solve(a, x) -> bool:
    """x ← A⁻¹ x (x (9, k)) by Gaussian elimination with partial pivoting, overwriting a;
    False when a pivot is exactly zero (A singular). The twin of
    rrs3bench.check.batch_certify_kernel._solve: numba's disk cache does not notice a change in a
    kernel of another module it calls."""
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
def _kappa(rows, g, v, p, d, e, jac, x) -> float:
    """κ₂ of J from its nonzero entries rows (scratch of rows' type: g, jac, x (9, 9), v, p
    (9,); real: d, e (9,)). Up to KAPPA_MAX from JᴴJ's extreme eigenvalues; up to
    KAPPA_INVERSE σmin = 1 / ‖J⁻¹‖₂ instead, from the largest eigenvalue of XᴴX for
    X = J⁻¹ by Gaussian elimination (relative error ~eps·κ, as an SVD's); NaN beyond, or when
    an iteration does not settle or a pivot is zero."""
    _gram(rows, g)
    lmax, lmin = _extremes(g, v, p, d, e, True)
    if lmin > 0 and lmax <= KAPPA_MAX * KAPPA_MAX * lmin:
        return math.sqrt(lmax) / math.sqrt(lmin)
    if not (lmin > 0 and lmax <= KAPPA_INVERSE * KAPPA_INVERSE * lmin):
        return np.nan
    _full(rows, jac)                # rows were scaled by _gram: so is J, κ is not
    x[:, :] = 0
    for k in range(9):
        x[k, k] = 1.0
    if not _solve(jac, x):
        return np.nan
    for i in range(9):              # g ← XᴴX, lower triangle
        for j in range(i + 1):
            acc = 0.0 * x[0, 0]
            for k in range(9):
                acc += np.conj(x[k, i]) * x[k, j]
            g[i, j] = acc
    linv = _extremes(g, v, p, d, e, False)[0]
    return math.sqrt(lmax) * math.sqrt(linv)


@njit(cache=True)
def measure_rows(u, b, scale, w, cond, real, redo) -> None:
    """Per row: cond = κ₂ of J (NaN: J not finite), the real flag (max |Im w| ≤
    REAL_TOL·scale); redo marks the rows left to numpy's SVD (κ above KAPPA_INVERSE, an
    iteration that did not settle, a zero pivot). Rows whose w is exactly real run in real
    arithmetic (the same J, a quarter of the work)."""
    crow = np.empty((9, 3), np.complex128)
    cg = np.empty((9, 9), np.complex128)
    cj = np.empty((9, 9), np.complex128)
    cx = np.empty((9, 9), np.complex128)
    cv = np.empty(9, np.complex128)
    cp = np.empty(9, np.complex128)
    rrow = np.empty((9, 3))
    rg = np.empty((9, 9))
    rj = np.empty((9, 9))
    rx = np.empty((9, 9))
    rv = np.empty(9)
    rp = np.empty(9)
    xr = np.empty(9)
    d = np.empty(9)
    e = np.empty(9)
    for n in range(w.shape[0]):
        wk = w[n]
        exact_real = True
        tol = REAL_TOL * scale[n]
        real[n] = True
        for k in range(9):
            exact_real &= wk[k].imag == 0.0
            if not abs(wk[k].imag) <= tol:
                real[n] = False
        if exact_real:
            for k in range(9):
                xr[k] = wk[k].real
            ok = _jacobian_rows(u[n], b[n], xr, rrow)
            kappa = _kappa(rrow, rg, rv, rp, d, e, rj, rx) if ok else np.nan
        else:
            ok = _jacobian_rows(u[n], b[n], wk, crow)
            kappa = _kappa(crow, cg, cv, cp, d, e, cj, cx) if ok else np.nan
        cond[n] = kappa
        redo[n] = ok and np.isnan(kappa)
