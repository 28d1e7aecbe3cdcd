"""The nine closure equations of a mechanism evaluated in numpy (the same equations as
rrs3bench.model.problem.closure_equations, without SymPy: lambdifying the case's system costs
milliseconds per case), and the check that drops a candidate failing any of them."""

from __future__ import annotations

import numpy as np

from rrs3bench.mechanisms.kinematics import elbow_points

from .halfangle import PAIRS

#: The nine closure equations must hold to this (max-norm / scale²).
CLOSURE_TOL = 1e-8
EQUATION_NAMES = ("limb-plane equation 1", "limb-plane equation 2", "limb-plane equation 3",
                  "leg equation 1", "leg equation 2", "leg equation 3",
                  "side equation 12", "side equation 23", "side equation 31")


def closure_residuals(mech, w: np.ndarray, elbows: np.ndarray | None = None,
                      scale: float | None = None) -> np.ndarray:
    """|f_k(w)| / scale^deg f_k for the nine equations at points w (n, 9): shape (n, 9) (the
    limb-plane equations are linear, the others quadratic). `elbows`:
    B_i if already computed (as rrs3bench.mechanisms.kinematics.elbow_points does)."""
    c = np.asarray(w, dtype=complex).reshape(-1, 3, 3)
    b = elbow_points(mech) if elbows is None else elbows
    out = np.empty((c.shape[0], 9), dtype=complex)
    sc = mech.scale if scale is None else scale
    # the limb-plane equations are linear: divided by scale, so that /scale² below leaves /scale
    planes = mech.kind_object.plane_points(mech)
    out[:, 0:3] = np.einsum("nik,ik->ni", c - planes, mech.joint_axes) * sc
    d = c - b
    out[:, 3:6] = np.sum(d * d, axis=2) - mech.kind_object.radii(mech) ** 2
    for k, (i, j) in enumerate(PAIRS):
        e = c[:, i] - c[:, j]
        out[:, 6 + k] = np.sum(e * e, axis=1) - mech.platform_sides[k] ** 2
    return np.abs(out) / sc ** 2


def worst_failure(res: np.ndarray) -> str | None:
    """The worst equation of one point's residuals, if it fails: 'fails leg equation 2 by 3e-4'."""
    k = int(np.argmax(res))
    if np.isfinite(res[k]) and res[k] <= CLOSURE_TOL:
        return None
    return f"fails {EQUATION_NAMES[k]} by {res[k]:.2g}"


#: The sentinel of `closure_failures` for a point at infinity, numerically.
AT_INFINITY = "at infinity"


def closure_failures(mech, w: np.ndarray, scale: float, centre: np.ndarray
                     ) -> list[str | None]:
    """Per point of w (n, 9): None when it satisfies the nine closure equations (residuals /
    scale^deg below CLOSURE_TOL); AT_INFINITY when it fails them but satisfies them relative to
    its size (residuals / max(1, |w − centre|/scale)²): a double point of that size cannot do
    better, so it stands for a solution at infinity of the case (INF-G1-par: |w| ≈ 1e8·scale,
    residual 5); else worst_failure's sentence. Only the first kind is a solution."""
    if len(w) == 0:
        return []
    w = np.asarray(w, dtype=complex).reshape(-1, 9)
    res = closure_residuals(mech, w, scale=scale)
    size = np.maximum(1.0, np.max(np.abs(w - np.tile(centre, 3)), axis=1) / scale)
    out: list[str | None] = []
    for r, rel in zip(res, res / size[:, None] ** 2, strict=True):
        why = worst_failure(r)
        out.append(None if why is None else AT_INFINITY if worst_failure(rel) is None else why)
    return out
