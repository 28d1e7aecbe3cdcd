"""numba kernel of the batched float path's Newton polish in the angles (batched.py): per root,
the three side equations |C_i − C_j|² = s_k² in θ = (θ1, θ2, θ3), C_i = B_i + r_i (cos θ_i e_i +
sin θ_i f_i), scaled by 1 / scale²; Newton until its step is below `tol` or `iterations` are
spent (a non-finite or singular Jacobian ends a row's polish); then the residual, ‖J‖_F ‖J⁻¹‖_F
(an upper bound of κ₂, at most 3 times it), the size of one more step and the points C_i.

In numpy the polish walked (16 N, 3, 3) complex temporaries through memory six times, 0.1-0.2
ms an FKP; here each root's 3 × 3 work stays in registers. Compiled once and cached on disk
(numba's cache=True in __pycache__); rrs3bench.campaign.warm loads it at `make setup`.
"""

from __future__ import annotations

import cmath
import math

import numpy as np
from numba import njit

from rrs3bench.mechanisms.base import PAIRS

_PAIRS = np.array(PAIRS, dtype=np.int64)


@njit(cache=True)
def _points(b, e, f, r, th, pts, dpts) -> None:
    """C_i and dC_i/dθ_i (3, 3) of one FKP's circles at angles th (3,)."""
    for i in range(3):
        c, s = cmath.cos(th[i]), cmath.sin(th[i])
        for k in range(3):
            pts[i, k] = b[i, k] + r[i] * (c * e[i, k] + s * f[i, k])
            dpts[i, k] = r[i] * (-s * e[i, k] + c * f[i, k])


@njit(cache=True)
def _sides(b, e, f, r, s, inv_sq, th, pts, dpts, g, jac) -> None:
    """g (3,) and its Jacobian jac (3, 3) in the angles, both times inv_sq (1 / scale²)."""
    _points(b, e, f, r, th, pts, dpts)
    for p in range(3):
        i, j = _PAIRS[p, 0], _PAIRS[p, 1]
        acc = 0j
        di = 0j
        dj = 0j
        for k in range(3):
            d = pts[i, k] - pts[j, k]
            acc += d * d
            di += d * dpts[i, k]
            dj += d * dpts[j, k]
        g[p] = (acc - s[p] * s[p]) * inv_sq
        for q in range(3):
            jac[p, q] = 0j
        jac[p, i] = 2 * di * inv_sq
        jac[p, j] = -2 * dj * inv_sq


@njit(cache=True)
def _step(jac, g, out) -> float:
    """out ← J⁻¹ g by Cramer's rule (3 × 3); returns |det J| (0 or NaN: no step)."""
    a, b_, c = jac[0, 0], jac[0, 1], jac[0, 2]
    d, e, f = jac[1, 0], jac[1, 1], jac[1, 2]
    gg, h, i = jac[2, 0], jac[2, 1], jac[2, 2]
    c0 = e * i - f * h
    c1 = f * gg - d * i
    c2 = d * h - e * gg
    det = a * c0 + b_ * c1 + c * c2
    if not (abs(det) > 0 and np.isfinite(det.real) and np.isfinite(det.imag)):
        return 0.0
    inv = 1.0 / det
    x, y, z = g[0], g[1], g[2]
    out[0] = (c0 * x + (c * h - b_ * i) * y + (b_ * f - c * e) * z) * inv
    out[1] = (c1 * x + (a * i - c * gg) * y + (c * d - a * f) * z) * inv
    out[2] = (c2 * x + (b_ * gg - a * h) * y + (a * e - b_ * d) * z) * inv
    return abs(det)


@njit(cache=True)
def _kappa_f(jac) -> float:
    """‖J‖_F ‖J⁻¹‖_F of a 3 × 3 J (inf when singular or not finite), from the adjugate."""
    norm = 0.0
    for p in range(3):
        for q in range(3):
            norm += abs(jac[p, q]) ** 2
    adj = 0.0
    det = 0j
    for q in range(3):
        q1, q2 = (q + 1) % 3, (q + 2) % 3
        for p in range(3):
            p1, p2 = (p + 1) % 3, (p + 2) % 3
            cof = jac[p1, q1] * jac[p2, q2] - jac[p1, q2] * jac[p2, q1]
            adj += abs(cof) ** 2
            if q == 0:
                det += jac[p, 0] * cof
    if not abs(det) > 0:
        return np.inf
    k = math.sqrt(norm) * math.sqrt(adj) / abs(det)
    return k if np.isfinite(k) else np.inf


@njit(cache=True)
def polish_rows(b, e, f, r, s, scale, rows, theta, iterations, tol, res, cond, last, w) -> None:
    """Polish theta (R, 3) in place for the FKPs rows (R,) of the batch arrays b, e, f (N, 3, 3),
    r, s (N, 3), scale (N,); fill res (max |g|), cond (‖J‖_F ‖J⁻¹‖_F), last (max |step| of one
    more Newton step, inf when none can be taken) and w (R, 9), the points C_i."""
    pts = np.empty((3, 3), np.complex128)
    dpts = np.empty((3, 3), np.complex128)
    g = np.empty(3, np.complex128)
    jac = np.empty((3, 3), np.complex128)
    step = np.empty(3, np.complex128)
    for n in range(rows.shape[0]):
        k = rows[n]
        th = theta[n]
        for q in range(3):
            if not (np.isfinite(th[q].real) and np.isfinite(th[q].imag)):
                th[q] = 0j
        inv_sq = 1.0 / (scale[k] * scale[k]) if scale[k] > 0 else np.inf
        for _ in range(iterations):
            _sides(b[k], e[k], f[k], r[k], s[k], inv_sq, th, pts, dpts, g, jac)
            if _step(jac, g, step) == 0.0:
                break
            big = 0.0
            for q in range(3):
                if not (np.isfinite(step[q].real) and np.isfinite(step[q].imag)):
                    big = np.inf
            if big == np.inf:
                break
            for q in range(3):
                th[q] -= step[q]
                big = max(big, abs(step[q]))
            if big < tol:
                break
        _sides(b[k], e[k], f[k], r[k], s[k], inv_sq, th, pts, dpts, g, jac)
        worst = 0.0
        for q in range(3):
            v = abs(g[q])
            if not v <= worst:      # carries a NaN
                worst = v
        res[n] = worst
        cond[n] = _kappa_f(jac)
        if _step(jac, g, step) == 0.0:
            last[n] = np.inf
        else:
            big = 0.0
            for q in range(3):
                v = abs(step[q])
                if not v <= big:
                    big = v
            last[n] = big
        for i in range(3):
            for q in range(3):
                w[n, 3 * i + q] = pts[i, q]
