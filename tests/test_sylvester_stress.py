"""The `sylvester` backend (exact path and float path) on the stress cases of cases/stress/:
inputs next to a fold (a close real pair, or a near-real complex pair), no real solution, tiny
links, q = π/2 (points at infinity), parallel limb planes, odd scales. The truth is each case's
[expected] block (Krawczyk-certified counts, stated by the case file, not by this code); seeds
1–10 on the fold and no-real cases. Independent checks: inverse kinematics of every real
solution gives the case's inputs back; different seeds (other shifts, so another eliminant P)
give the same points to near double precision; phcpy where it is right (sylvester-svd,
nr-big-short)."""

from __future__ import annotations

import tomllib
from pathlib import Path

import numpy as np
import pytest

from rrs3bench.mechanisms.kinematics import inverse_kinematics
from rrs3bench.model.case import load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases

STRESS = Path(__file__).resolve().parents[1] / "cases" / "stress"
FOLDS = ("fold-p12", "fold-m12", "fold-p3e11", "fold-m3e11", "fold-p9", "fold-m1e10")
NO_REAL = ("nr-short", "nr-big-short", "l2tiny", "flat3")
#: every other stress case with an [expected] block (sylvester-svd, l1tiny, qhalfpi, parallel,
#: nearpar3, pico, s1e-5, s1e8, and any added later), at seed 1
OTHERS = tuple(sorted(p.stem for p in STRESS.glob("*.toml")
                      if p.stem not in FOLDS + NO_REAL and "[expected]" in p.read_text()))
SEEDS = range(1, 11)
LABELS = ("exact", "float")
#: every test here reads the ten-seed sweep (`runs`): the slow tier; in the fast tier sylvester
#: meets the stress cases in test_sylvester_batched (each case, the batch against the exact path)
pytestmark = pytest.mark.slow
SPECS = [SolverSpec("exact", "sylvester", {"method": "exact"}),
         SolverSpec("float", "sylvester", {"method": "float"})]


def expected(name: str) -> dict:
    with open(STRESS / f"{name}.toml", "rb") as fh:
        return tomllib.load(fh)["expected"]


@pytest.fixture(scope="module")
def cases():
    return {n: load_case(str(STRESS / f"{n}.toml")) for n in FOLDS + NO_REAL + OTHERS}


@pytest.fixture(scope="module")
def runs(cases):
    """{(name, seed): ResultFile}: every case at seed 1, the fold and no-real cases at 1..10;
    each seed's batch through one worker per label."""
    out = {}
    for seed in SEEDS:
        names = list(FOLDS + NO_REAL) + (list(OTHERS) if seed == 1 else [])
        res = solve_cases([cases[n] for n in names], SPECS, seed=seed)
        out.update({(n, seed): r for n, r in zip(names, res, strict=True)})
    return out


def all_keys():
    return [(n, s) for n in FOLDS + NO_REAL for s in SEEDS] + [(n, 1) for n in OTHERS]


def test_counts_match_the_certified_truth(runs, cases):
    """Every run ok with the stated numbers of finite and of real solutions (the float path
    either vouches for a right answer or falls back, saying why); residuals tiny; the points
    pairwise distinct (the fold pair 5e-7·scale apart stays two)."""
    bad = []
    for name, seed in all_keys():
        exp, scale = expected(name), cases[name].scale
        for label in LABELS:
            run = runs[name, seed].run(label)
            what = f"{name} seed {seed} {label}"
            if run.status != "ok":
                bad.append(f"{what}: {run.status} {run.message}")
                continue
            truth = (exp["solutions"], exp["real"])
            mine = (run.info["solutions_returned"], run.info["real_returned"])
            if mine != truth:
                bad.append(f"{what}: the backend returned {mine} for {truth}")
            # the core keeps a certified pair apart (finalize's certified duplicate rule)
            if run.duplicates or len(run.solutions) != truth[0]:
                bad.append(f"{what}: {len(run.solutions)} + {run.duplicates} duplicates")
            if len(run.real) != truth[1]:
                bad.append(f"{what}: {len(run.real)} real for {truth[1]}")
            # residual relative to the solution's own size (nearpar6 has |w| ~ 1e6·scale)
            res = max(s.residual / (1 + np.max(np.abs(s.w)) / scale) ** 2
                      for s in run.solutions)
            if not res < 1e-9:
                bad.append(f"{what}: relative residual {res:.1g}")
            w = np.array([s.w for s in run.solutions])
            gaps = np.max(np.abs(w[:, None] - w[None, :]), axis=2)
            np.fill_diagonal(gaps, np.inf)
            if not gaps.min() > 1e-8 * scale:
                bad.append(f"{what}: two points {gaps.min() / scale:.1g}·scale apart")
    assert not bad, f"{len(bad)} bad runs: {bad[:6]}"


