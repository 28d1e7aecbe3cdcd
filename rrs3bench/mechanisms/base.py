"""What every mechanism of the 2R1T family shares: three circles and a platform triangle.

Each spherical-joint centre C_i moves on a circle fixed by the inputs — centre B_i, radius r_i, in
the plane through B_i normal to u_i — and the platform fixes |C_i − C_j| (design.md § Architecture
sketch). Solvers, poses and certificates only need the circles; a `Kind` (3-RRS, 3-RPS, 3-PRS)
says how its geometry and inputs make them, how to invert them, and how to draw a limb.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

K = np.array([0.0, 0.0, 1.0])
#: The platform's sides as pairs of limbs: side k joins C_i and C_j for (i, j) = PAIRS[k], the
#: order of platform_sides and of the side equations.
PAIRS = ((0, 1), (1, 2), (2, 0))
#: The number of solutions of the FKP of a generic mechanism of the 2R1T family, every kind
#: (counted in C with the points at infinity): the multihomogeneous Bézout number of the
#: half-angle formulation, three biquadratics in (P¹)³. It bounds the isolated solutions of
#: every mechanism; the paths of the structured homotopies; the degree of the eliminant.
GENERIC_SOLUTIONS = 16
#: The geometry keys every kind has (the rest of its canonical geometry is Mechanism.links).
BASE_GEOMETRY = ("base_points", "joint_axes", "platform_sides")


class UnreachableError(ValueError):
    """Inverse kinematics has no solution for this pose (the message says which limb and why)."""


def limb_frames(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The in-plane basis of each limb plane: e_i = unit(u_i × k), f_i = e_i × u_i (rows)."""
    e = np.cross(axes, K)
    e /= np.linalg.norm(e, axis=1, keepdims=True)
    return e, np.cross(e, axes)


def wrap(x: float) -> float:
    """An angle in (−π, π]."""
    y = (x + np.pi) % (2 * np.pi) - np.pi
    return float(np.pi if y == -np.pi else y)


@dataclass(frozen=True)
class Circles:
    """The three circles C_i moves on: centres B_i, radii r_i, plane normals u_i, and the plane's
    basis (e_i, f_i) of design.md § Conventions."""

    centres: np.ndarray     # (3, 3)
    radii: np.ndarray       # (3,)
    normals: np.ndarray     # (3, 3), unit
    e: np.ndarray           # (3, 3)
    f: np.ndarray           # (3, 3)


@dataclass(frozen=True, eq=False)
class Mechanism:
    """One mechanism of a kind, explicit form: A_i, u_i (unit), platform sides, the kind's own
    link data (`links`, e.g. lower_links/upper_links for 3-RRS) and its three inputs (q in
    radians for 3-RRS, leg lengths d for 3-RPS, slider positions h for 3-PRS)."""

    kind: str
    base_points: np.ndarray      # (3, 3): A1, A2, A3
    joint_axes: np.ndarray       # (3, 3): u1..u3, unit
    platform_sides: np.ndarray   # (3,): s12, s23, s31
    inputs: np.ndarray           # (3,)
    links: dict[str, np.ndarray] = field(default_factory=dict)

    @property
    def kind_object(self) -> Kind:
        from . import kind_named

        return kind_named(self.kind)

    def circles(self) -> Circles:
        """The three circles at this mechanism's inputs."""
        e, f = limb_frames(self.joint_axes)
        k = self.kind_object
        return Circles(k.centres(self), k.radii(self), self.joint_axes, e, f)

    @property
    def scale(self) -> float:
        """The case's length scale: the geometry's largest length (inputs excluded)."""
        a = self.base_points
        base_sides = [np.linalg.norm(a[i] - a[(i + 1) % 3]) for i in range(3)]
        return float(max(*self.kind_object.lengths(self), *self.platform_sides, *base_sides))

    def with_inputs(self, inputs: Any) -> Mechanism:
        """The same geometry at other inputs (sweeps and round trips)."""
        x = np.asarray(inputs, dtype=float).reshape(3)
        return Mechanism(self.kind, self.base_points, self.joint_axes, self.platform_sides, x,
                         self.links)

    def moved(self, centre: np.ndarray, length: float) -> Mechanism:
        """The mechanism in the frame x = (w − centre) / length (rrs3bench.model.conditioning)."""
        k = self.kind_object
        links = {n: (v / length if n in k.length_links else v) for n, v in self.links.items()}
        x = self.inputs / length if k.inputs_are_lengths else self.inputs
        return Mechanism(self.kind, (self.base_points - centre) / length, self.joint_axes,
                         self.platform_sides / length, x, links)

    def _link(self, name: str) -> np.ndarray:
        if name not in self.links:
            raise AttributeError(f"a {self.kind} mechanism has no {name}")
        return self.links[name]

    # 3-RRS names, kept for the parts that only make sense for it (campaign fields, tables)
    @property
    def lower_links(self) -> np.ndarray:
        return self._link("lower_links")

    @property
    def upper_links(self) -> np.ndarray:
        return self._link("upper_links")

    @property
    def q_rad(self) -> np.ndarray:
        if self.kind != "3-RRS":
            raise AttributeError(f"a {self.kind} mechanism has no input angles q")
        return self.inputs


