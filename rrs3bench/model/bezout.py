"""Multi-homogeneous Bézout numbers of a square system: for a partition of the variables into
groups, the number of paths of the matching multi-homogeneous homotopy (the coefficient of
Π α_j^{n_j} in Π_i Σ_j d_ij α_j, d_ij the degree of equation i in group j), and the smallest
over the partitions tried (every set partition for n ≤ 8, else a few candidates).
"""

from __future__ import annotations

from collections.abc import Iterator, Sequence
from functools import cache

import sympy as sp

EXHAUSTIVE_MAX_N = 8


def group_degrees(polys: Sequence[sp.Poly], groups: Sequence[Sequence[int]]) -> list[list[int]]:
    """d[i][j]: the degree of polynomial i in the variables (indices) of group j."""
    out = []
    for p in polys:
        monos = p.monoms()
        out.append([max(sum(m[k] for k in g) for m in monos) for g in groups])
    return out


def bezout_number(degrees: Sequence[Sequence[int]], sizes: Sequence[int]) -> int:
    """Σ over assignments of the equations to groups, group j taking exactly sizes[j] of them,
    of Π d[i][group of i]."""
    n = len(degrees)

    @cache
    def count(i: int, caps: tuple[int, ...]) -> int:
        if i == n:
            return 1 if not any(caps) else 0
        total = 0
        for j, c in enumerate(caps):
            d = degrees[i][j]
            if c and d:
                total += d * count(i + 1, caps[:j] + (c - 1,) + caps[j + 1:])
        return total

    return count(0, tuple(sizes))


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
    Ties go to the partition with fewer groups."""
    if n <= EXHAUSTIVE_MAX_N:
        candidates: Iterator[list[list[int]]] = set_partitions(list(range(n)))
    else:
        candidates = iter([[list(range(n))], [[k] for k in range(n)]])
    best: tuple[int, int, list[list[int]]] | None = None
    for part in candidates:
        b = bezout_number(group_degrees(polys, part), [len(g) for g in part])
        key = (b, len(part))
        if best is None or key < best[:2]:
            best = (b, len(part), part)
    return best[0], best[2]
