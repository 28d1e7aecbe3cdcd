"""The vectorised Krawczyk certificates of campaigns against python-flint's
(rrs3bench.check.verdict, rrs3bench.check.certify): on the default case, T2, T3 and the near-fold
stress cases (close pairs 5e-7·scale apart) every box of ours must hold exactly one of flint's
certified roots, of the same kind (real or non-real), a campaign verdict of verified must agree
with flint's, and a point off its root must not be certified."""

from __future__ import annotations

import numpy as np
import pytest

from rrs3bench.check.batch_certify import certify, disjoint
from rrs3bench.check.point_verdict import point_verdict
from rrs3bench.check.verdict import verdict_of
from rrs3bench.model.batched import geometry_of, jacobian, residual
from rrs3bench.model.case import load_case
from rrs3bench.model.conditioning import Frame
from rrs3bench.model.problem import build_system
from rrs3bench.solve.runner import SolverSpec, solve_cases

NAMES = ["default", "t2", "t3", "cases/stress/fold-p3e11.toml", "cases/stress/fold-m12.toml",
         "cases/stress/fold-p9.toml"]


@pytest.fixture(scope="module")
def solved():
    cases = [load_case(n) for n in NAMES]
    res = solve_cases(cases, [SolverSpec("sylvester", "sylvester")], seed=1, timeout=120)
    return [(c, r.runs[0], np.array([s.w for s in r.runs[0].solutions]))
            for c, r in zip(cases, res, strict=True)]


def test_closure_matches_sympy(solved):
    case, _, w = solved[0]
    g = geometry_of([case.data] * len(w))
    frame = Frame.of(case)          # the campaign's rows work in the case's local frame too
    system = build_system(frame.local_case)
    x = frame.to_local(w)
    assert np.allclose(residual(g, w), system.residual(x), atol=1e-14)   # rounding
    assert np.allclose(jacobian(g, w), system.jacobian(x), atol=1e-13)


def test_agrees_with_flint_and_never_overclaims(solved):
    for case, run, w in solved:
        g = geometry_of([case.data] * len(w))
        mine = certify(g, w)
        flint = verdict_of(case, [run])          # python-flint, 128+ bits (rrs3bench.check.verdict)
        roots = np.array(flint.points)
        c = mine.certified
        for k in np.flatnonzero(c):
            # a box of mine holds one of flint's certified roots, of the same kind
            inside = np.all(np.abs((roots - mine.centre[k]).real) <= mine.radius[k], axis=1) & \
                np.all(np.abs((roots - mine.centre[k]).imag) <= mine.radius[k], axis=1)
            assert inside.sum() == 1, (case.name, k)
            r = flint.roots[int(np.flatnonzero(inside)[0])]
            assert (mine.real[k], mine.nonreal[k]) == (r.real, r.nonreal), (case.name, k)
        dj = disjoint(mine.boxes()[c], mine.radius[c], mine.boxes()[c], mine.radius[c])
        np.fill_diagonal(dj, True)
        assert dj.all(), case.name
        v = point_verdict(mine.boxes()[c], mine.radius[c], mine.real[c], mine.nonreal[c])
        if v.status == "verified":
            assert flint.verified and v.n_real == flint.real == case.expected["real"], case.name
        assert v.n_certified <= flint.solutions
        if case.name in ("default", "t2", "t3"):       # well separated: all certified
            assert v.status == "verified" and v.n_real == case.expected["real"]


def test_points_off_their_root_are_not_certified(solved):
    case, _, w = solved[0]
    g = geometry_of([case.data] * len(w))
    rng = np.random.default_rng(7)
    off = w + 1e-6 * case.scale * rng.standard_normal(w.shape)
    assert not certify(g, off).certified.any()
    # two copies of one root give overlapping boxes: the verdict counts it once
    both = np.concatenate([w, w[:1]])
    gb = geometry_of([case.data] * len(both))
    cb = certify(gb, both)
    v = point_verdict(cb.boxes(), cb.radius, cb.real, cb.nonreal)
    assert v.n_certified == 16 and v.status == "verified"


def test_point_verdicts_match_point_verdict_on_overlapping_boxes():
    """The chunk-wide verdict (sweep for overlapping pairs, greedy merge by rank over all
    points) against point_verdict point by point, on random clusters of overlapping boxes:
    the same statuses, counts and kept boxes in the same order."""
    from rrs3bench.check.point_verdict import point_verdicts

    rng = np.random.default_rng(5)
    for _ in range(60):
        pt, c, r, re, nr = [], [], [], [], []
        for p in range(int(rng.integers(1, 6))):
            centres = rng.normal(size=(int(rng.integers(1, 8)), 18))
            for _ in range(int(rng.integers(0, 40))):
                x = centres[rng.integers(len(centres))] + rng.normal(size=18) * 10 ** rng.uniform(
                    -4, -1)
                is_real = rng.random() < 0.3
                if is_real:
                    x[9:] = 0
                pt.append(7 * p)
                c.append(x)
                r.append(10 ** rng.uniform(-3, -1))
                re.append(is_real)
                nr.append(not is_real and rng.random() < 0.7)
        if not pt:
            continue
        pt, c, r, re, nr = map(np.array, (pt, c, r, re, nr))
        ids = np.r_[np.unique(pt), [999]]               # 999: a point without boxes
        for asked in (ids, rng.permutation(ids)):       # the points asked in any order
            vs = point_verdicts(asked, pt, c, r, re, nr)
            for j, p in enumerate(asked):
                m = pt == p
                one = point_verdict(c[m].reshape(-1, 18), r[m], re[m], nr[m])
                assert (one.status, one.reason, one.n_certified, one.n_real) == (
                    vs.status[j], vs.reason[j], vs.n_certified[j], vs.n_real[j])
                k = vs.point == p
                assert np.array_equal(one.roots, vs.roots[k])
                assert np.array_equal(one.radius, vs.radius[k])
                assert np.array_equal(one.real, vs.real[k])


def test_reduce_rows_is_numpys_reduce_along_the_rows():
    """verdict._reduce_rows (blocks of rows side by side) against op.reduce(x, axis=0), bit for
    bit, NaN included, for heights around the block size."""
    from rrs3bench.check.point_verdict import _reduce_rows

    rng = np.random.default_rng(3)
    for n in (1, 2, 15, 16, 17, 33, 200):
        x = rng.normal(size=(n, 18)) * 10.0 ** rng.integers(-30, 3, size=(n, 18))
        if n > 2:
            x[1, 4] = np.nan
        for op in (np.maximum, np.minimum):
            assert np.array_equal(_reduce_rows(op, x), op.reduce(x, axis=0), equal_nan=True)
