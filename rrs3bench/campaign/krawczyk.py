"""Krawczyk certificates for the closure system, vectorised over many solutions in numpy.

The nine complex equations are written as 18 real ones in x = (Re w, Im w). Around a refined
centre x̃ take the box X = x̃ ± r (every real coordinate) and Y = J(x̃)⁻¹ (floating point, used as
an exact matrix). Because f is quadratic, J(X) = J(x̃) + ΔJ with |ΔJ| ≤ D·r entrywise (D = 2 on
the leg rows, 4 on the side rows, 0 on the limb-plane rows), so

    |K(X) − x̃| ≤ |Y f(x̃)| + (|I − Y J(x̃)| + r |Y| D) · r·1,

each term bounded from above with the rounding errors of its floating-point evaluation (a
multiple of eps times the same expression in absolute values) and then rounded outward with
np.nextafter. Bound < r in every coordinate proves that X holds exactly one root (Krawczyk).
A box around a real centre is conjugation-symmetric, so its unique root is real (the system has
real coefficients); a box whose imaginary interval excludes 0 in some coordinate holds a
non-real root. This is the float twin of rrs3bench.check.certify (python-flint, ~tens of ms a
solution); here a chunk of thousands of solutions costs milliseconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .closure import Geometry, jacobian, newton, residual, residual_bound

EPS = np.finfo(float).eps
GAMMA = 64 * EPS           # generous bound of the relative rounding error of each evaluation
MAX_RADIUS = 1e-8          # relative to the scale, as rrs3bench.check.certify
N_RADII = 10
NEAR_REAL = 1e-6

_D9 = np.zeros((9, 9))
for _i in range(3):
    _D9[3 + _i, 3 * _i:3 * _i + 3] = 2.0
for _k, (_i, _j) in enumerate(((0, 1), (1, 2), (2, 0))):
    _D9[6 + _k, 3 * _i:3 * _i + 3] = 4.0
    _D9[6 + _k, 3 * _j:3 * _j + 3] = 4.0


@dataclass
class Certificates:
    """Per solution: certified, real, nonreal, radius (NaN if not certified), centre (n, 9)."""

    certified: np.ndarray
    real: np.ndarray
    nonreal: np.ndarray
    radius: np.ndarray
    centre: np.ndarray

    def boxes(self) -> np.ndarray:
        """Centres as (n, 18) real vectors (Re w, Im w)."""
        return np.concatenate([self.centre.real, self.centre.imag], axis=1)


def _up(x: np.ndarray) -> np.ndarray:
    """x rounded one step towards +inf."""
    return np.nextafter(x, np.inf)


def _abs_apply(yr: np.ndarray, yi: np.ndarray | None, v: np.ndarray) -> np.ndarray:
    """|Y_R| @ v for the real form Y_R = [[Yr, -Yi], [Yi, Yr]] of a complex Y, v (n, 18).
    yi = None stands for Yi = 0 (a real centre): the terms it would add are exact zeros."""
    vr, vi = v[:, :9, None], v[:, 9:, None]
    if yi is None:
        return np.concatenate([(yr @ vr)[..., 0], (yr @ vi)[..., 0]], axis=1)
    top = (yr @ vr + yi @ vi)[..., 0]
    bottom = (yi @ vr + yr @ vi)[..., 0]
    return np.concatenate([top, bottom], axis=1)


def _coefficients(g: Geometry, x: np.ndarray) -> tuple[np.ndarray, ...]:
    """(c0, c1, c2, ok, |Y f|) with |K(X) − x̃| ≤ c0 + r c1 + r² c2 (each (n, 18)) for the box
    x̃ ± r. The 18×18 real forms are never built: Y is the complex inverse (its real form is
    the inverse of the real form of J), and only products of absolute values with vectors are
    needed for the bounds, so the one matrix product is M = I − Y J in complex 9×9."""
    f = residual(g, x)
    ef = _up(GAMMA * residual_bound(g, x))
    ef = np.concatenate([ef, ef], axis=1)
    jac = jacobian(g, x)
    ok = np.all(np.isfinite(jac), axis=(1, 2))
    y = np.zeros_like(jac)
    with np.errstate(all="ignore"):
        good = ok.copy()
        try:        # one batched inverse; an exactly singular J is found by its determinant
            if np.any(good):
                y[good] = np.linalg.inv(jac[good])
        except np.linalg.LinAlgError:
            good &= np.abs(np.linalg.det(np.where(ok[:, None, None], jac, 0))) > 0
            if np.any(good):
                y[good] = np.linalg.inv(jac[good])
        ok = good & np.all(np.isfinite(y), axis=(1, 2))
        y[~ok] = 0.0
        yr, yi = np.abs(y.real), np.abs(y.imag)
        if not yi.any() and all(np.all(np.isfinite(a)) for a in (f, ef, jac)):
            yi = None       # real Y: skip the Yi products (zeros; finite vectors, no 0 * inf)
        yf = (y @ f[..., None])[..., 0]
        yf = np.concatenate([yf.real, yf.imag], axis=1)
        fabs = np.concatenate([np.abs(f.real), np.abs(f.imag)], axis=1)
        c0 = np.abs(yf) + GAMMA * _abs_apply(yr, yi, fabs) + _abs_apply(yr, yi, ef)
        m = np.eye(9)[None] - y @ jac
        mrow = np.sum(np.abs(m.real), axis=2) + np.sum(np.abs(m.imag), axis=2)
        jrow = np.sum(np.abs(jac.real), axis=2) + np.sum(np.abs(jac.imag), axis=2)
        yj = _abs_apply(yr, yi, np.concatenate([jrow, jrow], axis=1))
        c1 = np.concatenate([mrow, mrow], axis=1) + (GAMMA + 4 * EPS) * yj + GAMMA * 18
        drow = 2 * _D9.sum(axis=1)
        c2 = _abs_apply(yr, yi, np.broadcast_to(np.concatenate([drow, drow]), yf.shape).copy())
    inflate = 1 + 4 * GAMMA
    c0, c1, c2 = (_up(_up(c * inflate) + 1e-300) for c in (c0, c1, c2))
    c0[~ok] = np.inf
    return c0, c1, c2, ok, np.max(np.abs(yf), axis=1)


def _try(g: Geometry, x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """The smallest radius (from a geometric ladder) that passes the Krawczyk test, NaN if none.
    The box also contains the reported point w (as in rrs3bench.check.certify), so a certificate
    says that w lies within the radius of a unique root."""
    c0, c1, c2, ok, delta = _coefficients(g, x)
    scale = g.scale
    off = np.maximum(np.max(np.abs((x - w).real), axis=1), np.max(np.abs((x - w).imag), axis=1))
    r0 = np.maximum(np.maximum(8 * delta, 2 * off),
                    1e-14 * np.maximum(scale, np.max(np.abs(x), axis=1)))
    out = np.full(x.shape[0], np.nan)
    todo = np.flatnonzero(ok)            # rows still climbing the ladder
    for k in range(N_RADII):
        r = r0[todo] * 16.0 ** k
        live = r <= MAX_RADIUS * scale[todo]         # a radius only grows: past it, done
        todo, r = todo[live], r[live]
        if not len(todo):
            break
        rr = r[:, None]
        bound = _up(_up(c0[todo] + _up(rr * c1[todo])) + _up(rr * _up(rr * c2[todo])))
        passed = np.all(bound < rr, axis=1)
        out[todo[passed]] = r[passed]
        todo = todo[~passed]
    return out


def certify(g: Geometry, w: np.ndarray) -> Certificates:
    """Certify every row w (n, 9) of the closure system with geometry rows g."""
    n = w.shape[0]
    w = np.asarray(w, dtype=complex)
    finite = np.all(np.isfinite(w), axis=1)
    w = np.where(finite[:, None], w, 0)
    x = newton(g, w)
    near = finite & (np.max(np.abs(x.imag), axis=1) <= NEAR_REAL * g.scale)
    radius = np.full(n, np.nan)
    centre = x.copy()
    real = np.zeros(n, dtype=bool)
    if np.any(near):
        idx = np.flatnonzero(near)
        gs = g.take(idx)
        xr = newton(gs, x[idx].real + 0j).real + 0j
        rr = _try(gs, xr, w[idx])
        hit = np.isfinite(rr)
        radius[idx[hit]] = rr[hit]
        centre[idx[hit]] = xr[hit]
        real[idx[hit]] = True
    rest = np.flatnonzero(finite & np.isnan(radius))
    if rest.size:
        rc = _try(g.take(rest), x[rest], w[rest])
        radius[rest] = rc
    certified = np.isfinite(radius)
    nonreal = certified & ~real & (np.max(np.abs(centre.imag), axis=1) > radius * (1 + 1e-9))
    return Certificates(certified, real, nonreal, radius, centre)


def disjoint(ca: np.ndarray, ra: np.ndarray, cb: np.ndarray, rb: np.ndarray) -> np.ndarray:
    """Whether boxes a (k, 18) ± ra and b (m, 18) ± rb are disjoint: a (k, m) bool matrix."""
    gap = np.abs(ca[:, None, :] - cb[None, :, :])
    return np.any(gap > (ra[:, None] + rb[None, :])[..., None] * (1 + 1e-12), axis=2)
