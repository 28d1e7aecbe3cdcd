"""The shipped cases through the real phcpy: counts, closure residuals, T3's generating pose."""

from __future__ import annotations

import numpy as np

from rrs3bench.mechanisms.kinematics import platform_points
from rrs3bench.model.problem import build_system


def _residual(case, sol) -> float:
    system = build_system(case)
    return float(np.max(np.abs(system.residual(sol.w)))) / case.scale ** 2


def test_t2_sixteen_real(shipped, phcpy_shipped):
    run = phcpy_shipped["t2"].runs[0]
    assert run.status == "ok", run.message
    assert len(run.solutions) == 16 and len(run.real) == 16
    assert all(_residual(shipped["t2"], s) < 1e-9 for s in run.solutions)


def test_t3_sixteen_real_with_its_pose(shipped, phcpy_shipped):
    case = shipped["t3"]
    run = phcpy_shipped["t3"].runs[0]
    assert run.status == "ok", run.message
    assert len(run.solutions) == 16 and len(run.real) == 16
    assert all(_residual(case, s) < 1e-9 for s in run.solutions)
    pose = platform_points(case.mechanism, [0.0, 0.0, 80.0], np.eye(3))
    nearest = min(float(np.max(np.abs(s.w.real - pose))) for s in run.solutions)
    assert nearest < 1e-8 * case.scale


def test_default_sixteen_six_real(shipped, phcpy_shipped):
    run = phcpy_shipped["default"].runs[0]
    assert run.status == "ok", run.message
    assert (len(run.solutions), len(run.real)) == (16, 6)
    assert all(_residual(shipped["default"], s) < 1e-9 for s in run.solutions)
    for s in run.real:
        assert s.pose is not None and len(s.pose["centre"]) == 3
    assert all(s.pose is None for s in run.solutions if not s.real)
    assert run.seed == 1 and run.paths["success"] == 16
    assert run.version and "2.4.86" in run.version
