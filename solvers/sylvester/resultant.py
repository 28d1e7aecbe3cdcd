"""Dialytic (Sylvester) elimination of two variables from the three platform equations.

For P in t_a (order a; b = a+1, c = a+2 mod 3): R(t_a, t_b) = Res_{t_c}(F_bc, F_ca), bidegree
(4, 4); P(t_a) = Res_{t_b}(F_ab, R), degree 16 for generic data. python-flint's exact
multivariate resultant (`fmpq_mpoly.resultant`) is the default; SymPy's `resultant` over QQ is
the reference implementation. Both return P as exact integer coefficients, lowest degree first.
"""

from __future__ import annotations

from fractions import Fraction

from .halfangle import PAIRS

NAMES = ("t1", "t2", "t3")


def side_index(i: int, j: int) -> tuple[int, bool]:
    """The side equation joining limbs i and j, and whether it is stored as F(t_j, t_i)."""
    for k, (p, q) in enumerate(PAIRS):
        if (p, q) == (i, j):
            return k, False
        if (p, q) == (j, i):
            return k, True
    raise ValueError(f"no side joins limbs {i} and {j}")


def elimination_order(var: int) -> tuple[int, int, int]:
    """(a, b, c): P is in t_a; t_c is eliminated first, then t_b."""
    return var, (var + 1) % 3, (var + 2) % 3


def _terms(coeffs: tuple[tuple[tuple[int, ...], ...], ...]):
    """Each side equation as {(e1, e2, e3): coefficient} over t1, t2, t3."""
    out = []
    for k, (i, j) in enumerate(PAIRS):
        d = {}
        for p in range(3):
            for q in range(3):
                c = coeffs[k][p][q]
                if c:
                    e = [0, 0, 0]
                    e[i] += p
                    e[j] += q
                    d[tuple(e)] = c
        out.append(d)
    return out


def _sides(a: int) -> tuple[int, int, int]:
    """Indices of F_ab, F_bc, F_ca in PAIRS for order a."""
    _, b, c = elimination_order(a)
    return side_index(a, b)[0], side_index(b, c)[0], side_index(c, a)[0]


def _primitive(coeffs: list[Fraction]) -> list[int]:
    """Integer coefficients (content 1, positive leading coefficient) of a rational polynomial;
    trailing zeros of the highest degrees removed. [] for the zero polynomial."""
    import math

    while coeffs and coeffs[-1] == 0:
        coeffs = coeffs[:-1]
    if not coeffs:
        return []
    den = 1
    for x in coeffs:
        den = den * x.denominator // math.gcd(den, x.denominator)
    ints = [int(x * den) for x in coeffs]
    g = 0
    for x in ints:
        g = math.gcd(g, x)
    if ints[-1] < 0:
        g = -g
    return [x // g for x in ints]


def eliminate_flint(coeffs, var: int = 0) -> list[int]:
    """P(t_var) with python-flint: primitive integer coefficients, lowest degree first."""
    import flint

    ctx = flint.fmpq_mpoly_ctx.get(NAMES, "lex")
    polys = [ctx.from_dict({e: flint.fmpq(c) for e, c in d.items()}) for d in _terms(coeffs)]
    a, b, c = elimination_order(var)
    k_ab, k_bc, k_ca = _sides(var)
    r = polys[k_bc].resultant(polys[k_ca], NAMES[c])
    p = polys[k_ab].resultant(r, NAMES[b])
    terms = p.to_dict()
    deg = max((e[a] for e in terms), default=-1)
    out = [Fraction(0)] * (deg + 1)
    for e, v in terms.items():
        if e[b] or e[c]:
            raise ArithmeticError("resultant still depends on an eliminated variable")
        out[e[a]] = Fraction(int(v.p), int(v.q))
    return _primitive(out)


def eliminate_sympy(coeffs, var: int = 0) -> list[int]:
    """P(t_var) with SymPy over QQ (the reference): the same normalisation as the flint one."""
    import sympy as sp

    t = sp.symbols(NAMES)
    polys = [sp.Poly.from_dict({e: sp.Integer(c) for e, c in d.items()}, *t, domain="QQ")
             for d in _terms(coeffs)]
    a, b, c = elimination_order(var)
    k_ab, k_bc, k_ca = _sides(var)
    r = sp.resultant(polys[k_bc], polys[k_ca], t[c])
    p = sp.resultant(polys[k_ab], r, t[b])
    p = sp.Poly(p, t[a], domain="QQ")
    if p.is_zero:
        return []
    co = p.all_coeffs()[::-1]
    return _primitive([Fraction(int(x.p), int(x.q)) for x in co])


def eliminate(coeffs, var: int = 0, backend: str = "flint") -> list[int]:
    if backend == "flint":
        return eliminate_flint(coeffs, var)
    if backend == "sympy":
        return eliminate_sympy(coeffs, var)
    raise ValueError(f"unknown backend {backend!r} (flint or sympy)")
