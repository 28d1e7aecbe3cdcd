"""Mixed volume and stable mixed volume of a square polynomial system, from the toolkit's own
mixed cells (no PHCpack, no solver package: the verdict may use these numbers as proven bounds).

Bernstein (BKK): for generic coefficients a square system with supports A_1..A_n has exactly
MV(A_1..A_n) isolated solutions in (C*)^n, and never more. Solutions with zero coordinates are
counted by the *stable* mixed volume SMV (Huber & Sturmfels, "Bernstein's theorem in affine
space", Discrete Comput. Geom. 17, 1997; T. Y. Li and X. Wang, "The BKK root count in C^n",
Math. Comp. 65, 1996): the isolated solutions in C^n, counted with multiplicity, are at most
SMV, and MV <= SMV <= MV(A_1 u {0}, ..., A_n u {0}) (the Li-Wang bound). katsura-6 has mixed
volume 54 and 64 solutions (10 with a zero coordinate): only SMV bounds the affine count.

How it is computed
------------------
Each support point a of A_i is lifted to (a, w_i(a)) with a seeded random w_i (uniform in
[0, 1)). The lower hull of the lifted Minkowski sum induces a regular fine mixed subdivision;
its *mixed cells* are sums C_1 + ... + C_n of one edge C_i = {a_i, b_i} per support such that
for an inner normal alpha in R^n the lifted points a_i, b_i minimise <p, alpha> + w_i(p) over
A_i (for every i), and the edge vectors b_i - a_i are linearly independent. Then

    MV = sum over the mixed cells of |det(b_1 - a_1, ..., b_n - a_n)|.

The cells are found by a depth-first search over one support at a time (the approach of
Gao-Li's MixedVol and of DEMiCs, written here from the papers):

- the candidate edges of a support are its *lower edges*: pairs of points on a common lower
  facet of the lifted support (scipy's qhull; an LP per pair where qhull cannot be used), and
  only the points on a lower facet through an edge bound its normal cone (fewer LP rows);
- a *relation table* says which pairs of edges of two supports fit one inner normal: the lower
  facets of the lifted Minkowski sum of the two (qhull), built where that is cheap (small sums
  or low dimension), otherwise left out;
- a partial choice of k edges puts alpha in an affine subspace of dimension n - k; it is
  extended only while "an inner normal fits every chosen edge" is feasible: the next support's
  candidates are first screened by the lower hull of its points projected to the subspace
  (qhull: an edge must be a lower edge there; it surely fits when a lower facet through it has
  its normal inside the region), then tested by a linear program (scipy.optimize.linprog,
  HiGHS); in two dimensions and on the last line the tests are vectorised intervals, no LP;
- the next support is the one with the fewest edges still compatible with the chosen ones.

Every cell found is checked again from scratch: alpha solved from its n equations, every
support's slack non-negative, no slack ambiguously close to zero (a non-generic lifting is
redrawn from the next seed, and the seed used is in the result). `root_counts(check=True)`
recomputes with a second lifting: a cell missed by the search would lower the count.

The stable mixed volume
-----------------------
The origin is added to every support that lacks it (an *artificial* origin, the last row of
that support) and lifted to the large value M (plus its random part); the other points keep
their random lifting. A cell using no artificial origin is an *original* cell; their volumes
sum to MV. A cell with an artificial origin counts for SMV when it is *stable*: with the
origins lifted to M the cell's inner normal is alpha(M) = alpha' + M * gamma, where gamma solves
<b_i - a_i, gamma> = z_i(a_i) - z_i(b_i) (z = 1 on an artificial origin, else 0); gamma is the
inner normal of the coarse cell of Huber-Sturmfels' 0/1 lifting that contains this cell, and
the cell is stable iff gamma >= 0 (no component of the normal runs to -infinity as M grows;
PHCpack's Is_Stable/Zero_Type test the same by relifting the origins higher). The coordinates
j with gamma_j > 0 are zero on the solutions the cell counts (`MixedCell.zeros`). SMV = MV +
the volumes of the stable cells with an artificial origin. gamma is computed exactly (rational
elimination). "M large enough" is checked, not assumed: every cell must stay a cell for all
larger M (the M-part of every slack, <c - a_i, gamma> + z(c) - z(a_i), exactly >= 0); since the
volumes of the cells at any M sum to the same MV(A_i u {0}), that makes the subdivision the
limiting one. If the check fails M is raised and the cells are recomputed.

The cells are returned as data (`MixedSubdivision.cells`, `MixedCell`) for a polyhedral
homotopy: cell c gives the binomial start system x^(b_i - a_i) = -coef_i(a_i)/coef_i(b_i) with
|det| solutions, and its inner normal gives the powers of t of the toric homotopy.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

import numpy as np
from scipy.optimize import linprog
from scipy.spatial import ConvexHull

#: seed of the random lifting when none is given
DEFAULT_SEED = 0
#: a slack closer to zero than this (relative) makes the lifting non-generic: redraw it
_AMBIGUOUS = 1e-9
#: LP feasibility tolerance used to keep a branch (loose: the final check decides)
_LP_TOL = 1e-7
#: redraws of a non-generic lifting, and raises of the artificial origins' lifting, at most
_MAX_TRIES = 8


@dataclass(frozen=True)
class MixedCell:
    """One fine mixed cell C_1 + ... + C_n of a regular mixed subdivision.

    edges:   for support i, (a, b): row indices into `MixedSubdivision.supports[i]` of the two
             points spanning C_i (a < b).
    normal:  inner normal alpha (float, length n): over support i the lifted value
             <p, alpha> + lifting[i][p] is smallest, and equal, at rows a and b.
    volume:  |det| of the n x n integer matrix with rows supports[i][b] - supports[i][a]: the
             number of solutions of the cell's binomial system (its mixed volume).
    artificial: the cell uses an artificial origin (stable subdivisions only).
    stable:  the cell counts for the stable mixed volume (original cells: True; artificial
             cells: gamma >= 0, see the module docstring; unstable cells are kept, with False).
    gamma_num, gamma_den: (stable subdivisions only) the coarse inner normal gamma =
             gamma_num / gamma_den exactly (integers, gamma_den > 0); () and 1 for a plain
             subdivision.
    zeros:   coordinates (0-based) that vanish on the solutions this cell counts (gamma_j > 0).
    """

    edges: tuple[tuple[int, int], ...]
    normal: np.ndarray = field(repr=False)
    volume: int
    artificial: bool = False
    stable: bool = True
    gamma_num: tuple[int, ...] = ()
    gamma_den: int = 1
    zeros: tuple[int, ...] = ()

    def edge_matrix(self, supports: Sequence[np.ndarray]) -> np.ndarray:
        """The integer matrix whose row i is supports[i][b_i] - supports[i][a_i]."""
        return np.array([supports[i][b] - supports[i][a] for i, (a, b) in enumerate(self.edges)],
                        dtype=np.int64)


@dataclass(frozen=True)
class MixedSubdivision:
    """The mixed cells of the regular fine mixed subdivision induced by a seeded lifting.

    supports:   per equation the exponent vectors (int64, shape (m_i, n)), in the order given;
                where an artificial origin was added it is the last row.
    lifting:    per equation the lifting values (float, shape (m_i,)).
    artificial: per equation, whether its last row is an artificial origin.
    origin_lift: the large lifting M of the artificial origins (None: plain subdivision).
    cells:      every mixed cell (`MixedCell`), original, stable and unstable alike.
    seed:       the seed whose lifting was used (the requested one, or a later one when a
                lifting had to be redrawn); the same seed gives the same cells.
    lps, seconds: the number of linear programs solved and the wall time.
    """

    supports: tuple[np.ndarray, ...]
    lifting: tuple[np.ndarray, ...]
    artificial: tuple[bool, ...]
    origin_lift: float | None
    cells: tuple[MixedCell, ...]
    seed: int
    lps: int = 0
    seconds: float = 0.0

    @property
    def n(self) -> int:
        return len(self.supports)

    @property
    def mixed_volume(self) -> int:
        """Sum of the volumes of the original cells (those without an artificial origin)."""
        return sum(c.volume for c in self.cells if not c.artificial)

    @property
    def stable_mixed_volume(self) -> int:
        """Mixed volume plus the volumes of the stable cells with an artificial origin (equal to
        the mixed volume for a subdivision without artificial origins)."""
        return sum(c.volume for c in self.cells if c.stable)

    @property
    def total_volume(self) -> int:
        """Sum of every cell's volume: MV of the supports as given (with any added origins)."""
        return sum(c.volume for c in self.cells)


