"""Multi-homogeneous Bézout numbers of a square system: for a partition of the variables into
groups, the number of paths of the matching multi-homogeneous homotopy (the coefficient of
Π α_j^{n_j} in Π_i Σ_j d_ij α_j, d_ij the degree of equation i in group j), and the smallest
over the partitions tried (every set partition for n ≤ 8, else a few candidates).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence

import numpy as np
import sympy as sp

EXHAUSTIVE_MAX_N = 8


def group_degrees(polys: Sequence[sp.Poly], groups: Sequence[Sequence[int]]) -> list[list[int]]:
    """d[i][j]: the degree of polynomial i in the variables (indices) of group j."""
    return _group_degrees(_exponents(polys), groups)


def _exponents(polys: Sequence[sp.Poly]) -> tuple[np.ndarray, np.ndarray]:
    """All polynomials' exponent vectors stacked (one row per monomial) and the row where each
    polynomial's monomials start."""
    rows = [np.array(p.monoms(), dtype=np.int64).reshape(-1, len(p.gens)) for p in polys]
    starts = np.cumsum([0] + [len(r) for r in rows[:-1]])
    return np.vstack(rows), starts


def _group_degrees(exps: tuple[np.ndarray, np.ndarray], groups: Sequence[Sequence[int]]
                   ) -> list[list[int]]:
    e, starts = exps
    member = np.zeros((e.shape[1], len(groups)), dtype=np.int64)
    for j, g in enumerate(groups):
        member[list(g), j] = 1
    return np.maximum.reduceat(e @ member, starts, axis=0).tolist()


def bezout_number(degrees: Sequence[Sequence[int]], sizes: Sequence[int]) -> int:
    """Σ over assignments of the equations to groups, group j taking exactly sizes[j] of them,
    of Π d[i][group of i]: the coefficient of Π α_j^sizes[j] in Π_i Σ_j d[i][j] α_j, multiplied
    out on the array of exponents up to sizes (higher powers cannot contribute)."""
    d = np.asarray(degrees, dtype=object if _large(degrees) else np.int64)
    shape = tuple(int(c) + 1 for c in sizes)
    poly = np.zeros(shape, dtype=d.dtype)
    poly[(0,) * len(shape)] = 1
    for row in d:
        nxt = np.zeros_like(poly)
        for j, dij in enumerate(row):
            if dij and shape[j] > 1:
                dst = [slice(None)] * len(shape)
                src = [slice(None)] * len(shape)
                dst[j], src[j] = slice(1, None), slice(None, -1)
                nxt[tuple(dst)] += dij * poly[tuple(src)]
        poly = nxt
    return int(poly[tuple(int(c) for c in sizes)])


def _large(degrees: Sequence[Sequence[int]]) -> bool:
    """Could a count overflow int64 (the product of each equation's largest degree)?"""
    bound = 1
    for row in degrees:
        bound *= max(1, max(int(v) for v in row) if len(row) else 1) * len(row)
    return bound >= 2**62


def set_partitions(items: list[int]) -> Iterator[list[list[int]]]:
    if not items:
        yield []
        return
    first, rest = items[0], items[1:]
    for part in set_partitions(rest):
        yield [[first]] + part
        for k in range(len(part)):
            yield part[:k] + [[first] + part[k]] + part[k + 1:]


def best_partition(polys: Sequence[sp.Poly], n: int) -> tuple[int, list[list[int]]]:
    """The smallest multi-homogeneous Bézout number found and its partition (variable indices).
    Ties go to the partition with fewer groups, then to the first in set_partitions' order.
    The partitions with the same group sizes are counted together (one batched product)."""
    if n <= EXHAUSTIVE_MAX_N:
        candidates = list(set_partitions(list(range(n))))
    else:
        candidates = [[list(range(n))], [[k] for k in range(n)]]
    e, starts = _exponents(polys)
    by_sizes: dict[tuple[int, ...], list[int]] = {}
    ordered = []
    for k, part in enumerate(candidates):
        groups = sorted(part, key=lambda g: (-len(g), g[0]))
        ordered.append(groups)
        by_sizes.setdefault(tuple(len(g) for g in groups), []).append(k)
    best: tuple[int, int, int] | None = None
    for sizes, ks in by_sizes.items():
        member = np.zeros((len(ks), e.shape[1], len(sizes)), dtype=np.int64)
        for r, k in enumerate(ks):
            for j, g in enumerate(ordered[k]):
                member[r, g, j] = 1
        deg = np.maximum.reduceat(e @ member, starts, axis=1)       # (K, polys, groups)
        if _large(deg.max(axis=0).tolist()):
            counts = [bezout_number(deg[r].tolist(), sizes) for r in range(len(ks))]
        else:
            counts = _bezout_batch(deg, sizes).tolist()
        for k, b in zip(ks, counts, strict=True):
            key = (int(b), len(sizes), k)
            if best is None or key < best:
                best = key
    return best[0], candidates[best[2]]


def _bezout_batch(deg: np.ndarray, sizes: tuple[int, ...]) -> np.ndarray:
    """bezout_number for a stack of degree matrices (K, n, groups) with the same sizes."""
    shape = tuple(int(c) + 1 for c in sizes)
    poly = np.zeros((deg.shape[0], *shape), dtype=np.int64)
    poly[(slice(None),) + (0,) * len(shape)] = 1
    for i in range(deg.shape[1]):
        nxt = np.zeros_like(poly)
        for j in range(len(shape)):
            if shape[j] < 2:
                continue
            dst = [slice(None)] * (len(shape) + 1)
            src = [slice(None)] * (len(shape) + 1)
            dst[j + 1], src[j + 1] = slice(1, None), slice(None, -1)
            w = deg[:, i, j].reshape((-1,) + (1,) * len(shape))
            nxt[tuple(dst)] += w * poly[tuple(src)]
        poly = nxt
    return poly[(slice(None),) + tuple(int(c) for c in sizes)]
