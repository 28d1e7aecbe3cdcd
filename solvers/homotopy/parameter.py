"""Parameter homotopy for the 3-RRS FKP: carry the 16 solutions of one case to another case with
the same structure (neighbouring inputs, another geometry), along the gamma arc in the space of
half-angle coefficients (the generic complex instance the structured start tracks from is in
generic.py).

Python API for sweeps::

    ph = ParameterHomotopy(case.mechanism, seed=1)     # solves the first case
    for q in qs:
        w = ph.move_to(case.mechanism.with_inputs(q))  # (16, 9) complex, w1..w9
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from rrs3bench.mechanisms.halfangle import normalised
from rrs3bench.model.case import Mechanism

from .formulation import HalfAngle, random_turns
from .generic import CAREFUL, FAST, RECHART, distinct
from .homotopy import CoefficientHomotopy
from .path_result import PathCode, PathResults
from .run import run_paths
from .start_systems import random_gamma
from .tracker import TrackOptions


def track_parameter(m_a: np.ndarray, m_b: np.ndarray, x_a: np.ndarray, gamma: complex,
                    opts: TrackOptions = FAST, endgame_radius: float = 0.05) -> PathResults:
    """Solutions x_a (P, 3) of coefficients m_a to those of m_b (half-angle coordinates)."""
    hom = CoefficientHomotopy(m_a, m_b - m_a, gamma)
    return run_paths(hom, x_a, opts, endgame_radius=endgame_radius)


def _finite(res: PathResults) -> np.ndarray:
    return (res.code == PathCode.SUCCESS) | (res.code == PathCode.SINGULAR)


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
