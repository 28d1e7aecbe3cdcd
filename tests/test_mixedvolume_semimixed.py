"""The semi-mixed cell search (rrs3bench.model.mixedvolume.semimixed_subdivision): equal supports
grouped, one lifting each, cells of type (k_1..k_r). Root counts known by hand (Bezout and
multi-homogeneous Bezout numbers of dense systems), equality with the fully mixed search and
with phcpy, the two searches of one support (depth-first and pivoting) against each other, the
LP budget."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
import sympy as sp
from test_mixedvolume import as_system, needs_phcpy, phcpy_counts

from rrs3bench.model import cells_kernel as ck
from rrs3bench.model import cells_semimixed_kernel as sk
from rrs3bench.model.case import load_case
from rrs3bench.model.mixedvolume import (
    CellSearchBudget,
    MixedSubdivision,
    SemiMixedSubdivision,
    mixed_subdivision,
    mixed_volume,
    root_counts,
    semimixed_subdivision,
    stable_mixed_volume,
    stable_subdivision,
    support_groups,
    supports_of,
)
from rrs3bench.model.problem import build_system


def dense(n: int, d: int, constant: bool = True) -> np.ndarray:
    """Every exponent vector of total degree <= d in n variables (without 0 if not constant)."""
    return np.array([e for e in itertools.product(range(d + 1), repeat=n)
                     if sum(e) <= d and (constant or sum(e) > 0)], dtype=np.int64)


def bidense(d1: int, d2: int) -> np.ndarray:
    """Every exponent of degree <= d1 in (x1, x2) and <= d2 in (y1, y2)."""
    return np.array([a + b for a in (tuple(e) for e in dense(2, d1))
                     for b in (tuple(e) for e in dense(2, d2))], dtype=np.int64)


def _check_cells(sub: SemiMixedSubdivision) -> None:
    """Each cell: k_j + 1 points of support j, |det| its volume, and its normal makes exactly
    those points minimise the lifted values."""
    for cell in sub.cells:
        assert [len(f) for f in cell.faces] == [k + 1 for k in sub.multiplicity]
        e = cell.difference_matrix(sub.supports)
        assert e.shape == (sub.n, sub.n)
        assert cell.volume == abs(round(np.linalg.det(e))) > 0
        for j, f in enumerate(cell.faces):
            vals = sub.supports[j] @ cell.normal + sub.lifting[j]
            assert np.ptp(vals[list(f)]) < 1e-8 * (1 + abs(vals).max())
            assert (np.delete(vals, list(f)) > vals[f[0]]).all()


@pytest.mark.parametrize("n, d", [(2, 3), (3, 2), (4, 2), (3, 3)])
def test_dense_systems_give_the_bezout_number(n, d) -> None:
    """n equations of degree d, every monomial: d^n roots, all in the torus (Bezout)."""
    sups = [dense(n, d)] * n
    sub = semimixed_subdivision(sups)
    assert sub.multiplicity == (n,) and sub.groups == (0,) * n
    assert sub.mixed_volume == d**n
    _check_cells(sub)
    rc = root_counts(sups)
    assert (rc.mixed_volume, rc.stable_mixed_volume) == (d**n, d**n)
    assert isinstance(rc.subdivision, SemiMixedSubdivision)


@pytest.mark.parametrize("n, d", [(2, 2), (3, 2), (2, 3)])
def test_dense_without_constant_terms(n, d) -> None:
    """Without the constant terms every equation vanishes at 0, a simple root (the linear parts
    are generic), the only one with a zero coordinate: d^n - 1 roots in the torus, d^n in C^n
    (the artificial origin, added once for the repeated support)."""
    sups = [dense(n, d, constant=False)] * n
    sub = semimixed_subdivision(sups, stable=True)
    assert sub.artificial == (True,) and sub.origin_lift > 10
    assert (sub.mixed_volume, sub.stable_mixed_volume) == (d**n - 1, d**n)
    _check_cells(sub)
    zeros = [c.zeros for c in sub.cells if c.artificial and c.stable]
    assert zeros == [tuple(range(n))]                  # the origin
    assert mixed_volume(sups) == d**n - 1 and stable_mixed_volume(sups) == d**n


def test_multihomogeneous_bezout_numbers() -> None:
    """Dense equations in (x1, x2 | y1, y2): four of bidegree (1, 1) have the coefficient of
    a^2 b^2 in (a + b)^4 = 6 roots; two of bidegree (1, 1) and two of (2, 1) that of
    (a + b)^2 (2a + b)^2: 1 + 2 * 4 + 4 = 13."""
    b11, b21 = bidense(1, 1), bidense(2, 1)
    assert semimixed_subdivision([b11] * 4).mixed_volume == 6
    sups = [b11, b21, b21, b11]
    sub = semimixed_subdivision(sups, stable=True)
    assert sub.multiplicity == (2, 2) and sub.groups == (0, 1, 1, 0)
    assert (sub.mixed_volume, sub.stable_mixed_volume) == (13, 13)
    _check_cells(sub)
    assert mixed_subdivision(sups).mixed_volume == 13


def test_support_groups_by_point_sets() -> None:
    a = np.array([[0, 0], [1, 0], [0, 1]])
    b = np.array([[0, 1], [0, 0], [1, 0], [0, 0]])          # a's points, another order, twice
    c = np.array([[2, 0], [0, 0]])
    distinct, mult, groups = support_groups([a, c, b])
    assert mult == [2, 1] and groups == [0, 1, 0] and len(distinct[0]) == 3


def _random_repeated(rng: np.random.Generator, n: int) -> list[np.ndarray]:
    parts, left = [], n
    while left:
        k = int(rng.integers(1, left + 1))
        parts.append(k)
        left -= k
    sups = []
    for k in parts:
        m = int(rng.integers(2, 10))
        sups += [np.unique(rng.integers(0, 4, size=(m, n)), axis=0)] * k
    return [sups[i] for i in rng.permutation(n)]


def test_equal_to_the_fully_mixed_search() -> None:
    """Random supports with repeats (n <= 5): the semi-mixed mixed volume and stable mixed
    volume are the fully mixed search's (that one equals phcpy's on the demo database)."""
    rng = np.random.default_rng(2024)
    for _ in range(25):
        sups = _random_repeated(rng, int(rng.integers(2, 6)))
        plain = semimixed_subdivision(sups)
        stable = semimixed_subdivision(sups, stable=True, seed=3)
        full = stable_subdivision(sups)
        assert plain.mixed_volume == mixed_subdivision(sups).mixed_volume
        assert (stable.mixed_volume, stable.stable_mixed_volume) == (
            full.mixed_volume, full.stable_mixed_volume)
        _check_cells(stable)


def test_one_support_by_search_and_by_pivots() -> None:
    """One support, one lifting: the depth-first search and the pivots across facets find the
    same simplices (the regular triangulation)."""
    P = dense(4, 2).astype(float)
    W = np.random.default_rng(5).random(len(P))
    off = np.array([0, len(P)], dtype=np.int64)
    kk = np.array([4], dtype=np.int64)
    edges, eoff, normals, _, _ = ck.lower_edges(P, W, off, -1)
    found, _, stopped = sk.search(P, W, off, kk, edges, eoff, normals, -1)
    piv, work, stopped2, ambiguous = sk.pivot_cells(P, W, found[0], -1, 1e-9)
    assert not (stopped or stopped2 or ambiguous)
    assert {tuple(r) for r in found} == {tuple(r) for r in piv}
    assert work == 5 * len(piv)                             # a pivot per facet
    vol = sum(abs(round(np.linalg.det(P[r[1:]] - P[r[0]]))) for r in piv)
    assert vol == 16                                        # 4! vol(2 * simplex) = 2^4


def test_root_counts_switch_to_semimixed_only_with_repeats() -> None:
    x, y = sp.symbols("x y")
    rep = [sp.Poly(e, x, y) for e in (x**2 + y**2 + x * y + x + y + 1,
                                      2 * x**2 - y**2 + 3 * x * y - x + 2 * y - 1)]
    rc = root_counts(rep, check=True)
    rep = supports_of(rep)
    assert isinstance(rc.subdivision, SemiMixedSubdivision) and rc.checked
    assert (rc.mixed_volume, rc.stable_mixed_volume) == (4, 4)
    other = root_counts([sp.Poly(x**2 + y - 1, x, y), sp.Poly(x * y - 2, x, y)])
    assert isinstance(other.subdivision, MixedSubdivision)
    one, two = semimixed_subdivision(rep, seed=7), semimixed_subdivision(rep, seed=7)
    assert [c.faces for c in one.cells] == [c.faces for c in two.cells] and one.seed == 7


@pytest.mark.parametrize("sups", [[dense(3, 3)] * 3, [bidense(1, 1)] * 2 + [bidense(2, 1)] * 2],
                         ids=["one support (pivots)", "two supports (search)"])
def test_lp_budget_stops_deterministically(sups) -> None:
    full = semimixed_subdivision(sups, stable=True)
    assert semimixed_subdivision(sups, stable=True, max_lps=full.lps).stable_mixed_volume == \
        full.stable_mixed_volume
    with pytest.raises(CellSearchBudget, match="unfinished"):
        semimixed_subdivision(sups, stable=True, max_lps=full.lps - 1)
    with pytest.raises(CellSearchBudget):
        root_counts(sups, max_lps=10)


def _system(name: str, sups: list[np.ndarray], seed: int):
    """A system with these supports and random small integer coefficients (nonzero)."""
    n = sups[0].shape[1]
    xs = sp.symbols(f"x1:{n + 1}")
    rng = np.random.default_rng(seed)
    eqs = []
    for s in sups:
        coef = rng.integers(1, 10, size=len(s)) * rng.choice([-1, 1], size=len(s))
        eqs.append(sum(int(c) * sp.Mul(*[v**int(e) for v, e in zip(xs, row, strict=True)])
                       for c, row in zip(coef, s, strict=True)))
    return as_system(name, [sp.Poly(e, *xs) for e in eqs])


@needs_phcpy
def test_equal_to_phcpy_with_repeated_supports() -> None:
    """Demo systems whose supports repeat (fourbar: 4 equal supports, proddeco, geneig: 4 + 1
    + 1) and a random one written here (3 + 2 supports, one without the origin): mixed volume
    and stable mixed volume equal phcpy's."""
    systems = [build_system(load_case(n)) for n in ("fourbar", "proddeco", "geneig")]
    rng = np.random.default_rng(11)
    a = np.unique(rng.integers(0, 3, size=(9, 5)), axis=0)
    b = np.unique(np.vstack([rng.integers(0, 3, size=(6, 5)), [[0] * 5]]), axis=0)
    a = a[(a != 0).any(axis=1)]
    systems.append(_system("semimixed-3-2", [a, b, a, b, a], 1))
    ref = phcpy_counts(systems)
    for s, r in zip(systems, ref, strict=True):
        assert len(support_groups(supports_of(s))[0]) < len(s.equations), s.name
        rc = root_counts(s)
        assert isinstance(rc.subdivision, SemiMixedSubdivision)
        assert mixed_volume(s) == r["mv"], s.name
        assert [rc.mixed_volume, rc.stable_mixed_volume] == r["stable"], s.name


