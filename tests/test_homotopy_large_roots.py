"""Roots far from the origin: at |x| ~ 8000 the chart's |X0|/|X| is ~1e-4 and the chart's
condition ~1e10, where the endgame's loops need not close and the at-infinity tests took such
roots for roots at infinity (PHCpack's discret3s lost 18 of its 112 regular solutions so).
The roots here come from SymPy (a quintic's roots), independent of the tracker."""

import numpy as np
import pytest
import sympy as sp

from rrs3bench.model.case import case_from_data
from rrs3bench.model.problem import build_system
from solvers.homotopy import HomotopySolver

EQUATIONS = ["(x - 8000)*(y - 1) + 1/1000*x*y", "x^2 - 8001*x + 8000 + y^3 - y"]


@pytest.fixture(scope="module")
def exact_roots() -> np.ndarray:
    """The first equation is linear in x: x = 8e6 (y - 1) / (1001 y - 1000); the second then
    is a quintic in y (its numerator), whose roots SymPy gives to 30 digits."""
    x, y = sp.symbols("x y")
    xe = 8000000 * (y - 1) / (1001 * y - 1000)
    f2 = sp.sympify(EQUATIONS[1].replace("^", "**"), locals={"x": x, "y": y})
    quintic = sp.Poly(sp.numer(sp.together(f2.subs(x, xe))), y)
    ys = quintic.nroots(n=30)
    return np.array([[complex(xe.subs(y, r)), complex(r)] for r in ys])


@pytest.mark.parametrize("start", ["default", "total-degree", "polyhedral"])
def test_roots_near_8000_are_found_at_every_start(exact_roots, start):
    case = case_from_data({"name": "far-roots", "system": {
        "variables": ["x", "y"], "equations": EQUATIONS}}, "inline")
    out = HomotopySolver().solve(build_system(case), case, {"start": start}, 1)
    got = np.array([s.w for s in out.solutions])
    assert len(exact_roots) == 5 and sum(np.abs(exact_roots[:, 0]) > 1e3) == 4
    assert len(got) == len(exact_roots), (start, out.message, out.paths)
    for r in exact_roots:
        err = np.max(np.abs(got - r) / (1 + np.abs(r)), axis=1)
        assert err.min() < 1e-9, (start, r)


def test_newton_in_the_case_coordinates_rescues_a_large_root(exact_roots):
    """Paths counted at infinity (as the chart's ill-conditioning makes them): one ending near
    a large root no path found is made a success at that root; one near a root already found,
    one far from any root and one beyond |x| = 1e8 stay at infinity."""
    from solvers.homotopy.large_roots import rescue_large_roots
    from solvers.homotopy.path_result import PathCode, PathResults

    case = case_from_data({"name": "far-roots", "system": {
        "variables": ["x", "y"], "equations": EQUATIONS}}, "inline")
    system = build_system(case)
    big = exact_roots[np.abs(exact_roots[:, 0]) > 1e3]
    x = np.array([big[0], big[0] * (1 + 1e-7), big[1] * (1 + 1e-7), [3e3, 0.5], [1e9, 2.0]],
                 dtype=complex)
    p = len(x)
    code = np.array([PathCode.SUCCESS] + [PathCode.AT_INFINITY] * (p - 1))
    res = PathResults(x.copy(), code, [None] * p, np.zeros(p, int), np.zeros(p, int),
                      np.zeros(p), np.zeros(p), np.zeros(p), np.ones(p, int), np.zeros(p, bool))
    assert rescue_large_roots(system, res) == 1
    assert list(res.code) == [PathCode.SUCCESS, PathCode.AT_INFINITY, PathCode.SUCCESS,
                              PathCode.AT_INFINITY, PathCode.AT_INFINITY]
    assert np.max(np.abs(res.x[2] - big[1]) / (1 + np.abs(big[1]))) < 1e-12
    assert "Newton in the case's coordinates" in res.reason[2]
