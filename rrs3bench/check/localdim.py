"""Is a numerical solution on a positive-dimensional solution set? A local test: at a point
whose Jacobian is rank-deficient, step a little along its null direction and project back to
the solution set by Gauss–Newton. From an isolated (possibly multiple) root the projection
falls back onto the root; on a curve or surface of solutions it stays at the step's distance.
Used to explain solution counts above a source's number of isolated solutions."""

from __future__ import annotations

import numpy as np

from ..model.problem import PolynomialSystem


def on_positive_dimensional(system: PolynomialSystem, x, step: float = 1e-3,
                            rank_tol: float = 1e-7, iters: int = 30) -> bool:
    """True if `x` (complex n-vector) lies on a positive-dimensional component of `system`."""
    x = np.asarray(x, dtype=complex)
    scale = max(1.0, float(np.max(np.abs(x))))
    jac = system.jacobian(x)
    _, sv, vh = np.linalg.svd(jac)
    if sv[-1] > rank_tol * max(sv[0], 1e-300):
        return False                       # regular: isolated
    eps = step * scale
    y = x + eps * np.conj(vh[-1])
    for _ in range(iters):
        f = system.residual(y)
        dy = np.linalg.lstsq(system.jacobian(y), f, rcond=None)[0]
        y = y - dy
        if np.max(np.abs(dy)) < 1e-14 * scale:
            break
    res = float(np.max(np.abs(system.residual(y))))
    terms = 1.0 + float(np.max(np.abs(system.jacobian(y)))) * scale
    return res <= 1e-10 * terms and float(np.max(np.abs(y - x))) > 0.3 * eps
