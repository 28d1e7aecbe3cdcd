"""Newton's method on the full platform system in the limb angles θ_1..θ_3, batched in complex
double precision (numpy) and, where the Jacobian is ill-conditioned (solutions close together),
in higher precision (mpmath). The angles, not the half-angle tangents, are the unknowns, so a
solution near t = ∞ is as well scaled as any other.

The unknowns parametrise the circles C_i = B_i + l2_i (cos θ_i e_i + sin θ_i f_i), so the three
limb-plane and three leg equations hold by construction; Newton solves the three side equations
|C_i − C_j|² = s_ij² (complex, not conjugated: complex solutions are solutions too).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .halfangle import PAIRS

_I = np.array([i for i, _ in PAIRS])
_J = np.array([j for _, j in PAIRS])
_K = np.arange(3)


@dataclass(frozen=True)
class Circles:
    """Float data of the parametrisation (from a HalfAngleSystem or straight from the case)."""

    elbows: np.ndarray    # (3, 3)
    e: np.ndarray         # (3, 3)
    f: np.ndarray         # (3, 3)
    upper: np.ndarray     # (3,)
    sides: np.ndarray     # (3,)
    scale: float

    def points(self, theta: np.ndarray) -> np.ndarray:
        """C_i for angles theta (n, 3): (n, 3, 3) complex."""
        c = np.cos(theta)[..., None]
        s = np.sin(theta)[..., None]
        return self.elbows + self.upper[:, None] * (c * self.e + s * self.f)

    def residual_jacobian(self, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Side equations / scale² (n, 3) and their Jacobian in θ (n, 3, 3)."""
        c = np.cos(theta)[..., None]
        s = np.sin(theta)[..., None]
        pts = self.elbows + self.upper[:, None] * (c * self.e + s * self.f)
        dpts = self.upper[:, None] * (-s * self.e + c * self.f)
        d = pts[:, _I] - pts[:, _J]                              # (n, 3 sides, 3)
        g = np.sum(d * d, axis=2) - self.sides ** 2
        jac = np.zeros((theta.shape[0], 3, 3), dtype=complex)
        jac[:, _K, _I] = 2 * np.sum(d * dpts[:, _I], axis=2)
        jac[:, _K, _J] = -2 * np.sum(d * dpts[:, _J], axis=2)
        s2 = self.scale ** 2
        return g / s2, jac / s2


def newton(circ: Circles, theta: np.ndarray, iterations: int = 8, tol: float = 1e-15,
           condition: bool = True) -> tuple[np.ndarray, np.ndarray, np.ndarray | None]:
    """Batched Newton from theta (n, 3): (theta, relative residual max-norm, κ of the Jacobian
    or None when not asked for)."""
    theta = np.array(theta, dtype=complex)
    for _ in range(iterations):
        g, jac = circ.residual_jacobian(theta)
        try:
            step = np.linalg.solve(jac, g[..., None])[..., 0]
        except np.linalg.LinAlgError:
            step = np.stack([np.linalg.lstsq(m, v, rcond=None)[0] for m, v in zip(jac, g,
                                                                                  strict=True)])
        step = np.where(np.isfinite(step), step, 0)
        theta = theta - step
        if np.max(np.abs(step), initial=0.0) < tol:
            break
    g, jac = circ.residual_jacobian(theta)
    res = np.max(np.abs(g), axis=1)
    if not condition:
        return theta, res, None
    with np.errstate(all="ignore"):
        cond = np.linalg.cond(jac)
    return theta, res, cond


def newton_mp(circ: Circles, theta: np.ndarray, dps: int = 50, iterations: int = 30
              ) -> tuple[np.ndarray, float]:
    """Newton on one point in mpmath at `dps` digits (the data are the floats they are, exactly):
    for solutions whose Jacobian is nearly singular. Returns (theta, relative residual)."""
    import mpmath as mp

    with mp.workdps(dps):
        b = [[mp.mpf(float(x)) for x in row] for row in circ.elbows]
        e = [[mp.mpf(float(x)) for x in row] for row in circ.e]
        f = [[mp.mpf(float(x)) for x in row] for row in circ.f]
        l2 = [mp.mpf(float(x)) for x in circ.upper]
        s = [mp.mpf(float(x)) for x in circ.sides]
        if not np.all(np.isfinite(theta)):
            return np.full(3, np.nan + 0j), float("inf")
        th = [mp.mpc(complex(x)) for x in theta]
        s2 = mp.mpf(circ.scale) ** 2
        eps = mp.mpf(10) ** (-dps + 5)

        def fj(th):
            pts, dps_ = [], []
            for i in range(3):
                c, sn = mp.cos(th[i]), mp.sin(th[i])
                pts.append([b[i][k] + l2[i] * (c * e[i][k] + sn * f[i][k]) for k in range(3)])
                dps_.append([l2[i] * (-sn * e[i][k] + c * f[i][k]) for k in range(3)])
            g = mp.matrix(3, 1)
            jac = mp.matrix(3, 3)
            for k, (i, j) in enumerate(PAIRS):
                d = [pts[i][m] - pts[j][m] for m in range(3)]
                g[k] = (sum(x * x for x in d) - s[k] ** 2) / s2
                jac[k, i] = 2 * sum(d[m] * dps_[i][m] for m in range(3)) / s2
                jac[k, j] = -2 * sum(d[m] * dps_[j][m] for m in range(3)) / s2
            return g, jac

        for _ in range(iterations):
            g, jac = fj(th)
            try:
                step = mp.lu_solve(jac, g)
            except (ZeroDivisionError, TypeError, ValueError):   # singular (mpmath's pivoting
                break                                           # fails with a TypeError)
            th = [th[i] - step[i] for i in range(3)]
            if max(abs(x) for x in step) < eps:
                break
        g, _ = fj(th)
        return np.array([complex(x) for x in th]), float(max(abs(x) for x in g))


def to_w(circ: Circles, theta: np.ndarray) -> np.ndarray:
    """w1..w9 (n, 9) of angles theta (n, 3)."""
    return circ.points(np.asarray(theta, dtype=complex)).reshape(-1, 9)
