"""Krawczyk certification (rrs3bench.certify) on real phcpy runs and on exactly known points."""

from __future__ import annotations

import numpy as np
import pytest
from xval_runs import independent_runs

from rrs3bench.certify import MAX_RADIUS, IntervalSystem, certify_point, certify_points
from rrs3bench.compare import case_of
from rrs3bench.geometry import platform_points
from rrs3bench.problem import build_system


def _certs(result):
    case = case_of(result)
    pts = [s.w for s in result.runs[0].solutions]
    return case, pts, *certify_points(build_system(case, exact=True), pts, case.scale)


def test_t2_all_sixteen_certified_real_and_distinct(phcpy_shipped):
    case, pts, certs, overlaps = _certs(phcpy_shipped["t2"])
    assert len(pts) == 16
    assert all(c.certified for c in certs), [c.message for c in certs if not c.certified]
    assert all(c.real for c in certs)             # T2: all 16 real (design notes)
    assert overlaps == []                         # pairwise disjoint boxes: 16 distinct roots
    for p, c in zip(pts, certs, strict=True):     # each box holds the reported point
        assert np.max(np.abs(p - c.centre)) <= c.radius
        assert c.radius <= MAX_RADIUS * case.scale


def test_default_six_certified_real_ten_certified_nonreal(phcpy_shipped):
    _, pts, certs, overlaps = _certs(phcpy_shipped["default"])
    assert len(pts) == 16 and all(c.certified for c in certs)
    assert sum(c.real for c in certs) == 6        # 6 real (design notes, Test data)
    assert sum(c.nonreal for c in certs) == 10
    assert not any(c.real and c.nonreal for c in certs)
    assert overlaps == []


@pytest.mark.parametrize("shift", [1e-6, 1e-4])
def test_perturbed_point_is_not_certified(phcpy_shipped, shift):
    result = phcpy_shipped["t2"]
    case = case_of(result)
    isys = IntervalSystem(build_system(case, exact=True))
    w = result.runs[0].solutions[3].w
    assert certify_point(isys, w, case.scale).certified
    bad = w + shift * case.scale * np.array([1, -1, 1, 0, 0, 1, -1, 0, 1])
    c = certify_point(isys, bad, case.scale)
    assert not c.certified
    assert "failed" in c.message


def test_t3_known_level_pose_certified_and_found_by_phcpy(shipped, phcpy_shipped):
    """T3: the level pose with centre (0, 0, 80) is a solution (design notes); its exact
    coordinates are certified real, and phcpy's nearest solution lies in the certified box."""
    case = shipped["t3"]
    w = platform_points(case.mechanism, np.array([0.0, 0.0, 80.0]), np.eye(3)).astype(complex)
    isys = IntervalSystem(build_system(case, exact=True))
    c = certify_point(isys, w, case.scale)
    assert c.certified and c.real
    sols = [s.w for s in phcpy_shipped["t3"].runs[0].solutions]
    near = min(sols, key=lambda s: float(np.max(np.abs(s - w))))
    assert float(np.max(np.abs(near - c.centre))) <= c.radius
    _, _, certs, overlaps = _certs(phcpy_shipped["t3"])
    assert all(x.certified and x.real for x in certs) and overlaps == []


def test_generic_system_noon3_certified():
    """noon-3 (21 solutions): a generic [system] case with a decimal coefficient (1.1)."""
    res = independent_runs()["noon-3"]
    case, pts, certs, overlaps = _certs(res)
    assert len(pts) == 21
    assert all(c.certified for c in certs) and overlaps == []
    n_real = sum(c.real for c in certs)
    assert n_real == sum(s.real for s in res.runs[0].solutions)
    assert n_real + sum(c.nonreal for c in certs) == 21


def test_non_finite_point_is_not_certified(phcpy_shipped):
    case = case_of(phcpy_shipped["t2"])
    isys = IntervalSystem(build_system(case, exact=True))
    w = np.full(9, np.nan, dtype=complex)
    assert not certify_point(isys, w, case.scale).certified
