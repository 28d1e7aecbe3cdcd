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


def _two_scales(eqs: list[str]):
    return case_from_data({"name": "two-scales", "system": {
        "variables": ["x", "y"], "equations": eqs}}, "inline")


def _quadratic_roots(b: float, c: float) -> list[float]:
    """Roots of y^2 + b y + c, the small one without cancellation."""
    big = -(b + np.sign(b) * np.sqrt(b * b - 4 * c)) / 2
    return [big, c / big]


#: roots near 1e-5 and near 20 at once: the scaling that brings the small ones into view puts
#: the large ones at |y| ~ 1e6, where tracking takes them for roots at infinity (pb601's kind)
TWO_SCALES = [
    (["(x - 25)*(x - 1e-5)*(x - 2e-5)", "y^2 - 0.64*x^2 - 1e-12"],
     [(x, s * np.sqrt(0.64 * x * x + 1e-12)) for x in (25, 1e-5, 2e-5) for s in (1, -1)]),
    (["(x - 25)*(x - 1e-6)*(x - 2e-6)", "(y - 20)*(y - 1e-6) - x*y"],
     [(x, y) for x in (25, 1e-6, 2e-6) for y in _quadratic_roots(-(20 + 1e-6 + x), 2e-5)]),
]


def test_small_and_large_roots_both_found():
    for eqs, roots in TWO_SCALES:
        case = _two_scales(eqs)
        system = build_system(case)
        assert choose_scaling(system) is not None
        for start in ("default", "polyhedral", "total-degree"):
            out = HomotopySolver().solve(system, case, {"start": start}, 1)
            got = np.array([s.w for s in out.solutions])
            assert len(got) == len(roots), (eqs, start, out.message)
            for r in np.array(roots):
                err = (np.abs(got - r) / np.abs(r)).max(axis=1)
                assert err.min() < 1e-8, (eqs, start, r)
            # the second pass runs unless the first one ended every path on a finite root
            assert ("the equations scaled alone too" in out.message
                    or "every path ended on a finite root" in out.message), out.message