@dataclass(frozen=True)
class RootCounts:
    """Mixed volume (bound on the isolated roots in (C*)^n) and stable mixed volume (bound on
    the isolated roots in C^n, with multiplicity), with the subdivision they came from."""

    mixed_volume: int
    stable_mixed_volume: int
    seed: int
    subdivision: MixedSubdivision = field(repr=False)
    checked: bool = False      # recomputed with a second lifting and the plain subdivision

    def as_dict(self) -> dict[str, Any]:
        s = self.subdivision
        return {"mixed_volume": self.mixed_volume,
                "stable_mixed_volume": self.stable_mixed_volume, "seed": self.seed,
                "checked": self.checked, "cells": len(s.cells), "lps": s.lps,
                "seconds": round(s.seconds, 3)}


# ----------------------------------------------------------------------------- supports

def supports_of(system: Any) -> list[np.ndarray]:
    """Exponent vectors per equation (int64 arrays of shape (m_i, n)).

    `system` is a PolynomialSystem (its `.polys`), a sequence of SymPy `Poly` (their
    `monoms()`), or a sequence of sequences of exponent tuples. Terms with a zero coefficient
    are not part of a support (SymPy drops them). The system must be square."""
    polys = getattr(system, "polys", system)
    rows: list[tuple[list[tuple[int, ...]], int | None]] = []
    for p in polys:
        if hasattr(p, "monoms") and hasattr(p, "gens"):
            monoms = [] if p.is_zero else [
                m for m, c in zip(p.monoms(), p.coeffs(), strict=True) if c != 0]
            rows.append((monoms, len(p.gens)))
        else:
            monoms = [tuple(int(e) for e in m) for m in p]
            rows.append((monoms, len(monoms[0]) if monoms else None))
    widths = {w for _, w in rows if w is not None}
    if len(widths) > 1:
        raise ValueError(f"supports of different dimensions {sorted(widths)}")
    n = widths.pop() if widths else 0
    if len(rows) != n or n == 0:
        raise ValueError(f"mixed volumes need a square system: {len(rows)} equations in "
                         f"{n} variables")
    out = []
    for monoms, _ in rows:
        if any(len(m) != n for m in monoms):
            raise ValueError("exponent vectors of different lengths in one support")
        out.append(_unique_rows(np.array(monoms, dtype=np.int64).reshape(len(monoms), n)))
    return out


