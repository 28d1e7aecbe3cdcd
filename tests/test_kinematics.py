"""Kinematics: the symmetric shorthand, limb frames, poses, and round trips through inverse
kinematics and the FKP (with the real phcpy)."""

from __future__ import annotations

import numpy as np
import pytest

from rrs3bench.mechanisms.kinematics import (
    UnreachableError,
    elbow_points,
    inverse_kinematics,
    limb_frames,
    platform_points,
    pose_of,
    rotation_rpy,
)
from rrs3bench.model.case import case_from_data, load_case
from rrs3bench.model.randomcase import random_cases
from rrs3bench.solve.runner import SolverSpec, solve_cases


def _angle_gap(a: float, b: float) -> float:
    return abs((a - b + np.pi) % (2 * np.pi) - np.pi)


def test_symmetric_shorthand_expands_to_the_explicit_form():
    case = load_case("default")
    m = case.mechanism
    r = 0.6 / np.sqrt(3)
    assert np.allclose(m.base_points[0], [0, r, 0])
    assert np.allclose(m.joint_axes[0], [-1, 0, 0])
    assert np.allclose(m.platform_sides, 0.3) and np.allclose(m.q_rad, np.radians([60, 75, 50]))
    e, f = limb_frames(m)
    for i in range(3):
        assert e[i] @ m.base_points[i] > 0            # outward
        assert np.allclose(f[i], [0, 0, 1])           # f = k for horizontal axes
    # the same case written out explicitly loads to the same mechanism
    again = case_from_data(case.data, "<explicit>")
    assert np.allclose(again.mechanism.base_points, m.base_points)
    assert np.allclose(again.mechanism.q_rad, m.q_rad)
    # q = 0 puts B_i straight out along e_i
    b = elbow_points(m, np.zeros(3))
    assert np.allclose(b, m.base_points + 0.25 * e)


def test_level_pose_is_identity_and_rpy_round_trip():
    case = load_case("t3")
    w = platform_points(case.mechanism, [0, 0, 80], np.eye(3))
    pose = pose_of(w)
    assert np.allclose(pose.rotation, np.eye(3), atol=1e-12)
    assert np.allclose(pose.centre, [0, 0, 80])
    rot = rotation_rpy(10.0, -20.0, 30.0)
    w2 = platform_points(case.mechanism, [1, 2, 3], rot)
    p2 = pose_of(w2)
    assert np.allclose([p2.roll, p2.pitch, p2.yaw], [10, -20, 30])
    assert np.allclose(p2.centre, [1, 2, 3])


def test_t3_pose_gives_its_inputs():
    case = load_case("t3")
    w = platform_points(case.mechanism, [0, 0, 80], np.eye(3))
    q = inverse_kinematics(case.mechanism, w)
    for i in range(3):
        assert min(_angle_gap(q[i, k], np.pi - np.arcsin(0.25)) for k in range(2)) < 1e-12
        assert min(_angle_gap(q[i, k], np.arcsin(0.25)) for k in range(2)) < 1e-12


def test_unreachable_pose_is_a_clear_error():
    case = load_case("t3")
    with pytest.raises(UnreachableError, match="out of limb 1's reach"):
        inverse_kinematics(case.mechanism, platform_points(case.mechanism, [0, 0, 500],
                                                           np.eye(3)))
    w = platform_points(case.mechanism, [0, 0, 80], np.eye(3))
    w[0] += 3.0                              # C1 pushed off limb 1's plane
    with pytest.raises(UnreachableError, match="platform side|off limb 1's plane"):
        inverse_kinematics(case.mechanism, w)


@pytest.fixture(scope="module")
def random_fkp():
    """phcpy on 12 seeded random geometries."""
    cases = random_cases(12, seed=11)
    return cases, solve_cases(cases, [SolverSpec("phcpy", "phcpy")])


@pytest.mark.slow
def test_fkp_solutions_give_back_their_inputs(random_fkp):
    """Each real FKP solution, through inverse kinematics, has the case's q on one branch."""
    cases, results = random_fkp
    checked = 0
    for case, rf in zip(cases, results, strict=True):
        for s in rf.runs[0].real:
            q = inverse_kinematics(case.mechanism, s.w.real)
            for i in range(3):
                assert min(_angle_gap(q[i, k], case.mechanism.q_rad[i]) for k in range(2)) < 1e-7
            checked += 1
    assert checked >= 12


@pytest.mark.slow
def test_pose_to_inverse_kinematics_to_fkp_contains_the_pose(random_fkp):
    """A real pose, rebuilt from its centre and rotation, then its inputs on the other elbow
    branch, then the FKP at those inputs: the pose is among the solutions."""
    cases, results = random_fkp
    made = []
    poses = []
    for case, rf in zip(cases, results, strict=True):
        if not rf.runs[0].real:
            continue
        s = rf.runs[0].real[0]
        pose = pose_of(s.w.real)
        w = platform_points(case.mechanism, pose.centre, pose.rotation)
        assert np.allclose(w, s.w.real, atol=1e-9 * case.scale)
        q = inverse_kinematics(case.mechanism, w)
        other = [q[i, 1] if _angle_gap(q[i, 0], case.mechanism.q_rad[i]) < 1e-7 else q[i, 0]
                 for i in range(3)]
        data = dict(case.data, name=case.name + "-other", inputs={"q_rad": other})
        made.append(case_from_data(data, "<round trip>"))
        poses.append(w)
    assert len(made) >= 6
    again = solve_cases(made, [SolverSpec("phcpy", "phcpy")])
    for case, w, rf in zip(made, poses, again, strict=True):
        run = rf.runs[0]
        assert run.status == "ok"
        nearest = min(float(np.max(np.abs(x.w - w))) for x in run.solutions)
        assert nearest < 1e-8 * case.scale, case.name
