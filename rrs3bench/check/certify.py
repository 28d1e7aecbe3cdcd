"""Certified roots: Newton in high precision, then the Krawczyk test in interval arithmetic.

Everything here works on a case's exact system in its local frame (rrs3bench.model.conditioning:
base centroid at the origin, lengths divided by a power of two near the scale), whose roots map
exactly to the case's roots.

For a box X around a centre c and Y ≈ J(c)⁻¹ (any matrix, used exactly), the Krawczyk operator
K(X) = c − Y f(c) + (I − Y J(X))(X − c) is evaluated in ball arithmetic (python-flint acb);
K(X) inside the interior of X proves that X holds exactly one root of f and that J is
non-singular there. The polynomials are evaluated term by term with their coefficients as balls:
exact rationals, or enclosures of the transcendental ones (rrs3bench.model.exact) — the operator
then encloses K for every system in the balls, the case's own among them.

How a candidate point becomes a certified root:
1. Newton's method in `prec`-bit arithmetic from the point (for a real system and a nearly real
   point, first in real arithmetic from its real part), to a centre accurate to ~prec bits;
2. Krawczyk on a tiny box around that centre (half-width 2^(-0.6·prec) times the point's size,
   far below any gap to another root that double precision could resolve); on failure the same at
   256 and then 512 bits;
3. near a singular Jacobian (a fold, where two roots nearly merge) the local quadratic model of f
   along the Jacobian's near-null direction gives both roots of the pair as Newton starts
   (`pair_starts`), so that a pair comes out as two roots, never as one midpoint.

- certified real: the centre is real and the box is symmetric about the real space; the system
  has real coefficients, so the conjugate of its unique root is a root in the same box, hence
  equal to it: the root is real. Never claimed for complex coefficients.
- certified non-real: the box excludes the real space in some coordinate.
- distinct: disjoint certified boxes hold different roots; two overlapping boxes are one root
  only when a Krawczyk test on a box holding both succeeds (`same_root`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..model.exact import ExactSystem, from_polynomial_system
from ..model.problem import PolynomialSystem

PRECISIONS = (128, 256, 512)    # bits of the ball arithmetic, tried in turn
MAX_NEWTON = 40                 # Newton steps at one precision
DIVERGED = 1e12                 # |x| (local units) beyond which Newton has diverged
ILL_CONDITIONED = 1e-4          # σ_min/σ_max below which a point is near a singular Jacobian
NEARLY_REAL = 1e-4              # |Im x| / size below which a real root is tried first


@dataclass
class Root:
    """A certified root in local coordinates."""

    x: np.ndarray                # complex128 rounding of the centre
    radius: float                # half-width of the certified box (each real coordinate)
    prec: int                    # bits that certified it
    real: bool                   # certified real
    nonreal: bool                # certified non-real
    condition: float | None      # κ₂ of the Jacobian at the centre
    centre: list = field(default_factory=list, repr=False)   # acb midpoints
    box: list = field(default_factory=list, repr=False)      # acb box

    def to_json(self) -> dict:
        return {"radius": self.radius, "bits": self.prec, "real": self.real,
                "nonreal": self.nonreal, "condition": self.condition}


class IntervalSystem:
    """A polynomial system with its Jacobian, evaluable on acb vectors (exact or enclosed
    coefficients: rrs3bench.model.exact) and, for Newton starts and models, in complex double
    precision."""

    def __init__(self, system: ExactSystem | PolynomialSystem) -> None:
        self.exact = system if isinstance(system, ExactSystem) else from_polynomial_system(system)
        self.system = self.exact.source if self.exact.source is not None else self.exact
        self.n = self.exact.n
        self.real_coefficients = self.exact.real_coefficients
        self.degrees = self.exact.degrees
        self.max_power = max((max(max(ex, default=0) for ex in row) if row else 0
                              for row in self.exact.exponents), default=0)
        # Jacobian: for each (equation, variable), the (equation-term index, factor, exps)
        self.jac_terms = [[[(t, ex[j], ex[:j] + (ex[j] - 1,) + ex[j + 1:])
                            for t, ex in enumerate(row) if ex[j] > 0]
                           for j in range(self.n)] for row in self.exact.exponents]
        self._cache: dict[int, tuple] = {}

    # ----------------------------------------------------------- ball arithmetic

    def _coeffs(self, prec: int) -> tuple:
        """acb terms of f and of its Jacobian at `prec` bits (cached per precision)."""
        if prec not in self._cache:
            cs = self.exact.coefficients(prec)
            f = [list(zip(row, ex, strict=True))
                 for row, ex in zip(cs, self.exact.exponents, strict=True)]
            jac = [[[(cs[k][t] * m, ex) for t, m, ex in col] for col in row]
                   for k, row in enumerate(self.jac_terms)]
            self._cache[prec] = (f, jac)
        return self._cache[prec]

    def _approx(self) -> tuple:
        if -1 not in self._cache:
            a = self.exact.approx
            f = [list(zip(row, ex, strict=True))
                 for row, ex in zip(a, self.exact.exponents, strict=True)]
            jac = [[[(a[k][t] * m, ex) for t, m, ex in col] for col in row]
                   for k, row in enumerate(self.jac_terms)]
            self._cache[-1] = (f, jac)
        return self._cache[-1]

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

    def value(self, x: Sequence, prec: int):
        from flint import acb_mat

        f, _ = self._coeffs(prec)
        pw = self._powers(x)
        return acb_mat([[self._eval(t, pw)] for t in f])

    def jacobian(self, x: Sequence, prec: int):
        from flint import acb_mat

        _, jac = self._coeffs(prec)
        pw = self._powers(x)
        return acb_mat([[self._eval(t, pw) for t in row] for row in jac])

    # ----------------------------------------------------------- complex double precision

    @staticmethod
    def _feval(terms: list, x: np.ndarray) -> complex:
        s = 0j
        for c, exps in terms:
            t = c
            for i, e in enumerate(exps):
                if e:
                    t *= x[i] ** e
            s += t
        return s

    def fjacobian(self, x: np.ndarray) -> np.ndarray:
        _, jac = self._approx()
        return np.array([[self._feval(t, x) for t in row] for row in jac])


# ----------------------------------------------------------------------------- helpers

def _acb_vec(x: np.ndarray) -> list:
    from flint import acb

    return [acb(float(z.real), float(z.imag)) for z in np.asarray(x, dtype=complex)]


def _to_complex(v: Sequence) -> np.ndarray:
    return np.array([complex(z.mid()) for z in v])


def _size(x: np.ndarray) -> float:
    return max(1.0, float(np.max(np.abs(x)))) if x.size else 1.0


def newton(isys: IntervalSystem, x0: np.ndarray | list, prec: int, real: bool = False
           ) -> list | None:
    """Newton's method at `prec` bits from x0 (complex array or acb list): the converged centre
    as acb midpoints, or None (singular, diverged or not converged). real=True keeps every
    iterate real (for a real system this converges only to a real root)."""
    from flint import acb, acb_mat, ctx

    old = ctx.prec
    ctx.prec = prec
    try:
        x = _acb_vec(x0) if isinstance(x0, np.ndarray) else [acb(z) for z in x0]
        if real:
            x = [acb(z.real) for z in x]
        tol = 2.0 ** (-prec + 12)
        floor = 2.0 ** (-prec / 2)     # below this, a step that stops shrinking is round-off
        prev = math.inf
        for _ in range(MAX_NEWTON):
            fx = isys.value(x, prec)
            try:    # an approximate solve: Newton needs the midpoint, not enclosures
                dx = isys.jacobian(x, prec).solve(fx, algorithm="approx")
            except ZeroDivisionError:
                jm = isys.fjacobian(_to_complex(x))
                try:
                    step = np.linalg.solve(jm, _to_complex([fx[i, 0] for i in range(isys.n)]))
                except np.linalg.LinAlgError:
                    return None
                dx = acb_mat([[acb(complex(s).real, complex(s).imag)] for s in step])
            x = [(x[i] - dx[i, 0]).mid() for i in range(isys.n)]
            if real:
                x = [acb(z.real) for z in x]
            size = max(1.0, max(float(abs(z).mid()) for z in x))
            if not math.isfinite(size) or size > DIVERGED:
                return None
            step_norm = max(float(abs(dx[i, 0]).mid()) for i in range(isys.n))
            if not math.isfinite(step_norm):
                return None
            if step_norm <= tol * size or (step_norm <= floor * size and step_norm > prev / 4):
                return x
            prev = step_norm
        return None
    finally:
        ctx.prec = old


def krawczyk(isys: IntervalSystem, centre: list, r: float, prec: int) -> tuple[bool, list]:
    """Whether K(X) ⊂ int X for the box X of half-width r around the centre (acb midpoints)."""
    from flint import acb, acb_mat, arb, ctx

    old = ctx.prec
    ctx.prec = prec
    try:
        n = isys.n
        box = [acb(arb(c.real.mid(), r), arb(c.imag.mid(), r)) for c in centre]
        eye = acb_mat([[acb(1) if i == j else acb(0) for j in range(n)] for i in range(n)])
        try:    # Y: any approximate inverse (the test uses it as an exact matrix)
            y = isys.jacobian(centre, prec).solve(eye, algorithm="approx")
        except ZeroDivisionError:
            return False, box
        y = acb_mat([[y[i, j].mid() for j in range(n)] for i in range(n)])
        if not all(y[i, j].is_finite() for i in range(n) for j in range(n)):
            return False, box
        fc = isys.value(centre, prec)
        jx = isys.jacobian(box, prec)
        dx = acb_mat([[box[i] - centre[i]] for i in range(n)])
        c = acb_mat([[v] for v in centre])
        k = c - y * fc + (eye - y * jx) * dx
        return all(box[i].contains_interior(k[i, 0]) for i in range(n)), box
    finally:
        ctx.prec = old


def _condition(isys: IntervalSystem, x: np.ndarray) -> float | None:
    try:
        c = float(np.linalg.cond(isys.fjacobian(x)))
    except np.linalg.LinAlgError:
        return None
    return c if math.isfinite(c) and c < 1e300 else None


def certify_centre(isys: IntervalSystem, centre: list, prec: int) -> Root | None:
    """Krawczyk on a tiny box around a Newton-converged centre; None if it fails."""
    x = _to_complex(centre)
    r = _size(x) * 2.0 ** (-0.6 * prec)
    ok, box = krawczyk(isys, centre, r, prec)
    if not ok:
        return None
    is_real = isys.real_coefficients and all(c.imag == 0 for c in centre)
    nonreal = any(not b.imag.contains(0) for b in box)
    return Root(x, r, prec, bool(is_real), bool(nonreal), _condition(isys, x), centre, box)


def certify_start(isys: IntervalSystem, x0: np.ndarray) -> Root | None:
    """A certified root reached from the start point x0 (local coordinates), or None."""
    x0 = np.asarray(x0, dtype=complex)
    if not np.all(np.isfinite(x0)):
        return None
    tries: list[bool] = []
    if isys.real_coefficients and float(np.max(np.abs(x0.imag))) <= NEARLY_REAL * _size(x0):
        tries.append(True)
    tries.append(False)
    for real in tries:
        start: np.ndarray | list = x0
        for prec in PRECISIONS:
            centre = newton(isys, start, prec, real=real)
            if centre is None:
                break
            root = certify_centre(isys, centre, prec)
            if root is not None:
                return root
            start = centre
    return None


def pair_starts(isys: IntervalSystem, x: np.ndarray) -> list[np.ndarray]:
    """Near a singular Jacobian: Newton starts for both roots of a nearly merged pair.

    Along the near-null right singular vector v (J v = σ u), f(x + s v) projected on u is the
    quadratic u^H f(x) + σ s + q s² (q from a second difference); its two roots s give the
    starts x + s v (complex when the pair is). Empty when J is well conditioned."""
    x = np.asarray(x, dtype=complex)
    try:
        jm = isys.fjacobian(x)
        u_, sv, vh = np.linalg.svd(jm)
    except np.linalg.LinAlgError:
        return []
    if not np.all(np.isfinite(sv)) or sv[0] == 0 or sv[-1] / sv[0] > ILL_CONDITIONED:
        return []
    u, v, sigma = u_[:, -1], vh[-1].conj(), sv[-1]
    h = _size(x) * 1e-3 if max(isys.degrees) > 2 else _size(x)

    def f(p: np.ndarray) -> np.ndarray:
        """f in 128-bit arithmetic: near a fold f(x) is all cancellation in double."""
        val = isys.value(_acb_vec(p), PRECISIONS[0])
        return np.array([complex(val[i, 0].mid()) for i in range(isys.n)])

    f0 = f(x)
    q = np.vdot(u, f(x + h * v) + f(x - h * v) - 2 * f0) / (2 * h * h)
    c0 = np.vdot(u, f0)
    if q == 0:
        return [x - c0 / sigma * v] if sigma else []
    disc = np.sqrt(complex(sigma * sigma - 4 * q * c0))
    out = []
    for s in ((-sigma + disc) / (2 * q), (-sigma - disc) / (2 * q)):
        if np.isfinite(s):
            out.append(x + s * v)
    return out


def same_root(isys: IntervalSystem, a: Root, b: Root) -> bool | None:
    """True: one root (a Krawczyk box holding both centres succeeds); False: different roots
    (disjoint boxes); None: overlapping boxes that no single box certifies."""
    if not all(u.overlaps(v) for u, v in zip(a.box, b.box, strict=True)):
        return False
    prec = max(a.prec, b.prec)
    gap = float(np.max(np.abs(a.x - b.x)))
    r = 4 * (gap + a.radius + b.radius)
    ok, _ = krawczyk(isys, a.centre, r, prec)
    return True if ok else None


def conjugate(isys: IntervalSystem, root: Root) -> Root | None:
    """The conjugate of a certified non-real root of a real system, certified."""
    from flint import acb

    if not isys.real_coefficients or root.real:
        return None
    centre = [acb(c.real, -c.imag) for c in root.centre]
    return certify_centre(isys, centre, root.prec)