#: An exact number constructor (float -> Fraction, flint fmpq or SymPy Rational).
Exact = Callable[[float], Any]


class Kind(ABC):
    """One mechanism kind: how geometry and inputs make the circles, and the way back."""

    name: str                          # "3-RRS"
    input_symbol: str                  # "q", "d", "h": the inputs' name in tables and `ik`
    input_meaning: str                 # one line for reports: what an input is
    inputs_are_lengths: bool           # scaled with the geometry by the conditioning frame
    length_links: tuple[str, ...] = ()  # the `links` that are lengths
    geometry_keys: tuple[str, ...] = ()    # explicit form
    shorthand_keys: tuple[str, ...] = ()   # symmetric shorthand
    input_keys: tuple[str, ...] = ()
    #: The `[inputs]` key of the canonical form ("q_rad", "d", "h").
    canonical_input: str = ""
    #: Branches of inverse kinematics per limb (2 for an elbow or a slider, 1 for a leg length).
    branches: int = 1

    @property
    def link_keys(self) -> tuple[str, ...]:
        """The canonical geometry keys held in Mechanism.links (all but A_i, u_i, the sides)."""
        return tuple(k for k in self.geometry_keys if k not in BASE_GEOMETRY)

    # ------------------------------------------------------------------ case files
    @abstractmethod
    def parse(self, v, geometry: dict[str, Any], inputs: dict[str, Any]) -> Mechanism:
        """Validate `[geometry]` and `[inputs]` (the rrs3bench.model.validate.Validator given
        names the fields)."""

    @abstractmethod
    def canonical(self, mech: Mechanism) -> tuple[dict[str, Any], dict[str, Any]]:
        """The explicit `[geometry]` and `[inputs]` tables of the canonical JSON form."""

    def from_canonical(self, geometry: dict[str, Any], inputs: dict[str, Any]) -> Mechanism:
        """The Mechanism of canonical data that was validated before (campaign points), without
        validating it again: the inverse of `canonical`."""
        def arr(key: str) -> np.ndarray:
            return np.array(geometry[key], dtype=float)

        return Mechanism(self.name, arr("base_points"), arr("joint_axes"), arr("platform_sides"),
                         np.array(inputs[self.canonical_input], dtype=float).reshape(3),
                         {k: arr(k) for k in self.link_keys})

    # ------------------------------------------------------------------ circles
    @abstractmethod
    def centres(self, mech: Mechanism) -> np.ndarray:
        """B_1..B_3, (3, 3)."""

    @abstractmethod
    def radii(self, mech: Mechanism) -> np.ndarray:
        """r_1..r_3."""

    @abstractmethod
    def exact_centre(self, mech: Mechanism, i: int, q: Exact, e: tuple, f: tuple,
                     trig: Callable[[float], tuple] | None = None) -> tuple:
        """B_i in exact arithmetic: q turns a float into the exact number it equals; e, f are the
        limb-plane basis in the same field. Only + and * are used, so any exact field works, and
        so do balls: `trig(x)` gives (cos x, sin x) there (default: the rounded doubles, made
        exact by q)."""

    def plane_point(self, mech: Mechanism, i: int, q: Exact) -> tuple:
        """A point of limb i's plane (the plane through the joint B_i normal to u_i), exactly:
        A_i where B_i − A_i lies in the plane by construction (3-RRS, 3-RPS)."""
        return tuple(q(float(x)) for x in mech.base_points[i])

    def plane_points(self, mech: Mechanism) -> np.ndarray:
        """The points of `plane_point` in double precision, (3, 3)."""
        return np.asarray(mech.base_points, dtype=float)

    def batch_plane_points(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """`plane_points` of n mechanisms from their A_i and circle centres B_i (n, 3, 3)."""
        return a

    def batch_circles(self, a: np.ndarray, u: np.ndarray, e: np.ndarray, f: np.ndarray,
                      links: dict[str, np.ndarray], inputs: np.ndarray
                      ) -> tuple[np.ndarray, np.ndarray]:
        """Centres B_i (n, 3, 3) and radii r_i (n, 3) of n mechanisms at once (campaigns): A_i,
        u_i and the limb frames e_i, f_i (n, 3, 3), the `links` arrays (leading axis n), the
        inputs (n, 3). This fallback loops over `centres` and `radii`; the kinds override it
        with the same arithmetic vectorised."""
        b = np.empty(a.shape)
        r = np.empty(inputs.shape)
        for k in range(a.shape[0]):
            m = Mechanism(self.name, a[k], u[k], np.zeros(3), inputs[k],
                          {n: v[k] for n, v in links.items()})
            b[k], r[k] = self.centres(m), self.radii(m)
        return b, r

    def exact_radius(self, mech: Mechanism, i: int, q: Exact):
        return q(float(self.radii(mech)[i]))

    @abstractmethod
    def lengths(self, mech: Mechanism) -> list[float]:
        """The geometry's own lengths (for the length scale, inputs excluded)."""

    @abstractmethod
    def reach(self, mech: Mechanism) -> np.ndarray:
        """Per limb, a bound on |C_i − A_i| (the newton-homotopy's start box)."""

    # ------------------------------------------------------------------ the way back
    @abstractmethod
    def inverse_kinematics(self, mech: Mechanism, c: np.ndarray, tol: float) -> np.ndarray:
        """Inputs that place C_i at the rows of c: (3, branches). Raises UnreachableError.
        The platform sides are checked by the caller."""

    def input_columns(self, x: float) -> list[tuple[str, float]]:
        """One input value as `ik` prints it: (unit, value) pairs."""
        return [("length", float(x))]

    def check_plane(self, mech: Mechanism, c: np.ndarray, i: int, tol: float) -> np.ndarray:
        """C_i − A_i, after checking that C_i lies in limb i's plane (through the joint)."""
        d = c[i] - mech.base_points[i]
        off = float((c[i] - self.plane_points(mech)[i]) @ mech.joint_axes[i])
        if abs(off) > tol * mech.scale:
            raise UnreachableError(f"C{i + 1} is {off:.3g} off limb {i + 1}'s plane")
        return d

    # ------------------------------------------------------------------ reports and figures
    @abstractmethod
    def parameter_rows(self, mech: Mechanism, unit: str, num: Callable) -> list[list[str]]:
        """Table 1's rows after A_i and u_i: the kind's links and inputs."""

    #: The leg equations in the report's LaTeX `aligned` block (two columns, no line end).
    leg_latex: str = ""
    #: The name of the circle's centre B_i in drawings ("B" an elbow, "P" a slider); None when
    #: B_i is A_i itself (a limb is drawn A_i–B_i–C_i).
    mid_symbol: str | None = "B"

    @abstractmethod
    def random(self, rng: np.random.Generator, symmetric: bool) -> Mechanism:
        """A seeded random mechanism of this kind (generic: 16 complex solutions)."""
