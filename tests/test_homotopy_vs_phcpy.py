"""The homotopy at default settings against an independent answer, phcpy's blackbox solver, on
PHCpack's demo systems shipped in cases/phcpack-demo (issue 21): every regular solution phcpy
finds (condition < 1e8, i.e. rco >= 1e-8, judged by the core the same way for both) is among
the homotopy's. Fast: a few small systems; slow: all of the folder."""

from __future__ import annotations

import importlib.util

import pytest

from rrs3bench.check.regular_missed import regular_missed
from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases

DEMO = CASES_DIR / "phcpack-demo"
needs_phcpy = pytest.mark.skipif(importlib.util.find_spec("phcpy") is None,
                                 reason="phcpy is not importable")


def _missed(names: list[str]) -> dict[str, list]:
    cases = [load_case(DEMO / f"{n}.toml") for n in names]
    res = solve_cases(cases, [SolverSpec("homotopy", "homotopy"), SolverSpec("phcpy", "phcpy")],
                      seed=1, timeout=600, jobs=2)
    out = {}
    for case, rf in zip(cases, res, strict=True):
        h, p = rf.run("homotopy"), rf.run("phcpy")
        assert p.status == "ok", (case.name, p.message)
        assert h.status == "ok", (case.name, h.message)
        miss = regular_missed(h, p)
        out[case.name] = (miss, h.message)
    return out


@needs_phcpy
def test_small_demo_systems_regular_solutions_as_phcpy():
    # sendra: at the polyhedral start one path ends on an endgame estimate that does not solve
    # the target; only the retries (careful steps, another gamma) find its root
    got = _missed(["mickey", "rediff3", "conform1", "lorentz", "solotarev", "sendra"])
    for name, (miss, msg) in got.items():
        assert not miss, f"{name}: {len(miss)} of phcpy's regular solutions missed ({msg})"


@needs_phcpy
@pytest.mark.slow
def test_every_shipped_demo_system_regular_solutions_as_phcpy():
    got = _missed(sorted(p.stem for p in DEMO.glob("*.toml")))
    bad = {n: (len(m), msg) for n, (m, msg) in got.items() if m}
    assert not bad, bad