def _unique_rows(a: np.ndarray) -> np.ndarray:
    seen: dict[tuple[int, ...], None] = {}
    for row in a:
        seen.setdefault(tuple(int(x) for x in row), None)
    return np.array(list(seen), dtype=np.int64).reshape(len(seen), a.shape[1])


# ----------------------------------------------------------------------------- public API

def mixed_volume(system: Any, seed: int = DEFAULT_SEED) -> int:
    """The mixed volume of the system's supports (`supports_of`)."""
    return mixed_subdivision(supports_of(system), seed=seed).mixed_volume


def root_counts(system: Any, seed: int = DEFAULT_SEED, check: bool = False) -> RootCounts:
    """Mixed volume and stable mixed volume, from one stable subdivision (`stable_subdivision`).

    check=True also computes the plain subdivision (seed) and a second stable one (seed + 1, a
    different lifting) and raises RuntimeError unless all three give the same numbers: the
    cells are verified one by one, but a cell missed by the search would lower the count, and
    two liftings missing cells of the same total volume is not a coincidence to expect."""
    sups = supports_of(system)
    sub = stable_subdivision(sups, seed=seed)
    if check:
        plain = mixed_subdivision(sups, seed=seed).mixed_volume
        other = stable_subdivision(sups, seed=seed + 1)
        got = {(sub.mixed_volume, sub.stable_mixed_volume),
               (other.mixed_volume, other.stable_mixed_volume),
               (plain, sub.stable_mixed_volume)}
        if len(got) != 1:
            raise RuntimeError(f"mixed volumes disagree between liftings: plain {plain}, "
                               f"stable seeds {sub.seed} and {other.seed}: "
                               f"{(sub.mixed_volume, sub.stable_mixed_volume)}, "
                               f"{(other.mixed_volume, other.stable_mixed_volume)}")
    return RootCounts(sub.mixed_volume, sub.stable_mixed_volume, sub.seed, sub, check)


def stable_mixed_volume(system: Any, seed: int = DEFAULT_SEED) -> int:
    """The stable mixed volume of the system's supports (`root_counts`)."""
    return root_counts(system, seed).stable_mixed_volume


def mixed_subdivision(supports: Sequence[Any], seed: int = DEFAULT_SEED) -> MixedSubdivision:
    """The mixed cells of the supports as given, for a random lifting drawn from `seed` (the
    next seeds if a lifting turns out non-generic)."""
    sups = [np.asarray(s, dtype=np.int64) for s in supports]
    _check_square(sups)
    t0 = time.perf_counter()
    for k in range(_MAX_TRIES):
        s = seed + k
        lifts = _draw_lifting(sups, s)
        found = _MixedCellSearch(sups, lifts).run()
        if found is not None:
            cells, lps = found
            return MixedSubdivision(tuple(sups), tuple(lifts), (False,) * len(sups), None,
                                    tuple(cells), s, lps, time.perf_counter() - t0)
    raise RuntimeError(f"no generic lifting in {_MAX_TRIES} seeds from {seed}")


def stable_subdivision(supports: Sequence[Any], seed: int = DEFAULT_SEED) -> MixedSubdivision:
    """The mixed cells of the supports with the origin added where missing, lifted high, each
    cell classified as original, stable or unstable (module docstring)."""
    sups = [np.asarray(s, dtype=np.int64) for s in supports]
    _check_square(sups)
    if any((s < 0).any() for s in sups):
        raise ValueError("the stable mixed volume needs non-negative exponents")
    artificial = [not (s == 0).all(axis=1).any() for s in sups]
    aug = [np.vstack([s, np.zeros((1, s.shape[1]), dtype=np.int64)]) if art else s
           for s, art in zip(sups, artificial, strict=True)]
    t0 = time.perf_counter()
    n = len(sups)
    deg = max((int(s.sum(axis=1).max()) for s in sups if len(s)), default=1)
    big = 100.0 * (n + 1) * max(deg, 1)
    tries = 0
    k = 0
    while tries < 2 * _MAX_TRIES:
        tries += 1
        s = seed + k
        lifts = _draw_lifting(aug, s)
        for w, art in zip(lifts, artificial, strict=True):
            if art:
                w[-1] += big
        found = _MixedCellSearch(aug, lifts).run()
        if found is None:        # non-generic lifting: the next seed
            k += 1
            continue
        cells, lps = found
        classified = [_classify(c, aug, artificial) for c in cells]
        if any(c is None for c in classified):     # M too small: raise it, same seed
            big *= 100.0
            continue
        return MixedSubdivision(tuple(aug), tuple(lifts), tuple(artificial), big,
                                tuple(classified), s, lps, time.perf_counter() - t0)
    raise RuntimeError(f"no generic lifting with the origins lifted high enough from seed {seed}")


def _check_square(sups: list[np.ndarray]) -> None:
    n = len(sups)
    for s in sups:
        if s.ndim != 2 or s.shape[1] != n:
            raise ValueError(f"mixed volumes need n supports of points in Z^n (n = {n}); got "
                             f"shape {s.shape}")


