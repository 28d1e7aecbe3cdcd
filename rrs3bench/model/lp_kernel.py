"""Feasibility of small dense systems of linear inequalities {t : g t <= h} (t free), for the
mixed-cell search (cells_kernel.py, called from mixedvolume.py), which asks up to millions of
them with a few unknowns and a few dozen rows each: a phase-I simplex on a dense tableau,
compiled with numba (scipy's linprog spends most of such a call outside HiGHS, in its own
set-up).

The answer is one of FEASIBLE, INFEASIBLE or UNSURE: the phase-I optimum (the least sum of
violations, rows scaled to unit norm) at most `sure_in` says feasible, above `sure_out`
infeasible; in between, or when the pivoting does not finish, unsure (the search keeps the
branch).
"""

from __future__ import annotations

import numpy as np

FEASIBLE, INFEASIBLE, UNSURE = 1, 0, -1

try:
    from numba import njit
except ImportError:         # numba is a dependency; the pure-Python function still works
    def njit(*args, **kwargs):
        def wrap(f):
            return f
        return wrap if not (args and callable(args[0])) else args[0]


@njit(cache=True)
def phase1(g: np.ndarray, h: np.ndarray, sure_in: float, sure_out: float) -> int:
    """FEASIBLE / INFEASIBLE / UNSURE for {t : g t <= h} (g (m, d), h (m,), t free)."""
    return phase1_point(g, h, sure_in, sure_out, np.empty(g.shape[1]))


@njit(cache=True)
def phase1_point(g: np.ndarray, h: np.ndarray, sure_in: float, sure_out: float,
                 t: np.ndarray) -> int:
    """phase1, and on FEASIBLE the point found in t (length d): the phase-I optimum, whose
    violations sum to at most sure_in (rows scaled to unit norm)."""
    m, d = g.shape
    for j in range(d):
        t[j] = 0.0
    gs = np.empty((m, d))
    hs = np.empty(m)
    for r in range(m):
        nr = 0.0
        for j in range(d):
            nr += g[r, j] * g[r, j]
        nr = np.sqrt(nr)
        if nr <= 1e-12:
            if h[r] < -sure_out:
                return INFEASIBLE
            if h[r] < -sure_in:
                return UNSURE
            nr = -1.0                       # a trivially satisfied row: dropped below
        for j in range(d):
            gs[r, j] = g[r, j] / nr if nr > 0 else 0.0
        hs[r] = h[r] / nr if nr > 0 else 1.0
    k = 0
    for r in range(m):
        if hs[r] < 0:
            k += 1
    if k == 0:
        return FEASIBLE                     # t = 0
    ncol = 2 * d + m + k
    tab = np.zeros((m, ncol + 1))
    basis = np.empty(m, np.int64)
    a = 0
    for r in range(m):
        sgn = 1.0 if hs[r] >= 0 else -1.0
        for j in range(d):
            tab[r, j] = sgn * gs[r, j]
            tab[r, d + j] = -sgn * gs[r, j]
        tab[r, 2 * d + r] = sgn
        tab[r, ncol] = sgn * hs[r]
        if sgn > 0:
            basis[r] = 2 * d + r
        else:
            tab[r, 2 * d + m + a] = 1.0
            basis[r] = 2 * d + m + a
            a += 1
    # reduced costs of phase I (minimise the sum of the artificial variables)
    cost = np.zeros(ncol + 1)
    for r in range(m):
        if basis[r] >= 2 * d + m:
            for j in range(ncol + 1):
                cost[j] -= tab[r, j]
    for j in range(2 * d + m, ncol):
        cost[j] += 1.0
    eps = 1e-11
    max_it = 50 * (m + ncol)
    bland_after = 5 * (m + ncol)
    for it in range(max_it):
        enter = -1
        best = -eps
        for j in range(ncol):
            if cost[j] < best:
                enter = j
                if it >= bland_after:
                    break                   # Bland's rule: the first improving column
                best = cost[j]
        if enter < 0:
            obj = -cost[ncol]
            if obj <= sure_in:
                for r in range(m):
                    if basis[r] < d:
                        t[basis[r]] += tab[r, ncol]
                    elif basis[r] < 2 * d:
                        t[basis[r] - d] -= tab[r, ncol]
                return FEASIBLE
            if obj > sure_out:
                return INFEASIBLE
            return UNSURE
        leave = -1
        ratio = np.inf
        for r in range(m):
            v = tab[r, enter]
            if v > 1e-12:
                q = tab[r, ncol] / v
                if q < ratio - 1e-15 or (abs(q - ratio) <= 1e-15 and leave >= 0
                                         and basis[r] < basis[leave]):
                    ratio = q
                    leave = r
        if leave < 0:
            return UNSURE                   # unbounded phase I cannot happen: numerical trouble
        piv = tab[leave, enter]
        for j in range(ncol + 1):
            tab[leave, j] /= piv
        for r in range(m):
            if r != leave:
                f = tab[r, enter]
                if f != 0.0:
                    for j in range(ncol + 1):
                        tab[r, j] -= f * tab[leave, j]
        f = cost[enter]
        for j in range(ncol + 1):
            cost[j] -= f * tab[leave, j]
        basis[leave] = enter
    return UNSURE
