"""The problem in SymPy: closure equations of a mechanism (nine, or six reduced) or a generic
system, as one `PolynomialSystem` with a compiled, vectorised residual and Jacobian.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy as sp

from ..mechanisms.base import PAIRS
from ..mechanisms.kinematics import elbow_points, limb_frames
from .case import Case, Mechanism
from .equations import parse_equations


@dataclass(eq=False)
class PolynomialSystem:
    """A square polynomial system f(x) = 0 over C.

    `scale` is the length scale: residuals are reported divided by scale². For the reduced
    mechanism system `lift` maps a point of its six variables to w1..w9.
    """

    name: str
    symbols: tuple[sp.Symbol, ...]
    equations: tuple[sp.Expr, ...]
    scale: float = 1.0
    kind: str = "generic"          # "closure" (nine), "reduced" (six), or "generic"
    lift: Callable[[np.ndarray], np.ndarray] | None = field(default=None, repr=False)

    @property
    def variables(self) -> tuple[str, ...]:
        return tuple(s.name for s in self.symbols)

    @property
    def n(self) -> int:
        return len(self.symbols)

    @cached_property
    def polys(self) -> tuple[sp.Poly, ...]:
        return tuple(sp.Poly(e, *self.symbols) for e in self.equations)

    @cached_property
    def degrees(self) -> tuple[int, ...]:
        return tuple(p.total_degree() for p in self.polys)

    @property
    def total_degree(self) -> int:
        """Bézout number: the number of paths of a total-degree homotopy."""
        return int(np.prod(self.degrees))

    @cached_property
    def _f(self) -> Callable:
        return sp.lambdify(self.symbols, list(self.equations), modules="numpy")

    @cached_property
    def _j(self) -> Callable:
        jac = sp.Matrix(self.equations).jacobian(sp.Matrix(self.symbols))
        return sp.lambdify(self.symbols, [list(r) for r in jac.tolist()], modules="numpy")

    def residual(self, x: np.ndarray) -> np.ndarray:
        """f at points x of shape (..., n) (real or complex): shape (..., m)."""
        x = np.asarray(x)
        shape = x.shape[:-1]
        vals = self._f(*np.moveaxis(x, -1, 0))
        return np.stack([np.broadcast_to(v, shape) for v in vals], axis=-1).astype(
            np.result_type(x.dtype, float))

    def jacobian(self, x: np.ndarray) -> np.ndarray:
        """Jacobian at points x of shape (..., n): shape (..., m, n)."""
        x = np.asarray(x)
        shape = x.shape[:-1]
        rows = self._j(*np.moveaxis(x, -1, 0))
        return np.stack([np.stack([np.broadcast_to(v, shape) for v in r], axis=-1)
                         for r in rows], axis=-2).astype(np.result_type(x.dtype, float))


# ----------------------------------------------------------------------------- mechanism

def closure_equations(mech: Mechanism, exact: bool = False) -> tuple[tuple[sp.Symbol, ...],
                                                                       list[sp.Expr]]:
    """The nine closure equations in w1..w9, in the order: three linear (limb planes through
    the joints, (C_i − B_i)·u_i), three legs |C_i − B_i|² − r_i², three platform sides
    |C1−C2|² − s12², |C2−C3|² − s23², |C3−C1|² − s31².

    With exact=True every float of the data becomes the rational it equals and B_i is computed
    from them in exact arithmetic (only cos q_i, sin q_i and the limb frames are the rounded
    doubles); certificates use rrs3bench.model.exact, which encloses those too.
    """
    w = sp.symbols("w1:10")
    c = [sp.Matrix(w[3 * i:3 * i + 3]) for i in range(3)]
    kind = mech.kind_object
    radii = kind.radii(mech)
    u = mech.joint_axes
    if exact:
        from .exact import fmpq_of

        def num(x: float) -> sp.Expr:
            return _rational(fmpq_of(float(x)))

        e_f, f_f = limb_frames(mech)
        ef = [(tuple(fmpq_of(x) for x in e_f[i]), tuple(fmpq_of(x) for x in f_f[i]))
              for i in range(3)]
        planes = [[_rational(x) for x in kind.plane_point(mech, i, fmpq_of)] for i in range(3)]
        b = [[_rational(x) for x in kind.exact_centre(mech, i, fmpq_of, *ef[i])]
             for i in range(3)]
    else:
        def num(x: float) -> sp.Expr:
            return sp.Float(float(x), 17)

        planes = [[num(x) for x in row] for row in kind.plane_points(mech)]
        b = [[num(x) for x in row] for row in elbow_points(mech)]
    eqs: list[sp.Expr] = []
    for i in range(3):
        eqs.append(sp.expand(sum((c[i][k] - planes[i][k]) * num(u[i, k]) for k in range(3))))
    for i in range(3):
        d = [c[i][k] - b[i][k] for k in range(3)]
        eqs.append(sp.expand(sum(x * x for x in d) - num(radii[i]) ** 2))
    for i, j in PAIRS:
        d = [c[i][k] - c[j][k] for k in range(3)]
        eqs.append(sp.expand(sum(x * x for x in d) - num(mech.platform_sides[i]) ** 2))
    return w, eqs


def _rational(x) -> sp.Rational:
    """A python-flint fmpq as a SymPy Rational."""
    return sp.Rational(int(x.p), int(x.q))


def mechanism_system(case: Case, exact: bool = False) -> PolynomialSystem:
    """The nine closure equations of a mechanism case."""
    w, eqs = closure_equations(case.mechanism, exact)
    return PolynomialSystem(case.name, tuple(w), tuple(eqs), case.scale, "closure")


def reduced_system(case: Case, exact: bool = False) -> PolynomialSystem:
    """The six quadratics left after solving the three linear equations, as the source paper does.

    Limb i's plane equation is solved for the coordinate of C_i with the largest |u_i| component;
    `lift` rebuilds w1..w9 from the six remaining variables.
    """
    mech = case.mechanism
    w, eqs = closure_equations(mech, exact)
    subs: dict[sp.Symbol, sp.Expr] = {}
    for i in range(3):
        j = int(np.argmax(np.abs(mech.joint_axes[i])))
        sym = w[3 * i + j]
        subs[sym] = sp.solve(eqs[i], sym)[0]
    keep = tuple(s for s in w if s not in subs)
    reduced = tuple(sp.expand(e.subs(subs)) for e in eqs[3:])
    exprs = [subs.get(s, s) for s in w]
    back = sp.lambdify(keep, exprs, modules="numpy")

    def lift(x: np.ndarray) -> np.ndarray:
        x = np.asarray(x)
        vals = back(*np.moveaxis(x, -1, 0))
        return np.stack([np.broadcast_to(v, x.shape[:-1]) for v in vals], axis=-1)

    return PolynomialSystem(case.name, keep, reduced, case.scale, "reduced", lift)


# ----------------------------------------------------------------------------- generic

def generic_system(case: Case) -> PolynomialSystem:
    syms, eqs = parse_equations(case.system.variables, case.system.equations, case.file)
    return PolynomialSystem(case.name, syms, tuple(eqs), 1.0, "generic")


def build_system(case: Case, reduced: bool = False, exact: bool = False) -> PolynomialSystem:
    """The case's system: the nine closure equations (or six reduced), or the generic system."""
    if case.is_mechanism:
        return reduced_system(case, exact) if reduced else mechanism_system(case, exact)
    return generic_system(case)