def _draw_lifting(sups: list[np.ndarray], seed: int) -> list[np.ndarray]:
    rng = np.random.default_rng([0x6D76, int(seed)])
    return [rng.random(len(s)) for s in sups]


# ----------------------------------------------------------------------------- stable cells

def _classify(cell: MixedCell, sups: list[np.ndarray], artificial: list[bool]) -> MixedCell | None:
    """The cell with its coarse normal gamma and stability, or None when some slack's M-part
    is negative (the artificial origins are not lifted high enough for this cell to persist)."""
    n = len(sups)

    def z(i: int, p: int) -> int:
        return 1 if artificial[i] and p == len(sups[i]) - 1 else 0

    uses = any(z(i, a) or z(i, b) for i, (a, b) in enumerate(cell.edges))
    e = cell.edge_matrix(sups)
    r = np.array([z(i, a) - z(i, b) for i, (a, b) in enumerate(cell.edges)], dtype=np.int64)
    num, den = _solve_integer(e, r)          # gamma = num / den, den > 0
    for i, (a, _b) in enumerate(cell.edges):
        # den * (M-part of the slack of every point c): <c - a, num> + den * (z(c) - z(a))
        zc = np.zeros(len(sups[i]), dtype=object)
        if artificial[i]:
            zc[-1] = 1
        diff = [sum(int(x) * g for x, g in zip(row, num, strict=True))
                for row in (sups[i] - sups[i][a])]
        part = [d + den * (int(zc[p]) - z(i, a)) for p, d in enumerate(diff)]
        if min(part) < 0:
            return None
    stable = all(g >= 0 for g in num) if uses else True
    zeros = tuple(j for j in range(n) if num[j] > 0)
    return MixedCell(cell.edges, cell.normal, cell.volume, uses, stable, tuple(num), den, zeros)


def _solve_integer(e: np.ndarray, r: np.ndarray) -> tuple[list[int], int]:
    """x = num / den with e x = r exactly (e a nonsingular integer matrix), den > 0."""
    n = len(e)
    m = [[Fraction(int(v)) for v in row] + [Fraction(int(rv))]
         for row, rv in zip(e, r, strict=True)]
    for col in range(n):
        piv = next(k for k in range(col, n) if m[k][col] != 0)
        m[col], m[piv] = m[piv], m[col]
        p = m[col][col]
        m[col] = [v / p for v in m[col]]
        for k in range(n):
            if k != col and m[k][col] != 0:
                f = m[k][col]
                m[k] = [vk - f * vc for vk, vc in zip(m[k], m[col], strict=True)]
    x = [m[k][n] for k in range(n)]
    den = 1
    for v in x:
        den = den * v.denominator // _gcd(den, v.denominator)
    return [int(v * den) for v in x], den


def _gcd(a: int, b: int) -> int:
    while b:
        a, b = b, a % b
    return a


# ----------------------------------------------------------------------------- the search

