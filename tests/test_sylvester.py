"""The `sylvester` backend: exact elimination to P(t) of degree 16, certified roots, Sturm count,
back-substitution; compared with phcpy, with SymPy's resultants, with other elimination orders,
and on degenerate inputs built with inverse kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import same_solution_set
from rrs3bench.mechanisms import rrs
from rrs3bench.mechanisms.kinematics import inverse_kinematics, limb_frames, platform_points
from rrs3bench.model.case import mechanism_case
from rrs3bench.solve.runner import SolverSpec, solve_cases
from solvers.sylvester.halfangle import draw_shifts, half_angle_system
from solvers.sylvester.resultant import eliminate_flint, eliminate_sympy
from solvers.sylvester.roots import _sturm_exact, isolate, sturm_count

TOL = 1e-6          # solution-set matching, relative to the case's length scale
EXACT = SolverSpec("exact", "sylvester", {"method": "exact"})
FLOAT = SolverSpec("float", "sylvester", {"method": "float"})


def points(run) -> list[np.ndarray]:
    return [s.w for s in run.solutions]


def assert_same(run, ref, scale: float, what: str) -> None:
    assert run.status == "ok", f"{what}: {run.status} {run.message}"
    assert ref.status == "ok", f"{what}: reference {ref.status} {ref.message}"
    ok, why = same_solution_set(points(run), points(ref), TOL * scale)
    assert ok, f"{what}: {why}"


@pytest.fixture(scope="module")
def shipped_runs(shipped):
    """exact (flint), float and exact (SymPy) on default, T2, T3; orders t2 and t3."""
    names = list(shipped)
    specs = [EXACT, FLOAT, SolverSpec("sympy", "sylvester", {"backend": "sympy"}),
             SolverSpec("order2", "sylvester", {"order": "t2"}),
             SolverSpec("order3", "sylvester", {"order": "t3"})]
    res = solve_cases([shipped[n] for n in names], specs, seed=7)
    return dict(zip(names, res, strict=True))


# ----------------------------------------------------------------------------- shipped cases

def test_t2_degree_16_all_real_matches_phcpy(shipped, shipped_runs, phcpy_shipped):
    run = shipped_runs["t2"].run("exact")
    assert run.status == "ok", run.message
    assert run.info["degree"] == 16
    assert len(run.info["coefficients"]) == 17
    assert run.info["real_roots"] == run.info["sturm_count"] == 16
    assert len(run.real) == 16
    assert_same(run, phcpy_shipped["t2"].run("phcpy"), shipped["t2"].scale, "t2")


def test_t3_sixteen_real_distinct_with_the_generating_pose(shipped, shipped_runs):
    case = shipped["t3"]
    pose = platform_points(case.mechanism, [0.0, 0.0, 80.0], np.eye(3))
    for label in ("exact", "float", "order2", "order3"):
        run = shipped_runs["t3"].run(label)
        assert run.status == "ok", run.message
        assert len(run.solutions) == 16 and len(run.real) == 16, label
        w = np.array([s.w.real for s in run.real])
        gaps = np.max(np.abs(w[:, None] - w[None, :]), axis=2) + np.eye(16) * 1e9
        assert gaps.min() > 1e-3 * case.scale, f"{label}: two solutions coincide"
        assert np.min(np.max(np.abs(w - pose), axis=1)) < TOL * case.scale, label
    # P's roots come in triples that differ only by the rounding of the data (three solutions
    # share C1 up to it: degenerate for elimination); each root still gives its own solution.
    assert shipped_runs["t3"].run("exact").info["min_root_gap"] < 1e-12


def test_default_case_six_real(shipped, shipped_runs, phcpy_shipped):
    for label in ("exact", "float"):
        run = shipped_runs["default"].run(label)
        assert run.status == "ok", run.message
        assert len(run.solutions) == 16 and len(run.real) == 6, label
        assert_same(run, phcpy_shipped["default"].run("phcpy"), shipped["default"].scale, label)
    info = shipped_runs["default"].run("exact").info
    assert info["real_roots"] == info["sturm_count"] == 6


def test_flint_and_sympy_give_the_same_polynomial(shipped, shipped_runs):
    for name in shipped:
        a = shipped_runs[name].run("exact").info
        b = shipped_runs[name].run("sympy").info
        assert a["shifts"] == b["shifts"]
        assert a["coefficients"] == b["coefficients"], name
    # Also straight, in each order, on a random explicit geometry with other shifts.
    from rrs3bench.model.randomcase import random_cases

    case = random_cases(3, seed=11)[2]
    h = half_angle_system(case.mechanism, draw_shifts(np.random.default_rng(5)))
    for var in range(3):
        p = eliminate_flint(h.coeffs, var)
        assert len(p) == 17
        assert p == eliminate_sympy(h.coeffs, var)


def test_other_orders_same_solution_sets(shipped, shipped_runs):
    for name in shipped:
        ref = shipped_runs[name].run("exact")
        for label in ("order2", "order3"):
            run = shipped_runs[name].run(label)
            assert run.info["variable"] == {"order2": "t2", "order3": "t3"}[label]
            assert run.info["degree"] == 16
            assert_same(run, ref, shipped[name].scale, f"{name} {label}")


# ----------------------------------------------------------------------------- 200 random

@pytest.fixture(scope="module")
def random_runs(random_cases_200):
    return solve_cases(random_cases_200, [EXACT, FLOAT], seed=3)


@pytest.mark.slow
@pytest.mark.parametrize("label", ["exact", "float"])
def test_random_200_same_as_phcpy(label, random_cases_200, random_runs, phcpy_random):
    bad = []
    for case, mine, ref in zip(random_cases_200, random_runs, phcpy_random, strict=True):
        run, phc = mine.run(label), ref.run("phcpy")
        if run.status != "ok":
            bad.append(f"{case.name}: {run.status} {run.message}")
            continue
        ok, why = same_solution_set(points(run), points(phc), TOL * case.scale)
        if not ok:
            bad.append(f"{case.name}: {why}")
    assert not bad, f"{len(bad)} of 200 differ: {bad[:5]}"


@pytest.mark.slow
def test_other_orders_on_random_geometries(random_cases_200, random_runs):
    """P in t2 and in t3 (other elimination orders) on 20 random geometries, symmetric and
    explicit: the same solution sets as P in t1."""
    picks = list(range(0, 200, 10))
    cases = [random_cases_200[k] for k in picks]
    res = solve_cases(cases, [SolverSpec("order2", "sylvester", {"order": "t2"}),
                              SolverSpec("order3", "sylvester", {"order": "t3"})], seed=4)
    for k, case, r in zip(picks, cases, res, strict=True):
        for label in ("order2", "order3"):
            assert_same(r.run(label), random_runs[k].run("exact"), case.scale,
                        f"{case.name} {label}")


@pytest.mark.slow
def test_random_200_certificates(random_runs, phcpy_random):
    """The certified counts of the exact path against phcpy's independent answer: the real
    solutions are those certified real in ball arithmetic, as many as phcpy finds; a real
    solution has a real t1, so they never exceed the real roots of P (Sturm count)."""
    for res, ref in zip(random_runs, phcpy_random, strict=True):
        run, info = res.run("exact"), res.run("exact").info
        assert info["degree"] == 16
        assert info["real_roots"] == info["sturm_count"]
        real_solutions = sum(s.multiplicity for s in run.real)
        assert real_solutions == info["certified_real"] == len(ref.run("phcpy").real)
        assert real_solutions <= info["real_roots_with_multiplicity"]


# ----------------------------------------------------------------------------- degenerate

def theta_pi_case(case, solution: np.ndarray):
    """A case with a solution at θ_1 = π, built by inverse kinematics from a real solution of
    `case`: the elbow B_1 moved to C_1 + l2_1 e_1 (so C_1 − B_1 = −l2_1 e_1), the lower link
    l1_1 = |B_1 − A_1| and q_1 the input that places B_1 there."""
    m = case.mechanism
    e, f = limb_frames(m)
    c1 = solution.real[:3]
    b1 = c1 + m.upper_links[0] * e[0]
    d = b1 - m.base_points[0]
    l1 = m.lower_links.copy()
    l1[0] = float(np.linalg.norm(d))
    q = m.q_rad.copy()
    q[0] = float(np.arctan2(d @ f[0], d @ e[0]))
    mech = rrs(m.base_points, m.joint_axes, l1, m.upper_links, m.platform_sides, q)
    return mechanism_case(mech, f"{case.name}-theta-pi", "a solution at θ_1 = π")


def no_real_case():
    """Symmetric geometry whose platform (side 0.35) is far too small for limbs that reach
    0.5 from base points 1.73 apart: 16 complex solutions, none real."""
    r, s, l1, l2 = 1.0, 0.35, 0.2, 0.3
    phi = np.radians([90.0, 210.0, 330.0])
    base = np.stack([r * np.cos(phi), r * np.sin(phi), np.zeros(3)], axis=1)
    axes = np.stack([-np.sin(phi), np.cos(phi), np.zeros(3)], axis=1)
    mech = rrs(base, axes, np.full(3, l1), np.full(3, l2), np.full(3, s),
                     np.radians([40.0, 70.0, 100.0]))
    return mechanism_case(mech, "no-real", "no real solution")


@pytest.mark.slow
def test_degenerate_inputs_give_clean_runs(random_cases_200, phcpy_random):
    k = next(k for k in range(100, 200) if len(phcpy_random[k].run("phcpy").real) >= 2)
    base = random_cases_200[k]
    sol = phcpy_random[k].run("phcpy").real[0].w
    pi_case = theta_pi_case(base, sol)
    # The round trip: inverse kinematics of the solution gives q_1 back on one branch.
    branches = inverse_kinematics(pi_case.mechanism, sol.real)
    assert np.min(np.abs(np.angle(np.exp(1j * (branches[0] - pi_case.mechanism.q_rad[0]))))
                  ) < 1e-9
    none = no_real_case()
    cases = [pi_case, none]
    mine = solve_cases(cases, [EXACT, FLOAT], seed=1)
    phc = solve_cases(cases, [SolverSpec("phcpy", "phcpy")], seed=1)
    for case, res, ref in zip(cases, mine, phc, strict=True):
        for label in ("exact", "float"):
            assert_same(res.run(label), ref.run("phcpy"), case.scale, f"{case.name} {label}")
    for label in ("exact", "float"):
        run = mine[0].run(label)
        w = np.array([s.w.real for s in run.real])
        assert np.min(np.max(np.abs(w - sol.real), axis=1)) < TOL * base.scale
    run = mine[1].run("exact")
    assert run.status == "ok" and len(run.solutions) == 16 and len(run.real) == 0
    assert run.info["real_roots"] == run.info["sturm_count"] == 0


# ----------------------------------------------------------------------------- Sturm

def test_sturm_count_known_polynomials():
    from flint import fmpz_poly

    cases = [([-2, 0, 1], 2), ([1, 0, 1], 0), ([1, -3, 0, 1], 3),
             ((fmpz_poly([-2, 0, 1]) * fmpz_poly([1, 0, 1]) * fmpz_poly([-3, 1])), 3),
             ([-1, -1, 0, 0, 0, 1], 1)]                   # x^5 - x - 1: one real root
    for poly, n in cases:
        c = [int(x) for x in (poly.coeffs() if hasattr(poly, "coeffs") else poly)]
        assert sturm_count(c)[0] == n, c
        assert _sturm_exact(c) == n, c
        assert isolate(c).real_distinct == n, c


# ----------------------------------------------------------------------------- close together

def real_count(case) -> int:
    from solvers.sylvester.exact import solve_exact

    out = solve_exact(None, case, 0, "flint", 1)
    return sum(1 for s in out.solutions if np.max(np.abs(s.w.imag)) <= 1e-8 * case.scale)


def near_fold_case(case):
    """The case with q_1 moved to within 1e-10 rad of a fold, where two real solutions meet:
    found by a scan of q_1 and bisection on the number of real solutions."""
    m = case.mechanism

    def at(q1: float):
        q = m.q_rad.copy()
        q[0] = q1
        return mechanism_case(m.with_inputs(q), f"{case.name}-fold", "two solutions close")

    grid = m.q_rad[0] + np.linspace(0.0, 2 * np.pi, 13)
    counts = [real_count(at(q)) for q in grid]
    k = next(i for i in range(len(grid) - 1) if counts[i] != counts[i + 1])
    lo, hi, n_lo = grid[k], grid[k + 1], counts[k]
    while hi - lo > 1e-10:
        mid = 0.5 * (lo + hi)
        if real_count(at(mid)) == n_lo:
            lo = mid
        else:
            hi = mid
    return at(lo if n_lo > counts[k + 1] else hi)


@pytest.mark.slow
def test_two_solutions_close_together(random_cases_200):
    case = near_fold_case(random_cases_200[150])
    mine = solve_cases([case], [EXACT, FLOAT], seed=1)[0]
    run = mine.run("exact")
    assert run.status == "ok", run.message
    assert len(run.solutions) == 16
    assert_same(mine.run("float"), run, case.scale, "float vs exact")
    w = np.array([s.w for s in run.solutions])
    gaps = np.max(np.abs(w[:, None] - w[None, :]), axis=2) + np.eye(len(w)) * 1e9
    i, j = np.unravel_index(int(np.argmin(gaps)), gaps.shape)
    assert gaps[i, j] < 1e-4 * case.scale      # the case is what it claims to be
    # Both close solutions are genuine: tiny residuals, and inverse kinematics of each gives
    # the case's inputs back (on one elbow branch per limb).
    for k in (i, j):
        assert run.solutions[k].residual < 1e-10
        if run.solutions[k].real:
            q = inverse_kinematics(case.mechanism, run.solutions[k].w.real)
            d = np.abs(np.angle(np.exp(1j * (q - case.mechanism.q_rad[:, None]))))
            assert np.all(d.min(axis=1) < 1e-6)
    # phcpy (which may end one path at the pair's midpoint, flagged singular, accurate to about
    # the square root of the machine epsilon) finds nothing that sylvester does not.
    phc = solve_cases([case], [SolverSpec("phcpy", "phcpy")], seed=1)[0].run("phcpy")
    for s in phc.solutions:
        assert np.min(np.max(np.abs(w - s.w), axis=1)) < 1e-5 * case.scale


# ----------------------------------------------------------------------------- t = ∞

def integer_case():
    """Integer data with an exact solution at θ_1 = π: axis-aligned limbs (exact frames), q = 0,
    l1 = 2, l2 = 5, sides 7, 9, 8; C1 = (0, 3, 0) = B_1 − l2 e_1, C2 = (−2, −3, 3),
    C3 = (−8, 3, 0). Limbs 1 and 3 lie in parallel planes: a degenerate geometry."""
    a = np.array([[0.0, 0, 0], [-8, -3, 0], [-8, -4, 0]])
    u = np.array([[1.0, 0, 0], [0, 1, 0], [-1, 0, 0]])
    mech = rrs(a, u, np.full(3, 2.0), np.full(3, 5.0), np.array([7.0, 9.0, 8.0]),
                     np.zeros(3))
    w = np.array([0, 3, 0, -2, -3, 3, -8, 3, 0], dtype=float)
    return mechanism_case(mech, "theta-pi-exact", "a solution exactly at θ_1 = π"), w


@pytest.mark.slow
def test_solution_at_infinity_makes_new_shifts(monkeypatch):
    import sympy as sp

    from rrs3bench.model.problem import closure_equations
    from solvers.sylvester import exact

    case, w = integer_case()
    syms, eqs = closure_equations(case.mechanism, exact=True)
    at = dict(zip(syms, (sp.Integer(int(x)) for x in w), strict=True))
    assert all(e.subs(at) == 0 for e in eqs)           # w solves the case exactly
    real_draw = exact.draw_shifts
    calls = []

    def zero_first(rng):                               # s_1 = 0 puts that solution at t_1 = ∞
        calls.append(1)
        s = real_draw(rng)
        return (type(s[0])(0), s[1], s[2]) if len(calls) == 1 else s

    monkeypatch.setattr(exact, "draw_shifts", zero_first)
    out = exact.solve_exact(None, case, 0, "flint", 1)
    draws = out.info["shift_draws"]
    assert draws[0]["shifts"][0] == "0" and draws[0]["degree"] < 16
    assert out.info["degree"] == 16 and len(draws) >= 2
    assert "drew new shifts" in out.message
    assert min(np.max(np.abs(s.w - w)) for s in out.solutions) < 1e-9 * case.scale
    # The same case through a worker (random shifts) against phcpy; P's roots t = ±i (points
    # at infinity of the complexified circles) are removed with that reason.
    mine = solve_cases([case], [EXACT, FLOAT], seed=1)[0]
    phc = solve_cases([case], [SolverSpec("phcpy", "phcpy")], seed=1)[0].run("phcpy")
    for label in ("exact", "float"):
        assert_same(mine.run(label), phc, case.scale, label)
    assert any("±i" in r["reason"] for r in mine.run("exact").removed)


# ----------------------------------------------------------------------------- the equations

def test_equations_and_eliminant_vanish_at_phcpy_solutions(shipped, phcpy_shipped):
    """Independent of the back-substitution: at each of phcpy's T2 solutions the three exact
    (2, 2) equations and P(t1) vanish (relative to the size of their terms)."""
    from solvers.sylvester.backsub import relative_value, side_matrix
    from solvers.sylvester.resultant import eliminate

    case = shipped["t2"]
    h = half_angle_system(case.mechanism, draw_shifts(np.random.default_rng(3)))
    fc = h.float_coeffs()
    from fractions import Fraction

    exact_p = eliminate(h.coeffs)
    big = max(abs(c) for c in exact_p)
    p = [float(Fraction(c, big)) for c in exact_p]      # 3000-bit integers, scaled to max 1
    e, f = limb_frames(case.mechanism)
    sols = phcpy_shipped["t2"].run("phcpy").solutions
    assert len(sols) == 16
    for s in sols:
        c = s.w.real.reshape(3, 3) - h.elbows
        theta = np.arctan2(np.sum(c * f, axis=1), np.sum(c * e, axis=1))
        t = np.tan((theta - h.alpha) / 2)
        for i, j in ((0, 1), (1, 2), (2, 0)):
            assert relative_value(side_matrix(fc, i, j), t[i:i + 1], t[j:j + 1])[0] < 1e-9
        powers = t[0] ** np.arange(17)
        at_root = abs(np.dot(p, powers))
        assert at_root < 1e-9 * np.sum(np.abs(np.array(p) * powers))
        # a control: 1e-4 away, |P| is orders of magnitude larger
        assert abs(np.dot(p, (t[0] + 1e-4) ** np.arange(17))) > 1e3 * at_root