@pytest.mark.slow
@needs_phcpy
def test_larger_semimixed_systems_against_phcpy() -> None:
    """Larger random systems with repeated supports (n = 8: 5 + 3 equal supports; n = 7: one
    support of 30 points without the origin) and dense ones: phcpy's mixed volume and stable
    mixed volume, and Bezout's d^n."""
    rng = np.random.default_rng(8)
    a = np.unique(rng.integers(0, 2, size=(24, 8)), axis=0)
    b = np.unique(np.vstack([rng.integers(0, 3, size=(10, 8)), [[0] * 8]]), axis=0)
    c = np.unique(rng.integers(0, 3, size=(30, 7)), axis=0)
    c = c[(c != 0).any(axis=1)]
    systems = [_system("semimixed-5-3", [a, b, a, a, b, a, b, a], 2),
               _system("unmixed-7", [c] * 7, 3)]
    ref = phcpy_counts(systems)
    for s, r in zip(systems, ref, strict=True):
        rc = root_counts(s, check=True)
        assert mixed_volume(s) == r["mv"], s.name
        assert [rc.mixed_volume, rc.stable_mixed_volume] == r["stable"], s.name
    for n, d in ((6, 3), (8, 2)):
        assert root_counts([dense(n, d)] * n).stable_mixed_volume == d**n