class _MixedCellSearch:
    """Depth-first search for the mixed cells of lifted supports (module docstring)."""

    def __init__(self, sups: list[np.ndarray], lifts: list[np.ndarray]) -> None:
        self.sups = sups
        self.pts = [s.astype(float) for s in sups]
        self.w = lifts
        self.n = len(sups)
        self.lps = 0
        self.lps_highs = 0      # of those, the ones the compiled test left to HiGHS
        self.cells: list[MixedCell] = []
        #: (support, a, b) -> the points whose inequalities bound the edge's normal cone
        self.near: dict[tuple[int, int, int], np.ndarray] = {}

    # -- linear programs

    def _feasible(self, a_ub: np.ndarray, b_ub: np.ndarray, a_eq: np.ndarray | None = None,
                  b_eq: np.ndarray | None = None) -> bool:
        """Is {t : a_ub t <= b_ub, a_eq t = b_eq} non-empty (up to the LP tolerance)?"""
        d = a_ub.shape[1] if a_ub.size else (a_eq.shape[1] if a_eq is not None else 0)
        if d == 0:
            ok = (b_ub >= -_LP_TOL).all()
            if a_eq is not None:
                ok = ok and (np.abs(b_eq) <= _LP_TOL).all()
            return bool(ok)
        self.lps += 1
        quick = _quick_feasible(a_ub, b_ub, a_eq, b_eq, d)
        if quick is not None:
            return quick
        self.lps_highs += 1
        res = linprog(np.zeros(d), A_ub=a_ub if a_ub.size else None,
                      b_ub=b_ub if a_ub.size else None, A_eq=a_eq, b_eq=b_eq,
                      bounds=(None, None), method="highs")
        return res.status == 0

    def _rows(self, i: int, a: int, b: int, alpha0: np.ndarray, basis: np.ndarray
              ) -> tuple[np.ndarray, np.ndarray]:
        """Inequalities <p_a - p_c, alpha> <= w_c - w_a (c != a, b) of support i in the
        coordinates t of alpha = alpha0 + basis t."""
        p, w = self.pts[i], self.w[i]
        keep = self.near.get((i, a, b))
        if keep is None:
            keep = np.ones(len(p), dtype=bool)
            keep[[a, b]] = False
        g = p[a] - p[keep]
        h = w[keep] - w[a] - g @ alpha0
        return g @ basis, h

    # -- the pieces of the search

    def _lifted_lower_faces(self, idx: list[int]) -> list[np.ndarray] | None:
        """Per support of `idx` (one or two) the boolean matrix points x lower facets of their
        lifted Minkowski sum (`_lower_faces`), or None."""
        found = _lower_faces([self.pts[i] for i in idx], [self.w[i] for i in idx])
        return None if found is None else found[0]

    def _lower_edges(self, i: int) -> list[tuple[int, int]]:
        m = len(self.pts[i])
        if m < 3:
            return [(0, 1)] if m == 2 else []
        faces = self._lifted_lower_faces([i])
        if faces is not None:
            mask = faces[0]
            mi = mask.astype(np.int64)
            both = (mi @ mi.T) > 0                          # a and b on one lower facet
            ia, ib = np.nonzero(np.triu(both, 1))
            out = []
            for a, b in zip(ia.tolist(), ib.tolist(), strict=True):
                # the points on a lower facet through the edge: the only inequalities of the
                # edge's normal cone that are not implied by others
                near = mask[:, mask[a] & mask[b]].any(axis=1)
                near[[a, b]] = False
                self.near[(i, a, b)] = np.flatnonzero(near)
                out.append((a, b))
            return out
        eye, zero = np.eye(self.n), np.zeros(self.n)
        out = []
        for a in range(m):
            for b in range(a + 1, m):
                g, h = self._rows(i, a, b, zero, eye)
                v = self.pts[i][b] - self.pts[i][a]
                if self._feasible(g, h, v[None, :], np.array([self.w[i][a] - self.w[i][b]])):
                    out.append((a, b))
        return out

    def _table_affordable(self, i: int, j: int) -> bool:
        """qhull on the lifted sum of two supports costs about (points)^(dimension / 2): the
        relation table is built where that is cheap; elsewhere the search does without it."""
        size = len(self.pts[i]) * len(self.pts[j])
        if size <= 40:
            return True
        rank = np.linalg.matrix_rank(np.vstack([self.pts[i] - self.pts[i][0],
                                                self.pts[j] - self.pts[j][0]]))
        return size <= 120 and rank <= 7

    def _relation(self, i: int, j: int) -> tuple[list[set[int]], list[set[int]]]:
        """Which lower edges of supports i and j fit one inner normal (the relation table)."""
        ei, ej = self.edges[i], self.edges[j]
        faces = self._lifted_lower_faces([i, j])
        if faces is not None:
            mi, mj = faces
            on_i = np.array([mi[a] & mi[b] for a, b in ei]).astype(np.int64)   # edges x facets
            on_j = np.array([mj[a] & mj[b] for a, b in ej]).astype(np.int64)
            both = (on_i @ on_j.T) > 0
            vi = np.array([self.pts[i][b] - self.pts[i][a] for a, b in ei])
            vj = np.array([self.pts[j][b] - self.pts[j][a] for a, b in ej])
            # independent edge vectors only: |vi|^2 |vj|^2 - (vi.vj)^2 > 0 (integers)
            gram = (vi * vi).sum(1)[:, None] * (vj * vj).sum(1)[None, :] - (vi @ vj.T) ** 2
            both &= gram > 0.5
            tab_ij = [set(np.flatnonzero(row).tolist()) for row in both]
            tab_ji = [set(np.flatnonzero(col).tolist()) for col in both.T]
            return tab_ij, tab_ji
        tab_ij = [set() for _ in ei]
        tab_ji = [set() for _ in ej]
        for x, e in enumerate(ei):
            for y, f in enumerate(ej):
                if self._compatible(i, e, j, f):
                    tab_ij[x].add(y)
                    tab_ji[y].add(x)
        return tab_ij, tab_ji

    def _compatible(self, i: int, e: tuple[int, int], j: int, f: tuple[int, int]) -> bool:
        eye = np.eye(self.n)
        zero = np.zeros(self.n)
        gi, hi = self._rows(i, *e, zero, eye)
        gj, hj = self._rows(j, *f, zero, eye)
        vi = self.pts[i][e[1]] - self.pts[i][e[0]]
        vj = self.pts[j][f[1]] - self.pts[j][f[0]]
        a_eq = np.vstack([vi, vj])
        if np.linalg.matrix_rank(a_eq) < 2:
            return False
        b_eq = np.array([self.w[i][e[0]] - self.w[i][e[1]], self.w[j][f[0]] - self.w[j][f[1]]])
        return self._feasible(np.vstack([gi, gj]), np.concatenate([hi, hj]), a_eq, b_eq)

    def run(self) -> tuple[list[MixedCell], int] | None:
        n = self.n
        self.edges = [self._lower_edges(i) for i in range(n)]
        if any(not e for e in self.edges):
            return [], self.lps
        self.compat: dict[tuple[int, int], list[set[int]]] = {}
        if n > 1:
            for i in range(n):
                for j in range(i + 1, n):
                    if self._table_affordable(i, j):
                        self.compat[(i, j)], self.compat[(j, i)] = self._relation(i, j)
        self.ambiguous = False
        cand = {i: set(range(len(self.edges[i]))) for i in range(n)}
        self._dfs({}, np.zeros(n), np.eye(n), np.zeros((0, n)), np.zeros(0), cand)
        if self.ambiguous:
            return None
        return self.cells, self.lps

    def _dfs(self, chosen: dict[int, int], alpha0: np.ndarray, basis: np.ndarray,
             g: np.ndarray, h: np.ndarray, cand: dict[int, set[int]]) -> None:
        """chosen: support -> edge index; alpha = alpha0 + basis t with g t <= h (the chosen
        supports' inequalities); cand: per unchosen support the indices of its edges compatible
        with every chosen edge. Extends by the support with the fewest candidates."""
        if self.ambiguous:
            return
        j = min(cand, key=lambda s: (len(cand[s]), s))
        if not cand[j]:
            return
        d = basis.shape[1]
        todo = sorted(cand[j])
        if d == 1:
            self._leaf(j, chosen, alpha0, basis[:, 0], g[:, 0], h, todo)
            return
        sure: set[int] = set()
        if d == 2:
            todo = self._plane(j, todo, alpha0, basis, g, h)
            sure = set(todo)
        elif len(todo) > 1:
            todo, sure = self._screen(j, todo, alpha0, basis, g, h)
        p, w = self.pts[j], self.w[j]
        for y in todo:
            a, b = self.edges[j][y]
            v = p[b] - p[a]
            q = v @ basis                                   # the new equation q.t = rhs
            if np.linalg.norm(q) <= 1e-9 * max(1.0, np.linalg.norm(v)):
                continue                                    # edge dependent on the chosen ones
            rhs = w[a] - w[b] - v @ alpha0
            gj, hj = self._rows(j, a, b, alpha0, basis)
            t0 = q * (rhs / (q @ q))
            _, _, vt = np.linalg.svd(q[None, :])
            sub = vt[1:].T                                  # d x (d-1), orthonormal, q.sub = 0
            gg = np.vstack([g, gj])
            hh = np.concatenate([h, hj]) - gg @ t0
            gg = gg @ sub
            if y not in sure and not self._region_feasible(gg, hh):
                continue
            new_cand = {s: (c & self.compat[(j, s)][y]) if (j, s) in self.compat else c
                        for s, c in cand.items() if s != j}
            self._dfs({**chosen, j: y}, alpha0 + basis @ t0, basis @ sub, gg, hh, new_cand)

    def _node_lines(self, j: int, todo: list[int], alpha0: np.ndarray, basis: np.ndarray):
        """Support j at a node: lifted values base + slope.t of its points, and per candidate
        edge (a, b) the equation q.t = rhs of L_a = L_b."""
        p, w = self.pts[j], self.w[j]
        slope = p @ basis
        base = p @ alpha0 + w
        e = np.array([self.edges[j][y] for y in todo], dtype=np.int64)
        a, b = e[:, 0], e[:, 1]
        return slope, base, a, b, slope[b] - slope[a], base[a] - base[b]

    def _leaf(self, j: int, chosen: dict[int, int], alpha0: np.ndarray, u: np.ndarray,
              g: np.ndarray, h: np.ndarray, todo: list[int]) -> None:
        """alpha = alpha0 + t u on a line, g t <= h: the candidate edges of the last support j
        where its lower envelope breaks inside the interval are the cells (vectorised)."""
        scale = 1.0 + np.abs(h).max(initial=0.0)
        pos, neg = g > 1e-12, g < -1e-12
        hi = (h[pos] / g[pos]).min(initial=np.inf)
        lo = (h[neg] / g[neg]).max(initial=-np.inf)
        if (h[~(pos | neg)] < -_LP_TOL * scale).any() or lo > hi + _LP_TOL * scale:
            return
        slope, base, a, b, q, rhs = self._node_lines(j, todo, alpha0, u[:, None])
        q = q[:, 0]
        ok = np.abs(q) > 1e-12 * (1.0 + np.abs(slope).max())
        t = np.where(ok, rhs / np.where(ok, q, 1.0), 0.0)
        tol = _LP_TOL * (1.0 + np.abs(t))
        ok &= (t >= lo - tol) & (t <= hi + tol)
        vals = base[None, :] + t[:, None] * slope[None, :, 0]   # candidates x points
        ref = vals[np.arange(len(t)), a]
        ok &= (vals >= ref[:, None] - _LP_TOL * (1.0 + np.abs(vals).max(axis=1))[:, None]).all(1)
        for y, good in zip(todo, ok, strict=True):
            if good:
                self._cell({**chosen, j: y})

    def _plane(self, j: int, todo: list[int], alpha0: np.ndarray, basis: np.ndarray,
               g: np.ndarray, h: np.ndarray) -> list[int]:
        """A node in two dimensions: the candidate edges of support j whose line q.t = rhs
        meets the region g t <= h and support j's own inequalities (vectorised interval test)."""
        slope, base, a, b, q, rhs = self._node_lines(j, todo, alpha0, basis)
        qn = np.linalg.norm(q, axis=1)
        ok = qn > 1e-9
        qn = np.where(ok, qn, 1.0)
        t0 = q * (rhs / qn**2)[:, None]                     # K x 2
        u = np.stack([-q[:, 1], q[:, 0]], axis=1) / qn[:, None]
        # rows coef * s <= const along t = t0 + s u: the region's, then support j's
        coef = [u @ g.T] if len(g) else []
        const = [h[None, :] - t0 @ g.T] if len(g) else []
        ds = slope[None, :, :] - slope[a][:, None, :]        # K x m x 2
        db = base[None, :] - base[a][:, None]                # K x m
        coef.append(-(ds * u[:, None, :]).sum(axis=2))
        const.append(db + (ds * t0[:, None, :]).sum(axis=2))
        cf = np.concatenate(coef, axis=1)
        ct = np.concatenate(const, axis=1)
        k = np.arange(len(todo))
        off = cf.shape[1] - len(base)
        ct[k, off + a] = np.inf                             # a and b themselves: no row
        ct[k, off + b] = np.inf
        cf[k, off + a] = 0.0
        cf[k, off + b] = 0.0
        tol = _LP_TOL * (1.0 + np.abs(np.where(np.isfinite(ct), ct, 0.0)).max(axis=1))
        pos, neg = cf > 1e-12, cf < -1e-12
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = ct / np.where(pos | neg, cf, 1.0)
        hi = np.where(pos, ratio, np.inf).min(axis=1)
        lo = np.where(neg, ratio, -np.inf).max(axis=1)
        flat_bad = (~(pos | neg) & (ct < -tol[:, None])).any(axis=1)
        ok &= ~flat_bad & (lo <= hi + tol)
        return [y for y, good in zip(todo, ok, strict=True) if good]

    def _screen(self, j: int, todo: list[int], alpha0: np.ndarray, basis: np.ndarray,
                g: np.ndarray, h: np.ndarray) -> tuple[list[int], set[int]]:
        """Screen the candidate edges of support j at a node without LPs: an edge can extend the
        node only if it is a lower edge of j's lifted points projected to the node's subspace
        (alpha = alpha0 + basis t: point c becomes (c.basis, c.alpha0 + w(c))); it surely
        extends it when a lower facet through it has its normal t inside the node's region."""
        p, w = self.pts[j], self.w[j]
        found = _lower_faces([p @ basis], [p @ alpha0 + w])
        if found is None or found[1] is None:
            return todo, set()
        (mask,), normals = found
        edges = np.array([self.edges[j][y] for y in todo])
        on = mask[edges[:, 0]] & mask[edges[:, 1]]          # edges x facets
        keep = on.any(axis=1)
        tol = _LP_TOL * (1.0 + np.abs(h).max(initial=0.0))
        inside = (g @ normals.T <= h[:, None] + tol).all(axis=0) if len(g) else \
            np.ones(len(normals), dtype=bool)
        surely = (on & inside[None, :]).any(axis=1)
        kept = [y for y, k in zip(todo, keep, strict=True) if k]
        return kept, {y for y, k in zip(todo, surely, strict=True) if k}

    def _region_feasible(self, g: np.ndarray, h: np.ndarray) -> bool:
        """Is {t : g t <= h} non-empty? Directly in one and two dimensions, else an LP."""
        d = g.shape[1]
        tol = _LP_TOL * (1.0 + np.abs(h).max(initial=0.0))
        norms = np.linalg.norm(g, axis=1)
        flat = norms <= 1e-12
        if (h[flat] < -tol).any():
            return False
        g, h = g[~flat], h[~flat]
        if d == 1:
            g = g[:, 0]
            pos, neg = g > 0, g < 0
            hi = (h[pos] / g[pos]).min(initial=np.inf)
            lo = (h[neg] / g[neg]).max(initial=-np.inf)
            return bool(lo <= hi + tol)
        if d == 2:
            return _feasible_2d(g, h, tol)
        return self._feasible(g, h)
    def _cell(self, chosen: dict[int, int]) -> None:
        """Check a candidate cell from scratch and record it."""
        edges = tuple(self.edges[i][chosen[i]] for i in range(self.n))
        e = np.array([self.sups[i][b] - self.sups[i][a] for i, (a, b) in enumerate(edges)],
                     dtype=np.int64)
        det = _int_det(e)
        if det == 0:
            return
        r = np.array([self.w[i][a] - self.w[i][b] for i, (a, b) in enumerate(edges)])
        alpha = np.linalg.solve(e.astype(float), r)
        worst = np.inf
        for i, (a, b) in enumerate(edges):
            vals = self.pts[i] @ alpha + self.w[i]
            scale = 1.0 + np.abs(vals).max()
            others = np.delete(vals - vals[a], [a, b]) / scale
            if others.size:
                worst = min(worst, float(others.min()))
        if worst < -_AMBIGUOUS:
            return                                          # not a cell (LP tolerance let it in)
        if worst <= _AMBIGUOUS:
            self.ambiguous = True                           # a tie: the lifting is not generic
            return
        self.cells.append(MixedCell(edges, alpha, abs(det)))


