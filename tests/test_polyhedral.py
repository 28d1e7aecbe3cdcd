"""The polyhedral start of the homotopy (solvers/homotopy/polyhedral_homotopy.py): the compiled
kernels against the numpy reference, the start system's roots, and whole solves against phcpy
with as many paths as the mixed volume of the supports with the origin added (the stable mixed
volume on these systems): cyclic-5 70 (total degree 120), noon-3 21, katsura-5 32 (mixed
volume 30: two roots with a zero coordinate), chemequ 16 (multi-homogeneous 56), cyclic-6 156
(slow)."""

from __future__ import annotations

import numpy as np
import pytest

from helpers import same_solution_set
from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.model.mixedvolume import root_counts, supports_of
from rrs3bench.model.problem import build_system
from rrs3bench.solve.runner import SolverSpec, solve_cases

DEMO = CASES_DIR / "phcpack-demo"
FAST = {"cyclic-5": 70, "noon-3": 21, "chemequ": 16}       # katsura-5, cyclic-6: slow
POLY = [SolverSpec("poly", "homotopy", {"start": "polyhedral"})]
AUTO = SolverSpec("auto", "homotopy", {"start": "auto"})


def _case(name):
    return load_case(DEMO / f"{name}.toml") if name == "chemequ" else load_case(name)


def test_kernels_match_numpy():
    pytest.importorskip("numba")
    from solvers.homotopy import polyhedral_homotopy as ph
    from solvers.homotopy.corrector import newton
    from solvers.homotopy.predictor import rk4, tangent
    from solvers.homotopy.tracker import TrackOptions

    s = build_system(load_case("cyclic-5"))
    rng = np.random.default_rng(3)
    sub = ph.subdivision(s, 5)
    st = ph.solve_start(supports_of(s), rng, TrackOptions(), sub=sub)
    lin, x0 = ph.parameter_homotopy(s.polys, st, 0.6 + 0.8j, rng)
    coeffs = st.coefficients
    teq = np.concatenate([np.full(len(q), i) for i, q in enumerate(sub.supports)])
    lev = np.array([ph.cell_levels(c, sub.supports, sub.lifting) for c in sub.cells])
    tor = ph.TermHomotopy(teq, np.vstack(sub.supports), np.concatenate(coeffs), lev, 5, "toric")
    y0 = np.vstack([ph.cell_start_solutions(c, sub.supports, coeffs) for c in sub.cells])
    cell = np.concatenate([np.full(c.volume, j) for j, c in enumerate(sub.cells)])
    for hom, x, t in ((lin, x0, np.full(len(x0), 0.3 + 0.01j)), (tor, y0, -0.5 + 1j * cell)):
        p = len(x)
        dt, hs = np.ones(p, complex), np.full(p, 0.01)
        a = hom.rk4(x, t, dt, hs)
        b = rk4(hom, x, t, dt, hs, tangent(hom, x, t, dt))
        assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))
        xc, _, _, ok = hom.newton(a, t + 0.01, 3, 1e-9)
        ref = newton(hom, a, t + 0.01, 3, 1e-9)
        assert np.max(np.abs(xc - ref.x)) <= 1e-8 * (1 + np.max(np.abs(ref.x)))
        assert np.array_equal(ok, ref.converged)


@pytest.mark.parametrize("phases", [False, True])
def test_start_system_roots(phases):
    """Every cell's toric homotopy ends on a root of G; MV(A u 0)-many, distinct. With the
    target's polys, G's coefficients have the target's magnitudes and random phases."""
    from solvers.homotopy import polyhedral_homotopy as ph
    from solvers.homotopy.tracker import TrackOptions

    s = build_system(load_case("noon-3"))
    st = ph.solve_start(supports_of(s), np.random.default_rng(2), TrackOptions(),
                        polys=s.polys if phases else None)
    assert len(st.roots) == st.mixed_volume == 21 and st.failed == 0 and st.distinct
    if phases:     # x1*(x2^2 + x3^2) - 1.1*x1 + 1: magnitudes 1, 1, 1.1, 1
        for sup, c in zip(st.supports, st.coefficients, strict=True):
            want = [1.1 if sum(row) == 1 else 1.0 for row in sup]
            assert np.allclose(np.abs(c), want) and len(set(np.angle(c).round(6))) == len(c)
    for i, (sup, c) in enumerate(zip(st.supports, st.coefficients, strict=True)):
        val = np.exp(np.log(st.roots) @ sup.T.astype(float)) @ c
        assert np.max(np.abs(val)) < 1e-9 * np.max(np.abs(c)), i


def _check(name, run, ref, paths):
    assert run.status == "ok", run.message
    assert run.message.startswith(f"start polyhedral: {paths} paths"), run.message
    assert run.paths["tracked"] == paths
    assert len(run.solutions) == len(ref.solutions) == _case(name).expected["solutions"]
    assert same_solution_set([s.w for s in run.solutions], [s.w for s in ref.solutions],
                             1e-6)[0]


@pytest.fixture(scope="module")
def runs():
    """{name: (polyhedral run, auto run, phcpy run)}, one solve_cases batch."""
    names = list(FAST)
    res = solve_cases([_case(n) for n in names], POLY + [AUTO, SolverSpec("phcpy", "phcpy")],
                      seed=1)
    return {n: tuple(r.runs) for n, r in zip(names, res, strict=True)}


@pytest.mark.parametrize("name", list(FAST))
def test_solutions_match_phcpy(runs, name):
    run, _, ref = runs[name]
    _check(name, run, ref, FAST[name])


@pytest.mark.parametrize("name", list(FAST))
def test_path_count_is_the_stable_mixed_volume(runs, name):
    rc = root_counts(build_system(_case(name)))
    assert runs[name][0].paths["tracked"] == rc.stable_mixed_volume == rc.mixed_volume


def test_auto_picks_the_fewest_paths(runs):
    """auto: polyhedral where it needs fewer paths (cyclic-5 70 < 120, chemequ 16 < 56, noon-3
    21 < 27), and the message says what it beat."""
    for name in FAST:
        auto = runs[name][1]
        assert auto.status == "ok", auto.message
        assert auto.message.startswith(f"start polyhedral: {FAST[name]} paths"), auto.message
        assert "chosen by auto: multi-homogeneous" in auto.message
        assert len(auto.solutions) == FAST[name]


@pytest.mark.slow
def test_katsura5_zero_coordinates():
    """katsura-5: 32 paths = the stable mixed volume (the mixed volume is 30: the origin added
    to G's supports reaches the roots with a zero coordinate); auto keeps the total degree (a
    tie, 32)."""
    case = load_case("katsura-5")
    res = solve_cases([case], POLY + [AUTO, SolverSpec("phcpy", "phcpy")], seed=1)[0]
    run, auto, ref = res.runs
    _check("katsura-5", run, ref, 32)
    rc = root_counts(build_system(case))
    assert (rc.mixed_volume, rc.stable_mixed_volume) == (30, 32)
    assert auto.message.startswith("start total degree"), auto.message
    assert len(auto.solutions) == 32


@pytest.mark.slow
def test_cyclic6():
    case = load_case("cyclic-6")
    res = solve_cases([case], POLY + [SolverSpec("phcpy", "phcpy")], seed=1)[0]
    _check("cyclic-6", res.runs[0], res.runs[1], 156)
