"""The nine closure equations of a 3-RRS case in w1..w9, in units of the case's length scale,
evaluated in double precision for many points at once and in mpmath for a few: the judge of
every endpoint of the half-angle homotopy (an endpoint is a solution only if it satisfies these,
not merely the half-angle equations it was tracked on), and the Newton that makes it accurate.

Data are the same floats the core builds its equations from (base points, normalised axes,
elbow points, links, sides); mpmath takes each float exactly, so a 40-digit Newton converges to
a root of the case's own system.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rrs3bench.mechanisms import Mechanism
from rrs3bench.mechanisms.base import PAIRS
from rrs3bench.mechanisms.kinematics import elbow_points

_SIDES = PAIRS


@dataclass(frozen=True)
class Closure:
    """A (3, 3) a point of each limb plane (the plane through the joint: A_i, or a 3-PRS's
    slider), U (3, 3) axes, B (3, 3) elbows, l2 (3,), s (3,): all divided by
    `scale` except the axes."""

    a: np.ndarray
    u: np.ndarray
    b: np.ndarray
    l2: np.ndarray
    s: np.ndarray
    scale: float
    raw: tuple[np.ndarray, ...]     # (A, B, l2, s) unscaled: the exact data for high precision
    mech: Mechanism | None = field(default=None, repr=False)

    @classmethod
    def of(cls, mech: Mechanism) -> Closure:
        sc = float(mech.scale)
        raw = (mech.kind_object.plane_points(mech), elbow_points(mech),
               np.asarray(mech.kind_object.radii(mech), float),
               np.asarray(mech.platform_sides, float))
        return cls(raw[0] / sc, np.asarray(mech.joint_axes, float), raw[1] / sc, raw[2] / sc,
                   raw[3] / sc, sc, raw, mech)

    # ------------------------------------------------------------------ double, batched
    def values(self, x: np.ndarray) -> np.ndarray:
        """f (P, 9) at x (P, 9) (scaled coordinates w / scale)."""
        c = x.reshape(-1, 3, 3)
        out = np.empty((c.shape[0], 9), dtype=complex)
        out[:, 0:3] = np.einsum("pik,ik->pi", c - self.a, self.u)
        d = c - self.b
        out[:, 3:6] = np.einsum("pik,pik->pi", d, d) - self.l2 ** 2
        for k, (i, j) in enumerate(_SIDES):
            e = c[:, i] - c[:, j]
            out[:, 6 + k] = np.einsum("pk,pk->p", e, e) - self.s[k] ** 2
        return out

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """∂f/∂x (P, 9, 9)."""
        c = x.reshape(-1, 3, 3)
        jac = np.zeros((c.shape[0], 9, 9), dtype=complex)
        for i in range(3):
            jac[:, i, 3 * i:3 * i + 3] = self.u[i]
            jac[:, 3 + i, 3 * i:3 * i + 3] = 2.0 * (c[:, i] - self.b[i])
        for k, (i, j) in enumerate(_SIDES):
            e = 2.0 * (c[:, i] - c[:, j])
            jac[:, 6 + k, 3 * i:3 * i + 3] = e
            jac[:, 6 + k, 3 * j:3 * j + 3] = -e
        return jac

    def residual(self, x: np.ndarray) -> np.ndarray:
        """Normalised residual (P,): each equation divided by (1 + |x|)^degree, so that a point
        of any size that satisfies the equations to rounding has a residual near 1e-16."""
        size = 1.0 + np.max(np.abs(x), axis=1, initial=0.0)
        f = np.abs(self.values(x))
        return np.maximum(f[:, :3].max(1) / size, f[:, 3:].max(1) / size ** 2)

    def condition(self, x: np.ndarray) -> np.ndarray:
        """κ₁ of the row-equilibrated Jacobian (P,): large when two roots are close (κ₁
        through the inverse: a third of the cost of an SVD)."""
        jac = self.jacobian(x)
        with np.errstate(all="ignore"):
            jac = jac / np.abs(jac).sum(axis=2, keepdims=True)
            try:
                inv = np.linalg.inv(jac)
                out = np.abs(jac).sum(1).max(1) * np.abs(inv).sum(1).max(1)
            except np.linalg.LinAlgError:
                out = np.array([np.linalg.cond(j, 1) for j in jac])
        return np.where(np.isfinite(out), out, np.inf)

    def newton(self, x: np.ndarray, iters: int = 3) -> tuple[np.ndarray, np.ndarray]:
        """Up to `iters` Newton steps for all points; (points, size of the last step relative
        to 1 + |x|)."""
        x = np.array(x, dtype=complex)
        step = np.full(x.shape[0], np.inf)
        for _ in range(iters):
            with np.errstate(all="ignore"):
                try:
                    dx = np.linalg.solve(self.jacobian(x), self.values(x)[..., None])[..., 0]
                except np.linalg.LinAlgError:
                    dx = np.stack([_solve_or_nan(j, f) for j, f in
                                   zip(self.jacobian(x), self.values(x), strict=True)])
            ok = np.all(np.isfinite(dx), axis=1)
            x[ok] -= dx[ok]
            step = np.where(ok, np.max(np.abs(dx), axis=1) / (1 + np.max(np.abs(x), axis=1)),
                            np.inf)
            if np.all(step < 1e-13):
                break
        return x, step

    # ------------------------------------------------------------------ high precision
    def mp_newton(self, x0: np.ndarray, bits: int = 140, iters: int = 40
                  ) -> tuple[np.ndarray, bool, float]:
        """Newton at `bits` bits (140: 42 digits; python-flint's acb, midpoints only) from x0
        (9,); (root rounded to double, converged, last step relative to 1 + |x|). Converged: a
        step below 2^(20 − bits) (the root is then known far beyond double precision)."""
        from flint import acb, acb_mat, ctx

        old = ctx.prec
        ctx.prec = bits
        try:
            data = self._flint_data()
            x = [acb(complex(v)) for v in x0]
            tol = 2.0 ** (20 - bits)
            last = np.inf
            for _ in range(iters):
                f, jac = _flint_fj(data, x)
                try:
                    dx = acb_mat(jac).solve(acb_mat([[v] for v in f]))
                except (ZeroDivisionError, ValueError):
                    return np.asarray(x0, complex), False, np.inf
                x = [(x[k] - dx[k, 0]).mid() for k in range(9)]
                size = 1.0 + max(abs(complex(v)) for v in x)
                step = max(abs(complex(dx[k, 0].mid())) for k in range(9)) / size
                if step < tol:
                    return np.array([complex(v) for v in x]), True, step
                if not np.isfinite(step) or step > 1e3 or (last < 1e-8 and step > 0.9 * last):
                    break           # diverging, or only linear convergence (a singular root)
                last = step
            return np.array([complex(v) for v in x]), False, float(last)
        finally:
            ctx.prec = old

    def _flint_data(self) -> tuple:
        """The case's floats taken exactly and divided by scale at the working precision (a
        division in double would perturb the system by an ulp, and a close pair's roots by
        an ulp over the gap); the circles' centres B_i as the case's own system has them
        (rrs3bench.model.exact.ball_centres: cos q_i, sin q_i and the frames at this precision,
        not rounded to doubles)."""
        from flint import acb

        from rrs3bench.model.exact import ball_centres

        sc = acb(self.scale)
        a, b, l2, s = self.raw

        def conv(arr, div=True):
            return [[acb(float(v)) / sc if div else acb(float(v)) for v in row] for row in arr]
        bb = ([[acb(v) / sc for v in row] for row in ball_centres(self.mech)]
              if self.mech is not None else conv(b))
        return (conv(a), conv(self.u, False), bb,
                [(acb(float(v)) / sc) ** 2 for v in l2], [(acb(float(v)) / sc) ** 2 for v in s])

    def quadratic_part(self, v: np.ndarray) -> np.ndarray:
        """q(v) (9,): f(x + s v) = f(x) + s J v + s² q(v) exactly (the equations are quadratic)."""
        c = v.reshape(3, 3)
        q = np.zeros(9, complex)
        q[3:6] = np.einsum("ik,ik->i", c, c)
        for k, (i, j) in enumerate(_SIDES):
            e = c[i] - c[j]
            q[6 + k] = e @ e
        return q


def _flint_fj(data: tuple, x: list) -> tuple[list, list]:
    """f (9,) and ∂f/∂x (9 × 9) as lists of acb, the same equations as Closure.values."""
    from flint import acb

    a, u, b, l2sq, ssq = data
    zero = acb(0)
    c = [x[3 * i:3 * i + 3] for i in range(3)]
    f = [zero] * 9
    jac = [[zero] * 9 for _ in range(9)]
    for i in range(3):
        f[i] = sum(((c[i][k] - a[i][k]) * u[i][k] for k in range(3)), zero)
        d = [c[i][k] - b[i][k] for k in range(3)]
        f[3 + i] = sum((v * v for v in d), zero) - l2sq[i]
        for k in range(3):
            jac[i][3 * i + k] = u[i][k]
            jac[3 + i][3 * i + k] = 2 * d[k]
    for q, (i, j) in enumerate(_SIDES):
        e = [c[i][k] - c[j][k] for k in range(3)]
        f[6 + q] = sum((v * v for v in e), zero) - ssq[q]
        for k in range(3):
            jac[6 + q][3 * i + k] = 2 * e[k]
            jac[6 + q][3 * j + k] = -2 * e[k]
    return f, jac


def _solve_or_nan(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    try:
        return np.linalg.solve(a, b)
    except np.linalg.LinAlgError:
        return np.full(b.shape, np.nan, complex)


def split_starts(cl: Closure, x0: np.ndarray) -> list[np.ndarray]:
    """Starting points for the two roots of a close pair around x0 (9,): along the Jacobian's
    near-null vector v, x0 + s v with s the roots of the pair's quadratic model
    uᴴ f(x1 + s v) = 0 (u the left near-null vector, x1 = x0 corrected in the other
    directions). Near a fold the two roots are x0 ± O(√ε) v: Newton from x0 alone lands on one
    of them, or stalls between."""
    jac = cl.jacobian(x0[None])[0]
    uu, sv, vh = np.linalg.svd(jac)
    u, v = uu[:, -1], vh[-1].conj()
    f0 = cl.values(x0[None])[0]
    # one Newton step restricted to the well-conditioned directions
    inv = (vh[:-1].conj().T / sv[:-1]) @ uu[:, :-1].conj().T
    x1 = x0 - inv @ f0
    f1 = cl.values(x1[None])[0]
    j1 = cl.jacobian(x1[None])[0]
    qa = u.conj() @ cl.quadratic_part(v)
    qb = u.conj() @ (j1 @ v)
    qc = u.conj() @ f1
    starts = [x0]
    if abs(qa) > 1e-300:
        starts += [x1 + s * v for s in np.roots([qa, qb, qc])]
    gap = float(np.sqrt(abs(qc) / max(abs(qa), 1e-300)))
    for h in (gap, 1e-6):
        starts += [x1 + h * v, x1 - h * v]
    return starts
