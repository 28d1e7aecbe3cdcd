"""Newton corrector at fixed t, batched over paths."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .homotopy import Homotopy


@dataclass
class Correction:
    x: np.ndarray          # corrected points (P, N)
    first: np.ndarray      # norm of the first Newton update (≈ the predictor's error)
    last: np.ndarray       # norm of the last update (the accuracy)
    converged: np.ndarray  # bool (P,)


def newton(hom: Homotopy, x: np.ndarray, t: np.ndarray, iters: int, tol: float) -> Correction:
    """Up to `iters` Newton steps; converged when the last update is below tol·(1 + |x|) and the
    updates contract (a safe stand-in for Kantorovich's test)."""
    first = last = None
    ok = np.zeros(x.shape[0], bool)
    for k in range(iters):
        h, hx = hom.evaluate_h(x, t)
        dx = linsolve(hx, h)
        x = x - dx
        nrm = np.max(np.abs(dx), axis=1)
        scale = 1.0 + np.max(np.abs(x), axis=1)
        if k == 0:
            first = nrm
            ok = nrm < tol * scale
        else:
            ok = (nrm < tol * scale) & (nrm <= 0.5 * last + 1e-300) | (nrm < 1e-14 * scale)
        last = nrm
        if k > 0 and np.all(ok):
            break
    ok &= np.all(np.isfinite(x), axis=1)
    return Correction(x, first, last, ok)


def linsolve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a⁻¹ b for stacks (P, N, N), (P, N); NaN rows where a matrix is exactly singular."""
    try:
        return np.linalg.solve(a, b[..., None])[..., 0]
    except np.linalg.LinAlgError:
        pass
    out = np.full(b.shape, np.nan, dtype=complex)
    for p in range(a.shape[0]):
        try:
            out[p] = np.linalg.solve(a[p], b[p])
        except np.linalg.LinAlgError:
            pass
    return out
