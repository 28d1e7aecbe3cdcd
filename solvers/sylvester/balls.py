"""Back-substitution in arb ball arithmetic: from each certified root of P(t_a) to its
solutions (t_a, t_b, t_c) and w1..w9, rigorously enclosed, with no clustering and no Newton.

For a root ball r of a square-free factor of P (isolated at `prec` bits): the two roots t_b of
F_ab(r, t_b) = 0 and, for each, the two roots t_c of F_bc(t_b, t_c) = 0, by the quadratic
formula in balls; of the four pairs, those whose ball F_ca(t_c, r) contains 0 are consistent.
The true solution's pair is always consistent (the balls enclose it); a pair whose ball
excludes 0 is proven not to be a solution. A simple root of P carries one solution; a root of
multiplicity m at most m distinct ones (T3: three solutions share C1). Where the balls cannot
decide (two consistent pairs for a simple root, a ball too wide or infinite) the factor's roots
are isolated again with twice the bits, up to MAX_PREC.

The points come from t rationally, cos φ = (1 − t²)/(1 + t²), sin φ = 2t/(1 + t²), C_i = B_i +
cos φ_i a_i + sin φ_i b_i, with the case's exact data: each coordinate's ball is far narrower
than a double's spacing, so its midpoint rounded to double is accurate to full precision (two
roots 1e-12 apart stay two solutions). A simple real root's solution is real (the conjugate of
its solution is a solution with the same t_a, and there is only one), so its imaginary parts
are set to exactly zero; a non-real root's solution is certified non-real.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from rrs3bench.tolerance import FAR

from .resultant import elimination_order, side_index

START_PREC = 128
MAX_PREC = 1024
#: A solution farther than this from the base centroid (relative to the scale) is reported as at
#: infinity: its position is decided by the last bits of the data (qhalfpi: t = ±i up to the
#: rounding of π/2 puts six solutions at |w| ≈ 1e16·scale) and no double can hold it usefully.
#: The core's rule for every solver (rrs3bench.tolerance.FAR).
INFINITY_SIZE = FAR
#: The balls must be this narrow (relative to |w| + scale) for the midpoints to be exact doubles.
TIGHT = 2.0 ** -70


@dataclass
class Lifted:
    """One solution over a root of P: t (three acb balls), w (nine complex doubles: the balls'
    midpoints), the largest radius of the coordinate balls (each encloses the exact solution of
    the case's data), whether it is certified real, the bits used, the root's index."""

    t: list
    w: np.ndarray
    radius: float
    real: bool
    prec: int
    root: int


@dataclass
class RootOutcome:
    """What one distinct root of P gave: its solutions, and what could not be recovered."""

    value: complex
    multiplicity: int
    real: bool
    solutions: list[Lifted] = field(default_factory=list)
    at_infinity: int = 0
    reason: str | None = None      # why fewer solutions than the multiplicity


def int_side(coeffs, first: int, second: int) -> list[list[int]]:
    """M[p][q] = integer coefficient of t_first^p t_second^q in the side equation joining them."""
    k, swapped = side_index(first, second)
    m = coeffs[k]
    return [[m[q][p] for q in range(3)] for p in range(3)] if swapped else \
        [[m[p][q] for q in range(3)] for p in range(3)]


def _poly_in_second(m: list[list[int]], x) -> list:
    """Coefficients (c0, c1, c2) in t_second of F(x, t_second)."""
    x2 = x * x
    return [m[0][q] + m[1][q] * x + m[2][q] * x2 for q in range(3)]


def _quadratic(c: list) -> list:
    """Both roots of c0 + c1 y + c2 y² as acb balls (infinite balls where c2 may vanish)."""
    import flint

    c0, c1, c2 = c
    disc = c1 * c1 - 4 * c2 * c0
    # a square root away from arb's branch cut (the negative real axis)
    sq = (-disc).sqrt() * flint.acb(0, 1) if float(disc.real.mid()) < 0 else disc.sqrt()
    plus, minus = c1 + sq, c1 - sq
    qq = -(plus if float(abs(plus.mid())) >= float(abs(minus.mid())) else minus) / 2
    return [qq / c2, c0 / qq]


def _finite(x) -> bool:
    return bool(x.is_finite())


def _circle_point(t, base, av, bv) -> list:
    """C = B + cos φ a + sin φ b with cos φ = (1 − t²)/(1 + t²), sin φ = 2t/(1 + t²)."""
    den = 1 + t * t
    c = (1 - t * t) / den
    s = 2 * t / den
    return [base[k] + c * av[k] + s * bv[k] for k in range(3)]


def lift_root(r, mult: int, sides, pts, var: int, scale: float, prec: int, index: int,
              real_root: bool, centre: np.ndarray | None = None
              ) -> tuple[RootOutcome | None, str | None]:
    """The solutions over root ball r of multiplicity `mult`, or (None, why) when the balls at
    `prec` bits cannot decide. `sides`: (M_ab, M_bc, M_ca) integer matrices; `pts`: exact
    (B_i, a_i, b_i) per limb; `centre`: where sizes are measured from (the base centroid)."""
    a, b, c = elimination_order(var)
    m_ab, m_bc, m_ca = sides
    out = RootOutcome(complex(r.mid()), mult, real_root)
    if (1 + r * r).contains(0):
        out.at_infinity = mult
        out.reason = ("root t = ±i of P: 1 + t² = 0, a point at infinity of the complexified "
                      "circle, not a finite solution")
        return out, None
    consistent = []
    r2 = r * r
    d = [m_ca[p][0] + m_ca[p][1] * r + m_ca[p][2] * r2 for p in range(3)]   # F_ca(·, r)
    for tb in _quadratic(_poly_in_second(m_ab, r)):
        if not _finite(tb):
            return None, "t_b ball not finite"
        for tc in _quadratic(_poly_in_second(m_bc, tb)):
            if not _finite(tc):
                return None, "t_c ball not finite"
            if (d[0] + (d[1] + d[2] * tc) * tc).contains(0):
                if not any(tb.overlaps(x[0]) and tc.overlaps(x[1]) for x in consistent):
                    consistent.append((tb, tc))
    if not consistent:
        return None, "no consistent (t_b, t_c) pair"
    if len(consistent) > mult:
        return None, f"{len(consistent)} consistent pairs for a root of multiplicity {mult}"
    for tb, tc in consistent:
        t = [None, None, None]
        t[a], t[b], t[c] = r, tb, tc
        if any((1 + x * x).contains(0) for x in t):
            out.at_infinity += 1
            continue
        pt = [_circle_point(t[i], *pts[i]) for i in range(3)]
        coords = [x for p in pt for x in p]
        mids = np.array([complex(x.mid()) for x in coords])
        off = np.tile(centre, 3) if centre is not None else 0.0
        size = float(np.max(np.abs(mids - off)))
        if not np.isfinite(size) or size > INFINITY_SIZE * scale:
            out.at_infinity += 1
            continue
        rad = max(float(x.rad()) for x in coords)
        if not rad <= TIGHT * float(np.max(np.abs(mids)) + scale):
            return None, f"coordinate balls too wide ({rad:.1g})"
        real = real_root and mult == 1 and len(consistent) == 1
        w = mids.real.astype(complex) if real else mids
        out.solutions.append(Lifted(t, w, rad, real, prec, index))
    if out.at_infinity and out.reason is None:
        out.reason = (f"{out.at_infinity} solution(s) over this root lie at infinity (|w| > "
                      f"{INFINITY_SIZE:.0e}·scale, or 1 + t² = 0: the circle's point at "
                      f"infinity)")
    elif len(out.solutions) < mult:
        out.reason = (f"{len(out.solutions)} distinct solution(s) for a root of multiplicity "
                      f"{mult}")
    return out, None


def exact_points(h) -> list[tuple]:
    """(B_i, a_i, b_i) per limb as acb-compatible exact rationals (fmpq)."""
    return [(h.exact_elbows[i], h.exact_a[i], h.exact_b[i]) for i in range(3)]


def lift_all(factors, h, var: int, scale: float, start: int = START_PREC,
             centre: np.ndarray | None = None) -> tuple[list[RootOutcome], list[str]]:
    """Every distinct root of every square-free factor (fmpz_poly, multiplicity, root balls at
    `start` bits), lifted; the notes say which factors needed more bits and which roots stayed
    undecided."""
    import flint

    a, b, c = elimination_order(var)
    sides = (int_side(h.coeffs, a, b), int_side(h.coeffs, b, c), int_side(h.coeffs, c, a))
    pts = exact_points(h)
    outcomes: list[RootOutcome] = []
    notes: list[str] = []
    index = 0
    old = flint.ctx.prec
    try:
        for fac, mult, first in factors:
            prec = start
            while True:
                flint.ctx.prec = prec
                balls = first if prec == start else [x for x, _ in fac.complex_roots()]
                got = [lift_root(r, int(mult), sides, pts, var, scale, prec, index + k,
                                 bool(r.imag == 0), centre) for k, r in enumerate(balls)]
                why = next((y for o, y in got if o is None), None)
                if why is None or prec >= MAX_PREC:
                    break
                prec *= 2
            if prec > start:
                notes.append(f"a factor of degree {fac.degree()} needed {prec} bits")
            for r, (o, y) in zip(balls, got, strict=True):
                if o is None:
                    notes.append(f"a root of P stayed undecided at {prec} bits ({y})")
                    o = RootOutcome(complex(r.mid()), int(mult), bool(r.imag == 0),
                                    reason=f"undecided at {prec} bits: {y}")
                outcomes.append(o)
            index += len(balls)
    finally:
        flint.ctx.prec = old
    return outcomes, notes
