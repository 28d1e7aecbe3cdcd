"""Newton's method on the full platform system in the limb angles θ_1..θ_3, batched in complex
double precision (numpy), for the floating-point fast path. The angles, not the half-angle
tangents, are the unknowns, so a solution near t = ∞ is as well scaled as any other.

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
    with np.errstate(all="ignore"):
        for _ in range(iterations):
            g, jac = circ.residual_jacobian(theta)
            step = _steps(jac, g)
            theta = theta - step
            if np.max(np.abs(step), initial=0.0) < tol:
                break
        g, jac = circ.residual_jacobian(theta)
        res = np.max(np.abs(g), axis=1)
        res = np.where(np.isfinite(res), res, np.inf)
        if not condition:
            return theta, res, None
        ok = np.all(np.isfinite(jac), axis=(1, 2))
        cond = np.full(theta.shape[0], np.inf)
        if np.any(ok):
            cond[ok] = np.linalg.cond(jac[ok])
    return theta, res, cond


def _steps(jac: np.ndarray, g: np.ndarray) -> np.ndarray:
    """Newton steps J⁻¹ g per point; zero where J is singular or anything is not finite (such
    a point keeps its value, and its residual says it failed). No SVD: lstsq on badly scaled
    or non-finite data raises "SVD did not converge"."""
    step = np.zeros_like(g)
    ok = np.all(np.isfinite(jac), axis=(1, 2)) & np.all(np.isfinite(g), axis=1)
    if not np.any(ok):
        return step
    try:
        step[ok] = np.linalg.solve(jac[ok], g[ok][..., None])[..., 0]
    except np.linalg.LinAlgError:
        for k in np.flatnonzero(ok):
            try:
                step[k] = np.linalg.solve(jac[k], g[k])
            except np.linalg.LinAlgError:
                pass
    return np.where(np.isfinite(step), step, 0)


def to_w(circ: Circles, theta: np.ndarray) -> np.ndarray:
    """w1..w9 (n, 9) of angles theta (n, 3)."""
    return circ.points(np.asarray(theta, dtype=complex)).reshape(-1, 9)
