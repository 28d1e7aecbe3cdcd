"""Verdicts (rrs3bench.check.verdict) on the stress cases: verified with the true counts, or
unverified with the reason — never verified and wrong. The truth is each case's `[expected]`
block, which comes from outside the verdict (the exact eliminant's Sturm count, translation
invariance, the real count on the far side of a fold where every solver agrees; see each file's
`source`)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from rrs3bench.check.compare import cross_validate
from rrs3bench.check.verdict import verdict_of
from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases
from rrs3bench.store.result import ResultFile, Run, case_block

STRESS = sorted(p.stem for p in (CASES_DIR / "stress").glob("*.toml"))
#: cases with solutions beyond FAR·scale or at infinity (rrs3bench.check.infinity): 16 less
#: those bound the finite ones
BEYOND_FAR = {"parallel": 4, "qhalfpi": 6, "INF-G1-par": 4}


@pytest.fixture(scope="module")
def stress_runs() -> dict[str, ResultFile]:
    """homotopy, sylvester and phcpy on every stress case, one worker per solver."""
    cases = [load_case(n) for n in STRESS]
    specs = [SolverSpec("homotopy", "homotopy"), SolverSpec("sylvester", "sylvester"),
             SolverSpec("phcpy", "phcpy")]
    return dict(zip(STRESS, solve_cases(cases, specs, seed=1), strict=True))


def _check(case, v) -> None:
    exp = case.expected or {}
    assert v.reason
    if v.verified:
        assert v.solutions == v.bound == 16 - v.beyond_far
        if "solutions" in exp:
            assert v.solutions == exp["solutions"], (case.name, v.reason)
        if "real" in exp:
            assert v.real == exp["real"], (case.name, v.reason)
    else:
        assert v.solutions < (v.bound or 0) or v.uncertified or "overlap" in v.reason


@pytest.mark.slow
@pytest.mark.parametrize("name", STRESS)
def test_verdict_of_all_runs(stress_runs, name):
    case = load_case(name)
    v = verdict_of(case, stress_runs[name].runs)
    _check(case, v)
    exp = case.expected or {}
    if exp:
        assert v.verified, v.reason
    assert v.beyond_far == BEYOND_FAR.get(name, 0)


@pytest.mark.slow
@pytest.mark.parametrize("name", STRESS)
def test_verdict_of_each_run_alone_is_never_wrong(stress_runs, name):
    """One run's answer, judged alone: verified only with the true counts."""
    case = load_case(name)
    for run in stress_runs[name].runs:
        if run.status == "ok":
            _check(case, verdict_of(case, [run]))


def test_missing_real_solution_makes_it_unverified(phcpy_shipped):
    """Drop one real solution from phcpy's default run: no certificate can vouch for 16, so the
    verdict says unverified (agreement among what is left proves nothing)."""
    res = phcpy_shipped["default"]
    case = load_case("default")
    full = verdict_of(case, res.runs)
    assert full.verified and full.real == 6
    run = copy.deepcopy(res.runs[0])
    k = next(i for i, s in enumerate(run.solutions) if s.real)
    del run.solutions[k]
    twice = copy.deepcopy(run)
    twice.label = "again"
    v = verdict_of(case, [run, twice])
    assert not v.verified and v.solutions == 15 and "fewer than the bound" in v.reason


@pytest.mark.slow
def test_midpoint_of_a_close_pair_is_uncertified(stress_runs):
    """fold-m3e11: the real pair is 2.8e-6·scale apart; a point at its midpoint (where
    continuation tends to end) matches neither root, however many runs report it."""
    case = load_case("fold-m3e11")
    v = verdict_of(case, stress_runs["fold-m3e11"].runs)
    assert v.verified and v.real == 8
    roots = [np.asarray(p) for p in v.points]
    d = [(i, j, float(np.max(np.abs(roots[i] - roots[j]))))
         for i in range(len(roots)) for j in range(i + 1, len(roots))]
    i, j, gap = min(d, key=lambda t: t[2])
    assert gap < 1e-5 * case.scale
    mid = (roots[i] + roots[j]) / 2
    from rrs3bench.store.result import Solution
    runs = [Run("x", f"x{k}", "ok", solutions=[Solution(mid, True, 1e-12, 1e6)])
            for k in range(3)]
    res = ResultFile(case_block(case), runs + stress_runs["fold-m3e11"].runs[:1])
    cv = cross_validate(res)
    assert all(len(cv.runs[f"x{k}"].spurious) == 1 for k in range(3))
    assert cv.verdict.uncertified >= 1
    assert not any(d.trusted for d in cv.distinct if set(d.members) >= {"x0", "x1", "x2"})
