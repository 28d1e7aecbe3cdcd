"""PHCpack's demo database reproduced (cases/phcpack-demo, converted from PHCpack's src/Demo):
every published regular solution (PHCpack's rco above 1e-8) is found by phcpy and by the
homotopy (total-degree and multi-homogeneous starts) within 1e-6 relative, and the number of
solutions is the published one or differs for a flagged, identified reason. The published
solutions and counts are PHCpack's, not ours.

The homotopy (default start: the fewest paths, multi-homogeneous or polyhedral) runs on all 19
systems, phcpy and the total-degree start on the cheap ones (one worker per solver); Bertini on
the smallest. The full table is `rrs3bench report cases/phcpack-demo`
(reports/phcpack-demo/index.md).
"""

from __future__ import annotations

import pytest

from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.report.published_solutions import flags, match_run
from rrs3bench.solve.runner import SolverSpec, solve_cases

DEMO = CASES_DIR / "phcpack-demo"
CHEAP = ("mickey", "rediff3", "lumped", "lorentz", "katsura5", "redeco7", "sendra", "conform1",
         "cyclic5")
ALL = tuple(sorted(p.stem for p in DEMO.glob("*.toml")))
BERTINI = ("mickey", "rediff3", "lorentz")
#: Reasons that explain a count different from the published one without any solver fault.
EXPLAINED = ("affine solutions with zero coordinates", "multiple root listed once per path",
             "on a positive-dimensional solution set", "which disagrees with its own count")


@pytest.fixture(scope="module")
def demo_runs():
    """{name: (case, ResultFile)}: the homotopy on every demo system; phcpy and the
    total-degree start on the cheap ones (their runs merged into the same ResultFile)."""
    cases = [load_case(DEMO / f"{n}.toml") for n in ALL]
    res = solve_cases(cases, [SolverSpec("homotopy", "homotopy")], seed=1, timeout=300)
    cheap = [c for c in cases if c.name in CHEAP]
    more = solve_cases(cheap, [SolverSpec("phcpy", "phcpy"),
                               SolverSpec("homotopy-td", "homotopy", {"start": "total-degree"})],
                       seed=1, timeout=120)
    out = {c.name: (c, r) for c, r in zip(cases, res, strict=True)}
    for c, r in zip(cheap, more, strict=True):
        out[c.name][1].runs.extend(r.runs)
    return out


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


def _check_published(case, result) -> None:
    """Every run found every published regular solution; a count other than the published one
    is flagged with an explaining reason."""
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


def test_published_solutions_found_on_two_small_systems():
    """The fast tier's share of the corpus: mickey and lorentz, by phcpy and by the homotopy's
    default and total-degree starts (the slow tier runs all 19)."""
    cases = [load_case(DEMO / f"{n}.toml") for n in ("mickey", "lorentz")]
    res = solve_cases(cases, [SolverSpec("homotopy", "homotopy"), SolverSpec("phcpy", "phcpy"),
                              SolverSpec("homotopy-td", "homotopy", {"start": "total-degree"})],
                      seed=1, timeout=300)
    for case, result in zip(cases, res, strict=True):
        _check_published(case, result)


@pytest.mark.slow
@pytest.mark.parametrize("name", ALL)
def test_published_solutions_found(demo_runs, name):
    _check_published(*demo_runs[name])


@pytest.mark.slow
def test_zero_coordinates_flagged(demo_runs):
    """rediff3: 7 solutions in (C*)^3 published, 8 in C^3 (one with a zero coordinate)."""
    case, result = demo_runs["rediff3"]
    assert {len(r.solutions) for r in result.runs} == {8}
    fl = flags(case, result.runs)
    assert len(fl) == 3 and all("1 affine solutions with zero coordinates" in f for f in fl)


@pytest.mark.slow
def test_default_start_names_its_paths(demo_runs):
    """The default start is the one of the fewest paths and says so in the run's message:
    rbpl's best partition needs 160 of 486 (the published bz), as many as its mixed volume
    with the origin added (a tie keeps the multi-homogeneous start); cyclic5: no partition
    beats the total degree 120, the polyhedral start tracks 70 (its published count)."""
    case, result = demo_runs["rbpl"]
    run = result.run("homotopy")
    assert run.info["start"] == "multihomogeneous" and run.paths["tracked"] == 160
    assert "160 paths" in run.message and "total degree 486" in run.message
    assert "chosen by default: polyhedral 160" in run.message
    assert run.info["start_choice"]["polyhedral_paths"] == 160
    run = demo_runs["cyclic5"][1].run("homotopy")
    assert run.info["start"] == "polyhedral" and run.paths["tracked"] == 70
    assert "chosen by default: multi-homogeneous 120" in run.message


@pytest.mark.slow
def test_fourbar_extra_points_lie_on_components(demo_runs):
    """fourbar: 36 isolated solutions (the source's note), which the homotopy returns alone;
    phcpy's further points lie on X1 = ±i·X2, Y1 = ±i·Y2 — two 2-dimensional solution sets,
    checked here by substitution, independently of the local-dimension test of the flags."""
    import numpy as np

    from rrs3bench.model.problem import build_system
    from rrs3bench.report.published_solutions import published_points

    case, result = demo_runs["fourbar"]
    assert len(result.run("homotopy").solutions) == 36
    system = build_system(case)
    rng = np.random.default_rng(3)
    for sign in (1, -1):                    # the sets are solutions: X1 = s·i·X2, Y1 = s·i·Y2
        x2, y2 = 0.5 * (rng.normal(size=2) + 1j * rng.normal(size=2))
        on = np.array([sign * 1j * x2, sign * 1j * y2, y2, x2])
        off = np.array([sign * 1j * x2, -sign * 1j * y2, y2, x2])
        # zero up to the rounding of the file's 12-digit coefficients; not on the mixed signs
        assert np.max(np.abs(system.residual(on))) < 1e-10
        assert np.max(np.abs(system.residual(off))) > 1e-3
    run = solve_cases([case], [SolverSpec("phcpy", "phcpy")], seed=1)[0].run("phcpy")
    pub, _ = published_points(case)
    extra = [np.asarray(s.w) for s in run.solutions
             if min(np.max(np.abs(np.asarray(s.w) - p)) for p in pub) > 1e-6]
    assert len(run.solutions) > 36 and len(extra) == len(run.solutions) - 36
    for x1, y1, y2, x2 in extra:
        assert abs(x1 ** 2 + x2 ** 2) < 1e-6 and abs(y1 ** 2 + y2 ** 2) < 1e-6
    fl = flags(case, [run])
    assert len(fl) == 1 and "on a positive-dimensional solution set" in fl[0], fl
