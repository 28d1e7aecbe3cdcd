"""The projective at-infinity screen of solvers.homotopy.run (issue 11): paths told at infinity
without Cauchy loops must be the ones elimination says diverge, never a finite (even singular)
endpoint. Counts come from hand elimination, not from the tracker."""

from __future__ import annotations

import numpy as np
import sympy as sp

from rrs3bench.model.case import case_from_data
from rrs3bench.model.problem import build_system
from solvers.homotopy import _total_degree
from solvers.homotopy.tracker import TrackOptions

X, Y = sp.symbols("x y")
OPTS = TrackOptions(step_target=1e-5, step_max_error=1e-3, corrector_tol=1e-9, h_max=0.1,
                    h_init=0.02, max_steps=2000, max_norm=np.inf)


def _solve(eqs):
    system = build_system(case_from_data({"name": "screen", "system": {
        "variables": ["x", "y"], "equations": [str(e) for e in eqs]}}, "inline"))
    return _total_degree(system, np.random.default_rng(3), OPTS, 0.05, 3)


def test_paths_to_infinity_screened_finite_kept():
    # x·y = 1 and x·y + x = 2: x = 1, y = 1 only; total degree 4, so 3 paths diverge
    out = _solve([X * Y - 1, X * Y + X - 2])
    assert out.paths.at_infinity == 3 and out.paths.success == 1
    assert np.allclose(out.solutions[0].w, [1, 1], atol=1e-8)
    # told by the screen, not by the Cauchy loops
    assert sum("falls geometrically" in (p.get("reason") or "") for p in out.info["paths"]) == 3


def test_singular_finite_end_not_screened():
    # (x − 1)² = 0, (y − 2)·(x + y) = 0: two double roots, (1, 2) and (1, −1), and no point at
    # infinity: all 4 paths end finite; none may be counted at infinity. (The endgame does not
    # finish these double roots in projective coordinates — the paths fail, with the screen
    # or without it; that is a separate weakness.)
    out = _solve([(X - 1) ** 2, (Y - 2) * (X + Y)])
    assert out.paths.at_infinity == 0
    assert not any("falls geometrically" in (p.get("reason") or "") for p in out.info["paths"])
