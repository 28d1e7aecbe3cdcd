"""The hand-written `homotopy` on the stress cases (cases/stress/), seeds 1–10, against the truth
in each case's [expected] block: no real pose (nr-short, l2tiny), half-angle roots at infinity
(qhalfpi), parallel and nearly parallel limb planes, and inputs within 1e-12..1e-9 rad of a fold
where two real solutions merge. One worker runs all 110 jobs (the runner's batch API, a seed
per job)."""

from __future__ import annotations

from pathlib import Path

import mpmath
import numpy as np
import pytest
import sympy as sp

from rrs3bench.mechanisms.kinematics import inverse_kinematics
from rrs3bench.model.case import load_case
from rrs3bench.model.problem import build_system
from rrs3bench.solve.isolate import Job, run_batch

STRESS = Path(__file__).resolve().parent.parent / "cases" / "stress"
FOLDS = ("fold-p12", "fold-m12", "fold-p3e11", "fold-m3e11", "fold-p9", "fold-m1e10")
NAMES = ("nr-short", "l2tiny", "qhalfpi", "parallel", "nearpar3") + FOLDS
SEEDS = range(1, 11)
PATHS = 16


@pytest.fixture(scope="module")
def cases():
    return {n: load_case(str(STRESS / f"{n}.toml")) for n in NAMES}


@pytest.fixture(scope="module")
def runs(cases):
    """{seed: {name: Run}}: every case with every seed, in one worker."""
    keys = [(seed, n) for seed in SEEDS for n in NAMES]
    jobs = [Job.of(cases[n], "homotopy", {}, seed) for seed, n in keys]
    done = run_batch("homotopy", jobs)
    out: dict[int, dict] = {seed: {} for seed in SEEDS}
    for (seed, n), run in zip(keys, done, strict=True):
        assert run.seed == seed
        out[seed][n] = run
    return out


def _problems(case, run) -> list[str]:
    """What is wrong with one run, compared with the case's truth."""
    want, real = case.expected["solutions"], case.expected["real"]
    bad = []
    if run.status != "ok" or run.message:
        return [f"status {run.status}: {run.message}"]
    p = run.paths
    if (p["success"], p["at_infinity"], p["failed"]) != (want, PATHS - want, 0):
        bad.append(f"paths {p}, want {want} finite and {PATHS - want} at infinity")
    if run.info["roots"] != want or run.info["real_roots"] != real:
        bad.append(f"{run.info['roots']} roots ({run.info['real_roots']} real), "
                   f"want {want} ({real})")
    if run.duplicates or len(run.solutions) != want:     # the core keeps certified pairs apart
        bad.append(f"{len(run.solutions)} solutions, {run.duplicates} duplicates")
    if len(run.real) != real:
        bad.append(f"{len(run.real)} real solutions, want {real}")
    for s in run.solutions:
        size = 1.0 + np.max(np.abs(s.w)) / case.scale
        if s.residual is None or s.residual / size ** 2 > 1e-13:
            bad.append(f"residual {s.residual} at |w| = {size:.1e}·scale")
        if s.real:     # independent check: inverse kinematics gives back the case's inputs
            q = inverse_kinematics(case.mechanism, s.w.real)
            err = np.abs(np.angle(np.exp(1j * (q - case.mechanism.q_rad[:, None]))))
            if err.min(axis=1).max() > 1e-6:
                bad.append(f"inverse kinematics of a real solution misses the inputs by "
                           f"{err.min(axis=1).max():.1e} rad")
    return bad


@pytest.mark.slow
@pytest.mark.parametrize("name", NAMES)
def test_stress_truth_seeds_1_to_10(cases, runs, name):
    failures = [f"seed {seed}: {why}" for seed in SEEDS
                for why in _problems(cases[name], runs[seed][name])]
    assert not failures, "\n".join(failures)


