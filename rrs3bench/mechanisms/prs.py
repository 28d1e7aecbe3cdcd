"""3-PRS: an actuated slider at position h_i along a rail r̂_i (default vertical) from A_i, a
passive revolute joint on the slider with axis u_i ⊥ r̂_i, a link of length l_i to the spherical
joint C_i. The circle of C_i is centred on the slider P_i = B_i = A_i + h_i r̂_i, radius l_i;
inverse kinematics has two slider positions per limb."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .base import Kind, Mechanism, UnreachableError
from .common import (
    SYMMETRIC_BASE_KEYS,
    base_geometry,
    normalised_axes,
    one_input,
    per_limb,
    random_sides,
    tangential_base,
)

#: |u_i · r̂_i| above this: the joint axis is not perpendicular to its rail.
PERPENDICULAR_TOL = 1e-9


def prs(base_points, rail_directions, joint_axes, links, platform_sides, h) -> Mechanism:
    return Mechanism("3-PRS", np.asarray(base_points, float), np.asarray(joint_axes, float),
                     np.asarray(platform_sides, float), np.asarray(h, float).reshape(3),
                     {"rail_directions": np.asarray(rail_directions, float),
                      "links": np.asarray(links, float)})


class PRS(Kind):
    name = "3-PRS"
    input_symbol = "h"
    input_meaning = "the input h_i places the slider at P_i = A_i + h_i r̂_i"
    inputs_are_lengths = True
    length_links = ("links",)
    geometry_keys = ("base_points", "rail_directions", "joint_axes", "links", "platform_sides")
    shorthand_keys = SYMMETRIC_BASE_KEYS + ("link", "rail_direction")
    input_keys = ("h",)
    canonical_input = "h"
    branches = 2
    leg_latex = (
        r"\lVert C_i - P_i\rVert^2 &= l_i^2, & P_i &= A_i + h_i\, \hat r_i")
    mid_symbol = "P"

    def parse(self, v, g: dict[str, Any], inputs: dict[str, Any]) -> Mechanism:
        v.known_keys(g, self.geometry_keys + self.shorthand_keys, "geometry")
        a, u, s = base_geometry(v, g, ("base_points", "joint_axes", "platform_sides"),
                                SYMMETRIC_BASE_KEYS)
        if "rail_directions" in g and "rail_direction" in g:
            raise v.fail("geometry.rail_direction", "give only one of rail_directions and "
                                                    "rail_direction")
        if "rail_directions" in g:
            rails = v.matrix3(g["rail_directions"], "geometry.rail_directions")
            key = "rail_directions"
        else:
            one = v.vector(g.get("rail_direction", [0.0, 0.0, 1.0]), "geometry.rail_direction", 3)
            rails, key = np.tile(one, (3, 1)), "rail_direction"
        rails = normalised_axes(v, rails, key)
        links = per_limb(v, g, "links", "link", positive=True)
        for i in range(3):
            dot = float(u[i] @ rails[i])
            if abs(dot) > PERPENDICULAR_TOL:
                raise v.fail(f"geometry.joint_axes[{i}]",
                             f"must be perpendicular to its rail (u·r̂ = {dot:.3g})")
        return prs(a, rails, u, links, s, one_input(v, inputs, "h", positive=False, kind=self))

    def canonical(self, mech: Mechanism) -> tuple[dict[str, Any], dict[str, Any]]:
        return ({"base_points": mech.base_points.tolist(),
                 "rail_directions": mech.links["rail_directions"].tolist(),
                 "joint_axes": mech.joint_axes.tolist(),
                 "links": mech.links["links"].tolist(),
                 "platform_sides": mech.platform_sides.tolist()},
                {"h": mech.inputs.tolist()})

    def centres(self, mech: Mechanism) -> np.ndarray:
        return mech.base_points + mech.inputs[:, None] * mech.links["rail_directions"]

    def radii(self, mech: Mechanism) -> np.ndarray:
        return mech.links["links"]

    def batch_circles(self, a, u, e, f, links, inputs):
        return a + inputs[..., None] * links["rail_directions"], links["links"]

    def exact_centre(self, mech: Mechanism, i: int, q, e: tuple, f: tuple,
                     trig=None) -> tuple:
        h = q(float(mech.inputs[i]))
        r = mech.links["rail_directions"][i]
        return tuple(q(float(mech.base_points[i, k])) + h * q(float(r[k])) for k in range(3))

    def plane_point(self, mech: Mechanism, i: int, q) -> tuple:
        """The slider P_i: the joint's plane passes through it, not through A_i (the rail is
        perpendicular to u_i only to the loader's tolerance)."""
        return self.exact_centre(mech, i, q, (), ())

    def plane_points(self, mech: Mechanism) -> np.ndarray:
        return self.centres(mech)

    def batch_plane_points(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return b

    def lengths(self, mech: Mechanism) -> list[float]:
        return list(mech.links["links"])

    def reach(self, mech: Mechanism) -> np.ndarray:
        return np.abs(mech.inputs) + mech.links["links"]

    def inverse_kinematics(self, mech: Mechanism, c: np.ndarray, tol: float) -> np.ndarray:
        out = np.empty((3, 2))
        for i in range(3):
            d = self.check_plane(mech, c, i, tol)
            rail = mech.links["rail_directions"][i]
            link = float(mech.links["links"][i])
            p = float(d @ rail)
            disc = p * p - float(d @ d) + link * link
            if disc < -tol * mech.scale ** 2:
                raise UnreachableError(
                    f"C{i + 1} is out of limb {i + 1}'s reach: {np.sqrt(float(d @ d) - p * p):.6g}"
                    f" from rail {i + 1}, link {link:.6g}")
            root = np.sqrt(max(disc, 0.0))
            out[i] = [p + root, p - root]
        return out

    def parameter_rows(self, mech: Mechanism, unit: str, num: Callable) -> list[list[str]]:
        def vec(x: np.ndarray) -> str:
            return "(" + ", ".join(num(y, 8) for y in x) + ")"

        return [
            ["rail direction r̂_i (unit)", "r_i", *[vec(x) for x in mech.links["rail_directions"]],
             "–"],
            ["link |P_iC_i|", "l_i", *[num(x, 10) for x in mech.links["links"]], unit],
            ["platform sides s12, s23, s31", "s_ij", *[num(x, 10) for x in mech.platform_sides],
             unit],
            ["slider position", "h_i", *[num(x, 10) for x in mech.inputs], unit],
        ]

    def random(self, rng: np.random.Generator, symmetric: bool) -> Mechanism:
        big_r = rng.uniform(0.5, 1.5)
        small_r = big_r * rng.uniform(0.3, 1.0)
        phi = np.radians([90.0, 210.0, 330.0])
        link = big_r * rng.uniform(0.6, 1.5)
        links, sides = np.full(3, link), np.full(3, small_r * np.sqrt(3.0))
        if not symmetric:
            phi = phi + np.radians(rng.uniform(-15, 15, 3))
            links = link * rng.uniform(0.8, 1.2, 3)
            sides = random_sides(rng, small_r)
        base, axes = tangential_base(big_r, phi)
        rails = np.tile([0.0, 0.0, 1.0], (3, 1))
        h = big_r * rng.uniform(0.2, 1.5, 3)
        return prs(base, rails, axes, links, sides, h)
