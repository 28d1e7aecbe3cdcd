"""Proven bounds beyond Bézout (rrs3bench.check.bounds): the stable mixed volume and msolve's
degree let the verdict prove completeness where the Bézout numbers cannot, and a positive-
dimensional component found by msolve is named. Independent answers: the systems' published
counts (design notes, PHCpack's demo database), phcpy's own mixed volumes, and hand-solved
systems."""

from __future__ import annotations

import pytest

from rrs3bench.check.verdict import verdict_of
from rrs3bench.model.case import case_from_data, load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases

PHC_HOM = [SolverSpec("phcpy", "phcpy"), SolverSpec("homotopy", "homotopy")]


def _generic(name: str, variables: list[str], equations: list[str]):
    return case_from_data({"name": name, "system": {"variables": variables,
                                                     "equations": equations}}, f"{name}.toml")


@pytest.fixture(scope="module")
def cyclic5():
    case = load_case("cyclic-5")
    return case, solve_cases([case], PHC_HOM, seed=1)[0]


def test_cyclic5_is_verified_by_the_stable_mixed_volume(cyclic5):
    """70 solutions (the family's published count), total degree 120: only the stable mixed
    volume proves it; ours equals phcpy's (reported by its run)."""
    case, res = cyclic5
    v = verdict_of(case, res.runs)
    assert v.verified and v.solutions == v.bound == 70, v.reason
    assert "stable mixed volume" in v.bound_source
    assert v.bounds["total_degree"] == 120
    assert v.bounds["stable_mixed_volume"] == v.bounds["stable_mixed_volume_phcpy"] == 70
    assert v.bounds["mixed_volume"] == v.bounds["mixed_volume_phcpy"]


def test_a_missing_solution_is_still_unverified(cyclic5):
    case, res = cyclic5
    runs = res.runs
    for r in runs:
        del r.solutions[:]
    v = verdict_of(case, runs)
    assert not v.verified


def test_two_circles_are_verified_by_msolve_degree():
    """Two unit circles with centres 1 apart meet in 2 points; the two others of the Bézout
    number (and of the mixed volume) are the circular points at infinity. Only msolve's degree
    (2) proves the count, and the reason says it is probabilistic."""
    case = _generic("circles", ["x", "y"], ["x^2 + y^2 - 1", "(x - 1)^2 + y^2 - 1"])
    res = solve_cases([case], [SolverSpec("homotopy", "homotopy"),
                               SolverSpec("msolve", "msolve")], seed=1)[0]
    v = verdict_of(case, res.runs)
    assert v.verified and v.solutions == v.bound == 2 and v.real == 2, v.reason
    assert v.bounds["total_degree"] == 4 and v.bounds["msolve_degree"] == 2
    assert "msolve" in v.bound_source and "probabilistic" in v.bound_source
    alone = verdict_of(case, [r for r in res.runs if r.solver == "homotopy"])
    assert not alone.verified and alone.bound == 4        # without msolve: no proof
    assert alone.bounds["stable_mixed_volume"] == 4


def test_a_deterministic_bound_is_preferred_to_msolve_degree():
    """noon-3 (21 solutions, the family's published count; total degree 27): msolve's degree
    and the stable mixed volume both reach 21; the verdict names the stable mixed volume, a
    proof, not msolve's probabilistic degree, and keeps both numbers."""
    case = load_case("noon-3")
    res = solve_cases([case], [SolverSpec("homotopy", "homotopy"),
                               SolverSpec("msolve", "msolve")], seed=1)[0]
    v = verdict_of(case, res.runs)
    assert v.verified and v.solutions == v.bound == 21, v.reason
    assert v.bound_kind == "stable_mixed_volume"
    assert v.bounds["msolve_degree"] == v.bounds["stable_mixed_volume"] == 21


def test_positive_dimensional_component_is_named():
    """x·y = 0, x·(x − 1) = 0: the line x = 0 and the isolated point (1, 0)."""
    case = _generic("line-and-point", ["x", "y"], ["x*y", "x*(x - 1)"])
    res = solve_cases([case], [SolverSpec("homotopy", "homotopy"),
                               SolverSpec("msolve", "msolve")], seed=1)[0]
    v = verdict_of(case, res.runs)
    assert not v.verified
    assert "positive-dimensional component (dimension 1)" in v.reason


def test_multiple_roots_are_named_from_msolves_distinct_count():
    """solotarev: msolve's degree 6 counts multiplicity, its distinct count is 4; the verdict
    (2 certified) says the roots are multiple rather than only 'may be missing'."""
    case = load_case("solotarev")
    res = solve_cases([case], [SolverSpec("phcpy", "phcpy"), SolverSpec("msolve", "msolve")])[0]
    ms = res.run("msolve")
    assert ms.status == "ok" and ms.info["degree"] == 6 and ms.info["distinct_solutions"] == 4
    v = verdict_of(case, res.runs)
    assert v.status == "unverified"
    assert ("finds 4 distinct solutions of the degree 6 counted with multiplicity: there are "
            "multiple roots") in v.reason
