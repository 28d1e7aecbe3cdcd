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
Gao-Li's MixedVol and of DEMiCs, written here from the papers), compiled with numba
(cells_kernel.py), every test a small feasibility LP (lp_kernel.phase1), no convex hulls:

- the candidate edges of a support are its *lower edges*: the pairs {a, b} for which some alpha
  makes a and b minimise the lifted values (one LP per pair); only the points joined to both
  a and b by lower edges bound the edge's normal cone (its facets are the lower 2-faces
  through it), so only they give LP rows;
- a partial choice of k edges (a node) puts alpha in an affine subspace of dimension n - k
  (each edge's equation eliminated by a Householder reflection) and in the chosen edges' normal
  cones;
- dynamic enumeration (as in DEMiCs): at every node each edge of every unchosen support that
  was feasible at the parent node is tested against the node (an LP), after two cheap filters:
  the *relation table* (which pairs of edges of two supports fit one inner normal, an LP per
  pair, filled as the search asks) and the *one-point test* (as in MixedVol: both ends' vertex
  cones must meet the node, an LP per point). A node where some support has no feasible edge
  left is dead; otherwise its children are the feasible edges of the support with the fewest,
  and their LPs, solved at the node, give each child its starting point. An edge or a point
  infeasible at a node stays infeasible below it, so the tests only shrink going down.

Repeated supports (semi-mixed)
------------------------------
Where several equations share one support the search above explodes (each copy has its own
lifting, and the cells of the copies multiply). `semimixed_subdivision` groups equal supports,
S_1..S_r with multiplicities k_1..k_r (sum n), one lifting per distinct support; a fine mixed cell
of type (k_1..k_r) picks a lower k_j-simplex (k_j + 1 points a_{j,0} < ... < a_{j,k_j}) of every
S_j, all minimising <p, alpha> + w_j(p) at one inner normal alpha, the n differences
a_{j,l} - a_{j,0} independent, and MV = the sum over the cells of |det| of those differences
(Huber-Sturmfels; Gao-Li's MixedVol and DEMiCs work so). The search (cells_semimixed_kernel.py)
grows one face a point at a time: a support is started by a lower edge and extended by a larger
point; a node's rows are, per started support, the points joined by lower edges to every point
of its face; dynamic enumeration, the relation table and the one-point test as above, and a
node dies when a support has fewer candidates than its face still misses. One support only
(r = 1, the cells are the simplices of a regular triangulation): from the first simplex found,
the others by pivoting across facets (a ratio test per facet, no LP; the dual graph of a
triangulation is connected), every pivot and simplex checked, an ambiguous one sending the
search back to the tree. The stable mixed volume and the checks are as for the fully mixed
cells, gamma from the cell's n equations. `mixed_volume`, `root_counts` and
`stable_mixed_volume` use it when some supports repeat; `mixed_subdivision` and
`stable_subdivision` (one edge per support, the polyhedral homotopy's cells) do not.

An LP says "infeasible" only with a margin and an unsure answer keeps the branch, so the search
can only propose too many cells, never too few.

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

#: seed of the random lifting when none is given
DEFAULT_SEED = 0
#: a slack closer to zero than this (relative) makes the lifting non-generic: redraw it
_AMBIGUOUS = 1e-9
#: redraws of a non-generic lifting, and raises of the artificial origins' lifting, at most
_MAX_TRIES = 8


class CellSearchBudget(RuntimeError):
    """The mixed-cell search spent more LP solves than its budget (`max_lps`) allowed and
    stopped unfinished: no count is known. `lps` is the number spent (all tries together)."""

    def __init__(self, lps: int, max_lps: int) -> None:
        super().__init__(f"mixed-cell search stopped unfinished: {lps} LPs spent, more than "
                         f"the budget of {max_lps}")
        self.lps = lps
        self.max_lps = max_lps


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


class _CellVolumes:
    """The volumes of a subdivision's `cells` (fully or semi-mixed)."""

    cells: tuple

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
class MixedSubdivision(_CellVolumes):
    """The mixed cells of the regular fine mixed subdivision induced by a seeded lifting.

    supports:   per equation the exponent vectors (int64, shape (m_i, n)), in the order given;
                where an artificial origin was added it is the last row.
    lifting:    per equation the lifting values (float, shape (m_i,)).
    artificial: per equation, whether its last row is an artificial origin.
    origin_lift: the large lifting M of the artificial origins (None: plain subdivision).
    cells:      every mixed cell (`MixedCell`), original, stable and unstable alike.
    seed:       the seed whose lifting was used (the requested one, or a later one when a
                lifting had to be redrawn); the same seed gives the same cells.
    lps, seconds: the number of linear programs solved (all tries together) and the wall time.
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



@dataclass(frozen=True)
class SemiMixedCell:
    """One fine mixed cell of type (k_1..k_r) of a semi-mixed subdivision (equal supports
    grouped, `SemiMixedSubdivision`): the sum of one lower k_j-simplex of each distinct support.

    faces:   for distinct support j, the k_j + 1 row indices (ascending) into
             `SemiMixedSubdivision.supports[j]` of its simplex.
    normal:  inner normal alpha: over support j the lifted value <p, alpha> + lifting[j][p] is
             smallest, and equal, on the rows of faces[j].
    volume:  |det| of the n x n integer matrix of the differences supports[j][f] -
             supports[j][faces[j][0]] (f in faces[j][1:], the supports one after another).
    artificial, stable, gamma_num, gamma_den, zeros: as in `MixedCell`.
    """

    faces: tuple[tuple[int, ...], ...]
    normal: np.ndarray = field(repr=False)
    volume: int
    artificial: bool = False
    stable: bool = True
    gamma_num: tuple[int, ...] = ()
    gamma_den: int = 1
    zeros: tuple[int, ...] = ()

    def difference_matrix(self, supports: Sequence[np.ndarray]) -> np.ndarray:
        """The n x n integer matrix of the cell's difference vectors (see volume)."""
        return np.array([supports[j][q] - supports[j][f[0]] for j, f in enumerate(self.faces)
                         for q in f[1:]], dtype=np.int64).reshape(-1, supports[0].shape[1])


@dataclass(frozen=True)
class SemiMixedSubdivision(_CellVolumes):
    """The fine mixed cells of type (k_1..k_r) induced by one seeded lifting per distinct
    support (`semimixed_subdivision`); the mixed volume of the n supports is the sum of their
    volumes, the stable one as for `MixedSubdivision`.

    supports:     the distinct supports S_1..S_r (int64, (m_j, n)), in the order of their first
                  equation; where an artificial origin was added it is the last row.
    multiplicity: k_j, the number of equations with support S_j (sum n).
    groups:       per equation, the index j of its support.
    lifting, artificial, origin_lift, seed, lps, seconds: as in `MixedSubdivision`, per
                  distinct support.
    cells:        every cell (`SemiMixedCell`), original, stable and unstable alike.
    """

    supports: tuple[np.ndarray, ...]
    multiplicity: tuple[int, ...]
    groups: tuple[int, ...]
    lifting: tuple[np.ndarray, ...]
    artificial: tuple[bool, ...]
    origin_lift: float | None
    cells: tuple[SemiMixedCell, ...]
    seed: int
    lps: int = 0
    seconds: float = 0.0

    @property
    def n(self) -> int:
        return len(self.groups)



@dataclass(frozen=True)
class RootCounts:
    """Mixed volume (bound on the isolated roots in (C*)^n) and stable mixed volume (bound on
    the isolated roots in C^n, with multiplicity), with the subdivision they came from."""

    mixed_volume: int
    stable_mixed_volume: int
    seed: int
    subdivision: MixedSubdivision | SemiMixedSubdivision = field(repr=False)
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

def mixed_volume(system: Any, seed: int = DEFAULT_SEED, max_lps: int | None = None) -> int:
    """The mixed volume of the system's supports (`supports_of`); max_lps as in
    `mixed_subdivision`. Where some supports repeat, from the semi-mixed cells
    (`semimixed_subdivision`)."""
    return _plain(supports_of(system), seed, max_lps).mixed_volume


def _plain(sups: list[np.ndarray], seed: int, max_lps: int | None
           ) -> MixedSubdivision | SemiMixedSubdivision:
    if _repeated(sups):
        return semimixed_subdivision(sups, seed=seed, max_lps=max_lps)
    return mixed_subdivision(sups, seed=seed, max_lps=max_lps)


def _stable(sups: list[np.ndarray], seed: int, max_lps: int | None
            ) -> MixedSubdivision | SemiMixedSubdivision:
    if _repeated(sups):
        return semimixed_subdivision(sups, seed=seed, max_lps=max_lps, stable=True)
    return stable_subdivision(sups, seed=seed, max_lps=max_lps)


def _repeated(sups: list[np.ndarray]) -> bool:
    return len(support_groups(sups)[0]) < len(sups)


def root_counts(system: Any, seed: int = DEFAULT_SEED, check: bool = False,
                max_lps: int | None = None) -> RootCounts:
    """Mixed volume and stable mixed volume, from one stable subdivision (`stable_subdivision`;
    where some supports repeat, the semi-mixed one: `semimixed_subdivision(stable=True)`).

    check=True also computes the plain subdivision (seed) and a second stable one (seed + 1, a
    different lifting) and raises RuntimeError unless all three give the same numbers: the
    cells are verified one by one, but a cell missed by the search would lower the count, and
    two liftings missing cells of the same total volume is not a coincidence to expect.
    max_lps: the LP budget of each subdivision (`mixed_subdivision`; CellSearchBudget)."""
    sups = supports_of(system)
    sub = _stable(sups, seed, max_lps)
    if check:
        plain = _plain(sups, seed, max_lps).mixed_volume
        other = _stable(sups, seed + 1, max_lps)
        got = {(sub.mixed_volume, sub.stable_mixed_volume),
               (other.mixed_volume, other.stable_mixed_volume),
               (plain, sub.stable_mixed_volume)}
        if len(got) != 1:
            raise RuntimeError(f"mixed volumes disagree between liftings: plain {plain}, "
                               f"stable seeds {sub.seed} and {other.seed}: "
                               f"{(sub.mixed_volume, sub.stable_mixed_volume)}, "
                               f"{(other.mixed_volume, other.stable_mixed_volume)}")
    return RootCounts(sub.mixed_volume, sub.stable_mixed_volume, sub.seed, sub, check)


def stable_mixed_volume(system: Any, seed: int = DEFAULT_SEED,
                        max_lps: int | None = None) -> int:
    """The stable mixed volume of the system's supports (`root_counts`)."""
    return root_counts(system, seed, max_lps=max_lps).stable_mixed_volume


def mixed_subdivision(supports: Sequence[Any], seed: int = DEFAULT_SEED,
                      max_lps: int | None = None) -> MixedSubdivision:
    """The mixed cells of the supports as given, for a random lifting drawn from `seed` (the
    next seeds if a lifting turns out non-generic).

    max_lps: a work budget. When the search, all tries (redraws) together, has solved more
    than max_lps LPs it stops and CellSearchBudget is raised; None: no limit. The count is
    kept inside the compiled search, so the stop is deterministic (no clock)."""
    sups = [np.asarray(s, dtype=np.int64) for s in supports]
    _check_square(sups)
    t0 = time.perf_counter()
    spent = 0
    for k in range(_MAX_TRIES):
        s = seed + k
        lifts = _draw_lifting(sups, s)
        search = _MixedCellSearch(sups, lifts)
        found = search.run(_left(max_lps, spent))
        spent += search.lps
        _check_budget(spent, max_lps, search)
        if found is not None:
            cells, _ = found
            return MixedSubdivision(tuple(sups), tuple(lifts), (False,) * len(sups), None,
                                    tuple(cells), s, spent, time.perf_counter() - t0)
    raise RuntimeError(f"no generic lifting in {_MAX_TRIES} seeds from {seed}")


def _left(max_lps: int | None, spent: int) -> int:
    """The budget of the next try for the compiled search (-1: no limit)."""
    return -1 if max_lps is None else max(max_lps - spent, 0)


def _check_budget(spent: int, max_lps: int | None, search: Any) -> None:
    if max_lps is not None and (search.stopped or spent > max_lps):
        raise CellSearchBudget(spent, max_lps)


def stable_subdivision(supports: Sequence[Any], seed: int = DEFAULT_SEED,
                       max_lps: int | None = None) -> MixedSubdivision:
    """The mixed cells of the supports with the origin added where missing, lifted high, each
    cell classified as original, stable or unstable (module docstring). max_lps: the LP
    budget of all tries together (redraws and raises of M), as in `mixed_subdivision`."""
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
    spent = 0
    while tries < 2 * _MAX_TRIES:
        tries += 1
        s = seed + k
        lifts = _draw_lifting(aug, s)
        for w, art in zip(lifts, artificial, strict=True):
            if art:
                w[-1] += big
        search = _MixedCellSearch(aug, lifts)
        found = search.run(_left(max_lps, spent))
        spent += search.lps
        _check_budget(spent, max_lps, search)
        if found is None:        # non-generic lifting: the next seed
            k += 1
            continue
        cells, _ = found
        classified = [_classify(c, aug, artificial) for c in cells]
        if any(c is None for c in classified):     # M too small: raise it, same seed
            big *= 100.0
            continue
        return MixedSubdivision(tuple(aug), tuple(lifts), tuple(artificial), big,
                                tuple(classified), s, spent, time.perf_counter() - t0)
    raise RuntimeError(f"no generic lifting with the origins lifted high enough from seed {seed}")


def support_groups(supports: Sequence[Any]) -> tuple[list[np.ndarray], list[int], list[int]]:
    """Equal supports (as sets of points) grouped: (the distinct supports, in the order of their
    first equation, duplicate points dropped; their multiplicities; per equation the index of
    its support)."""
    index: dict[tuple[tuple[int, ...], ...], int] = {}
    distinct: list[np.ndarray] = []
    mult: list[int] = []
    groups: list[int] = []
    for s in supports:
        a = np.asarray(s, dtype=np.int64)
        key = tuple(sorted({tuple(int(x) for x in row) for row in a}))
        if key not in index:
            index[key] = len(distinct)
            distinct.append(_unique_rows(a))
            mult.append(0)
        mult[index[key]] += 1
        groups.append(index[key])
    return distinct, mult, groups


def semimixed_subdivision(supports: Sequence[Any], seed: int = DEFAULT_SEED,
                          max_lps: int | None = None, stable: bool = False
                          ) -> SemiMixedSubdivision:
    """The fine mixed cells of type (k_1..k_r) of the supports, equal ones grouped
    (`support_groups`), one random lifting per distinct support drawn from `seed` (the next
    seeds if a lifting turns out non-generic). Its mixed volume is that of the n supports as
    given, as `mixed_subdivision`'s, with far fewer cells to find when supports repeat.

    stable=True: the origin added to every distinct support that lacks it, lifted high, each
    cell classified as original, stable or unstable (as `stable_subdivision`). max_lps: the LP
    budget of all tries together (CellSearchBudget), as in `mixed_subdivision`; with one
    distinct support a pivot across a facet counts as one LP (in the budget and in `lps`)."""
    sups = [np.asarray(s, dtype=np.int64) for s in supports]
    _check_square(sups)
    distinct, mult, groups = support_groups(sups)
    n = len(sups)
    if stable:
        if any((s < 0).any() for s in distinct):
            raise ValueError("the stable mixed volume needs non-negative exponents")
        artificial = [not (s == 0).all(axis=1).any() for s in distinct]
    else:
        artificial = [False] * len(distinct)
    aug = [np.vstack([s, np.zeros((1, n), dtype=np.int64)]) if art else s
           for s, art in zip(distinct, artificial, strict=True)]
    deg = max((int(s.sum(axis=1).max()) for s in distinct if len(s)), default=1)
    big = 100.0 * (n + 1) * max(deg, 1)
    t0 = time.perf_counter()
    tries = k = spent = 0
    while tries < (2 * _MAX_TRIES if stable else _MAX_TRIES):
        tries += 1
        s = seed + k
        lifts = _draw_lifting(aug, s)
        for w, art in zip(lifts, artificial, strict=True):
            if art:
                w[-1] += big
        search = _SemiMixedSearch(aug, mult, lifts)
        found = search.run(_left(max_lps, spent))
        spent += search.lps
        _check_budget(spent, max_lps, search)
        if found is None:        # non-generic lifting: the next seed
            k += 1
            continue
        cells = found
        if stable:
            classified = [_classify_semi(c, aug, artificial) for c in cells]
            if any(c is None for c in classified):     # M too small: raise it, same seed
                big *= 100.0
                continue
            cells = classified
        return SemiMixedSubdivision(tuple(aug), tuple(mult), tuple(groups), tuple(lifts),
                                    tuple(artificial), big if stable else None, tuple(cells),
                                    s, spent, time.perf_counter() - t0)
    raise RuntimeError(f"no generic lifting{' with the origins lifted high enough' * stable} "
                       f"from seed {seed}")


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
    got = _coarse(cell.edges, sups, artificial)
    if got is None:
        return None
    uses, stable, num, den, zeros = got
    return MixedCell(cell.edges, cell.normal, cell.volume, uses, stable, num, den, zeros)


def _classify_semi(cell: SemiMixedCell, sups: list[np.ndarray], artificial: list[bool]
                   ) -> SemiMixedCell | None:
    """`_classify` for a semi-mixed cell (faces of k_j + 1 points of the distinct supports)."""
    got = _coarse(cell.faces, sups, artificial)
    if got is None:
        return None
    uses, stable, num, den, zeros = got
    return SemiMixedCell(cell.faces, cell.normal, cell.volume, uses, stable, num, den, zeros)


def _coarse(faces: Sequence[Sequence[int]], sups: list[np.ndarray], artificial: list[bool]
            ) -> tuple[bool, bool, tuple[int, ...], int, tuple[int, ...]] | None:
    """(uses an artificial origin, stable, gamma_num, gamma_den, zeros) of the cell whose
    support i contributes the points faces[i] (an edge, or a simplex of a semi-mixed cell):
    gamma solves <q - f_0, gamma> = z(f_0) - z(q) for the points q of each face after its
    first f_0; None when some slack's M-part <c - f_0, gamma> + z(c) - z(f_0) is negative."""
    n = sups[0].shape[1]

    def z(i: int, p: int) -> int:
        return 1 if artificial[i] and p == len(sups[i]) - 1 else 0

    uses = any(z(i, p) for i, f in enumerate(faces) for p in f)
    if not uses:        # gamma = 0, and every M-part z(c) - z(f_0) = z(c) >= 0
        return False, True, (0,) * n, 1, ()
    e = np.array([sups[i][q] - sups[i][f[0]] for i, f in enumerate(faces) for q in f[1:]],
                 dtype=np.int64).reshape(-1, n)
    r = np.array([z(i, f[0]) - z(i, q) for i, f in enumerate(faces) for q in f[1:]],
                 dtype=np.int64)
    num, den = _solve_integer(e, r)          # gamma = num / den, den > 0
    for i, f in enumerate(faces):
        a = f[0]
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
    return uses, stable, tuple(num), den, zeros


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
    """Depth-first search for the mixed cells of lifted supports (module docstring; the compiled
    pieces are in cells_kernel.py)."""

    def __init__(self, sups: list[np.ndarray], lifts: list[np.ndarray]) -> None:
        self.sups = sups
        self.pts = [s.astype(float) for s in sups]
        self.w = lifts
        self.n = len(sups)
        self.lps = 0
        self.stopped = False
        self.cells: list[MixedCell] = []

    def run(self, max_lps: int = -1) -> tuple[list[MixedCell], int] | None:
        """The cells and the LPs; None for a non-generic lifting. max_lps >= 0: stop once more
        than max_lps LPs were solved (then self.stopped, and the result is not to be used)."""
        from . import cells_kernel as ck

        n = self.n
        P = np.ascontiguousarray(np.vstack(self.pts))
        W = np.ascontiguousarray(np.concatenate(self.w).astype(float))
        off = np.zeros(n + 1, dtype=np.int64)
        off[1:] = np.cumsum([len(p) for p in self.pts])
        edges, eoff, normals, lps, stopped = ck.lower_edges(P, W, off, max_lps)
        self.lps += int(lps)
        if stopped:
            self.stopped = True
            return None
        self.edges = [[(int(a - off[i]), int(b - off[i])) for a, b in edges[eoff[i]:eoff[i + 1]]]
                      for i in range(n)]
        if any(not e for e in self.edges):
            return [], self.lps
        left = -1 if max_lps < 0 else max(max_lps - self.lps, 0)
        found, lps, stopped = ck.search(P, W, off, edges, eoff, normals, left)
        self.lps += int(lps)
        if stopped:
            self.stopped = True
            return None
        self.ambiguous = False
        if len(found):      # a canonical order (by the edges per support), whatever the search
            found = found[np.lexsort(found.T[::-1])]
        for row in found:
            self._cell({i: int(row[i] - eoff[i]) for i in range(n)})
            if self.ambiguous:
                return None
        return self.cells, self.lps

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


class _SemiMixedSearch:
    """The fine mixed cells of type (k_1..k_r) of distinct lifted supports: the depth-first
    search, or for one support the pivots (compiled: cells_semimixed_kernel.py; the lower edges
    from cells_kernel.py)."""

    def __init__(self, sups: list[np.ndarray], mult: list[int], lifts: list[np.ndarray]) -> None:
        self.sups = sups
        self.mult = mult
        self.pts = [s.astype(float) for s in sups]
        self.w = lifts
        self.lps = 0
        self.stopped = False

    def run(self, max_lps: int = -1) -> list[SemiMixedCell] | None:
        """The checked cells; None for a non-generic lifting or when stopped (self.stopped:
        more than max_lps >= 0 LPs were solved, the result is not to be used)."""
        from . import cells_kernel as ck
        from . import cells_semimixed_kernel as sk

        r = len(self.sups)
        P = np.ascontiguousarray(np.vstack(self.pts))
        W = np.ascontiguousarray(np.concatenate(self.w).astype(float))
        off = np.zeros(r + 1, dtype=np.int64)
        off[1:] = np.cumsum([len(p) for p in self.pts])
        edges, eoff, normals, lps, stopped = ck.lower_edges(P, W, off, max_lps)
        self.lps += int(lps)
        if stopped:
            self.stopped = True
            return None
        if any(eoff[j + 1] == eoff[j] for j in range(r)):
            return []
        kk = np.array(self.mult, dtype=np.int64)
        found = None
        if r == 1:      # one support: pivot from one simplex of the triangulation to the next
            found = self._pivots(P, W, off, kk, edges, eoff, normals, max_lps)
            if self.stopped:
                return None
        if found is None:
            found, lps, stopped = sk.search(P, W, off, kk, edges, eoff, normals,
                                            self._left(max_lps))
            self.lps += int(lps)
            if stopped:
                self.stopped = True
                return None
        return self._cells(found, P, W, off, kk)

    def _left(self, max_lps: int) -> int:
        return -1 if max_lps < 0 else max(max_lps - self.lps, 0)

    def _pivots(self, P: np.ndarray, W: np.ndarray, off: np.ndarray, kk: np.ndarray,
                edges: np.ndarray, eoff: np.ndarray, normals: np.ndarray, max_lps: int
                ) -> np.ndarray | None:
        """One support: its simplices (rows of global points) by pivoting from the first one
        the search finds (cells_semimixed_kernel.pivot_cells; a pivot counts as an LP for the
        budget); None when a pivot or a simplex was ambiguous (then the full search)."""
        from . import cells_semimixed_kernel as sk

        first, lps, stopped = sk.search(P, W, off, kk, edges, eoff, normals,
                                        self._left(max_lps), 1)
        self.lps += int(lps)
        if stopped:
            self.stopped = True
            return None
        if not len(first):
            return first                    # no simplex: a support of lower dimension
        found, work, stopped, ambiguous = sk.pivot_cells(P, W, first[0], self._left(max_lps),
                                                         _AMBIGUOUS)
        self.lps += int(work)
        if stopped:
            self.stopped = True
            return None
        return None if ambiguous else found

    def _cells(self, found: np.ndarray, P: np.ndarray, W: np.ndarray, off: np.ndarray,
               kk: np.ndarray) -> list[SemiMixedCell] | None:
        """Check the candidate cells from scratch (compiled: alpha from the cell's n equations,
        every support's slack) and keep the cells; None when a slack is ambiguously close to
        zero (a tie: the lifting is not generic)."""
        from . import cells_semimixed_kernel as sk

        if not len(found):
            return []
        found = np.unique(found, axis=0)      # a canonical order, whatever the search
        Pi = np.ascontiguousarray(np.vstack(self.sups).astype(np.int64))
        dets, exact, alphas, worst = sk.check_cells(Pi, P, W, off, kk, found)
        foff = np.concatenate([[0], np.cumsum(kk + 1)])
        cells = []
        for c, row in enumerate(found):
            faces = tuple(tuple(int(row[q] - off[j]) for q in range(foff[j], foff[j + 1]))
                          for j in range(len(self.sups)))
            det = int(dets[c])
            if not exact[c]:
                det = _int_det(self._differences(faces))
            if det == 0 or worst[c] < -_AMBIGUOUS:
                continue                    # not a cell (the LP tolerance let it in)
            if worst[c] <= _AMBIGUOUS:
                return None                 # a tie: the lifting is not generic
            cells.append(SemiMixedCell(faces, alphas[c].copy(), abs(det)))
        return cells

    def _differences(self, faces: tuple[tuple[int, ...], ...]) -> np.ndarray:
        return np.array([self.sups[j][q] - self.sups[j][f[0]] for j, f in enumerate(faces)
                         for q in f[1:]], dtype=np.int64)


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
