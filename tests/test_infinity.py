"""Solutions beyond FAR·scale and at infinity (rrs3bench.check.infinity): the verdict proves
where the rest of a mechanism's 16 half-angle roots are, so that qhalfpi (10 finite) and the
parallel-axes cases (12 finite) are verified. Independent answers: sylvester's exact eliminant
(its roots near or at t = ±i), msolve's degree on its rational system, the case files'
`[expected]` counts, and the nine closure equations (for the half-angle formulation)."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from rrs3bench.check.certify import IntervalSystem, certify_start
from rrs3bench.check.infinity import account, parallel_orientations
from rrs3bench.check.verdict import verdict_of
from rrs3bench.model.case import case_from_data, load_case
from rrs3bench.model.conditioning import Frame
from rrs3bench.model.exact import halfangle_exact
from rrs3bench.solve.runner import SolverSpec, solve_cases
from rrs3bench.tolerance import FAR

SYLVESTER_HOMOTOPY = [SolverSpec("sylvester", "sylvester"), SolverSpec("homotopy", "homotopy")]


def _flipped(name: str, limb: int):
    """The same mechanism with joint axis `limb` reversed: u → −u turns q into π − q."""
    case = load_case(name)
    data = copy.deepcopy(case.data)
    data["name"] = f"{name}-flipped"
    data["geometry"]["joint_axes"][limb] = [-x for x in data["geometry"]["joint_axes"][limb]]
    data["inputs"]["q_rad"][limb] = math.pi - data["inputs"]["q_rad"][limb]
    data.pop("expected", None)
    return case_from_data(data, f"{name}-flipped.toml")


@pytest.fixture(scope="module")
def degenerate_runs():
    """sylvester and homotopy on qhalfpi, parallel, INF-G1-par and parallel with axis 2
    reversed."""
    cases = [load_case(n) for n in ("qhalfpi", "parallel", "INF-G1-par")]
    cases.append(_flipped("parallel", 1))
    res = solve_cases(cases, SYLVESTER_HOMOTOPY, seed=1)
    return {c.name: (c, r) for c, r in zip(cases, res, strict=True)}


def test_half_angle_roots_are_the_closure_equations_roots(phcpy_shipped):
    """Every certified root of the default case (nine closure equations) maps to a root of the
    half-angle system, certified there, which maps back to the same point."""
    case = load_case("default")
    v = verdict_of(case, phcpy_shipped["default"].runs)
    assert v.verified and v.solutions == 16
    frame = Frame.of(case)
    h = halfangle_exact(case.mechanism, frame.centre, frame.length)
    isys = IntervalSystem(h.system)
    for w in v.points:
        x = frame.to_local(w)
        root = certify_start(isys, h.from_local(x))
        assert root is not None
        back = np.array([complex(z.mid()) for z in h.to_local(root.box, root.prec)])
        assert np.max(np.abs(back - x)) <= 1e-12 * max(1.0, float(np.max(np.abs(x))))


def test_ball_coefficients_match_the_float_ones():
    """The half-angle system's ball coefficients (midpoints) equal the float coefficients of
    rrs3bench.mechanisms.halfangle on the same circles (the solvers' code)."""
    from rrs3bench.mechanisms.halfangle import side_coefficients

    case = load_case("t2")
    frame = Frame.of(case)
    h = halfangle_exact(case.mechanism, frame.centre, frame.length)
    b, u, v = (np.array([c[k] for c in h.approx]) for k in range(3))
    r = np.array([float(x) for x in h.radii])
    sides = case.mechanism.platform_sides / frame.length
    m = side_coefficients(b, u, v, r ** 2, sides)
    for k, (row, exps) in enumerate(zip(h.system.approx, h.system.exponents, strict=True)):
        i, j = ((0, 1), (1, 2), (2, 0))[k]
        for c, e in zip(row, exps, strict=True):
            assert abs(c - m[k, e[i], e[j]]) <= 1e-13 * np.max(np.abs(m[k]))


def test_generic_case_has_nothing_beyond_far():
    case = load_case("default")
    b = account(case, Frame.of(case))
    assert b.count == 0 and not b.doubles and not b.roots


def test_qhalfpi_six_roots_beyond_far(degenerate_runs):
    """q = π/2 and the geometry as doubles: the six roots at infinity of the exact symmetric
    mechanism are finite, about 1e15·scale out; sylvester's exact eliminant has them near
    t = ±i (removed as at infinity), and the verdict certifies them beyond FAR."""
    case, res = degenerate_runs["qhalfpi"]
    b = account(case, Frame.of(case))
    assert len(b.roots) == 6 and not b.doubles and b.count == 6
    assert all(r.size > 1e14 and not r.at_infinity for r in b.roots)
    syl = res.run("sylvester")
    assert syl.info["at_infinity"] == 6 and len(syl.solutions) == 10
    v = verdict_of(case, res.runs)
    assert v.verified, v.reason
    assert (v.solutions, v.real, v.bound, v.beyond_far) == (10, 8, 10, 6)
    assert case.expected["solutions"] == 10 and case.expected["real"] == 8
    assert "within 1e+10·scale" in v.reason


@pytest.mark.parametrize("name", ["parallel", "INF-G1-par", "parallel-flipped"])
def test_parallel_axes_double_roots_at_infinity(degenerate_runs, name):
    """Three exactly parallel axes: t = ±i·(σ_1, σ_2, σ_3) are double roots (sylvester: P has
    double roots ±i, 4 at infinity), so 12 finite solutions are all of them."""
    case, res = degenerate_runs[name]
    sigma = parallel_orientations(case.mechanism)
    assert sigma == ((1, -1, 1) if name.endswith("flipped") else (1, 1, 1))
    b = account(case, Frame.of(case))
    assert sorted(b.doubles) == sorted([sigma, tuple(-s for s in sigma)]) and b.count == 4
    syl = res.run("sylvester")
    assert syl.info["at_infinity"] == 4 and len(syl.solutions) == 12
    v = verdict_of(case, res.runs)
    assert v.verified and (v.solutions, v.bound, v.beyond_far) == (12, 12, 4), v.reason
    assert v.real == (0 if name == "INF-G1-par" else 8)
    if case.expected:
        assert (v.solutions, v.real) == (case.expected["solutions"], case.expected["real"])


def test_nearly_parallel_axes_are_not_parallel():
    """nearpar3 (axes 1e-3 from parallel) and default: no exact parallelism, no double root."""
    for name in ("nearpar3", "default"):
        assert parallel_orientations(load_case(name).mechanism) is None


def test_a_missing_finite_solution_stays_unverified(degenerate_runs):
    """Beyond-FAR roots never make up for a missing finite one."""
    case, res = degenerate_runs["qhalfpi"]
    runs = [copy.deepcopy(r) for r in res.runs]
    w = next(s.w for s in runs[0].solutions if s.real)
    for r in runs:
        r.solutions = [s for s in r.solutions if np.max(np.abs(s.w - w)) > 1e-9]
    v = verdict_of(case, runs)
    assert not v.verified and v.solutions == 9 and v.bound == 10, v.reason
    assert "fewer than the bound 10" in v.reason


def test_far_points_are_removed_by_the_core_for_every_solver():
    """msolve with its own filter off (far=0) hands the six roots near 1e15·scale to the core,
    which removes them as at infinity (with their coordinates); the count is the same."""
    case = load_case("qhalfpi")
    res = solve_cases([case], [SolverSpec("m0", "msolve", {"far": 0})], seed=1)[0]
    run = res.runs[0]
    assert run.status == "ok", run.message
    far = [e for e in run.removed if "w" in e]
    assert len(far) == 6 and all(e["size"] > FAR for e in far)
    assert len(run.solutions) == 10 and run.info["degree"] == 16
    v = verdict_of(case, res.runs)
    assert v.verified and (v.solutions, v.beyond_far) == (10, 6), v.reason
