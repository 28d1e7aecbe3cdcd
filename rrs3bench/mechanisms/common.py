"""Case-file pieces every kind shares: the symmetric base and platform shorthand, the platform
sides, unit joint axes (never parallel to k), a rail direction per limb, one input vector."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .base import K

SYMMETRIC_BASE_KEYS = ("base_circumradius", "base_side", "platform_side",
                       "platform_circumradius", "leg_azimuths_deg")


def _snap(x: np.ndarray) -> np.ndarray:
    """Round-off of cos/sin at multiples of 90° (6e-17 for cos 90°) set to exact 0."""
    return np.where(np.abs(x) < 1e-15, 0.0, x)


def shorthand_base(v, g: dict[str, Any]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A_i on a circle at the leg azimuths (default 90°, 210°, 330°), tangential axes u_i, an
    equilateral platform: (A, u, sides) of the symmetric shorthand."""

    def one_of(a: str, b: str) -> tuple[str, float]:
        if a in g and b in g:
            raise v.fail(f"geometry.{b}", f"give only one of {a} and {b}")
        if a not in g and b not in g:
            raise v.fail(f"geometry.{a}", f"missing key (or give {b})")
        key = a if a in g else b
        return key, v.number(g[key], f"geometry.{key}", positive=True)

    kb, rb = one_of("base_circumradius", "base_side")
    kp, sp_ = one_of("platform_side", "platform_circumradius")
    radius = rb if kb == "base_circumradius" else rb / math.sqrt(3.0)
    side = sp_ if kp == "platform_side" else sp_ * math.sqrt(3.0)
    phis = v.vector(g.get("leg_azimuths_deg", [90.0, 210.0, 330.0]), "geometry.leg_azimuths_deg",
                    3)
    ph = np.deg2rad(phis)
    cos, sin = _snap(np.cos(ph)), _snap(np.sin(ph))
    a = np.stack([radius * cos, radius * sin, np.zeros(3)], axis=1)
    u = np.stack([-sin, cos, np.zeros(3)], axis=1)
    return a, u, np.full(3, side)


def base_geometry(v, g: dict[str, Any], explicit_keys: tuple[str, ...],
                  shorthand_keys: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A_i, unit u_i and the platform sides, from the explicit keys or the symmetric shorthand
    (never both), with the checks every kind makes (axes, triangle inequality)."""
    explicit = [k for k in g if k in explicit_keys]
    symmetric = [k for k in g if k in shorthand_keys]
    if explicit and symmetric:
        raise v.fail(f"geometry.{symmetric[0]}", "symmetric shorthand mixed with the explicit "
                                                 f"form (geometry.{explicit[0]})")
    if symmetric:
        a, u, s = shorthand_base(v, g)
    else:
        a = v.matrix3(v.require(g, "base_points", "geometry"), "geometry.base_points")
        u = v.matrix3(v.require(g, "joint_axes", "geometry"), "geometry.joint_axes")
        s = parse_sides(v, g)
    u = normalised_axes(v, u)
    check_triangle(v, s)
    return a, u, s


def parse_sides(v, g: dict[str, Any]) -> np.ndarray:
    return v.vector(v.require(g, "platform_sides", "geometry"), "geometry.platform_sides", 3, True)


def normalised_axes(v, u: np.ndarray, key: str = "joint_axes") -> np.ndarray:
    """Unit axes; an axis of zero length or parallel to k (a level limb plane) is an error."""
    u = np.array(u, dtype=float)
    for i in range(3):
        n = np.linalg.norm(u[i])
        fld = f"geometry.{key}[{i}]"
        if n == 0 or not np.isfinite(n):
            raise v.fail(fld, "axis has zero length")
        u[i] = u[i] / n
        if key == "joint_axes" and np.linalg.norm(np.cross(u[i], K)) < 1e-9:
            raise v.fail(fld, "axis is parallel to k = (0, 0, 1); the limb plane would be level")
    return u


def check_triangle(v, s: np.ndarray) -> None:
    for x, y, z in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        if s[x] >= s[y] + s[z]:
            raise v.fail("geometry.platform_sides",
                         f"sides {s.tolist()} break the triangle inequality "
                         f"(side {x + 1} >= sum of the other two)")


def per_limb(v, g: dict[str, Any], many: str, one: str, positive: bool) -> np.ndarray:
    """A per-limb length given explicitly (`links = [..]`) or once for all (`link = x`)."""
    if many in g and one in g:
        raise v.fail(f"geometry.{one}", f"give only one of {many} and {one}")
    if one in g:
        return np.full(3, v.number(g[one], f"geometry.{one}", positive=positive))
    return v.vector(v.require(g, many, "geometry"), f"geometry.{many}", 3, positive)


def inputs_hint(kind, key: str | None = None) -> str:
    """What an unknown key of [inputs] is told: the keys this kind takes and what they mean,
    and, when `key` is another kind's input, which kind that is."""
    from . import KINDS

    takes = " or ".join(kind.input_keys)
    text = f"a {kind.name} case takes {takes} in [inputs] ({kind.input_meaning})"
    other = [k.name for k in KINDS.values() if k.name != kind.name and key in k.input_keys]
    if other:
        text += f"; {key} is an input of {other[0]} (kind = \"{other[0]}\")"
    return text


def one_input(v, inputs: dict[str, Any], key: str, positive: bool, kind=None) -> np.ndarray:
    """The kind's single input vector `[inputs] key = [x1, x2, x3]`."""
    bad = next((k for k in inputs if k != key), None)
    if bad is not None:
        v.known_keys(inputs, (key,), "inputs",
                     hint=inputs_hint(kind, bad) if kind is not None else None)
    return v.vector(v.require(inputs, key, "inputs"), f"inputs.{key}", 3, positive)


def random_sides(rng: np.random.Generator, small_r: float) -> np.ndarray:
    """Three platform sides near an equilateral triangle of circumradius small_r."""
    while True:
        sides = small_r * np.sqrt(3.0) * rng.uniform(0.75, 1.25, 3)
        if all(sides[i] < sides[(i + 1) % 3] + sides[(i + 2) % 3] - 0.05 * sides.max()
               for i in range(3)):
            return sides


def tangential_base(radius: float, phi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A_i on a level circle at azimuths phi and their tangential axes u_i (random cases)."""
    base = np.stack([radius * np.cos(phi), radius * np.sin(phi), np.zeros(3)], axis=1)
    axes = np.stack([-np.sin(phi), np.cos(phi), np.zeros(3)], axis=1)
    return base, axes
