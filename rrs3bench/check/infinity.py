"""A mechanism's solutions beyond FAR·scale and at infinity: the rest of the bound 16, proven.

The verdict's bound for a mechanism is 16, the multihomogeneous Bézout number of the half-angle
formulation (rrs3bench.model.exact.halfangle_exact): the isolated roots of its three
biquadratics in (P¹)³, counted with multiplicity, are at most 16, and its roots with every
1 + t_i² ≠ 0 are the finite solutions of the nine closure equations. When fewer than 16 finite
solutions are certified, the others may be at infinity (1 + t_i² = 0: a point at infinity of
circle i) or so far out that no double holds them — beyond FAR·scale (rrs3bench.tolerance),
which every solver and the verdict count as at infinity. This module proves where they are:

- **Simple roots beyond FAR**: roots of the half-angle system certified by the Krawczyk test
  (rrs3bench.check.certify) in ball arithmetic on the case's own data, whose box maps entirely
  beyond FAR·scale (‖C_i − B_i‖₂ = r_i √(|1 − t_i²|² + 4|t_i|²) / |1 + t_i²| bounds it below on
  the box) or holds a point with 1 + t_i² = 0. Newton starts: the circles' points at infinity —
  t_i = ±i on one limb, the other two t from the two side equations through limb i there, where
  the roots at infinity of a nearby degenerate mechanism sit (qhalfpi: q = π/2 and the geometry
  as doubles move them to about 1e15·scale, 1e-16 from t = ±i, where they are well conditioned)
  —, the points that runs reported beyond FAR, and the conjugates (real data).
- **Double roots at infinity**: when the three joint axes are exactly parallel (as the rationals
  the case states; σ_j = ±1 the orientation of u_j against u_1), every circle has the same two
  points at infinity, and t = ±i·(σ_1, σ_2, σ_3) solves the half-angle system with a singular
  Jacobian for any centres, radii and sides (an identity: docs/verdicts.md). Each is proven an
  isolated root of multiplicity exactly 2 in ball arithmetic: the Jacobian has rank 2 there (two
  rows with a non-zero cross product), and with v, u its right and left null vectors,
  uᵀ F''(v, v) ≠ 0 (a fold: the local algebra is C[s]/(s²)).

The certified finite solutions within FAR, the simple roots beyond FAR and twice the double
roots at infinity are distinct roots of the one half-angle system; when they add up to 16 every
isolated solution within FAR·scale is accounted for (rrs3bench.check.verdict).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..mechanisms.base import PAIRS
from ..model.case import Case
from ..model.conditioning import Frame
from ..tolerance import FAR
from .certify import PRECISIONS, IntervalSystem, Root, certify_start, conjugate, same_root


@dataclass
class FarRoot:
    """A simple root of the half-angle system certified beyond FAR·scale (or at infinity)."""

    root: Root                 # in the half-angle variables t
    size: float                # a lower bound of max |w − o| / scale on the box (inf: none)
    at_infinity: bool          # the box holds a point with 1 + t_i² = 0

    def to_json(self) -> dict[str, Any]:
        return {"t": [[float(z.real), float(z.imag)] for z in self.root.x],
                "size_lower_bound": self.size if np.isfinite(self.size) else None,
                "box_meets_infinity": self.at_infinity, "bits": self.root.prec}


@dataclass
class Beyond:
    """What is proven about the roots of the half-angle system beyond FAR·scale."""

    roots: list[FarRoot] = field(default_factory=list)
    doubles: list[tuple[int, int, int]] = field(default_factory=list)   # t = i·pattern
    notes: list[str] = field(default_factory=list)

    @property
    def count(self) -> int:
        """Roots accounted for beyond FAR, with multiplicity."""
        return len(self.roots) + 2 * len(self.doubles)

    def describe(self) -> str:
        """One phrase for the verdict's reason, e.g. '6 simple roots certified beyond
        1e+10·scale (at 8.8e+14 to 1.8e+15·scale)'."""
        parts = []
        if self.roots:
            finite = [r for r in self.roots if not r.at_infinity]
            where = ""
            if finite:
                lo = min(r.size for r in finite)
                hi = max(r.size for r in finite)
                where = (f" (at least {lo:.2g}·scale)" if lo == hi else
                         f" (at least {lo:.2g} to {hi:.2g}·scale)")
            meets = len(self.roots) - len(finite)
            parts.append(f"{len(self.roots)} simple root(s) certified beyond {FAR:.0e}·scale"
                         f"{where}" + (f", {meets} of them possibly at infinity" if meets
                                       else ""))
        if self.doubles:
            parts.append(f"{len(self.doubles)} double root(s) at infinity (t_i = ±i on every "
                         "limb: the three joint axes are exactly parallel, so the circles share "
                         "their points at infinity), each proven of multiplicity exactly 2")
        return " and ".join(parts)

    def to_json(self) -> dict[str, Any]:
        return {"count": self.count, "far": len(self.roots),
                "double_at_infinity": len(self.doubles),
                "roots": [r.to_json() for r in self.roots],
                "doubles": [[[0.0, float(s)] for s in p] for p in self.doubles],
                "notes": list(self.notes)}


