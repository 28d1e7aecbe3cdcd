"""3-RRS: an actuated revolute joint at A_i (input angle q_i), a passive one at the elbow B_i with
the same axis u_i, a spherical joint at C_i. B_i = A_i + l1_i (cos q_i e_i + sin q_i f_i), r_i =
l2_i: the circle of C_i is centred on the elbow."""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

import numpy as np

from .base import Kind, Mechanism, UnreachableError, limb_frames, wrap
from .common import base_geometry, inputs_hint, random_sides

#: A full turn: q_rad beyond it, or q_deg values that all fit in it, look like the wrong unit.
TURN = 2.0 * math.pi


def rrs(base_points, joint_axes, lower_links, upper_links, platform_sides, q_rad) -> Mechanism:
    """A 3-RRS mechanism from its explicit data (arrays as in the case file, q in radians)."""
    return Mechanism("3-RRS", np.asarray(base_points, float), np.asarray(joint_axes, float),
                     np.asarray(platform_sides, float), np.asarray(q_rad, float).reshape(3),
                     {"lower_links": np.asarray(lower_links, float),
                      "upper_links": np.asarray(upper_links, float)})


def _check_angle_unit(v, key: str, q: np.ndarray) -> None:
    """A warning (not an error: the values are valid) when the angles look like the other unit.
    q_rad: some |q_i| > 2π. q_deg: every |q_i| <= 2π, not all whole numbers (whole small
    degrees such as [0, 0, 0] or [1, 2, 3] are plausible; 1.047 degrees rarely is)."""
    mag = np.abs(q)
    if key == "q_rad" and np.any(mag > TURN):
        v.warn("inputs.q_rad", f"{_listed(q)} has values above 2π (6.283): these look like "
                               "degrees; if so, write q_deg (read as radians)")
    elif (key == "q_deg" and np.all(mag <= TURN) and np.any(mag > 0)
          and not np.all(q == np.round(q))):
        v.warn("inputs.q_deg", f"{_listed(q)} all lie within ±2π (6.283) and are not all whole "
                               "numbers: these look like radians; if so, write q_rad (read "
                               "as degrees)")


def _listed(q: np.ndarray) -> str:
    return "[" + ", ".join(f"{x:g}" for x in q) + "]"


