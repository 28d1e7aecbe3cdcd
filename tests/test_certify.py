"""Certified roots (rrs3bench.check.certify) on real phcpy runs and on exactly known points."""

from __future__ import annotations

import numpy as np
import pytest
from xval_runs import independent_runs

from rrs3bench.check.certify import IntervalSystem, certify_start, pair_starts
from rrs3bench.check.verdict import match
from rrs3bench.mechanisms.kinematics import platform_points
from rrs3bench.model.case import case_of
from rrs3bench.model.conditioning import Frame


def _roots(result):
    case = case_of(result)
    frame = Frame.of(case)
    isys = IntervalSystem(frame.exact_system())
    pts = [s.w for s in result.runs[0].solutions]
    return case, frame, isys, pts, [certify_start(isys, frame.to_local(p)) for p in pts]


def _disjoint(roots) -> bool:
    return all(not all(u.overlaps(v) for u, v in zip(a.box, b.box, strict=True))
               for i, a in enumerate(roots) for b in roots[i + 1:])


def test_t2_all_sixteen_certified_real_and_distinct(phcpy_shipped):
    case, frame, _, pts, roots = _roots(phcpy_shipped["t2"])
    assert len(pts) == 16 and all(r is not None for r in roots)
    assert all(r.real for r in roots)             # T2: all 16 real (design notes)
    assert _disjoint(roots)
    for p, r in zip(pts, roots, strict=True):     # phcpy's point lies next to its root
        assert np.max(np.abs(frame.to_world(r.x) - p)) <= 1e-10 * case.scale


def test_default_six_certified_real_ten_certified_nonreal(phcpy_shipped):
    _, _, _, pts, roots = _roots(phcpy_shipped["default"])
    assert len(pts) == 16 and all(r is not None for r in roots)
    assert sum(r.real for r in roots) == 6        # 6 real (design notes, Test data)
    assert sum(r.nonreal for r in roots) == 10
    assert not any(r.real and r.nonreal for r in roots)
    assert _disjoint(roots)


def test_perturbed_point_does_not_match_its_root(phcpy_shipped):
    """Newton from a point 1e-4·scale off still reaches the root, but the point itself matches
    no certified root: a certificate is about the root, a match about the reported point."""
    case, frame, isys, pts, roots = _roots(phcpy_shipped["t2"])
    world = [frame.to_world(r.x) for r in roots]
    bad = pts[3] + 1e-4 * case.scale * np.array([1, -1, 1, 0, 0, 1, -1, 0, 1])
    again = certify_start(isys, frame.to_local(bad))
    assert again is not None and np.max(np.abs(again.x - roots[3].x)) < 1e-12
    assert match([bad], world, case.scale) == [None]
    assert match([pts[3]], world, case.scale) == [3]


def test_t3_known_level_pose_certified_and_found_by_phcpy(shipped, phcpy_shipped):
    """T3: the level pose with centre (0, 0, 80) is a solution (design notes); its exact
    coordinates are certified real, and phcpy's nearest solution matches that root."""
    case = shipped["t3"]
    frame = Frame.of(case)
    w = platform_points(case.mechanism, np.array([0.0, 0.0, 80.0]), np.eye(3)).astype(complex)
    isys = IntervalSystem(frame.exact_system())
    r = certify_start(isys, frame.to_local(w))
    assert r is not None and r.real
    assert np.max(np.abs(frame.to_world(r.x) - w)) <= 1e-12 * case.scale
    sols = [s.w for s in phcpy_shipped["t3"].runs[0].solutions]
    assert match(sols, [frame.to_world(r.x)], case.scale).count(0) == 1


def test_fold_pair_resolved_from_its_midpoint(shipped):
    """fold-p12: two complex roots 5.2e-7·scale apart. From their (real) midpoint the local
    quadratic model gives both, and both certify as non-real conjugates."""
    from rrs3bench.model.case import load_case

    case = load_case("fold-p12")
    frame = Frame.of(case)
    isys = IntervalSystem(frame.exact_system())
    from rrs3bench.solve.runner import SolverSpec, solve_case
    res = solve_case(case, [SolverSpec("sylvester", "sylvester")], seed=1)
    mids = [s.w for s in res.runs[0].solutions
            if s.condition is not None and s.condition > 1e5]
    found = []
    for m in mids:
        for s in pair_starts(isys, frame.to_local(m)):
            r = certify_start(isys, s)
            if r is not None:
                found.append(r)
    assert found, "no certified root from the pair model"
    assert any(r.nonreal for r in found)


@pytest.mark.slow
def test_generic_system_noon3_certified():
    """noon-3 (21 solutions): a generic [system] case with a decimal coefficient (1.1)."""
    res = independent_runs()["noon-3"]
    case, _, _, pts, roots = _roots(res)
    assert len(pts) == 21 and all(r is not None for r in roots) and _disjoint(roots)
    n_real = sum(r.real for r in roots)
    assert n_real == sum(s.real for s in res.runs[0].solutions)
    assert n_real + sum(r.nonreal for r in roots) == 21


def test_non_finite_point_is_not_certified(phcpy_shipped):
    case = case_of(phcpy_shipped["t2"])
    isys = IntervalSystem(Frame.of(case).exact_system())
    assert certify_start(isys, np.full(9, np.nan, dtype=complex)) is None