def beyond_far(frame: Frame, w: np.ndarray) -> bool:
    """Whether a point (the case's coordinates) lies beyond FAR·scale from the local origin."""
    d = np.abs(np.asarray(w, dtype=complex) - frame.origin)
    return not bool(np.all(np.isfinite(d))) or float(np.max(d)) > FAR * frame.case.scale


def account(case: Case, frame: Frame, points: Sequence[np.ndarray] = ()) -> Beyond:
    """The roots of the case's half-angle system proven beyond FAR·scale (module docstring);
    `points`: candidates in the case's coordinates (runs' points beyond FAR, roots certified
    beyond it)."""
    from ..model.exact import halfangle_exact

    h = halfangle_exact(case.mechanism, frame.centre, frame.length, case.name)
    isys = IntervalSystem(h.system)
    far_local = FAR * case.scale / frame.length
    out = Beyond()
    out.doubles = _double_roots_at_infinity(case, isys, out.notes)
    starts = _starts_at_infinity(h)
    for w in points:
        x = frame.to_local(np.asarray(w, dtype=complex))
        t = h.from_local(x) if np.all(np.isfinite(x)) else None
        if t is not None:
            starts.append(t)
    kept: list[Root] = []
    for s in starts:
        _keep(isys, h, certify_start(isys, s), kept, out, far_local)
    k = 0
    while k < len(kept):                       # conjugates (the data are real)
        _keep(isys, h, conjugate(isys, kept[k]), kept, out, far_local)
        k += 1
    return out


def _keep(isys: IntervalSystem, h, root: Root | None, kept: list[Root], out: Beyond,
          far_local: float) -> None:
    """Add a certified root beyond FAR unless it is one already kept."""
    if root is None:
        return
    size, meets = _size_lower_bound(h, root)
    if not (meets or size > far_local):
        return                                 # a finite root within FAR: the verdict's
    for r in kept:
        if float(np.max(np.abs(r.x - root.x))) > 1e-3 * max(1.0, float(np.max(np.abs(r.x)))):
            continue
        same = same_root(isys, r, root)
        if same is None:
            out.notes.append("two overlapping boxes beyond FAR that no single box certifies: "
                             "counted once")
        if same is not False:
            return
    kept.append(root)
    length_ratio = far_local / FAR             # local units per scale
    out.roots.append(FarRoot(root, size / length_ratio if not meets else float("inf"), meets))


def _size_lower_bound(h, root: Root) -> tuple[float, bool]:
    """(a lower bound of max |x| over the finite points of the box, in local units; whether the
    box holds a point with 1 + t_i² = 0)."""
    from flint import arb, ctx

    old = ctx.prec
    ctx.prec = root.prec
    try:
        best, meets = 0.0, False
        for i, (t, (b, _, _)) in enumerate(zip(root.box, h.circles(root.prec), strict=True)):
            den = 1 + t * t
            if den.contains(0):
                meets = True
                continue
            r = arb(h.radii[i])
            num = r * (abs(1 - t * t) ** 2 + 4 * abs(t) ** 2).sqrt()
            lo = num / abs(den) / arb(3).sqrt() - max(abs(x) for x in b)
            low = float(lo.lower()) if lo.is_finite() else 0.0
            best = max(best, low)
        return best, meets
    finally:
        ctx.prec = old


def _starts_at_infinity(h) -> list[np.ndarray]:
    """Newton starts next to the circles' points at infinity: t_i = ±i, and for each of the two
    other limbs j a root of the side equation F_ij(±i, t_j) (module docstring)."""
    coeffs, exps = h.system.approx, h.system.exponents
    starts = []
    for i in range(3):
        for sign in (1j, -1j):
            others = []
            for k, pair in enumerate(PAIRS):
                if i not in pair:
                    continue
                j = pair[1] if pair[0] == i else pair[0]
                c = [0j, 0j, 0j]
                for coef, e in zip(coeffs[k], exps[k], strict=True):
                    c[e[j]] += coef * sign ** e[i]
                roots = np.roots([c[2], c[1], c[0]]) if any(c) else []
                others.append((j, [z for z in roots if np.isfinite(z)]))
            (j1, r1), (j2, r2) = others
            for x in r1:
                for y in r2:
                    t = np.zeros(3, dtype=complex)
                    t[i], t[j1], t[j2] = sign, x, y
                    starts.append(t)
    return starts