class RRS(Kind):
    name = "3-RRS"
    input_symbol = "q"
    input_meaning = "q_i is measured from e_i = unit(u_i × k) towards f_i = e_i × u_i"
    inputs_are_lengths = False
    length_links = ("lower_links", "upper_links")
    geometry_keys = ("base_points", "joint_axes", "lower_links", "upper_links", "platform_sides")
    shorthand_keys = ("base_circumradius", "base_side", "platform_side",
                      "platform_circumradius", "lower_link", "upper_link", "leg_azimuths_deg")
    input_keys = ("q_deg", "q_rad")
    canonical_input = "q_rad"
    branches = 2
    leg_latex = (
        r"\lVert C_i - B_i\rVert^2 &= l_{2,i}^2, & "
        r"B_i &= A_i + l_{1,i}(\cos q_i\, e_i + \sin q_i\, f_i)")
    mid_symbol = "B"

    def parse(self, v, g: dict[str, Any], inputs: dict[str, Any]) -> Mechanism:
        v.known_keys(g, self.geometry_keys + self.shorthand_keys, "geometry")
        a, u, s = base_geometry(v, g, self.geometry_keys, self.shorthand_keys)
        if any(k in g for k in self.shorthand_keys):
            l1 = np.full(3, v.number(v.require(g, "lower_link", "geometry"),
                                     "geometry.lower_link", positive=True))
            l2 = np.full(3, v.number(v.require(g, "upper_link", "geometry"),
                                     "geometry.upper_link", positive=True))
        else:
            l1 = v.vector(v.require(g, "lower_links", "geometry"), "geometry.lower_links", 3,
                          True)
            l2 = v.vector(v.require(g, "upper_links", "geometry"), "geometry.upper_links", 3,
                          True)
        bad = next((k for k in inputs if k not in self.input_keys), None)
        if bad is not None:
            v.known_keys(inputs, self.input_keys, "inputs", hint=inputs_hint(self, bad))
        has = [k for k in self.input_keys if k in inputs]
        if len(has) != 1:
            raise v.fail("inputs", "give exactly one of q_deg or q_rad"
                         + (" (both given)" if has else " (neither given)"))
        q = v.vector(inputs[has[0]], f"inputs.{has[0]}", 3)
        _check_angle_unit(v, has[0], q)
        if has[0] == "q_deg":
            q = np.deg2rad(q)
        return rrs(a, u, l1, l2, s, q)

    def canonical(self, mech: Mechanism) -> tuple[dict[str, Any], dict[str, Any]]:
        return ({"base_points": mech.base_points.tolist(),
                 "joint_axes": mech.joint_axes.tolist(),
                 "lower_links": mech.lower_links.tolist(),
                 "upper_links": mech.upper_links.tolist(),
                 "platform_sides": mech.platform_sides.tolist()},
                {"q_rad": mech.inputs.tolist()})

    def centres(self, mech: Mechanism) -> np.ndarray:
        q = mech.inputs
        e, f = limb_frames(mech.joint_axes)
        return mech.base_points + mech.lower_links[:, None] * (
            np.cos(q)[:, None] * e + np.sin(q)[:, None] * f)

    def radii(self, mech: Mechanism) -> np.ndarray:
        return mech.upper_links

    def batch_circles(self, a, u, e, f, links, inputs):
        q = inputs
        b = a + links["lower_links"][..., None] * (np.cos(q)[..., None] * e
                                                   + np.sin(q)[..., None] * f)
        return b, links["upper_links"]

    def exact_centre(self, mech: Mechanism, i: int, q, e: tuple, f: tuple,
                     trig=None) -> tuple:
        l1 = q(float(mech.lower_links[i]))
        x = float(mech.inputs[i])
        cq, sq = trig(x) if trig is not None else (q(math.cos(x)), q(math.sin(x)))
        return tuple(q(float(mech.base_points[i, k])) + l1 * (cq * e[k] + sq * f[k])
                     for k in range(3))

    def lengths(self, mech: Mechanism) -> list[float]:
        return [*mech.lower_links, *mech.upper_links]

    def reach(self, mech: Mechanism) -> np.ndarray:
        return mech.lower_links + mech.upper_links

    def inverse_kinematics(self, mech: Mechanism, c: np.ndarray, tol: float) -> np.ndarray:
        e, f = limb_frames(mech.joint_axes)
        out = np.empty((3, 2))
        for i in range(3):
            d = self.check_plane(mech, c, i, tol)
            px, py = float(d @ e[i]), float(d @ f[i])
            r = np.hypot(px, py)
            l1, l2 = mech.lower_links[i], mech.upper_links[i]
            if r == 0:
                raise UnreachableError(f"C{i + 1} sits on joint A{i + 1}'s axis")
            cq = (r * r + l1 * l1 - l2 * l2) / (2 * l1 * r)
            if abs(cq) > 1 + tol:
                raise UnreachableError(
                    f"C{i + 1} is out of limb {i + 1}'s reach (distance {r:.6g} from "
                    f"A{i + 1}, links {l1:.6g} and {l2:.6g})")
            phi = np.arctan2(py, px)
            a = np.arccos(np.clip(cq, -1.0, 1.0))
            out[i] = [wrap(phi + a), wrap(phi - a)]
        return out

    def input_columns(self, x: np.ndarray) -> list[tuple[str, float]]:
        return [("deg", float(np.degrees(x))), ("rad", float(x))]

    def parameter_rows(self, mech: Mechanism, unit: str, num: Callable) -> list[list[str]]:
        return [
            ["lower link |A_iB_i|", "l1_i", *[num(x, 10) for x in mech.lower_links], unit],
            ["upper link |B_iC_i|", "l2_i", *[num(x, 10) for x in mech.upper_links], unit],
            ["platform sides s12, s23, s31", "s_ij", *[num(x, 10) for x in mech.platform_sides],
             unit],
            ["input angle q_i", "q_i", *[num(float(np.degrees(x)), 10) for x in mech.inputs],
             "deg"],
            ["input angle q_i", "q_i", *[num(float(x), 12) for x in mech.inputs], "rad"],
        ]

    def random(self, rng: np.random.Generator, symmetric: bool) -> Mechanism:
        big_r = rng.uniform(0.5, 1.5)
        small_r = big_r * rng.uniform(0.3, 1.0)
        l1 = big_r * rng.uniform(0.2, 0.8)
        l2 = big_r * rng.uniform(0.9, 2.0)
        phi = np.radians([90.0, 210.0, 330.0])
        if symmetric:
            base_r = np.full(3, big_r)
            axis_tilt = np.zeros(3)
            axis_turn = np.zeros(3)
            l1s, l2s = np.full(3, l1), np.full(3, l2)
            sides = np.full(3, small_r * np.sqrt(3.0))
        else:
            phi = phi + np.radians(rng.uniform(-15, 15, 3))
            base_r = big_r * rng.uniform(0.85, 1.15, 3)
            axis_tilt = np.radians(rng.uniform(-20, 20, 3))
            axis_turn = np.radians(rng.uniform(-15, 15, 3))
            l1s = l1 * rng.uniform(0.8, 1.2, 3)
            l2s = l2 * rng.uniform(0.8, 1.2, 3)
            sides = random_sides(rng, small_r)
        base = np.stack([base_r * np.cos(phi), base_r * np.sin(phi),
                         np.zeros(3) if symmetric else rng.uniform(-0.05, 0.05, 3) * big_r],
                        axis=1)
        az = phi + axis_turn
        axes = np.stack([-np.sin(az) * np.cos(axis_tilt), np.cos(az) * np.cos(axis_tilt),
                         np.sin(axis_tilt)], axis=1)
        q = rng.uniform(-np.pi, np.pi, 3)
        return rrs(base, axes, l1s, l2s, sides, q)

