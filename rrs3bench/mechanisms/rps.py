"""3-RPS (the tangential 3-RPS; Schadlbauer, Walter and Husty 2014): a passive revolute joint at A_i
with axis u_i, an actuated prismatic leg of length d_i to the spherical joint C_i. The circle of
C_i is centred on A_i itself (B_i = A_i), radius r_i = d_i."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .base import Kind, Mechanism
from .common import (
    SYMMETRIC_BASE_KEYS,
    base_geometry,
    one_input,
    random_sides,
    tangential_base,
)


def rps(base_points, joint_axes, platform_sides, d) -> Mechanism:
    return Mechanism("3-RPS", np.asarray(base_points, float), np.asarray(joint_axes, float),
                     np.asarray(platform_sides, float), np.asarray(d, float).reshape(3))


class RPS(Kind):
    name = "3-RPS"
    input_symbol = "d"
    input_meaning = "the input d_i is the leg length |A_iC_i|"
    inputs_are_lengths = True
    geometry_keys = ("base_points", "joint_axes", "platform_sides")
    shorthand_keys = SYMMETRIC_BASE_KEYS
    input_keys = ("d",)
    canonical_input = "d"
    branches = 1
    leg_latex = (
        r"\lVert C_i - A_i\rVert^2 &= d_i^2, & i &= 1, 2, 3")
    mid_symbol = None

    def parse(self, v, g: dict[str, Any], inputs: dict[str, Any]) -> Mechanism:
        v.known_keys(g, self.geometry_keys + self.shorthand_keys, "geometry")
        a, u, s = base_geometry(v, g, self.geometry_keys, self.shorthand_keys)
        return rps(a, u, s, one_input(v, inputs, "d", positive=True, kind=self))

    def canonical(self, mech: Mechanism) -> tuple[dict[str, Any], dict[str, Any]]:
        return ({"base_points": mech.base_points.tolist(),
                 "joint_axes": mech.joint_axes.tolist(),
                 "platform_sides": mech.platform_sides.tolist()},
                {"d": mech.inputs.tolist()})

    def centres(self, mech: Mechanism) -> np.ndarray:
        return mech.base_points

    def radii(self, mech: Mechanism) -> np.ndarray:
        return mech.inputs

    def batch_circles(self, a, u, e, f, links, inputs):
        return a, inputs

    def exact_centre(self, mech: Mechanism, i: int, q, e: tuple, f: tuple,
                     trig=None) -> tuple:
        return tuple(q(float(x)) for x in mech.base_points[i])

    def lengths(self, mech: Mechanism) -> list[float]:
        return []

    def reach(self, mech: Mechanism) -> np.ndarray:
        return mech.inputs

    def inverse_kinematics(self, mech: Mechanism, c: np.ndarray, tol: float) -> np.ndarray:
        return np.array([[float(np.linalg.norm(self.check_plane(mech, c, i, tol)))]
                         for i in range(3)])

    def parameter_rows(self, mech: Mechanism, unit: str, num: Callable) -> list[list[str]]:
        return [
            ["platform sides s12, s23, s31", "s_ij", *[num(x, 10) for x in mech.platform_sides],
             unit],
            ["leg length |A_iC_i|", "d_i", *[num(x, 10) for x in mech.inputs], unit],
        ]

    def random(self, rng: np.random.Generator, symmetric: bool) -> Mechanism:
        big_r = rng.uniform(0.5, 1.5)
        small_r = big_r * rng.uniform(0.3, 1.0)
        phi = np.radians([90.0, 210.0, 330.0])
        sides = np.full(3, small_r * np.sqrt(3.0))
        if not symmetric:
            phi = phi + np.radians(rng.uniform(-15, 15, 3))
            sides = random_sides(rng, small_r)
        base, axes = tangential_base(big_r, phi)
        d = big_r * rng.uniform(0.8, 2.0, 3)
        return rps(base, axes, sides, d)
