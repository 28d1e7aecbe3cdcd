"""A multi-homogeneous homotopy for any square system: the variables split into groups (a
partition chosen by rrs3bench.model.bezout, the fewest paths), each group homogenised with its own
coordinate X0_j and kept on its own random affine chart c_j · X_j = 1, and a linear-product
start system G_i = Π_j Π_{k ≤ d_ij} ℓ_ijk(X_j) (random linear forms in group j, d_ij the degree
of equation i in group j). Its start solutions — one per choice of a factor in each equation
with exactly n_j factors falling in group j, each found by n_j linear solves — number the
m-homogeneous Bézout number, e.g. 160 for rbpl against a total degree of 486.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .evaluator import MonomialSystem
from .homotopy import charted


class Layout:
    """Where each group's coordinates sit in X: block j = [X0_j, its variables...]."""

    def __init__(self, groups: Sequence[Sequence[int]], n: int) -> None:
        self.groups = [list(g) for g in groups]
        self.blocks: list[np.ndarray] = []
        self.pos = np.zeros(n, dtype=int)          # position in X of variable k
        self.home = np.zeros(n, dtype=int)         # position in X of its group's X0
        at = 0
        for g in self.groups:
            blk = np.arange(at, at + len(g) + 1)
            self.blocks.append(blk)
            for r, k in enumerate(g):
                self.pos[k] = at + 1 + r
                self.home[k] = at
            at += len(g) + 1
        self.size = at

    def to_affine(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Affine points and the smallest |X0_j| / max|X_j| over the groups (→ 0 at infinity)."""
        with np.errstate(all="ignore"):
            aff = x[:, self.pos] / x[:, self.home]
            rel = np.min(np.stack([np.abs(x[:, b[0]]) / np.max(np.abs(x[:, b]), axis=1)
                                   for b in self.blocks], axis=1), axis=1)
        return aff, rel


def group_degree_table(polys, groups) -> np.ndarray:
    """d[i, j]: degree of polynomial i in the variables of group j."""
    return np.array([[max(sum(m[k] for k in g) for m in p.monoms()) for g in groups]
                     for p in polys], dtype=int)


def homogenised_target(polys, layout: Layout, d: np.ndarray) -> MonomialSystem:
    """The target, each equation homogenised in every group (exponents over X)."""
    table: dict[tuple[int, ...], int] = {}
    entries: list[tuple[int, int, complex]] = []
    for i, p in enumerate(polys):
        for mono, c in p.terms():
            e = [0] * layout.size
            for j, g in enumerate(layout.groups):
                e[layout.blocks[j][0]] = int(d[i, j]) - sum(int(mono[k]) for k in g)
                for k in g:
                    e[layout.pos[k]] = int(mono[k])
            col = table.setdefault(tuple(e), len(table))
            entries.append((i, col, complex(c)))
    coeffs = np.zeros((len(polys), len(table)), dtype=complex)
    for i, col, c in entries:
        coeffs[i, col] += c
    exps = np.array(list(table), dtype=int).reshape(len(table), layout.size)
    return MonomialSystem(exps, coeffs, d.sum(axis=1))


class LinearProductStart:
    """G_i(X) = Π_f ℓ_if(X), each factor a linear form on one group's block; value and
    Jacobian at many points (product rule with prefix and suffix products)."""

    def __init__(self, forms: list[np.ndarray]) -> None:
        self.forms = forms                        # per equation: (F_i, N) rows

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p, n_eq = x.shape[0], len(self.forms)
        f = np.empty((p, n_eq), dtype=complex)
        jac = np.zeros((p, n_eq, x.shape[1]), dtype=complex)
        for i, a in enumerate(self.forms):
            lv = x @ a.T                                           # (P, F)
            pre = np.cumprod(np.concatenate([np.ones((p, 1)), lv[:, :-1]], axis=1), axis=1)
            suf = np.cumprod(np.concatenate([np.ones((p, 1)), lv[:, :0:-1]], axis=1),
                             axis=1)[:, ::-1]
            f[:, i] = pre[:, -1] * lv[:, -1]
            jac[:, i, :] = (pre * suf) @ a
        return f, jac


class MultiProjectiveHomotopy:
    """γ(1 − t)G(X) + tF(X), with one affine chart equation c_j · X_j = 1 per group."""

    def __init__(self, target: MonomialSystem, start: LinearProductStart, gamma: complex,
                 layout: Layout, charts: list[np.ndarray], compiled: bool = True) -> None:
        self.f, self.g, self.gamma, self.layout = target, start, gamma, layout
        self.n = layout.size
        self.chart = np.zeros((len(charts), layout.size), dtype=complex)
        for j, c in enumerate(charts):
            self.chart[j, layout.blocks[j]] = c
        self.kernels = _kernels(self) if compiled else None

    def rk4(self, x, t0, dt, h):
        return self.kernels.rk4(x, t0, dt, h)

    def newton(self, x, t, iters, tol):
        return self.kernels.newton(x, t, iters, tol)

    def evaluate_h(self, x, t):
        h, hx, _ = self.evaluate(x, t)
        return h, hx

    def evaluate(self, x, t):
        return charted(self.f, self.g, self.gamma, self.chart, x, t)


def _kernels(hom):
    """The compiled kernels (compiled_general.py), or None without numba."""
    try:
        from .compiled_general import Kernels
    except ImportError:
        return None
    return Kernels(hom)


def _assignments(d: np.ndarray, sizes: list[int]):
    """Every choice (group j_i, factor k_i) per equation with exactly sizes[j] equations in
    group j."""
    n = d.shape[0]

    def rec(i: int, caps: list[int], acc: list[tuple[int, int]]):
        if i == n:
            if not any(caps):
                yield list(acc)
            return
        for j, c in enumerate(caps):
            if c and d[i, j]:
                caps[j] -= 1
                for k in range(int(d[i, j])):
                    acc.append((j, k))
                    yield from rec(i + 1, caps, acc)
                    acc.pop()
                caps[j] += 1

    yield from rec(0, list(sizes), [])


def multihomogeneous(polys, groups: Sequence[Sequence[int]], rng: np.random.Generator,
                     compiled: bool = True
                     ) -> tuple[MultiProjectiveHomotopy, np.ndarray, complex, Layout]:
    """The homotopy, its start points (bz, N), γ and the layout of X."""
    from .start_systems import random_gamma

    n = len(polys)
    layout = Layout(groups, n)
    d = group_degree_table(polys, layout.groups)
    target = homogenised_target(polys, layout, d)
    sizes = [len(g) for g in layout.groups]
    # factor (i, j, k): a random complex linear form on block j
    coef = {(i, j, k): rng.normal(size=sizes[j] + 1) + 1j * rng.normal(size=sizes[j] + 1)
            for i in range(n) for j in range(len(sizes)) for k in range(int(d[i, j]))}
    forms = []
    for i in range(n):
        rows = []
        for j in range(len(sizes)):
            for k in range(int(d[i, j])):
                row = np.zeros(layout.size, dtype=complex)
                row[layout.blocks[j]] = coef[(i, j, k)]
                rows.append(row)
        forms.append(np.array(rows))
    charts = [rng.normal(size=s + 1) + 1j * rng.normal(size=s + 1) for s in sizes]
    gamma = random_gamma(rng)
    hom = MultiProjectiveHomotopy(target, LinearProductStart(forms), gamma, layout, charts,
                                  compiled)
    starts = []
    for choice in _assignments(d, sizes):
        x = np.zeros(layout.size, dtype=complex)
        for j, blk in enumerate(layout.blocks):
            rows = [coef[(i, jj, k)] for i, (jj, k) in enumerate(choice) if jj == j]
            a = np.vstack(rows + [charts[j]])
            rhs = np.zeros(sizes[j] + 1, dtype=complex)
            rhs[-1] = 1.0
            x[blk] = np.linalg.solve(a, rhs)
        starts.append(x)
    return hom, np.array(starts), gamma, layout


__all__ = ["multihomogeneous", "Layout", "MultiProjectiveHomotopy", "LinearProductStart"]


def choose_partition(system, spec: str = "") -> tuple[list[list[int]], int]:
    """The variable groups (indices) and their Bézout number: from `spec` ('x y | z', every
    variable once), or the fewest paths by rrs3bench.model.bezout."""
    from rrs3bench.model.bezout import best_partition, bezout_number, group_degrees

    if not spec.strip():
        bz, groups = best_partition(system.polys, system.n)
        return groups, bz
    names = list(system.variables)
    groups = [[names.index(v) if v in names else -1 for v in part.split()]
              for part in spec.split("|")]
    flat = sorted(k for g in groups for k in g)
    if any(not g for g in groups) or flat != list(range(len(names))):
        raise ValueError(f"option partition {spec!r}: every variable of {' '.join(names)} "
                         f"exactly once, groups separated by '|'")
    bz = bezout_number(group_degrees(system.polys, groups), [len(g) for g in groups])
    if bz == 0:
        raise ValueError(f"option partition {spec!r}: its Bézout number is 0 (no start system)")
    return groups, bz


def solve_multihomogeneous(system, rng: np.random.Generator, opts, radius: float, seed: int,
                           groups: Sequence[Sequence[int]] | None = None, why: str = ""):
    """Track the multi-homogeneous homotopy (partition: given, or the best one by
    rrs3bench.model.bezout) and return the solver's SolveOutput; `why` is appended to the
    start's part of its message."""
    from rrs3bench.solve.solver import SolveOutput

    from .large_roots import rescue_large_roots, rescue_note
    from .path_result import path_stats, raw_solutions
    from .run import run_paths

    if groups is None:
        groups, _ = choose_partition(system)
    hom, x0, gamma, layout = multihomogeneous(system.polys, groups, rng)
    res = run_paths(hom, x0, opts, endgame_radius=radius, to_affine=layout.to_affine)
    rescued = rescue_large_roots(system, res)
    sols, stats = raw_solutions(res), path_stats(res)
    info = {"start": "multihomogeneous", "seed": int(seed), "gamma": [gamma.real, gamma.imag],
            "partition": [[system.variables[k] for k in g] for g in groups],
            "bezout_number": int(len(x0)), "total_degree": int(system.total_degree),
            "coordinates": "multi-projective, one random affine chart per group",
            "large_roots_rescued": rescued, **res.summary()}
    part = " | ".join(" ".join(system.variables[k] for k in g) for g in groups)
    what = (f"start total degree (one group, linear-product start): {len(x0)} paths"
            if len(groups) == 1 else
            f"start {len(groups)}-homogeneous {{{part}}}: {len(x0)} paths "
            f"(total degree {system.total_degree})")
    return SolveOutput(sols, stats, seed=int(seed), info=info,
                       message=what + why + rescue_note(rescued))
