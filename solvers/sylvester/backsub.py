"""Back-substitution: from the roots of P(t_a) to every solution (t_a, t_b, t_c), polished,
mapped to w1..w9 and checked against all nine closure equations.

For each cluster of roots of P (roots that double precision cannot tell apart, or one multiple
root) with total multiplicity m: t_b from F_ab(t_a, t_b) = 0 (two roots), t_c from
F_bc(t_b, t_c) = 0 (two roots); of the four pairs, those that satisfy the third equation
F_ca(t_c, t_a) = 0 are the candidates. Each is polished by Newton on the full system (polish.py),
and up to m distinct solutions whose θ_a lies nearest to this cluster are kept (on T3 three
distinct solutions share C1, so one root carries three). Anything that fails is recorded.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .closure import closure_residuals, worst_failure
from .polish import Circles, newton, newton_mp, to_w
from .resultant import elimination_order, side_index
from .roots import Root

#: A pair (t_b, t_c) "satisfies the third equation" below this relative residual.
PAIR_TOL = 1e-6
#: A polished solution is accepted below this residual (side equations / scale²).
ACCEPT_TOL = 1e-10
#: Polish again in higher precision above this condition number (solutions close together).
MP_COND = 1e8


@dataclass
class Recovered:
    """One solution: angles, w, multiplicity, residual, condition, how it was polished."""

    theta: np.ndarray
    w: np.ndarray
    multiplicity: int
    residual: float
    condition: float
    precision: str
    cluster: int


@dataclass
class BackSubstitution:
    solutions: list[Recovered]
    removed: list[dict] = field(default_factory=list)
    candidates: int = 0          # (t_b, t_c) pairs tried
    pairs_failing: int = 0       # pairs that did not satisfy the third equation
    mp_polished: int = 0


def side_matrix(fc: np.ndarray, first: int, second: int) -> np.ndarray:
    """M[p][q] = coefficient of t_first^p t_second^q in the side equation joining the two."""
    k, swapped = side_index(first, second)
    return fc[k].T if swapped else fc[k]


def quadratic_roots(c: np.ndarray) -> np.ndarray:
    """Roots of c0 + c1 x + c2 x² (complex), dropping a vanishing leading coefficient."""
    big = np.max(np.abs(c))
    if big == 0:
        return np.array([], dtype=complex)
    co = [c[2], c[1], c[0]]
    while co and abs(co[0]) <= 1e-14 * big:
        co = co[1:]
    if len(co) <= 1:
        return np.array([], dtype=complex)
    return np.roots(co).astype(complex)


def _relative(m: np.ndarray, x: complex, y: complex) -> float:
    px = np.array([1, x, x * x])
    py = np.array([1, y, y * y])
    val = px @ m @ py
    mag = np.abs(px) @ np.abs(m) @ np.abs(py)
    return float(abs(val) / mag) if mag > 0 else float("inf")


def angle_of(t: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """θ = α + 2 atan t (complex)."""
    return alpha + 2 * np.arctan(np.asarray(t, dtype=complex))


def _angle_distance(x: complex, y: complex) -> float:
    d = complex(x - y)
    re = (d.real + np.pi) % (2 * np.pi) - np.pi
    return abs(complex(re, d.imag))


def back_substitute(fc: np.ndarray, alpha: np.ndarray, var: int, clusters: list[list[Root]],
                    circ: Circles) -> BackSubstitution:
    """Every solution over the root clusters of P(t_var) (see the module docstring)."""
    a, b, c = elimination_order(var)
    m_ab, m_bc, m_ca = side_matrix(fc, a, b), side_matrix(fc, b, c), side_matrix(fc, c, a)
    out = BackSubstitution([])
    cand_theta: list[np.ndarray] = []
    cand_info: list[tuple[int, float]] = []
    centres = []
    for cid, cl in enumerate(clusters):
        ta = complex(np.mean([r.value for r in cl]))
        centres.append(angle_of(np.array([ta]), alpha[a:a + 1])[0])
        for tb in quadratic_roots(np.array([1, ta, ta * ta]) @ m_ab):
            for tc in quadratic_roots(np.array([1, tb, tb * tb]) @ m_bc):
                t = np.empty(3, dtype=complex)
                t[a], t[b], t[c] = ta, tb, tc
                cand_theta.append(angle_of(t, alpha))
                cand_info.append((cid, _relative(m_ca, tc, ta)))
    out.candidates = len(cand_theta)
    out.pairs_failing = sum(1 for _, rel in cand_info if rel > PAIR_TOL)
    if not cand_theta:
        for cl in clusters:
            out.removed.append(_lost(cl, 0, "root of P with no finite t_b"))
        return out
    theta, res, cond = newton(circ, np.array(cand_theta))
    centres_arr = np.array(centres)
    for cid, cl in enumerate(clusters):
        mult = sum(r.multiplicity for r in cl)
        idx = sorted((k for k, (ci, _) in enumerate(cand_info) if ci == cid),
                     key=lambda k: cand_info[k][1])
        kept: list[Recovered] = []
        best = np.inf
        for k in idx:
            if len(kept) >= mult:
                break
            if cand_info[k][1] > PAIR_TOL and kept:
                continue
            th, r, kappa, prec = theta[k], float(res[k]), float(cond[k]), "double"
            if not np.all(np.isfinite(th)):
                continue
            if r > ACCEPT_TOL or not np.isfinite(kappa) or kappa > MP_COND:
                th2, r2 = newton_mp(circ, th)
                out.mp_polished += 1
                if np.all(np.isfinite(th2)) and r2 < r:
                    th, r, prec = th2, r2, "mpmath 50 digits"
            best = min(best, r)
            if r > ACCEPT_TOL:
                continue
            near = int(np.argmin([_angle_distance(th[a], z) for z in centres_arr]))
            if near != cid:
                continue
            w = to_w(circ, th[None, :])[0]
            if any(np.max(np.abs(w - s.w)) <= 1e-9 * circ.scale for s in kept):
                continue
            kept.append(Recovered(th, w, 1, r, kappa, prec, cid))
        if kept and len(kept) < mult:
            worst = max(kept, key=lambda s: s.condition if np.isfinite(s.condition) else np.inf)
            worst.multiplicity += mult - len(kept)
        if not kept:
            why = ("root of P with no common (t_b, t_c)" if best == np.inf
                   else f"Newton did not converge (best residual {best:.2g})")
            out.removed.append(_lost(cl, 0, why))
        out.solutions.extend(kept)
    return out


def _lost(cl: list[Root], found: int, why: str) -> dict:
    r = cl[0]
    return {"root": [r.value.real, r.value.imag], "multiplicity": sum(x.multiplicity for x in cl),
            "found": found, "reason": why}


def check_closure(mech, sols: list[Recovered]) -> tuple[list[Recovered], list[dict]]:
    """Keep the solutions that satisfy all nine closure equations; the others are returned as
    removed, naming the worst equation and by how much."""
    if not sols:
        return [], []
    res = closure_residuals(mech, np.array([s.w for s in sols]))
    kept, removed = [], []
    for s, r in zip(sols, res, strict=True):
        why = worst_failure(r)
        if why is None:
            kept.append(s)
        else:
            removed.append({"w9": [float(s.w[8].real), float(s.w[8].imag)], "reason": why})
    return kept, removed
