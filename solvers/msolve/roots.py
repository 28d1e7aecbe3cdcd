"""All complex solutions from msolve's rational parametrisation, in ball arithmetic.

The roots θ of the square-free eliminant w are isolated by python-flint
(`fmpz_poly.complex_roots`: certified balls, real roots with an imaginary part exactly zero) and
mapped to x_i = -(v_i(θ)/c_i) / w'(θ) in acb arithmetic; the working precision doubles until every
coordinate's ball is tight (relative radius below `REL_RADIUS`), so the midpoints are accurate
to double precision. Each ball provably contains a coordinate of a solution of the system msolve
was given (msolve's parametrisation itself being the probabilistic part).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .output import Parametrisation

REL_RADIUS = 2.0 ** -60
START_BITS = 128
MAX_BITS = 8192


@dataclass
class Point:
    x: np.ndarray          # complex, in the order of the `names` asked for
    real: bool             # θ is real (then every coordinate is real)
    radius: float          # largest coordinate ball radius (absolute)
    multiplicity: int      # θ's multiplicity in w (1: w is square-free, as msolve makes it)


def _radius(z) -> float:
    return float(z.real.rad()) + float(z.imag.rad())


def _mid(z) -> complex:
    return complex(float(z.real.mid()), float(z.imag.mid()))


def parametrised_points(par: Parametrisation, names: tuple[str, ...]) -> tuple[list[Point], int]:
    """Every root of the eliminant mapped to the variables `names` (msolve's names of the
    system's variables, in the system's order); also the precision (bits) that sufficed."""
    from flint import acb_poly, ctx, fmpz_poly

    w = fmpz_poly(par.eliminant)
    dw = acb_poly(par.denominator)
    coords = {v: (acb_poly(p), c) for v, (p, c) in zip(par.variables[:-1], par.coordinates,
                                                       strict=True)}
    t_name = par.variables[-1]
    missing = [n for n in names if n not in coords and n != t_name]
    if missing:
        raise ValueError(f"msolve's parametrisation lacks variable(s) {', '.join(missing)}")
    if w.degree() < 1:
        return [], START_BITS
    saved = ctx.prec
    bits = START_BITS
    try:
        while True:
            ctx.prec = bits
            points, worst = [], 0.0
            for theta, mult in w.complex_roots():
                den = dw(theta)
                xs = []
                for n in names:
                    if n == t_name:
                        xs.append(theta)
                    else:
                        p, c = coords[n]
                        xs.append(-p(theta) / (c * den))
                rad = max(_radius(z) for z in xs)
                size = max(max(abs(_mid(z)) for z in xs), 1.0)
                rel = rad / size if np.isfinite(rad) else np.inf
                worst = max(worst, rel)
                points.append(Point(np.array([_mid(z) for z in xs]), theta.imag.is_zero(), rad,
                                    int(mult)))
                if rel > REL_RADIUS and bits < MAX_BITS:
                    break                 # not tight: the next precision redoes every root
            if worst <= REL_RADIUS or bits >= MAX_BITS:
                return points, bits
            bits *= 2
    finally:
        ctx.prec = saved
