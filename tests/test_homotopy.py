"""The hand-written `homotopy` solver against phcpy: shipped cases, random geometries (three in
the fast tier, all 200 in the slow one), the benchmark families (total degree), seeds, and the
parameter-homotopy API."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import same_solution_set
from rrs3bench.model.case import load_case, mechanism_case
from rrs3bench.solve.runner import SolverSpec, solve_cases

HOM = [SolverSpec("homotopy", "homotopy")]


def _points(run) -> list[np.ndarray]:
    return [s.w for s in run.solutions]


def _tol(case_scale: float) -> float:
    return 1e-6 * case_scale


#: the homotopy's other starts on a mechanism (the slow tier)
OTHER_STARTS = [SolverSpec("lp", "homotopy", {"start": "linear-product"}),
                SolverSpec("td", "homotopy", {"start": "total-degree"})]


@pytest.fixture(scope="module")
def shipped_runs(shipped):
    names = list(shipped)
    res = solve_cases([shipped[n] for n in names], HOM, seed=1)
    return dict(zip(names, res, strict=True))


@pytest.fixture(scope="module")
def shipped_runs_other_starts(shipped):
    names = list(shipped)
    res = solve_cases([shipped[n] for n in names], OTHER_STARTS, seed=1)
    return dict(zip(names, res, strict=True))


@pytest.mark.parametrize("name,real", [("default", 6), ("t2", 16), ("t3", 16)])
@pytest.mark.parametrize("label", ["homotopy",
                                   pytest.param("lp", marks=pytest.mark.slow),
                                   pytest.param("td", marks=pytest.mark.slow)])
def test_shipped_all_16(request, shipped, phcpy_shipped, name, real, label):
    runs = request.getfixturevalue("shipped_runs" if label == "homotopy"
                                   else "shipped_runs_other_starts")
    run = runs[name].run(label)
    assert run.status == "ok", run.message
    assert len(run.solutions) == 16 and run.duplicates == 0
    assert len(run.real) == real
    assert max(s.residual for s in run.solutions) < 1e-9
    ref = phcpy_shipped[name].run("phcpy")
    ok, why = same_solution_set(_points(run), _points(ref), _tol(shipped[name].scale))
    assert ok, why
    if label == "homotopy":
        assert run.paths["tracked"] == 16 and run.paths["success"] == 16
        assert len(run.info["paths"]) == 16 and run.info["seed"] == 1


#: the fast tier's random geometries: two symmetric, one explicit with tilted axes
FEW = (0, 1, 150)


@pytest.fixture(scope="module")
def phcpy_few(random_cases_200) -> dict[int, object]:
    """phcpy on the random geometries FEW (the fast tier's share of `phcpy_random`)."""
    res = solve_cases([random_cases_200[k] for k in FEW], [SolverSpec("phcpy", "phcpy")], seed=1)
    return dict(zip(FEW, res, strict=True))


def _differences(cases, refs) -> list[str]:
    """The homotopy on `cases` against phcpy's ResultFiles `refs`: what differs."""
    res = solve_cases(cases, HOM, seed=1)
    bad = []
    for case, mine, ref in zip(cases, res, refs, strict=True):
        run, pr = mine.run("homotopy"), ref.run("phcpy")
        if run.status != "ok" or len(run.solutions) != 16 or run.duplicates:
            bad.append(f"{case.name}: {run.status} {len(run.solutions)} sols, "
                       f"{run.duplicates} dups, {run.paths}")
            continue
        theirs = _points(pr)
        if len(theirs) == 16:
            ok, why = same_solution_set(_points(run), theirs, _tol(case.scale))
        else:          # phcpy short of 16: each of its solutions must be among ours
            ok, why = all(min(np.max(np.abs(x - y)) for y in _points(run)) < _tol(case.scale)
                          for x in theirs), f"phcpy has {len(theirs)}"
        if not ok:
            bad.append(f"{case.name}: {why}")
    return bad


def test_random_three_against_phcpy(random_cases_200, phcpy_few):
    bad = _differences([random_cases_200[k] for k in FEW], [phcpy_few[k] for k in FEW])
    assert not bad, "\n".join(bad)


@pytest.mark.slow
def test_random_200_against_phcpy(random_cases_200, phcpy_random):
    bad = _differences(random_cases_200, phcpy_random)
    assert not bad, "\n".join(bad[:10])


FAMILIES = {"cyclic-5": 70, "katsura-5": 32, "noon-3": 21, "eco-5": 8}


@pytest.mark.slow
def test_total_degree_families():
    cases = [load_case(n) for n in FAMILIES]
    # start auto picks a multi-homogeneous start where it has fewer paths (eco-5: 20 of 54);
    # this test is about the total-degree start
    res = solve_cases(cases, [SolverSpec("homotopy", "homotopy", {"start": "total-degree"}),
                              SolverSpec("phcpy", "phcpy")], seed=1)
    for case, rf in zip(cases, res, strict=True):
        run, ref = rf.run("homotopy"), rf.run("phcpy")
        assert run.status == "ok", run.message
        n = FAMILIES[case.name]
        assert len(run.solutions) == n and run.duplicates == 0, (case.name, run.paths)
        assert run.paths["tracked"] == rf.run("homotopy").info["total_degree"]
        assert run.paths["success"] + run.paths["singular"] == n
        assert run.paths["at_infinity"] == run.paths["tracked"] - n, run.paths
        ok, why = same_solution_set(_points(run), _points(ref), 1e-6)
        assert ok, (case.name, why)


@pytest.mark.slow
def test_seed_repeatable(random_cases_200):
    cases = [load_case("default"), random_cases_200[3], random_cases_200[150]]
    a = solve_cases(cases, HOM, seed=7)
    b = solve_cases(cases, HOM, seed=7)
    c = solve_cases(cases, HOM, seed=8)
    for ra, rb, rc, case in zip(a, b, c, cases, strict=True):
        ja = [s["w"] for s in ra.run("homotopy").to_json()["solutions"]]
        jb = [s["w"] for s in rb.run("homotopy").to_json()["solutions"]]
        assert ja == jb                                   # bit for bit
        assert ra.run("homotopy").info["gamma"] == rb.run("homotopy").info["gamma"]
        assert ra.run("homotopy").info["gamma"] != rc.run("homotopy").info["gamma"]
        ok, why = same_solution_set(_points(ra.run("homotopy")), _points(rc.run("homotopy")),
                                    _tol(case.scale))
        assert ok, why


def test_parameter_homotopy_round_trip(random_cases_200, phcpy_few):
    """Track random case 0 to (a) neighbouring inputs, (b) the geometry of random case 1, and
    compare with phcpy solving the target directly; then back to the start."""
    from solvers.homotopy.parameter import ParameterHomotopy

    a = random_cases_200[0]
    near = mechanism_case(a.mechanism.with_inputs(a.mechanism.q_rad + 0.02), "near")
    ph = ParameterHomotopy(a.mechanism, seed=3)
    start = ph.w()
    ok, why = same_solution_set(list(start), _points(phcpy_few[0].run("phcpy")),
                                _tol(a.scale))
    assert ok, why
    ref_near = solve_cases([near], [SolverSpec("phcpy", "phcpy")], seed=1)[0].run("phcpy")
    w_near = ph.move_to(near.mechanism)
    ok, why = same_solution_set(list(w_near), _points(ref_near), _tol(a.scale))
    assert ok, why
    b = random_cases_200[1]
    w_b = ph.move_to(b.mechanism)
    ok, why = same_solution_set(list(w_b), _points(phcpy_few[1].run("phcpy")),
                                _tol(b.scale))
    assert ok, why
    w_back = ph.move_to(a.mechanism)
    ok, why = same_solution_set(list(w_back), list(start), _tol(a.scale))
    assert ok, why