def test_exact_path_certificates(runs, cases):
    """The certified real solutions equal the Sturm count (and the truth); a case with fewer
    than deg P finite solutions says so, with points at infinity accounted for."""
    for name, seed in all_keys():
        run = runs[name, seed].run("exact")
        exp = expected(name)
        assert run.info["sturm_count"] == run.info["real_roots"], (name, seed)
        assert run.info["certified_real"] == exp["real"], (name, seed, run.message)
        assert run.info["solutions_returned"] == exp["solutions"], (name, seed)
        assert sum(s.multiplicity for s in run.solutions) + run.duplicates == exp["solutions"]
        # each point is the midpoint of balls enclosing the exact solution, far narrower than
        # the gaps between solutions: pairwise disjoint enclosures, so all distinct; the
        # certified real flag agrees with the core's tolerance
        w = np.array([s.w for s in run.solutions])
        rad = np.array([s.extra["enclosure_radius"] for s in run.solutions])
        size = cases[name].scale + np.max(np.abs(w), axis=1)
        assert np.all(rad < 1e-20 * size), (name, seed, rad.max())
        gaps = np.max(np.abs(w[:, None] - w[None, :]), axis=2)
        np.fill_diagonal(gaps, np.inf)
        assert np.all(gaps > 1e6 * (rad[:, None] + rad[None, :])), (name, seed)
        assert all(s.extra["certified_real"] == s.real for s in run.solutions), (name, seed)
        if exp["solutions"] < run.info["degree"]:
            assert f"of deg P = {run.info['degree']}" in run.message, (name, run.message)
            assert "at infinity" in run.message, (name, run.message)
            assert run.info["at_infinity"] == run.info["degree"] - exp["solutions"]
        else:
            assert run.message is None, (name, seed, run.message)


def test_float_path_never_wrong_near_folds(runs):
    """On the fold cases the float path falls back (its real count there would be a guess),
    with the reason; where it does not fall back elsewhere its answer was checked above."""
    for name in FOLDS:
        for seed in SEEDS:
            run = runs[name, seed].run("float")
            assert run.info["method"] == "float, fell back to exact", (name, seed)
            assert run.info["fallback_reason"], (name, seed)
            assert "fast path fell back to exact" in run.message
    # qhalfpi's float path used to raise from lstsq; now it falls back.
    assert runs["qhalfpi", 1].run("float").info.get("fallback_reason")


def test_real_solutions_give_the_inputs_back(runs, cases):
    """Inverse kinematics of each real solution returns the case's inputs on one branch (q_i of
    a 3-RRS, modulo 2π; d_i of a 3-RPS and h_i of a 3-PRS relative to the length scale)."""
    for name, seed in all_keys():
        if seed > 2:
            continue
        mech = cases[name].mechanism
        for s in runs[name, seed].run("exact").real:
            x = inverse_kinematics(mech, s.w.real)
            if mech.kind == "3-RRS":
                d = np.abs(np.angle(np.exp(1j * (x - mech.inputs[:, None]))))
            else:
                d = np.abs(x - mech.inputs[:, None]) / mech.scale
            assert np.all(d.min(axis=1) < 1e-7), (name, seed, d.min(axis=1))


def test_seeds_agree_to_double_precision(runs, cases):
    """Ten seeds, ten shifts, ten different eliminants P: the same points to 1e-13 of their
    size — accurate far below the fold pair's gap (5e-7·scale at fold ± 1e-12)."""
    for name in FOLDS + NO_REAL:
        scale = cases[name].scale
        ref = np.array([s.w for s in runs[name, 1].run("exact").solutions])
        size = scale + np.max(np.abs(ref), axis=1)
        for seed in SEEDS[1:]:
            w = np.array([s.w for s in runs[name, seed].run("exact").solutions])
            assert w.shape == ref.shape, (name, seed)
            d = np.max(np.abs(w[:, None] - ref[None, :]), axis=2) / size[None, :]
            worst = float(np.max(np.min(d, axis=1)))
            assert worst < 1e-13, (name, seed, worst)


@pytest.fixture(scope="module")
def phcpy_runs(cases):
    names = ["sylvester-svd", "nr-big-short"]
    return dict(zip(names, solve_cases([cases[n] for n in names],
                                       [SolverSpec("phcpy", "phcpy")], seed=1), strict=True))


def test_same_points_as_phcpy_where_it_is_right(runs, cases, phcpy_runs):
    from helpers import same_solution_set

    for name, ref in phcpy_runs.items():
        phc = ref.run("phcpy")
        if phc.status == "unavailable":
            pytest.skip(phc.message)
        for label in LABELS:
            ok, why = same_solution_set([s.w for s in runs[name, 1].run(label).solutions],
                                        [s.w for s in phc.solutions], 1e-6 * cases[name].scale)
            assert ok, f"{name} {label}: {why}"
