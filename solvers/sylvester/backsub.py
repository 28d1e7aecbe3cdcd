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
    """Both roots of c0 + c1 x + c2 x² for each row of c (n, 3): (n, 2) complex, NaN where a
    root is at infinity (a vanishing leading coefficient). Stable: no cancellation."""
    c = np.asarray(c, dtype=complex)
    c0, c1, c2 = c[:, 0], c[:, 1], c[:, 2]
    big = np.max(np.abs(c), axis=1)
    out = np.full((c.shape[0], 2), np.nan + 0j)
    quad = np.abs(c2) > 1e-14 * big
    lin = ~quad & (np.abs(c1) > 1e-14 * big)
    with np.errstate(all="ignore"):
        disc = np.sqrt(c1 * c1 - 4 * c2 * c0)
        sgn = np.where((np.conj(c1) * disc).real >= 0, 1.0, -1.0)
        qq = -0.5 * (c1 + sgn * disc)
        r1 = qq / c2
        r2 = np.where(qq != 0, c0 / qq, 0)
        out[quad, 0], out[quad, 1] = r1[quad], r2[quad]
        out[lin, 0] = -c0[lin] / c1[lin]
    return out


def relative_value(m: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """|F(x, y)| / Σ|terms| for F with coefficient matrix m (x^p y^q at [p][q]), elementwise."""
    px = np.stack([np.ones_like(x), x, x * x], axis=-1)
    py = np.stack([np.ones_like(y), y, y * y], axis=-1)
    val = np.abs(np.einsum("np,pq,nq->n", px, m, py))
    mag = np.einsum("np,pq,nq->n", np.abs(px), np.abs(m), np.abs(py))
    with np.errstate(all="ignore"):
        return np.where(mag > 0, val / mag, np.inf)


def angle_of(t: np.ndarray, alpha: np.ndarray) -> np.ndarray:
    """θ = α + 2 atan t (complex)."""
    return alpha + 2 * np.arctan(np.asarray(t, dtype=complex))


def _angle_distance(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    d = np.asarray(x - y, dtype=complex)
    re = (d.real + np.pi) % (2 * np.pi) - np.pi
    return np.abs(re + 1j * d.imag)


def back_substitute(fc: np.ndarray, alpha: np.ndarray, var: int, clusters: list[list[Root]],
                    circ: Circles) -> BackSubstitution:
    """Every solution over the root clusters of P(t_var) (see the module docstring)."""
    a, b, c = elimination_order(var)
    m_ab, m_bc, m_ca = side_matrix(fc, a, b), side_matrix(fc, b, c), side_matrix(fc, c, a)
    out = BackSubstitution([])
    ncl = len(clusters)
    if ncl == 0:
        return out
    ta = np.array([np.mean([r.value for r in cl]) for cl in clusters], dtype=complex)
    tb = quadratic_roots(np.stack([np.ones_like(ta), ta, ta * ta], axis=1) @ m_ab).reshape(-1)
    tc = quadratic_roots(np.stack([np.ones_like(tb), tb, tb * tb], axis=1) @ m_bc).reshape(-1)
    ta4, tb4 = np.repeat(ta, 4), np.repeat(tb, 2)
    cid = np.repeat(np.arange(ncl), 4)
    finite = np.isfinite(tb4) & np.isfinite(tc)
    rel = np.full(4 * ncl, np.inf)
    rel[finite] = relative_value(m_ca, tc[finite], ta4[finite])
    t = np.empty((4 * ncl, 3), dtype=complex)
    t[:, a], t[:, b], t[:, c] = ta4, np.where(finite, tb4, 0), np.where(finite, tc, 0)
    out.candidates = int(np.sum(finite))
    out.pairs_failing = int(np.sum(finite & (rel > PAIR_TOL)))
    start = angle_of(t, alpha)
    theta, res, cond = newton(circ, start)
    centres = angle_of(ta, alpha[a])
    near = np.argmin(_angle_distance(theta[:, a][:, None], centres[None, :]), axis=1)
    w_all = to_w(circ, theta)
    for k_cl, cl in enumerate(clusters):
        mult = sum(r.multiplicity for r in cl)
        idx = [int(k) for k in np.argsort(rel[cid == k_cl]) + 4 * k_cl if finite[k]]
        kept: list[Recovered] = []
        best = np.inf
        for k in idx:
            if len(kept) >= mult:
                break
            if rel[k] > PAIR_TOL and kept:
                continue
            th, r, kappa, prec = theta[k], float(res[k]), float(cond[k]), "double"
            w = w_all[k]
            if not np.all(np.isfinite(th)):
                continue
            if r > ACCEPT_TOL or not np.isfinite(kappa) or kappa > MP_COND:
                # from the unpolished candidate: near a cluster, double-precision Newton may
                # have jumped to the neighbouring solution
                th2, r2 = newton_mp(circ, start[k])
                out.mp_polished += 1
                if np.all(np.isfinite(th2)) and r2 < r:
                    th, r, prec = th2, r2, "mpmath 50 digits"
                    w = to_w(circ, th[None, :])[0]
                    nearest = _angle_distance(th[a], centres)
                    if int(np.argmin(nearest)) != k_cl:
                        continue
                elif near[k] != k_cl:
                    continue
            elif near[k] != k_cl:
                continue
            best = min(best, r)
            if r > ACCEPT_TOL:
                continue
            if any(np.max(np.abs(w - s.w)) <= 1e-9 * circ.scale for s in kept):
                continue
            kept.append(Recovered(th, w, 1, r, kappa, prec, k_cl))
        if kept and len(kept) < mult:
            worst = max(kept, key=lambda s: s.condition if np.isfinite(s.condition) else np.inf)
            worst.multiplicity += mult - len(kept)
        if not kept:
            if abs(abs(ta[k_cl].imag) - 1) < 1e-9 and abs(ta[k_cl].real) < 1e-9:
                why = ("root t = ±i of P: 1 + t² = 0, a point at infinity of the complexified "
                       "circle, not a finite solution")
            elif not idx:
                why = "root of P with no common (t_b, t_c)"
            else:
                why = f"Newton did not converge (best residual {best:.2g})"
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
