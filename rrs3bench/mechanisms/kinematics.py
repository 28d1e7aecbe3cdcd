"""Kinematics shared by every mechanism kind: limb frames, circle centres B_i, inverse kinematics
(per kind, rrs3bench.mechanisms), pose of a solution.

Conventions (design.md § Conventions): e_i = unit(u_i × k), f_i = e_i × u_i; pose Rot =
[x_p y_p z_p] with y_p = unit(C1 − C), z_p = unit((C2 − C1) × (C3 − C1)), x_p = y_p × z_p,
angles Rot = Rz(yaw)·Ry(pitch)·Rx(roll).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import Mechanism, UnreachableError  # noqa: F401 (UnreachableError: re-exported)
from .base import limb_frames as frames


def limb_frames(mech: Mechanism) -> tuple[np.ndarray, np.ndarray]:
    """The in-plane basis (e_i, f_i) of each limb, as two (3, 3) arrays of rows."""
    return frames(mech.joint_axes)


def elbow_points(mech: Mechanism, inputs: np.ndarray | None = None) -> np.ndarray:
    """B_1..B_3, the centres of the circles C_1..C_3 move on (the elbows of a 3-RRS), at the
    case's inputs or the given ones."""
    m = mech if inputs is None else mech.with_inputs(inputs)
    return m.kind_object.centres(m)


def points_of(w: np.ndarray) -> np.ndarray:
    """w1..w9 (real) as the (3, 3) rows C1, C2, C3."""
    return np.asarray(w, dtype=float).reshape(3, 3)


def inverse_kinematics(mech: Mechanism, w: np.ndarray, tol: float = 1e-7) -> np.ndarray:
    """Inputs that place C1..C3 at w: (3, branches) — both elbow branches of a 3-RRS limb (q in
    radians), both slider positions of a 3-PRS limb, the leg length of a 3-RPS limb.

    Raises UnreachableError when a C_i is off its limb plane, out of the limb's reach, or the
    points do not form the case's platform (tolerances relative to the length scale).
    """
    c = points_of(w)
    scale = mech.scale
    sides = [np.linalg.norm(c[0] - c[1]), np.linalg.norm(c[1] - c[2]), np.linalg.norm(c[2] - c[0])]
    for k, (got, want) in enumerate(zip(sides, mech.platform_sides, strict=True)):
        if abs(got - want) > tol * scale:
            pair = ("C1-C2", "C2-C3", "C3-C1")[k]
            raise UnreachableError(f"|{pair}| = {got:.9g} but the platform side is {want:.9g}")
    return mech.kind_object.inverse_kinematics(mech, c, tol)


@dataclass(frozen=True)
class Pose:
    centre: np.ndarray     # (3,)
    rotation: np.ndarray   # (3, 3), columns x_p, y_p, z_p
    roll: float            # degrees
    pitch: float
    yaw: float

    def to_json(self) -> dict:
        return {"centre": self.centre.tolist(), "roll": self.roll, "pitch": self.pitch,
                "yaw": self.yaw, "rotation": self.rotation.tolist()}


def pose_of(w: np.ndarray) -> Pose:
    """Centre, rotation and roll/pitch/yaw (degrees) of the platform through C1, C2, C3."""
    c = points_of(w)
    centre = c.mean(axis=0)
    y = c[0] - centre
    y /= np.linalg.norm(y)
    z = np.cross(c[1] - c[0], c[2] - c[0])
    z /= np.linalg.norm(z)
    x = np.cross(y, z)
    rot = np.column_stack([x, y, z])
    roll, pitch, yaw = rpy_of(rot)
    return Pose(centre, rot, roll, pitch, yaw)


def rpy_of(rot: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) in degrees with rot = Rz(yaw)·Ry(pitch)·Rx(roll)."""
    pitch = -np.arcsin(np.clip(rot[2, 0], -1.0, 1.0))
    roll = np.arctan2(rot[2, 1], rot[2, 2])
    yaw = np.arctan2(rot[1, 0], rot[0, 0])
    return float(np.degrees(roll)), float(np.degrees(pitch)), float(np.degrees(yaw))


def rotation_rpy(roll_deg: float, pitch_deg: float, yaw_deg: float) -> np.ndarray:
    """Rz(yaw)·Ry(pitch)·Rx(roll) from angles in degrees."""
    r, p, y = np.radians([roll_deg, pitch_deg, yaw_deg])
    rx = np.array([[1, 0, 0], [0, np.cos(r), -np.sin(r)], [0, np.sin(r), np.cos(r)]])
    ry = np.array([[np.cos(p), 0, np.sin(p)], [0, 1, 0], [-np.sin(p), 0, np.cos(p)]])
    rz = np.array([[np.cos(y), -np.sin(y), 0], [np.sin(y), np.cos(y), 0], [0, 0, 1]])
    return rz @ ry @ rx


def platform_local_points(sides: np.ndarray) -> np.ndarray:
    """C1..C3 in the platform frame (rows): centroid at the origin, C1 on +y, normal +z."""
    s12, s23, s31 = (float(x) for x in sides)
    p1 = np.array([0.0, 0.0])
    p2 = np.array([s12, 0.0])
    x3 = (s12 ** 2 + s31 ** 2 - s23 ** 2) / (2 * s12)
    p3 = np.array([x3, np.sqrt(max(s31 ** 2 - x3 ** 2, 0.0))])
    pts = np.stack([p1, p2, p3])
    pts -= pts.mean(axis=0)
    ang = np.pi / 2 - np.arctan2(pts[0, 1], pts[0, 0])     # turn C1 onto +y
    rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    pts = pts @ rot.T
    return np.column_stack([pts, np.zeros(3)])


def platform_points(mech: Mechanism, centre: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """w1..w9 of the platform placed at a pose (centre, rotation matrix)."""
    local = platform_local_points(mech.platform_sides)
    return (np.asarray(centre, dtype=float) + local @ np.asarray(rotation).T).reshape(9)
