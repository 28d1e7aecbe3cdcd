"""Parameter homotopy for the 3-RRS FKP: carry the 16 solutions of one case to another case with
the same structure (neighbouring inputs, another geometry), along the gamma arc in the space of
half-angle coefficients. Also the generic complex instance that the structured start tracks
from (solved once per process by the linear-product start, then cached).

Python API for sweeps::

    ph = ParameterHomotopy(case.mechanism, seed=1)     # solves the first case
    for q in qs:
        w = ph.move_to(case.mechanism.with_inputs(q))  # (16, 9) complex, w1..w9
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np

from rrs3bench.case import Mechanism

from .formulation import HalfAngle, random_turns
from .homotopy import CoefficientHomotopy
from .path_result import PathCode, PathResults
from .run import run_paths
from .start_systems import random_gamma, structured
from .tracker import TrackOptions

#: Seed of the generic complex instance (fixed: same instance in every process).
GENERIC_SEED = 20261212
#: |t_i| beyond this: change the turned bases so that the solution is well inside the chart.
RECHART = 30.0
FAST = TrackOptions(step_target=1e-3, step_max_error=1e-2, h_max=1.0, h_init=0.1,
                    max_norm=1e8)
CAREFUL = TrackOptions(step_target=1e-6, step_max_error=1e-4, h_max=0.1, h_init=0.01,
                       max_norm=1e8)


def normalised(m: np.ndarray) -> np.ndarray:
    """Each equation divided by its largest coefficient (same solutions, O(1) coefficients)."""
    return m / np.abs(m).max(axis=(1, 2), keepdims=True)


@lru_cache(maxsize=1)
def generic_instance() -> tuple[np.ndarray, np.ndarray]:
    """(coefficients (3, 3, 3) complex, its 16 solutions (16, 3)): a random complex instance
    (GENERIC_SEED). Its solutions are shipped (generic_start.py) and checked here by Newton on
    the instance; on a mismatch they are computed again (solve_generic, ~0.3 s)."""
    m = _generic_coefficients(np.random.default_rng(GENERIC_SEED))
    x = _shipped(m)
    return (m, x) if x is not None else solve_generic()


def _generic_coefficients(rng: np.random.Generator) -> np.ndarray:
    return rng.normal(size=(3, 3, 3)) + 1j * rng.normal(size=(3, 3, 3))


def solve_generic() -> tuple[np.ndarray, np.ndarray]:
    """The generic instance solved by the 16-path linear-product homotopy with careful
    settings, checked distinct."""
    rng = np.random.default_rng(GENERIC_SEED)
    m = _generic_coefficients(rng)
    hom, x0, _ = structured(m, rng)
    res = run_paths(hom, x0, CAREFUL)
    x = res.x[res.code == PathCode.SUCCESS]
    d = np.abs(x[:, None] - x[None]).max(-1) + np.eye(len(x))
    if len(x) != 16 or d.min() < 1e-6:
        raise RuntimeError("the generic instance did not give 16 distinct solutions")
    return m, x


def _shipped(m: np.ndarray) -> np.ndarray | None:
    """The shipped solutions after two Newton steps on m, or None unless they are 16 distinct
    roots of m to rounding level (another numpy stream, an edited file)."""
    from .evaluator import biquadratic
    from .generic_start import SEED, SOLUTIONS

    if SEED != GENERIC_SEED or len(SOLUTIONS) != 16:
        return None
    x = np.array([[complex(*c) for c in row] for row in SOLUTIONS])
    with np.errstate(all="ignore"):
        for _ in range(2):
            f, jac = biquadratic(x, m)
            try:
                x = x - np.linalg.solve(jac, f[..., None])[..., 0]
            except np.linalg.LinAlgError:
                return None
        f, _ = biquadratic(x, m, jacobian=False)
    size = 1.0 + np.abs(x).max(axis=1)
    if not np.all(np.abs(f).max(axis=1) <= 1e-12 * size ** 4) or not distinct(x, 1e-6):
        return None
    return x


def track_parameter(m_a: np.ndarray, m_b: np.ndarray, x_a: np.ndarray, gamma: complex,
                    opts: TrackOptions = FAST, endgame_radius: float = 0.05) -> PathResults:
    """Solutions x_a (P, 3) of coefficients m_a to those of m_b (half-angle coordinates)."""
    hom = CoefficientHomotopy(m_a, m_b - m_a, gamma)
    return run_paths(hom, x_a, opts, endgame_radius=endgame_radius)


def _finite(res: PathResults) -> np.ndarray:
    return (res.code == PathCode.SUCCESS) | (res.code == PathCode.SINGULAR)


def distinct(x: np.ndarray, tol: float = 1e-7) -> bool:
    """No two rows within tol (relative, max-norm)."""
    if len(x) < 2:
        return True
    d = np.abs(x[:, None] - x[None]).max(-1) / (1 + np.abs(x).max())
    return bool((d + np.eye(len(x))).min() > tol)


class ParameterHomotopy:
    """The solutions of one mechanism, moved to others one call at a time."""

    def __init__(self, mech: Mechanism, seed: int = 1, opts: TrackOptions = FAST) -> None:
        self.rng = np.random.default_rng(seed)
        self.alpha = random_turns(self.rng)
        self.opts = opts
        self.near = replace(opts, h_init=0.5)
        self.mech = mech
        self._solve(mech)

    def move_to(self, mech: Mechanism) -> np.ndarray:
        """Track the current finite solutions to `mech`; returns them as w1..w9 (P, 9)."""
        frame = HalfAngle.of(mech, self.alpha)
        m = normalised(frame.coefficients())
        res = track_parameter(self.m, m, self.x, random_gamma(self.rng), self.near, 0.0)
        ok = _finite(res)
        if not ok.all() or not distinct(res.x[ok]):
            res = track_parameter(self.m, m, self.x, random_gamma(self.rng), CAREFUL)
            ok = _finite(res)
        if not ok.all() or not distinct(res.x[ok]):      # lost one: solve afresh there
            return self._solve(mech)
        self.mech, self.frame, self.m, self.last = mech, frame, m, res
        self.x = res.x[ok]
        w = frame.lift(self.x)
        if self.x.size and np.abs(self.x).max() > RECHART:
            self._rechart(w)
        return w

    def _solve(self, mech: Mechanism) -> np.ndarray:
        """Solve `mech` afresh (mechanism.solve_mechanism) and take its roots as the current
        solutions, in its final chart."""
        from .mechanism import solve_mechanism

        sol = solve_mechanism(mech, self.rng, opts=self.opts)
        self.mech, self.frame, self.alpha, self.last = mech, sol.frame, sol.alpha, sol.res
        self.m = normalised(self.frame.coefficients())
        w = sol.w()
        self.x = self.frame.project(w)
        if self.x.size and np.abs(self.x).max() > RECHART:
            self._rechart(w)
        return w

    def _rechart(self, w: np.ndarray) -> None:
        """A solution near φ_i = π (t_i large, ill-conditioned): turn the bases anew."""
        self.alpha = random_turns(self.rng)
        self.frame = HalfAngle.of(self.mech, self.alpha)
        self.m = normalised(self.frame.coefficients())
        self.x = self.frame.project(w)

    def w(self) -> np.ndarray:
        return self.frame.lift(self.x)
