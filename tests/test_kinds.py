"""The 2R1T family on one core: 3-RPS and 3-PRS beside 3-RRS. Each kind's shipped cases, a round
trip pose -> inverse kinematics -> FKP, and random cases of each kind solved by homotopy,
sylvester and phcpy, which must agree with each other and with inverse kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import cli, same_solution_set
from rrs3bench.check.verdict import verdict_of
from rrs3bench.mechanisms import KINDS
from rrs3bench.mechanisms.kinematics import inverse_kinematics, pose_of
from rrs3bench.model.case import case_from_data, load_case, mechanism_case
from rrs3bench.model.randomcase import random_cases
from rrs3bench.solve.runner import SolverSpec, solve_cases

SHIPPED = {"3rps-16-real": (16, 16), "3prs-16-real": (16, 16), "3rps-explicit": (16, 12),
           "3prs-tilted": (16, 10)}
OTHER_KINDS = ("3-RPS", "3-PRS")
SPECS = [SolverSpec("homotopy", "homotopy"), SolverSpec("sylvester", "sylvester"),
         SolverSpec("phcpy", "phcpy")]


@pytest.fixture(scope="module")
def kind_runs():
    """homotopy, sylvester and phcpy on the shipped cases and 3 random cases of each new kind,
    one worker per solver."""
    cases = [load_case(n) for n in SHIPPED]
    for k, kind in enumerate(OTHER_KINDS):
        cases += random_cases(3, seed=40 + k, symmetric_share=1 / 3, kind=kind)
    return {c.name: (c, rf) for c, rf in zip(cases, solve_cases(cases, SPECS, seed=1),
                                             strict=True)}


def _points(run) -> list[np.ndarray]:
    return [np.asarray(s.w, dtype=complex) for s in run.solutions]


def test_every_kind_is_registered_and_loads_from_its_canonical_form():
    assert set(KINDS) == {"3-RRS", "3-RPS", "3-PRS"}
    for name in SHIPPED:
        case = load_case(name)
        again = case_from_data(case.data, "<canonical>")
        assert again.kind == case.kind == case.data["kind"]
        assert np.array_equal(again.mechanism.inputs, case.mechanism.inputs)
    assert "kind" not in load_case("default").data         # 3-RRS files keep their form


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_shipped_cases_verified_with_their_counts(kind_runs, name):
    case, rf = kind_runs[name]
    assert all(r.status == "ok" for r in rf.runs), [(r.label, r.message) for r in rf.runs]
    v = verdict_of(case, rf.runs)
    assert v.verified, v.reason
    assert (v.solutions, v.real) == SHIPPED[name]


@pytest.mark.slow
@pytest.mark.parametrize("kind", OTHER_KINDS)
def test_random_cases_agree_across_solvers(kind_runs, kind):
    names = [n for n, (c, _) in kind_runs.items() if c.kind == kind and n.startswith("random")]
    assert len(names) == 3
    for n in names:
        case, rf = kind_runs[n]
        runs = {r.label: r for r in rf.runs}
        assert all(r.status == "ok" and len(r.solutions) == 16 for r in rf.runs), n
        tol = 1e-6 * case.scale
        for other in ("sylvester", "phcpy"):
            ok, why = same_solution_set(_points(runs["homotopy"]), _points(runs[other]), tol)
            assert ok, (n, other, why)
        # every real solution is a pose the case's inputs reach (inverse kinematics)
        for s in runs["sylvester"].solutions:
            if s.real:
                got = inverse_kinematics(case.mechanism, np.asarray(s.w).real)
                assert np.min(np.abs(got - case.mechanism.inputs[:, None]), axis=1).max() < 1e-7


@pytest.mark.parametrize("kind", sorted(KINDS))
def test_pose_to_inverse_kinematics_to_fkp_recovers_the_pose(kind):
    """A real pose of a random case; inverse kinematics gives its inputs on every branch; the FKP
    at the inputs of the *other* branch (a new mechanism state where there are two) again
    contains that pose."""
    case = random_cases(1, seed=7, symmetric_share=0, kind=kind)[0]
    rf = solve_cases([case], [SolverSpec("sylvester", "sylvester")], seed=1)[0]
    real = [np.asarray(s.w).real for s in rf.runs[0].solutions if s.real]
    assert real, "the random case has no real pose"
    w = real[0]
    branches = inverse_kinematics(case.mechanism, w)
    assert np.min(np.abs(branches - case.mechanism.inputs[:, None]), axis=1).max() < 1e-8
    other = branches[:, -1] if branches.shape[1] == 1 else np.array(
        [b[1] if abs(b[0] - x) < abs(b[1] - x) else b[0]
         for b, x in zip(branches, case.mechanism.inputs, strict=True)])
    moved = mechanism_case(case.mechanism.with_inputs(other), f"{case.name}-other")
    rf2 = solve_cases([moved], [SolverSpec("sylvester", "sylvester")], seed=1)[0]
    pts = [np.asarray(s.w).real for s in rf2.runs[0].solutions if s.real]
    dist = min(float(np.max(np.abs(p - w))) for p in pts)
    assert dist < 1e-8 * case.scale
    pose = pose_of(w)
    assert np.allclose(pose_of(min(pts, key=lambda p: np.max(np.abs(p - w)))).rotation,
                       pose.rotation, atol=1e-8)


def test_ik_prints_each_kinds_inputs():
    case = load_case("3prs-16-real")
    rf = solve_cases([case], [SolverSpec("sylvester", "sylvester")], seed=1)[0]
    w = np.asarray(rf.runs[0].solutions[0].w).real
    p = cli("ik", "3prs-16-real", "--w", ",".join(repr(float(x)) for x in w))
    assert p.returncode == 0, p.stderr
    assert "h branch 1 (length)" in p.stdout and "h branch 2 (length)" in p.stdout
    rows = [line.split() for line in p.stdout.splitlines()[2:5]]
    got = np.array([[float(r[1]), float(r[2])] for r in rows])
    want = case.mechanism.inputs
    assert np.min(np.abs(got - want[:, None]), axis=1).max() < 1e-9