def _lower_faces(pts: list[np.ndarray], ws: list[np.ndarray]
                 ) -> tuple[list[np.ndarray], np.ndarray | None] | None:
    """The lower facets of the Minkowski sum of the lifted point sets (pts[k], ws[k]) (points in
    R^D, lifting values), by qhull: per point set a boolean matrix points x facets (which points
    minimise the facet's inner normal (alpha, 1)) and the normals alpha (facets x D); normals
    None when the lifting is affine on the sum (one lower face, everything on it). None when
    qhull cannot be used."""
    dim = pts[0].shape[1]
    sums = np.zeros((1, dim + 1))
    for p, w in zip(pts, ws, strict=True):
        lifted = np.hstack([p, w[:, None]])
        sums = (sums[:, None, :] + lifted[None, :, :]).reshape(-1, dim + 1)
    centre = sums.mean(axis=0)
    _, sv, vt = np.linalg.svd(sums - centre, full_matrices=False)
    rank = int((sv > 1e-9 * max(1.0, sv[0])).sum())
    flat_sv = np.linalg.svd(sums[:, :-1] - centre[:-1], compute_uv=False)
    flat = int((flat_sv > 1e-9 * max(1.0, flat_sv[0] if len(flat_sv) else 0.0)).sum())
    if rank == flat:
        # the lifting is affine on the sum: the whole sum is one lower face
        return [np.ones((len(p), 1), dtype=bool) for p in pts], None
    if rank < 2:
        return None
    basis = vt[:rank]
    try:
        hull = ConvexHull((sums - centre) @ basis.T)
    except Exception:   # noqa: BLE001 - qhull's errors: the caller uses LPs instead
        return None
    outward = hull.equations[:, :-1] @ basis           # in R^(D+1), inside the span
    outward = outward[outward[:, -1] < -1e-12]         # the lower facets
    if not len(outward):
        return None
    alpha = outward[:, :-1] / outward[:, -1:]          # inner normals (alpha, 1)
    _, first = np.unique(np.round(alpha, 7), axis=0, return_index=True)
    alpha = alpha[np.sort(first)]                      # one per facet (qhull splits them)
    masks = []
    for p, w in zip(pts, ws, strict=True):
        vals = p @ alpha.T + w[:, None]                 # points x facets
        tol = 1e-9 * (1.0 + np.abs(vals).max(axis=0))
        masks.append(vals <= vals.min(axis=0) + tol)
    return masks, alpha


