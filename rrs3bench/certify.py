"""Certify approximate solutions with the Krawczyk test in interval arithmetic (python-flint acb).

For a box X around an approximation x̃ and Y ≈ J(x̃)⁻¹ (a floating-point inverse, used as an
exact matrix), the Krawczyk operator K(X) = x̃ − Y f(x̃) + (I − Y J(X))(X − x̃) is evaluated in
interval arithmetic; K(X) inside the interior of X proves that X holds exactly one root of f and
that J is non-singular there. The polynomials are evaluated term by term with exact rational
coefficients (the case's data converted exactly), so the certificate is about the case's system.

- certified real: the box is centred on the real point Re x̃ and symmetric about the real space;
  the system has real coefficients, so the conjugate of its unique root is a root in the same box,
  hence equal to it: the root is real.
- certified non-real: a certified box whose imaginary part excludes 0 in some coordinate.
- certified distinct: certified boxes that are pairwise disjoint hold different roots.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import sympy as sp

from .problem import PolynomialSystem

PREC = 128                       # bits of the interval arithmetic
#: Largest box half-width tried, relative to the length scale. A certificate says that a unique
#: root lies within this distance of the reported point (the box must contain the point), so a
#: point that is off by more is not certified, even though a root lies near it.
MAX_RADIUS = 1e-8
NEWTON_STEPS = 4


@dataclass
class Certificate:
    """The outcome for one approximate solution."""

    certified: bool
    real: bool = False           # certified real (the unique root in a conjugation-symmetric box)
    nonreal: bool = False        # certified non-real
    radius: float | None = None  # half-width of the certified box (per real coordinate)
    centre: np.ndarray | None = None
    message: str = ""
    box: list | None = None      # the acb box (flint objects), for the distinctness check

    def to_json(self) -> dict:
        return {"certified": self.certified, "real": self.real, "nonreal": self.nonreal,
                "radius": self.radius, "message": self.message}


class IntervalSystem:
    """A polynomial system with its Jacobian, evaluable on acb vectors (exact coefficients)."""

    def __init__(self, system: PolynomialSystem) -> None:
        from flint import ctx

        old = ctx.prec
        ctx.prec = PREC            # coefficient enclosures at the working precision
        try:
            self._build(system)
        finally:
            ctx.prec = old

    def _build(self, system: PolynomialSystem) -> None:
        from flint import acb, fmpq

        self.system = system
        self.n = system.n
        syms = system.symbols

        def terms(expr: sp.Expr) -> list[tuple[object, tuple[int, ...]]]:
            poly = sp.Poly(expr, *syms)
            out = []
            for exps, c in poly.terms():
                re_, im_ = (_exact(x) for x in sp.sympify(c).as_real_imag())
                val = (acb(fmpq(int(re_.p), int(re_.q))) if im_ == 0 else
                       acb(fmpq(int(re_.p), int(re_.q)), fmpq(int(im_.p), int(im_.q))))
                out.append((val, tuple(int(e) for e in exps)))
            return out

        self.f = [terms(e) for e in system.equations]
        self.jac = [[terms(sp.diff(e, s)) for s in syms] for e in system.equations]
        self.real_coefficients = all(bool(c.is_real) for e in system.equations
                                     for c in sp.Poly(e, *syms).coeffs())
        self.max_degree = max((max(sum(ex) for _, ex in t) if t else 0) for t in self.f)
        self.max_power = max((max((max(ex) for _, ex in t), default=0) for t in self.f),
                             default=0)

    def _powers(self, x: Sequence) -> list[list]:
        from flint import acb

        pw = []
        for xi in x:
            row = [acb(1)]
            for _ in range(self.max_power):
                row.append(row[-1] * xi)
            pw.append(row)
        return pw

    @staticmethod
    def _eval(terms: list, pw: list[list]):
        from flint import acb

        s = acb(0)
        for c, exps in terms:
            t = c
            for i, e in enumerate(exps):
                if e:
                    t = t * pw[i][e]
            s += t
        return s

    def value(self, x: Sequence) -> list:
        pw = self._powers(x)
        return [self._eval(t, pw) for t in self.f]

    def jacobian(self, x: Sequence):
        from flint import acb_mat

        pw = self._powers(x)
        return acb_mat([[self._eval(t, pw) for t in row] for row in self.jac])


def _newton(system: PolynomialSystem, x: np.ndarray) -> np.ndarray:
    """A few floating-point Newton steps; a step is kept only when the residual drops."""
    best = np.asarray(x, dtype=complex)
    rbest = float(np.max(np.abs(system.residual(best))))
    for _ in range(NEWTON_STEPS):
        try:
            step = np.linalg.solve(system.jacobian(best), system.residual(best))
        except np.linalg.LinAlgError:
            break
        cand = best - step
        r = float(np.max(np.abs(system.residual(cand))))
        if not np.isfinite(r) or r >= rbest:
            break
        best, rbest = cand, r
    return best


def _box(x: np.ndarray, r: float) -> list:
    from flint import acb, arb

    return [acb(arb(float(z.real), r), arb(float(z.imag), r)) for z in x]


def krawczyk(isys: IntervalSystem, x: np.ndarray, r: float) -> tuple[bool, list]:
    """Whether K(X) ⊂ int X for the box X of half-width r around x (each real coordinate)."""
    from flint import acb, acb_mat, ctx

    old = ctx.prec
    ctx.prec = PREC
    try:
        n = isys.n
        xc = [acb(float(z.real), float(z.imag)) for z in x]
        box = _box(x, r)
        jm = isys.system.jacobian(np.asarray(x, dtype=complex))
        try:
            yinv = np.linalg.inv(jm)
        except np.linalg.LinAlgError:
            return False, box
        if not np.all(np.isfinite(yinv)):
            return False, box
        y = acb_mat([[acb(float(v.real), float(v.imag)) for v in row] for row in yinv])
        fx = acb_mat([[v] for v in isys.value(xc)])
        jx = isys.jacobian(box)
        eye = acb_mat([[acb(1) if i == j else acb(0) for j in range(n)] for i in range(n)])
        dx = acb_mat([[box[i] - xc[i]] for i in range(n)])
        k = acb_mat([[v] for v in xc]) - y * fx + (eye - y * jx) * dx
        ok = all(box[i].contains_interior(k[i, 0]) for i in range(n))
        return ok, box
    finally:
        ctx.prec = old


def _exact(x: sp.Expr) -> sp.Rational:
    """A real coefficient as the exact rational (a Float as the decimal it prints)."""
    return sp.Rational(str(x)) if isinstance(x, sp.Float) else sp.Rational(x)


def certify_point(isys: IntervalSystem, w: np.ndarray, scale: float = 1.0,
                  try_real: bool | None = None) -> Certificate:
    """Certify one approximate solution: refine, then try boxes of growing radius.

    try_real (default: when the point is nearly real) first tries the conjugation-symmetric box
    around Re w, which certifies a real root; failing that, a box around w itself.
    """
    system = isys.system
    w = np.asarray(w, dtype=complex)
    if not np.all(np.isfinite(w)):
        return Certificate(False, message="non-finite coordinates")
    x = _newton(system, w)
    if try_real is None:
        try_real = bool(np.max(np.abs(x.imag)) <= 1e-6 * scale)
    centres = []
    if try_real and isys.real_coefficients:
        xr = _newton(system, x.real.astype(complex))
        centres.append((xr.real + 0j, True))
    centres.append((x, False))
    for centre, sym in centres:
        try:
            step = np.linalg.solve(system.jacobian(centre), system.residual(centre))
            delta = float(np.max(np.abs(step)))
        except np.linalg.LinAlgError:
            continue
        if not np.isfinite(delta):
            continue
        off = float(np.max(np.abs(np.concatenate([(centre - w).real, (centre - w).imag]))))
        r = max(8 * delta, 2 * off, 1e-14 * max(scale, float(np.max(np.abs(centre)))))
        while r <= MAX_RADIUS * scale:
            ok, box = krawczyk(isys, centre, r)
            if ok:
                nonreal = any(not b.imag.contains(0) for b in box)
                return Certificate(True, real=sym, nonreal=nonreal, radius=r,
                                   centre=centre, box=box,
                                   message="unique root in the box" +
                                           (" (real: conjugation-symmetric box)" if sym else ""))
            r *= 16
    return Certificate(False, centre=x, message="Krawczyk test failed for every box around the "
                                                f"point up to {MAX_RADIUS:g}·scale")


def certify_points(system: PolynomialSystem, points: Sequence[np.ndarray], scale: float = 1.0
                   ) -> tuple[list[Certificate], list[tuple[int, int]]]:
    """Certify each point; also the pairs (i, j) of certified points whose boxes overlap (such
    points may be one root: they are not certified distinct)."""
    isys = IntervalSystem(system)
    certs = [certify_point(isys, p, scale) for p in points]
    return certs, overlapping_pairs(certs)


def overlapping_pairs(certs: Sequence[Certificate]) -> list[tuple[int, int]]:
    """Pairs of certified boxes that intersect in every coordinate."""
    out = []
    idx = [k for k, c in enumerate(certs) if c.certified and c.box is not None]
    for a in range(len(idx)):
        for b in range(a + 1, len(idx)):
            ba, bb = certs[idx[a]].box, certs[idx[b]].box
            if all(u.overlaps(v) for u, v in zip(ba, bb, strict=True)):
                out.append((idx[a], idx[b]))
    return out