@pytest.mark.slow
def test_at_infinity_reasons(runs):
    """The half-angle roots t = ±i (qhalfpi) and the parallel planes' points at infinity are
    reported as such, with the reason."""
    for name, n in (("qhalfpi", 6), ("parallel", 4)):
        recs = [p for p in runs[1][name].info["paths"] if p["code"] == "at_infinity"]
        assert len(recs) == n, name
        assert all("t = ±i" in p["reason"] for p in recs), recs


def _own_system(case):
    """The case's closure equations in SymPy with symbolic coefficients: its floats as
    rationals, cos q_i, sin q_i and the frames' square roots left symbolic (mpmath evaluates
    them at the working precision) — the system a certificate is about, built here without the
    toolkit's own exact-system code."""
    m = case.mechanism
    w = sp.symbols("w1:10")
    eqs = []
    frames = []
    for i in range(3):
        u = sp.Matrix([sp.Rational(float(x)) for x in m.joint_axes[i]])
        u = u / sp.sqrt(u.dot(u))
        e = u.cross(sp.Matrix([0, 0, 1]))
        e = e / sp.sqrt(e.dot(e))
        frames.append((u, e, e.cross(u)))
    for i in range(3):
        a = sp.Matrix([sp.Rational(float(x)) for x in m.base_points[i]])
        eqs.append((sp.Matrix(w[3 * i:3 * i + 3]) - a).dot(
            sp.Matrix([sp.Rational(float(x)) for x in m.joint_axes[i]])))
    for i in range(3):
        u, e, f = frames[i]
        a = sp.Matrix([sp.Rational(float(x)) for x in m.base_points[i]])
        q = sp.Rational(float(m.inputs[i]))
        b = a + sp.Rational(float(m.lower_links[i])) * (sp.cos(q) * e + sp.sin(q) * f)
        d = sp.Matrix(w[3 * i:3 * i + 3]) - b
        eqs.append(d.dot(d) - sp.Rational(float(m.upper_links[i])) ** 2)
    for k, (i, j) in enumerate(((0, 1), (1, 2), (2, 0))):
        d = sp.Matrix(w[3 * i:3 * i + 3]) - sp.Matrix(w[3 * j:3 * j + 3])
        eqs.append(d.dot(d) - sp.Rational(float(m.platform_sides[k])) ** 2)

    class System:
        symbols, equations = w, eqs
    return System


def _mp_root(system, w: np.ndarray) -> np.ndarray:
    """An independent 40-digit Newton (mpmath.findroot on the case's exact equations)."""
    f = sp.lambdify(system.symbols, list(system.equations), "mpmath")
    jac = sp.lambdify(system.symbols, sp.Matrix(system.equations).jacobian(system.symbols),
                      "mpmath")
    with mpmath.workdps(40):
        r = mpmath.findroot(lambda *x: f(*x), [mpmath.mpc(complex(v)) for v in w],
                            J=lambda *x: jac(*x), tol=mpmath.mpf(10) ** -60, maxsteps=50)
        return np.array([complex(v) for v in r])


def test_fold_pairs_accurate_to_double():
    """Both roots of the close pair come back, each within a few ulps of the root that an
    independent 40-digit Newton reaches from it, and the two are different roots."""
    from solvers.homotopy import HomotopySolver

    for name in FOLDS:
        case = load_case(str(STRESS / f"{name}.toml"))
        system = _own_system(case)
        out = HomotopySolver().solve(build_system(case), case, {}, 1)
        w = np.array([s.w for s in out.solutions])
        d = np.abs(w[:, None] - w[None]).max(-1)
        np.fill_diagonal(d, np.inf)
        i, j = np.unravel_index(np.argmin(d), d.shape)
        assert 4e-7 * case.scale < d[i, j] < 3e-5 * case.scale, (name, d[i, j] / case.scale)
        ri, rj = _mp_root(system, w[i]), _mp_root(system, w[j])
        for a, r in ((w[i], ri), (w[j], rj)):
            assert np.max(np.abs(a - r)) <= 4e-16 * np.max(np.abs(r)), name
        assert np.max(np.abs(ri - rj)) > 1e-7 * case.scale, name
