"""The SymPy problem: equations, vectorised residual and Jacobian, degrees, exact mode, writers."""

from __future__ import annotations

import numpy as np
import sympy as sp

from rrs3bench.mechanisms.kinematics import elbow_points, platform_points
from rrs3bench.model.case import load_case
from rrs3bench.model.formats import export_names, phc_polynomials, to_bertini
from rrs3bench.model.problem import build_system


def test_closure_system_shape_and_degree():
    case = load_case("default")
    s = build_system(case)
    assert s.variables == tuple(f"w{i}" for i in range(1, 10))
    assert s.degrees == (1, 1, 1, 2, 2, 2, 2, 2, 2) and s.total_degree == 64
    r = build_system(case, reduced=True)
    assert r.n == 6 and r.degrees == (2,) * 6 and r.total_degree == 64


def test_equations_vanish_at_a_constructed_pose():
    case = load_case("t3")
    w = platform_points(case.mechanism, [0, 0, 80], np.eye(3))
    s = build_system(case)
    assert np.max(np.abs(s.residual(w))) < 1e-9 * case.scale ** 2
    # each leg equation is |C_i - B_i|^2 - l2^2, evaluated independently
    b = elbow_points(case.mechanism)
    c = w.reshape(3, 3)
    direct = np.sum((c - b) ** 2, axis=1) - 85.0 ** 2
    assert np.allclose(s.residual(w)[3:6], direct)


def test_vectorised_residual_and_jacobian_match_pointwise_and_finite_differences():
    case = load_case("default")
    s = build_system(case)
    rng = np.random.default_rng(5)
    x = rng.normal(size=(7, 9)) + 1j * rng.normal(size=(7, 9))
    f = s.residual(x)
    j = s.jacobian(x)
    assert f.shape == (7, 9) and j.shape == (7, 9, 9)
    for k in range(7):
        assert np.allclose(f[k], s.residual(x[k]))
    h = 1e-7
    for v in range(9):
        e = np.zeros(9)
        e[v] = h
        fd = (s.residual(x[0] + e) - s.residual(x[0] - e)) / (2 * h)
        assert np.allclose(fd, j[0][:, v], atol=1e-6)


def test_exact_mode_is_the_float_data_exactly():
    case = load_case("default")
    exact = build_system(case, exact=True)
    assert all(isinstance(c, sp.Rational) for e in exact.equations
               for c in sp.Poly(e, *exact.symbols).coeffs())
    approx = build_system(case)
    x = np.random.default_rng(1).normal(size=9)
    assert np.allclose(exact.residual(x), approx.residual(x), rtol=0, atol=1e-14)


def test_reduced_lift_rebuilds_the_plane_coordinates():
    case = load_case("t2")
    r = build_system(case, reduced=True)
    full = build_system(case)
    x = np.random.default_rng(2).normal(size=6)
    w = r.lift(x)
    assert np.max(np.abs(full.residual(w)[:3])) < 1e-12   # the linear equations hold


def test_export_names_avoid_misreadable_ones():
    m = export_names(("e", "x1", "i", "z1", "E2"), __import__("re").compile(r"^[a-dfhj-z]\w*$"),
                     prefix="z")
    assert m["x1"] == "x1" and m["z1"] == "z1"
    assert len(set(m.values())) == 5 and m["e"] not in ("e", "z1")
    case_text = load_case("cyclic-5")
    pols, mapping = phc_polynomials(build_system(case_text))
    assert mapping == {n: n for n in mapping} and len(pols) == 5
    assert "variable_group x1, x2, x3, x4, x5;" in to_bertini(build_system(case_text))
