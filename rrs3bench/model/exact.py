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
