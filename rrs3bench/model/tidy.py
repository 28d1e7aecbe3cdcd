"""The numbers of an exported system as a reader expects them: exact rationals where the case has
them, the double each float coefficient stands for (printed shortest, `repr`), integers as
integers, and no round-off terms.

A mechanism's equations are built in exact rationals from the case's floats (so that terms which
cancel exactly vanish) and each coefficient is then rounded once to the nearest double. A term that
is zero in exact geometry but not in the case's doubles (A_2·u_2 = R(−cos φ sin φ + sin φ cos φ)
gives 1.1e-17) is round-off of the input itself: a float coefficient whose term, weighted by
scale^degree, is below CHOP times the equation's largest term is dropped. Exact rationals (a
generic system's `x/3`) are never dropped.
"""

from __future__ import annotations

from fractions import Fraction

import sympy as sp

from .case import Case
from .problem import PolynomialSystem, build_system

CHOP = 1e-15


def _double(c: sp.Rational) -> sp.Expr:
    x = float(Fraction(int(c.p), int(c.q)))        # correctly rounded
    return sp.Integer(int(x)) if x.is_integer() else sp.Float(x)


def _part(c: sp.Expr, from_floats: bool) -> tuple[sp.Expr, bool]:
    """A real coefficient made tidy, and whether it stands for a float."""
    if c.is_Float or (from_floats and c.is_Rational and c.q != 1):
        return (_double(sp.Rational(c)) if c.is_Rational else _double(sp.Rational(float(c))),
                True)
    return c, False


def tidy_equation(expr: sp.Expr, symbols: tuple[sp.Symbol, ...], scale: float,
                  from_floats: bool) -> sp.Expr:
    """One equation with tidy coefficients (see the module's note). `from_floats`: its rationals
    stand for the case's floats (a mechanism), so they become doubles."""
    poly = sp.Poly(expr, *symbols)
    terms = []
    for monom, c in poly.terms():
        if c.is_real is False or (c.is_number and sp.im(c) != 0):   # complex: each part
            re, im = (_part(x, from_floats) for x in c.as_real_imag())
            c, float_origin = re[0] + sp.I * im[0], re[1] or im[1]
        else:
            c, float_origin = _part(c, from_floats)
        terms.append((monom, c, float_origin))
    weight = [abs(complex(c)) * scale ** sum(m) for m, c, _ in terms]
    top = max(weight, default=0.0)
    out = sp.Integer(0)
    for (monom, c, float_origin), wgt in zip(terms, weight, strict=True):
        if float_origin and wgt < CHOP * top:
            continue
        out += c * sp.Mul(*(s ** k for s, k in zip(symbols, monom, strict=True)))
    return out


def tidy_system(case: Case, reduced: bool = False) -> PolynomialSystem:
    """The case's system (optionally the six reduced quadratics) with tidy coefficients."""
    exact = build_system(case, reduced=reduced, exact=True)
    eqs = tuple(tidy_equation(e, exact.symbols, exact.scale, case.is_mechanism)
                for e in exact.equations)
    return PolynomialSystem(exact.name, exact.symbols, eqs, exact.scale, exact.kind, exact.lift)


def eliminated(case: Case) -> list[str]:
    """The variables `--reduced` eliminates (solved from the three linear equations)."""
    full = build_system(case).variables
    kept = set(build_system(case, reduced=True, exact=True).variables)
    return [v for v in full if v not in kept]
