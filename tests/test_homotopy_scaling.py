"""Coefficient scaling of the homotopy (solvers/homotopy/scaling.py) on an ill-scaled system
built here with known roots: x1^2 + x2^2 = 5, x1 x2 = 2 (roots (±1, ±2), (±2, ±1), same signs)
written in X1 = 1e-6 x1, X2 = 1e4 x2, so its coefficients spread over 1e20."""

import numpy as np

from rrs3bench.model.case import case_from_data
from rrs3bench.model.problem import build_system
from solvers.homotopy import HomotopySolver
from solvers.homotopy.scaling import choose_scaling

ILL = case_from_data({"name": "ill-scaled", "system": {
    "variables": ["X1", "X2"],
    "equations": ["1e12*X1^2 + 1e-8*X2^2 - 5", "1e2*X1*X2 - 2"]}}, "inline")
ROOTS = np.array([[1, 2], [2, 1], [-1, -2], [-2, -1]]) * np.array([1e-6, 1e4])


def test_ill_scaled_roots_all_found():
    system = build_system(ILL)
    assert choose_scaling(system) is not None
    for start in ("default", "auto", "polyhedral"):
        out = HomotopySolver().solve(system, ILL, {"start": start}, 1)
        got = np.array([s.w for s in out.solutions])
        assert len(got) == 4, (start, out.message)
        for r in ROOTS:
            err = (np.abs(got - r) / np.abs(r)).max(axis=1)     # per coordinate
            assert err.min() < 1e-10, (start, r)
        assert "coefficients scaled" in out.message


def test_well_scaled_systems_are_left_alone():
    ok = case_from_data({"name": "ok", "system": {
        "variables": ["x", "y"], "equations": ["x^2 + y^2 - 5", "x*y - 2"]}}, "inline")
    assert choose_scaling(build_system(ok)) is None
