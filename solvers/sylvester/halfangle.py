"""The three platform equations of a mechanism in shifted half-angle variables, exactly.

Limb i's spherical joint moves on a circle in the limb's plane: C_i = B_i + r_i (cos θ_i e_i +
sin θ_i f_i) (design.md § Elimination path), with e_i, f_i from
`rrs3bench.mechanisms.kinematics.limb_frames` and B_i, r_i from the mechanism's kind (for a
3-RRS, the elbow and l2_i). Every float of the mechanism (A_i, u_i's frame e_i and f_i, cos q_i
and sin q_i, the lengths) becomes the rational it equals (python-flint fmpq), so everything
below is exact.

With a rational shift s_i = tan(α_i/2) and t_i = tan((θ_i − α_i)/2), the vector
C_i − B_i = cos φ_i a_i + sin φ_i b_i (φ_i = θ_i − α_i, a_i = l2_i (cos α_i e_i + sin α_i f_i),
b_i = l2_i (−sin α_i e_i + cos α_i f_i)). The side equation |C_i − C_j|² = s_ij², with the leg
equations |C_i − B_i|² = l2_i² used for the squares, is bilinear in (1, cos φ_i, sin φ_i) and
(1, cos φ_j, sin φ_j); multiplied by (1 + t_i²)(1 + t_j²) it is a polynomial of bidegree (2, 2),
divided by its content (the minimal clearing: one factor (1 + t²) per variable, no squares).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from rrs3bench.mechanisms import Mechanism
from rrs3bench.mechanisms.base import PAIRS
from rrs3bench.mechanisms.kinematics import limb_frames

#: (1 + t², 1 − t², 2t) in the monomial basis (1, t, t²): rows of T.
_T = ((1, 0, 1), (1, 0, -1), (0, 2, 0))

Vec = tuple  # three exact rationals (python-flint fmpq)


def _dot(x: Vec, y: Vec):
    return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]


def _comb(p, x: Vec, q, y: Vec) -> Vec:
    return (p * x[0] + q * y[0], p * x[1] + q * y[1], p * x[2] + q * y[2])


def _q(x) -> object:
    """A float (or Fraction) as the fmpq it equals exactly."""
    import flint

    if isinstance(x, Fraction):
        return flint.fmpq(x.numerator, x.denominator)
    n, d = float(x).as_integer_ratio()
    return flint.fmpq(n, d)


def _vec(row: np.ndarray) -> Vec:
    return (_q(row[0]), _q(row[1]), _q(row[2]))


@dataclass(frozen=True)
class HalfAngleSystem:
    """The exact platform equations F_ij(t_i, t_j), one per side, and the data to map back.

    `coeffs[k][p][q]` is the integer coefficient of t_i^p t_j^q in side k's equation (PAIRS[k]),
    primitive (content 1). `shifts` are the s_i; `alpha` the float angles α_i = 2 atan s_i.
    """

    coeffs: tuple[tuple[tuple[int, ...], ...], ...]
    shifts: tuple[Fraction, Fraction, Fraction]
    alpha: np.ndarray          # (3,)
    elbows: np.ndarray         # (3, 3) B_i, float
    e: np.ndarray              # (3, 3) e_i
    f: np.ndarray              # (3, 3) f_i
    upper: np.ndarray          # (3,) l2_i
    sides: np.ndarray          # (3,) s12, s23, s31
    exact_elbows: tuple = ()   # B_i as exact rationals (fmpq triples)
    exact_a: tuple = ()        # a_i = l2_i (cos α_i e_i + sin α_i f_i), exact
    exact_b: tuple = ()        # b_i = l2_i (−sin α_i e_i + cos α_i f_i), exact

    def float_coeffs(self) -> np.ndarray:
        """(3, 3, 3) float coefficients, each equation scaled to a largest entry of 1."""
        out = np.empty((3, 3, 3))
        for k, c in enumerate(self.coeffs):
            big = max(abs(x) for row in c for x in row)
            out[k] = [[_ratio(x, big) for x in row] for row in c]
        return out


def _ratio(x: int, big: int) -> float:
    return float(Fraction(x, big))


def exact_data(mech: Mechanism) -> tuple[list[Vec], list[Vec], list[Vec], list, list]:
    """B_i, e_i, f_i, r_i and s_ij as exact rationals (floats converted exactly; the circle
    centres B_i computed exactly by the mechanism's kind)."""
    e_f, f_f = limb_frames(mech)
    e = [_vec(r) for r in e_f]
    f = [_vec(r) for r in f_f]
    kind = mech.kind_object
    b = [kind.exact_centre(mech, i, _q, e[i], f[i]) for i in range(3)]
    l2 = [kind.exact_radius(mech, i, _q) for i in range(3)]
    s = [_q(x) for x in mech.platform_sides]
    return b, e, f, l2, s


def side_matrix(bi: Vec, bj: Vec, ai: Vec, bbi: Vec, aj: Vec, bbj: Vec, l2i, l2j, sij
                ) -> list[list]:
    """M with side equation × (1+t_i²)(1+t_j²) = U_i^T M U_j, U = (1 + t², 1 − t², 2t)."""
    bij = (bi[0] - bj[0], bi[1] - bj[1], bi[2] - bj[2])
    k = l2i * l2i + l2j * l2j + _dot(bij, bij) - sij * sij
    return [[k, -2 * _dot(aj, bij), -2 * _dot(bbj, bij)],
            [2 * _dot(ai, bij), -2 * _dot(ai, aj), -2 * _dot(ai, bbj)],
            [2 * _dot(bbi, bij), -2 * _dot(bbi, aj), -2 * _dot(bbi, bbj)]]


def monomial_coeffs(m: list[list]) -> list[list]:
    """T^T M T: the coefficient of t_i^p t_j^q at [p][q]."""
    return [[sum(_T[r][p] * m[r][c] * _T[c][q] for r in range(3) for c in range(3))
             for q in range(3)] for p in range(3)]


def primitive(c: list[list]) -> tuple[tuple[int, ...], ...]:
    """The integer multiple of c with content 1 (positive first non-zero entry)."""
    den = 1
    for row in c:
        for x in row:
            q = int(x.q)
            den = den * q // math.gcd(den, q)
    ints = [[int(x.p) * (den // int(x.q)) for x in row] for row in c]
    g = 0
    for row in ints:
        for x in row:
            g = math.gcd(g, x)
    if g == 0:
        raise ValueError("a platform equation vanishes identically")
    first = next(x for row in ints for x in row if x != 0)
    g = g if first > 0 else -g
    return tuple(tuple(x // g for x in row) for row in ints)


def half_angle_system(mech: Mechanism, shifts: tuple[Fraction, Fraction, Fraction]
                      ) -> HalfAngleSystem:
    """The exact (2, 2) platform equations of `mech` with the given rational shifts."""
    b, e, f, l2, s = exact_data(mech)
    a_vec: list[Vec] = []
    b_vec: list[Vec] = []
    for i in range(3):
        sh = _q(shifts[i])
        ca = (1 - sh * sh) / (1 + sh * sh)
        sa = 2 * sh / (1 + sh * sh)
        a_vec.append(_comb(l2[i] * ca, e[i], l2[i] * sa, f[i]))
        b_vec.append(_comb(-l2[i] * sa, e[i], l2[i] * ca, f[i]))
    coeffs = []
    for k, (i, j) in enumerate(PAIRS):
        m = side_matrix(b[i], b[j], a_vec[i], b_vec[i], a_vec[j], b_vec[j], l2[i], l2[j], s[k])
        coeffs.append(primitive(monomial_coeffs(m)))
    e_f, f_f = limb_frames(mech)
    elbows = np.array([[float(x) for x in bi] for bi in b])
    alpha = np.array([2.0 * math.atan(float(x)) for x in shifts])
    return HalfAngleSystem(tuple(coeffs), tuple(shifts), alpha, elbows, e_f, f_f,
                           np.asarray(mech.kind_object.radii(mech), dtype=float),
                           np.asarray(mech.platform_sides, dtype=float),
                           tuple(b), tuple(a_vec), tuple(b_vec))


def draw_shifts(rng: np.random.Generator) -> tuple[Fraction, Fraction, Fraction]:
    """Three random small rationals p/q (q in 2..29, |p/q| < 2, p/q ≠ 0)."""
    out = []
    for _ in range(3):
        q = int(rng.integers(2, 30))
        p = 0
        while p == 0:
            p = int(rng.integers(-2 * q + 1, 2 * q))
        out.append(Fraction(p, q))
    return tuple(out)
