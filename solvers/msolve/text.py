"""msolve's input file, from a system's SymPy equations: integer coefficients only.

msolve (0.10.1) reads rational coefficients, but misreads a denominator written after a variable
(`x/2 - y` comes back with wrong solutions, a 3-RRS file with `*w5/5000000000000000` as no
solution, without a warning) and leaves a repeated monomial or a parenthesised product undefined
(`x^2*(x-1)` is not expanded). So every equation is written expanded, one term per monomial, and
multiplied by the lcm of its coefficients' denominators (then divided by the gcd of the
numerators): integers only. Variables are written x1..xn in the system's order.

Coefficients: SymPy integers and rationals as they are; a Float as the decimal it prints
(`floats="decimal"`: 1.1 is 11/10, what a case file says and what the certifier reads) or as the
exact rational of the double (`floats="binary"`); a complex coefficient is refused (msolve works
over Q).
`digits > 0` rounds every non-integer coefficient to that many significant digits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from fractions import Fraction
from typing import TYPE_CHECKING

import sympy as sp

if TYPE_CHECKING:
    from rrs3bench.model.problem import PolynomialSystem

class ComplexCoefficients(ValueError):
    """The system has a coefficient with a non-zero imaginary part."""


@dataclass
class IntegerSystem:
    """The system as integer polynomials: per equation, (coefficient, exponent tuple) terms."""

    names: tuple[str, ...]                      # x1..xn, as written for msolve
    originals: tuple[str, ...]                  # the system's variable names, same order
    equations: list[list[tuple[int, tuple[int, ...]]]]
    multipliers: list[Fraction]                 # equation k (integer) = multiplier_k × given
    rounded: int = 0                            # coefficients changed by `digits`
    floats: int = 0                             # Float coefficients met
    notes: list[str] = field(default_factory=list)

    @property
    def max_bits(self) -> int:
        return max((abs(c).bit_length() for eq in self.equations for c, _ in eq), default=0)

    def text(self) -> str:
        """msolve's input: variables, characteristic 0, the polynomials comma-separated."""
        polys = [_poly_text(eq, self.names) for eq in self.equations]
        return ",".join(self.names) + "\n0\n" + ",\n".join(polys) + "\n"


def _poly_text(terms: list[tuple[int, tuple[int, ...]]], names: tuple[str, ...]) -> str:
    if not terms:
        return "0"
    out = []
    for c, exps in terms:
        mono = "*".join(n if e == 1 else f"{n}^{e}" for n, e in zip(names, exps, strict=True)
                        if e)
        sign = "-" if c < 0 else "+"
        body = str(abs(c)) if not mono else (mono if abs(c) == 1 else f"{abs(c)}*{mono}")
        out.append(f"{sign}{body}")
    text = "".join(out)
    return text[1:] if text.startswith("+") else text


def _round(q: Fraction, digits: int) -> Fraction:
    """q to `digits` significant decimal digits (exactly: a decimal rational)."""
    if q == 0 or q.denominator == 1:
        return q
    e = math.floor(math.log10(abs(q.numerator)) - math.log10(q.denominator))
    shift = digits - 1 - e
    scaled = q * Fraction(10) ** shift
    return Fraction(round(scaled)) / Fraction(10) ** shift


def _coefficient(c: sp.Expr, floats: str, digits: int, sys_: IntegerSystem) -> Fraction:
    re_, im_ = c.as_real_imag() if not c.is_Rational else (c, sp.Integer(0))
    if im_ != 0:
        raise ComplexCoefficients(f"coefficient {c} is not real")
    if re_.is_Rational:
        q = Fraction(int(re_.p), int(re_.q))
    elif isinstance(re_, sp.Float):
        sys_.floats += 1
        q = (Fraction(str(re_)) if floats == "decimal" else Fraction(float(re_)))
    else:                       # the equation parser admits numbers, + - * / ^ only
        raise ValueError(f"coefficient {c} is neither rational nor a float")
    if digits and q.denominator != 1:
        r = _round(q, digits)
        if r != q:
            sys_.rounded += 1
        q = r
    return q


def integer_system(system: PolynomialSystem, floats: str = "decimal",
                   digits: int = 0) -> IntegerSystem:
    """The system's equations with integer coefficients (see the module doc)."""
    n = system.n
    names = tuple(f"x{k + 1}" for k in range(n))
    out = IntegerSystem(names, system.variables, [], [])
    for expr in system.equations:
        poly = sp.Poly(sp.expand(expr), *system.symbols)
        terms = [(_coefficient(c, floats, digits, out), tuple(int(e) for e in m))
                 for m, c in poly.terms()]
        terms = [(q, m) for q, m in terms if q != 0]
        den = math.lcm(*(q.denominator for q, _ in terms)) if terms else 1
        ints = [(int(q * den), m) for q, m in terms]
        g = math.gcd(*(c for c, _ in ints)) if ints else 1
        g = g or 1
        out.equations.append([(c // g, m) for c, m in ints])
        out.multipliers.append(Fraction(den, g))
    return out
