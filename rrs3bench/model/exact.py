"""The case's exact system: the one object a certificate is about.

A verdict proves something about the case's system as the case states it (design.md §
Architecture sketch). Every float of the case is an exact rational; what is not rational — cos q_i
and sin q_i, the normalisation of a limb frame — is enclosed in a ball (python-flint arb/acb) at
the precision asked for, never rounded. The system is written in the case's local frame
(rrs3bench.model.conditioning): w = centre + length · x with an exact rational centre and a
power-of-two length, each equation divided by length^degree — an exact change of variables, so a
box that holds a root in x holds a root of the case in w, in whatever frame the case is written.

Mechanism equations (design.md § Conventions), per limb i with circle centre B_i (the elbow of a
3-RRS, A_i for a 3-RPS, the slider P_i of a 3-PRS), radius r_i, unit axis û_i = u_i / |u_i|:
- limb plane: (C_i − B_i) · u_i = 0 — the plane through the joint, normal to the axis;
- leg: |C_i − B_i|² − r_i² = 0;
- sides: |C_i − C_j|² − s_ij² = 0.
For a 3-RRS, B_i − A_i lies in the plane, so the plane equation is written through A_i (exact
rationals); for the other kinds B_i is rational too.

Generic systems: the SymPy equations' exact coefficients, in the identity frame.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np

from ..mechanisms.base import PAIRS as SIDES

Exps = tuple[int, ...]


def fmpq_of(x: float | int | Fraction):
    """A float (or int, Fraction) as the python-flint fmpq it equals exactly."""
    from flint import fmpq

    if isinstance(x, Fraction):
        return fmpq(x.numerator, x.denominator)
    n, d = float(x).as_integer_ratio() if not isinstance(x, int) else (x, 1)
    return fmpq(n, d)


@dataclass(eq=False)
class ExactSystem:
    """A square polynomial system with exact (rational) or enclosed (ball) coefficients.

    `exponents[k]` are the monomials of equation k; `coefficients(prec)` gives their acb values
    at `prec` bits (exact rationals as exact balls, transcendental ones as enclosures);
    `approx` the same in complex double precision (Newton starts, condition numbers).
    """

    name: str
    variables: tuple[str, ...]
    exponents: tuple[tuple[Exps, ...], ...]
    build: Callable[[int], list[list[Any]]] = field(repr=False)
    real_coefficients: bool = True
    source: Any = field(default=None, repr=False)   # the SymPy PolynomialSystem, if any
    description: str = ""
    _cache: dict[int, list[list[Any]]] = field(default_factory=dict, repr=False)

    @property
    def n(self) -> int:
        return len(self.variables)

    @property
    def degrees(self) -> tuple[int, ...]:
        return tuple(max((sum(e) for e in row), default=0) for row in self.exponents)

    def coefficients(self, prec: int) -> list[list[Any]]:
        """acb coefficients at `prec` bits, in the order of `exponents` (cached)."""
        if prec not in self._cache:
            from flint import ctx

            old = ctx.prec
            ctx.prec = prec
            try:
                self._cache[prec] = self.build(prec)
            finally:
                ctx.prec = old
        return self._cache[prec]

    @property
    def approx(self) -> list[list[complex]]:
        if -1 not in self._cache:
            self._cache[-1] = [[complex(c.mid()) for c in row] for row in self.coefficients(128)]
        return self._cache[-1]


# ----------------------------------------------------------------------------- generic

def from_polynomial_system(system) -> ExactSystem:
    """A SymPy PolynomialSystem with rational (or float, taken exactly) coefficients."""
    import sympy as sp

    syms = system.symbols
    exps: list[tuple[Exps, ...]] = []
    values: list[list[tuple[Any, Any]]] = []
    real = True
    for e in system.equations:
        poly = sp.Poly(e, *syms)
        row_e, row_v = [], []
        for ex, c in poly.terms():
            re, im = (sp.Rational(str(x)) if isinstance(x, sp.Float) else sp.Rational(x)
                      for x in c.as_real_imag())
            row_e.append(tuple(int(k) for k in ex))
            row_v.append((Fraction(int(re.p), int(re.q)), Fraction(int(im.p), int(im.q))))
            real = real and im == 0
        exps.append(tuple(row_e))
        values.append(row_v)

    def build(prec: int) -> list[list[Any]]:
        from flint import acb

        return [[acb(fmpq_of(re), fmpq_of(im)) if im else acb(fmpq_of(re)) for re, im in row]
                for row in values]

    return ExactSystem(system.name, system.variables, tuple(exps), build, real, system,
                       "the case's equations with their exact rational coefficients")


# ----------------------------------------------------------------------------- mechanisms

def _unit(v: Sequence) -> list:
    n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
    return [x / n for x in v]


def _cross(a: Sequence, b: Sequence) -> list:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def ball_frames(axes: np.ndarray) -> tuple[list, list]:
    """Limb frames e_i = unit(û_i × k), f_i = e_i × û_i as arb vectors (current precision)."""
    from flint import arb

    es, fs = [], []
    for u in axes:
        uh = _unit([arb(fmpq_of(float(x))) for x in u])
        e = _unit([uh[1], -uh[0], arb(0)])
        es.append(e)
        fs.append(_cross(e, uh))
    return es, fs


def _ball_trig(x: float) -> tuple:
    from flint import arb

    a = arb(fmpq_of(float(x)))
    return a.cos(), a.sin()


VARIABLES = tuple(f"w{k}" for k in range(1, 10))


def ball_centres(mech) -> list[list]:
    """B_1..B_3, the centres of the case's circles, as arb triples at the current precision
    (python-flint's ctx.prec): the data taken exactly, cos q_i, sin q_i and the frames in balls."""
    from flint import arb

    e, f = ball_frames(mech.joint_axes)
    kind = mech.kind_object
    return [list(kind.exact_centre(mech, i, lambda x: arb(fmpq_of(x)), e[i], f[i], _ball_trig))
            for i in range(3)]


def mechanism_exact(mech, centre: np.ndarray, length: float, name: str = "mechanism"
                    ) -> ExactSystem:
    """The nine closure equations of a mechanism in local coordinates x, w = centre +
    length · x (centre: three floats taken exactly; length: a power of two)."""
    kind = mech.kind_object
    n = 9

    def unit_exp(*idx: int) -> Exps:
        out = [0] * n
        for k in idx:
            out[k] += 1
        return tuple(out)

    exps: list[tuple[Exps, ...]] = []
    for i in range(3):                                        # limb planes
        exps.append(tuple(unit_exp(3 * i + k) for k in range(3)) + (unit_exp(),))
    for i in range(3):                                        # legs
        exps.append(tuple(unit_exp(3 * i + k, 3 * i + k) for k in range(3))
                    + tuple(unit_exp(3 * i + k) for k in range(3)) + (unit_exp(),))
    for i, j in SIDES:                                        # sides
        row = []
        for k in range(3):
            row += [unit_exp(3 * i + k, 3 * i + k), unit_exp(3 * j + k, 3 * j + k),
                    unit_exp(3 * i + k, 3 * j + k)]
        exps.append(tuple(row) + (unit_exp(),))

    c0 = [fmpq_of(float(x)) for x in centre]
    inv = fmpq_of(1.0 / length)            # a power of two: exact
    if float(inv) * length != 1.0:
        raise ValueError(f"frame length {length} is not a power of two")

    def build(prec: int) -> list[list[Any]]:
        from flint import acb, arb

        centres = ball_centres(mech)
        rows: list[list[Any]] = []
        planes = [kind.plane_point(mech, i, fmpq_of) for i in range(3)]
        for i in range(3):
            u = [fmpq_of(float(x)) for x in mech.joint_axes[i]]
            p = [(planes[i][k] - c0[k]) * inv for k in range(3)]
            const = -(u[0] * p[0] + u[1] * p[1] + u[2] * p[2])
            rows.append([acb(x) for x in u] + [acb(const)])
        for i in range(3):
            bl = [(centres[i][k] - arb(c0[k])) * arb(inv) for k in range(3)]
            r = kind.exact_radius(mech, i, fmpq_of) * inv
            const = bl[0] * bl[0] + bl[1] * bl[1] + bl[2] * bl[2] - arb(r * r)
            rows.append([acb(1)] * 3 + [acb(-2 * x) for x in bl] + [acb(const)])
        for k, _ in enumerate(SIDES):
            s = fmpq_of(float(mech.platform_sides[k])) * inv
            rows.append([acb(1), acb(1), acb(-2)] * 3 + [acb(-(s * s))])
        return rows

    return ExactSystem(name, VARIABLES, tuple(exps), build, True, None,
                       "the case's closure equations: its floats as exact rationals, cos q_i, "
                       "sin q_i and the limb frames' normalisation in ball arithmetic, in the "
                       "local frame by an exact change of variables")


# ----------------------------------------------------------------------------- half-angle form

#: Rational shifts s_i = tan(α_i/2) of the half-angle variables (fixed: the formulation is a
#: change of coordinates on each circle, and only t = ±i, which no shift moves, matters here).
HALF_ANGLE_SHIFTS = (Fraction(1, 3), Fraction(-2, 5), Fraction(3, 7))
#: (1 + t², 1 − t², 2t) in the monomial basis (1, t, t²): rows of T.
_T = ((1, 0, 1), (1, 0, -1), (0, 2, 0))
T_VARIABLES = ("t1", "t2", "t3")


def _dot(x: Sequence, y: Sequence):
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


@dataclass(eq=False)
class HalfAngleExact:
    """A mechanism's forward problem on its three circles, in ball arithmetic.

    Limb i's spherical joint moves on the circle C_i = B_i + cos φ_i a_i + sin φ_i b_i, where
    a_i = r_i (cos α_i e_i + sin α_i f_i), b_i = r_i (−sin α_i e_i + cos α_i f_i) (B_i, r_i, e_i,
    f_i as in `mechanism_exact`, α_i = 2 atan HALF_ANGLE_SHIFTS[i]), and t_i = tan(φ_i/2). Each
    side equation |C_i − C_j|² = s_ij², multiplied by (1 + t_i²)(1 + t_j²), is a polynomial of
    bidegree (2, 2) (the design's elimination path): three equations in (P¹)³, whose
    multihomogeneous Bézout number is 16. A root with every 1 + t_i² ≠ 0 is a finite solution of
    the nine closure equations (and back: the map is a bijection on finite points that keeps
    multiplicities); 1 + t_i² = 0 is a point at infinity of circle i. Local frame as in
    `mechanism_exact` (w = centre + length · x). The coefficients are those of
    rrs3bench.mechanisms.halfangle (the solvers' floats), here in balls."""

    system: ExactSystem
    circles: Callable[[int], list[tuple[list, list, list]]] = field(repr=False)
    approx: list[tuple[np.ndarray, np.ndarray, np.ndarray]] = field(repr=False)
    radii: list = field(default_factory=list, repr=False)   # r_i, local, exact (fmpq)

    def to_local(self, t: Sequence, prec: int) -> list:
        """The nine local coordinates x of the point t (acb balls at `prec` bits)."""
        from flint import ctx

        old = ctx.prec
        ctx.prec = prec
        try:
            out = []
            for ti, (b, a, bb) in zip(t, self.circles(prec), strict=True):
                den = 1 + ti * ti
                c, s = (1 - ti * ti) / den, 2 * ti / den
                out += [b[k] + c * a[k] + s * bb[k] for k in range(3)]
            return out
        finally:
            ctx.prec = old

    def from_local(self, x: np.ndarray) -> np.ndarray | None:
        """t of a local point x (complex doubles, a Newton start), None if not finite."""
        x = np.asarray(x, dtype=complex).reshape(3, 3)
        t = np.empty(3, dtype=complex)
        for i, (b, a, bb) in enumerate(self.approx):
            r2 = float(np.dot(a.real, a.real))
            v = x[i] - b
            c, s = np.dot(v, a) / r2, np.dot(v, bb) / r2
            t[i] = s / (1 + c) if abs(1 + c) >= abs(1 - c) else (1 - c) / s if s else np.inf
        return t if np.all(np.isfinite(t)) else None


def halfangle_exact(mech, centre: np.ndarray, length: float, name: str = "mechanism"
                    ) -> HalfAngleExact:
    """The half-angle system of a mechanism (HalfAngleExact) in its local frame."""
    kind = mech.kind_object
    c0 = [fmpq_of(float(x)) for x in centre]
    inv = fmpq_of(1.0 / length)
    if float(inv) * length != 1.0:
        raise ValueError(f"frame length {length} is not a power of two")
    radii = [kind.exact_radius(mech, i, fmpq_of) * inv for i in range(3)]
    sides = [fmpq_of(float(s)) * inv for s in mech.platform_sides]
    shifts = [fmpq_of(s) for s in HALF_ANGLE_SHIFTS]
    cache: dict[int, list] = {}

    def circles(prec: int) -> list[tuple[list, list, list]]:
        """(B_i, a_i, b_i) per limb as arb triples at `prec` bits (cached)."""
        from flint import arb, ctx

        if prec not in cache:
            old = ctx.prec
            ctx.prec = prec
            try:
                bs = ball_centres(mech)
                es, fs = ball_frames(mech.joint_axes)
                out = []
                for i in range(3):
                    s = shifts[i]
                    ca, sa = (1 - s * s) / (1 + s * s), 2 * s / (1 + s * s)
                    b = [(bs[i][k] - arb(c0[k])) * arb(inv) for k in range(3)]
                    a = [radii[i] * (ca * es[i][k] + sa * fs[i][k]) for k in range(3)]
                    bb = [radii[i] * (-sa * es[i][k] + ca * fs[i][k]) for k in range(3)]
                    out.append((b, a, bb))
                cache[prec] = out
            finally:
                ctx.prec = old
        return cache[prec]

    exps: list[tuple[Exps, ...]] = []
    for i, j in SIDES:
        row = []
        for p in range(3):
            for q in range(3):
                e = [0, 0, 0]
                e[i] += p
                e[j] += q
                row.append(tuple(e))
        exps.append(tuple(row))

    def build(prec: int) -> list[list[Any]]:
        from flint import acb

        cs = circles(prec)
        rows = []
        for k, (i, j) in enumerate(SIDES):
            bi, ai, bbi = cs[i]
            bj, aj, bbj = cs[j]
            d = [bi[m] - bj[m] for m in range(3)]
            kk = _dot(d, d) + radii[i] * radii[i] + radii[j] * radii[j] - sides[k] * sides[k]
            m = [[kk, -2 * _dot(d, aj), -2 * _dot(d, bbj)],
                 [2 * _dot(d, ai), -2 * _dot(ai, aj), -2 * _dot(ai, bbj)],
                 [2 * _dot(d, bbi), -2 * _dot(bbi, aj), -2 * _dot(bbi, bbj)]]
            row = []
            for p in range(3):
                for q in range(3):
                    row.append(acb(sum((_T[u][p] * m[u][v] * _T[v][q]
                                        for u in range(3) for v in range(3)), 0 * kk)))
            rows.append(row)
        return rows

    system = ExactSystem(f"{name} (half-angle)", T_VARIABLES, tuple(exps), build, True, None,
                         "the case's three side equations on its circles in half-angle "
                         "variables, bidegree (2, 2), coefficients in ball arithmetic")
    mid = [tuple(np.array([float(v.mid()) for v in vec]) for vec in limb)
           for limb in circles(128)]
    return HalfAngleExact(system, circles, mid, radii)
