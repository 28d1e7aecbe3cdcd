"""Turn a backend's raw candidates into the run's solutions, the same way for every solver.

- residual: max-norm of the case's equations at w, divided by scale² (scale = the case's length
  scale, 1 for a generic system);
- real: every imaginary part below REAL_TOL · scale;
- condition: κ₂ of the Jacobian of the case's equations at w (None when not finite);
- pose: for real solutions of mechanism cases;
- distinct: candidates within DISTINCT_TOL · scale (max-norm) of a kept one are duplicates
  (counted, the better residual kept); non-finite candidates are removed with the reason.
"""

from __future__ import annotations

import math

import numpy as np

from .case import Case
from .geometry import pose_of
from .problem import PolynomialSystem
from .result import Solution
from .solver import RawSolution

REAL_TOL = 1e-8
DISTINCT_TOL = 1e-6


def _finite_or_none(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def measure(system: PolynomialSystem, case: Case, w: np.ndarray) -> tuple[float, float | None]:
    """(residual relative to scale², condition κ₂ or None) at one point w."""
    w = np.asarray(w, dtype=complex)
    res = float(np.max(np.abs(system.residual(w)))) / case.scale ** 2
    try:
        cond = float(np.linalg.cond(system.jacobian(w)))
    except np.linalg.LinAlgError:
        cond = math.inf
    return res, _finite_or_none(cond) if cond < 1e300 else None


def is_real(w: np.ndarray, scale: float) -> bool:
    return bool(np.max(np.abs(np.imag(w))) <= REAL_TOL * scale)


def finalize(system: PolynomialSystem, case: Case, raw: list[RawSolution]
             ) -> tuple[list[Solution], int, list[dict]]:
    """(distinct solutions, number of duplicates, removed candidates with reasons)."""
    scale = case.scale
    removed: list[dict] = []
    measured: list[tuple[float, RawSolution, float | None]] = []
    for k, r in enumerate(raw):
        w = np.asarray(r.w, dtype=complex).reshape(-1)
        if w.shape[0] != len(case.variables):
            removed.append({"index": k, "reason": f"has {w.shape[0]} coordinates, "
                                                  f"expected {len(case.variables)}"})
            continue
        if not np.all(np.isfinite(w)):
            removed.append({"index": k, "reason": "non-finite coordinates"})
            continue
        r.w = w
        res, cond = measure(system, case, w)
        measured.append((res, r, cond))
    # Better residual first, so a duplicate keeps the best representative.
    measured.sort(key=lambda t: t[0])
    kept: list[Solution] = []
    duplicates = 0
    for res, r, cond in measured:
        if any(np.max(np.abs(s.w - r.w)) <= DISTINCT_TOL * scale for s in kept):
            duplicates += 1
            continue
        real = is_real(r.w, scale)
        w = r.w.real + 0j if real else r.w
        pose = pose_of(w.real).to_json() if (real and case.is_mechanism) else None
        kept.append(Solution(w, real, _finite_or_none(res), cond, max(1, int(r.multiplicity)),
                             pose, dict(r.extra)))
    kept.sort(key=solution_order)
    return kept, duplicates, removed


def solution_order(s: Solution) -> tuple:
    """Real ones first, then by the last coordinate (w9 for a mechanism), real part then imag."""
    return (not s.real, round(float(s.w[-1].real), 12), round(float(s.w[-1].imag), 12))
