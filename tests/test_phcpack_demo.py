"""PHCpack's demo database reproduced (cases/phcpack-demo, converted from PHCpack's src/Demo):
every published regular solution (PHCpack's rco above 1e-8) is found by phcpy and by the
homotopy (total-degree and multi-homogeneous starts) within 1e-6 relative, and the number of
solutions is the published one or differs for a flagged, identified reason. The published
solutions and counts are PHCpack's, not ours.

The cheap systems run here (one worker per solver for all); the rest of the corpus is in
`rrs3bench report cases/phcpack-demo` (reports/phcpack-demo/index.md) and `make bench`.
"""

from __future__ import annotations

import pytest

from rrs3bench.case import CASES_DIR, load_case
from rrs3bench.report.corpus import flags, match_run
from rrs3bench.runner import SolverSpec, solve_cases

DEMO = CASES_DIR / "phcpack-demo"
CHEAP = ("mickey", "rediff3", "lumped", "lorentz", "katsura5", "redeco7", "sendra", "conform1",
         "cyclic5")
BERTINI = ("mickey", "rediff3", "lorentz")
#: Reasons that explain a count different from the published one without any solver fault.
EXPLAINED = ("affine solutions with zero coordinates", "multiple root listed once per path")


@pytest.fixture(scope="module")
def demo_runs():
    cases = [load_case(DEMO / f"{n}.toml") for n in CHEAP]
    specs = [SolverSpec("phcpy", "phcpy"), SolverSpec("homotopy", "homotopy"),
             SolverSpec("homotopy-mh", "homotopy", {"start": "multihomogeneous"})]
    res = solve_cases(cases, specs, seed=1, timeout=120)
    return {c.name: (c, r) for c, r in zip(cases, res, strict=True)}


def test_every_demo_file_is_a_valid_case():
    names = sorted(p.stem for p in DEMO.glob("*.toml"))
    assert len(names) == 19
    for n in names:
        case = load_case(DEMO / f"{n}.toml")
        pub = case.published
        assert "src/Demo/" + n in case.source and "commit" in case.source
        assert pub["counts"]["n"] == len(case.variables) and pub["solutions"]
    rbpl = load_case(DEMO / "rbpl.toml").published
    assert rbpl["counts"]["sols"] == 150 and len(rbpl["solutions"]) == 40
    assert "150" in rbpl["note"] and "40" in rbpl["note"]
    cyc = load_case(DEMO / "cyclic5.toml").published
    assert cyc["generating"] and len(cyc["solutions"]) == 7 and cyc["counts"]["sols"] == 70
    assert "positive-dimensional" in load_case(DEMO / "ipp.toml").published["note"]


@pytest.mark.parametrize("name", CHEAP)
def test_published_solutions_found(demo_runs, name):
    case, result = demo_runs[name]
    for run in result.runs:
        assert run.status == "ok", (run.label, run.message)
        m = match_run(case, run)
        assert m.required > 0
        assert m.matched == m.required, (run.label, f"missed published {m.missed}")
        assert m.digits >= 6
    sols = case.published["counts"]["sols"]
    for f in flags(case, result.runs):
        assert any(reason in f for reason in EXPLAINED), f
    for run in result.runs:
        if len(run.solutions) != sols:
            assert any(f.startswith(run.label + ":") for f in flags(case, result.runs))


def test_zero_coordinates_flagged(demo_runs):
    """rediff3: 7 solutions in (C*)^3 published, 8 in C^3 (one with a zero coordinate)."""
    case, result = demo_runs["rediff3"]
    assert {len(r.solutions) for r in result.runs} == {8}
    fl = flags(case, result.runs)
    assert len(fl) == 3 and all("1 affine solutions with zero coordinates" in f for f in fl)


def test_bertini_on_the_smallest(demo_runs):
    from rrs3bench import registry

    if registry.entries()["bertini"].availability() is not None:
        pytest.skip("Bertini 2 is not installed")
    cases = [demo_runs[n][0] for n in BERTINI]
    for case, res in zip(cases, solve_cases(cases, [SolverSpec("bertini", "bertini")], seed=1,
                                            timeout=120), strict=True):
        run = res.runs[0]
        assert run.status == "ok", run.message
        m = match_run(case, run)
        assert m.matched == m.required
