"""The regular solutions of a reference run that another run misses: issue 21's measure (every
regular solution phcpy finds, the homotopy must find too), used by the corpus bench and its
tests. Regular: the core's condition number of the point below 1 / RCO_REGULAR (PHCpack's
rco >= 1e-8), judged by the core the same way for both runs; found: a point of the run within
PUBLISHED_TOL of it, relative to 1 + its largest coordinate."""

from __future__ import annotations

import numpy as np

from ..store.result import Run
from ..tolerance import PUBLISHED_TOL, RCO_REGULAR


def regular_missed(run: Run, reference: Run, tol: float = PUBLISHED_TOL) -> list[np.ndarray]:
    """The regular solutions of `reference` that no solution of `run` matches."""
    ours = np.array([np.asarray(s.w, dtype=complex) for s in run.solutions])
    missed = []
    for s in reference.solutions:
        if s.condition is None or not s.condition < 1.0 / RCO_REGULAR:
            continue
        x = np.asarray(s.w, dtype=complex)
        if ours.size and np.min(np.max(np.abs(ours - x), axis=1)) <= tol * (
                1.0 + np.max(np.abs(x))):
            continue
        missed.append(x)
    return missed