def _feasible_2d(g: np.ndarray, h: np.ndarray, tol: float) -> bool:
    """Is the polygon {t in R^2 : g t <= h} non-empty? It is bounded by a large box; a non-empty
    bounded polygon has a vertex, an intersection of two of its lines: test them all."""
    big = 1e6 * (1.0 + np.abs(h).max(initial=0.0))
    g = np.vstack([g, np.eye(2), -np.eye(2)])
    h = np.concatenate([h, [big] * 4])
    ia, ib = np.triu_indices(len(g), 1)
    det = g[ia, 0] * g[ib, 1] - g[ia, 1] * g[ib, 0]
    ok = np.abs(det) > 1e-12 * np.linalg.norm(g[ia], axis=1) * np.linalg.norm(g[ib], axis=1)
    ia, ib, det = ia[ok], ib[ok], det[ok]
    x = (h[ia] * g[ib, 1] - h[ib] * g[ia, 1]) / det
    y = (g[ia, 0] * h[ib] - g[ib, 0] * h[ia]) / det
    viol = g @ np.vstack([x, y]) - h[:, None]
    return bool((viol.max(axis=0) <= tol).any())


def _int_det(e: np.ndarray) -> int:
    """Exact determinant of a small integer matrix (fraction-free Bareiss elimination)."""
    m = [[int(v) for v in row] for row in e]
    n = len(m)
    sign, prev = 1, 1
    for k in range(n - 1):
        if m[k][k] == 0:
            sw = next((i for i in range(k + 1, n) if m[i][k] != 0), None)
            if sw is None:
                return 0
            m[k], m[sw] = m[sw], m[k]
            sign = -sign
        for i in range(k + 1, n):
            for j in range(k + 1, n):
                m[i][j] = (m[i][j] * m[k][k] - m[i][k] * m[k][j]) // prev
        prev = m[k][k]
    return sign * m[n - 1][n - 1] if n else 1