def parallel_orientations(mech) -> tuple[int, int, int] | None:
    """(1, σ_2, σ_3) when the three joint axes are exactly parallel (the case's floats as
    rationals; σ_j the sign of u_1 · u_j), else None."""
    from ..model.exact import fmpq_of

    u = [[fmpq_of(float(x)) for x in ax] for ax in mech.joint_axes]
    signs = [1]
    for j in (1, 2):
        a, b = u[0], u[j]
        cross = (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])
        if any(c != 0 for c in cross):
            return None
        signs.append(1 if a[0] * b[0] + a[1] * b[1] + a[2] * b[2] > 0 else -1)
    return signs[0], signs[1], signs[2]


def _double_roots_at_infinity(case: Case, isys: IntervalSystem, notes: list[str]
                              ) -> list[tuple[int, int, int]]:
    """The double roots at infinity of exactly parallel axes, each proven isolated of
    multiplicity exactly 2 (module docstring)."""
    sigma = parallel_orientations(case.mechanism)
    if sigma is None:
        return []
    out = []
    for s in (1, -1):
        pattern = (s * sigma[0], s * sigma[1], s * sigma[2])
        why = _fold_at(isys, pattern)
        if why is None:
            out.append(pattern)
        else:
            notes.append(f"t = {_show(pattern)}: {why}")
    return out


def _show(pattern: Sequence[int]) -> str:
    return "(" + ", ".join("i" if p > 0 else "−i" for p in pattern) + ")"


def _cross(a: Sequence, b: Sequence) -> list:
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def _fold_at(isys: IntervalSystem, pattern: Sequence[int]) -> str | None:
    """None when t = i·pattern is proven an isolated root of multiplicity exactly 2 (F = 0 and
    det J = 0 there are the identity of parallel axes; the balls are checked to contain 0),
    else why not."""
    from flint import acb, ctx

    for prec in PRECISIONS:
        old = ctx.prec
        ctx.prec = prec
        try:
            p = [acb(0, int(k)) for k in pattern]
            f = isys.value(p, prec)
            if not all(f[k, 0].contains(0) for k in range(3)):
                return "not a root (a ball of F excludes 0): the parallel-axes identity fails"
            jac = isys.jacobian(p, prec)
            if not jac.det().contains(0):
                return "the Jacobian is non-singular there: not the parallel-axes double root"
            rows = [[jac[i, j] for j in range(3)] for i in range(3)]
            cols = [[jac[i, j] for i in range(3)] for j in range(3)]
            v = _nonzero_cross(rows)
            u = _nonzero_cross(cols)
            if v is None or u is None:
                continue                        # rank 2 not proven at this precision
            q = acb(0)
            for k in range(3):
                q += u[k] * _second_derivative(isys, k, p, v, prec)
            if not q.contains(0):
                return None
        finally:
            ctx.prec = old
    return "the second-order test (uᵀ F''(v, v) ≠ 0) did not decide: multiplicity not proven"


def _nonzero_cross(vectors: list[list]) -> list | None:
    for a, b in ((0, 1), (0, 2), (1, 2)):
        c = _cross(vectors[a], vectors[b])
        if any(not z.contains(0) for z in c):
            return c
    return None


def _second_derivative(isys: IntervalSystem, k: int, p: list, v: list, prec: int):
    """vᵀ H_k v at p: the second derivative of equation k along v."""
    from flint import acb

    coeffs = isys.exact.coefficients(prec)[k]
    total = acb(0)
    for c, e in zip(coeffs, isys.exact.exponents[k], strict=True):
        for a in range(len(e)):
            for b in range(len(e)):
                if a == b:
                    if e[a] < 2:
                        continue
                    m = e[a] * (e[a] - 1)
                    ex = list(e)
                    ex[a] -= 2
                else:
                    if e[a] < 1 or e[b] < 1:
                        continue
                    m = e[a] * e[b]
                    ex = list(e)
                    ex[a] -= 1
                    ex[b] -= 1
                mono = acb(1)
                for i, n in enumerate(ex):
                    for _ in range(n):
                        mono = mono * p[i]
                total += c * m * mono * v[a] * v[b]
    return total