def _quick_feasible(a_ub: np.ndarray, b_ub: np.ndarray, a_eq: np.ndarray | None,
                    b_eq: np.ndarray | None, d: int) -> bool | None:
    """The compiled phase-I test (lp_kernel.py) on {t : a_ub t <= b_ub, a_eq t = b_eq}, the
    equalities eliminated first (t = t0 + N z over their null space); None when it is not sure
    (then HiGHS decides). A wrong "infeasible" would lose cells, so it is said only with a
    margin of 10 times the LP tolerance on the rows scaled to unit norm."""
    from .lp_kernel import FEASIBLE, INFEASIBLE, phase1

    h = np.asarray(b_ub, dtype=float).reshape(-1)
    g = np.asarray(a_ub, dtype=float).reshape(len(h), d)
    if a_eq is not None and len(a_eq):
        u, sv, vt = np.linalg.svd(np.asarray(a_eq, dtype=float))
        rank = int((sv > 1e-10 * max(sv[0], 1.0)).sum())
        t0 = vt[:rank].T @ ((u[:, :rank].T @ b_eq) / sv[:rank])
        if np.abs(a_eq @ t0 - b_eq).max() > _LP_TOL * (1.0 + np.abs(b_eq).max()):
            return None                         # inconsistent or ill-conditioned equalities
        null = vt[rank:].T
        h = h - g @ t0
        g = g @ null
        if g.shape[1] == 0:
            return bool((h >= -_LP_TOL).all()) if (h >= -_LP_TOL).all() or (
                h < -10 * _LP_TOL).any() else None
    scale = 1.0 + np.abs(h).max(initial=0.0) / (1.0 + np.linalg.norm(g, axis=1).max(
        initial=0.0))
    r = phase1(np.ascontiguousarray(g), np.ascontiguousarray(h), 1e-3 * _LP_TOL * scale,
               10 * _LP_TOL * scale)
    if r == FEASIBLE:
        return True
    if r == INFEASIBLE:
        return False
    return None
