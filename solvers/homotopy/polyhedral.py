"""Start solutions of a polyhedral (BKK) homotopy: the binomial system of each mixed cell, solved
exactly through a Hermite normal form of the cell's exponent matrix.

A mixed cell (rrs3bench.model.mixedvolume.MixedCell) picks two points a_i, b_i of each support.
For a system with coefficients c_i(p) on the support points (random ones for the start system
of a coefficient-parameter homotopy), the toric homotopy x = t^alpha y of the cell's inner
normal alpha reduces at t = 0 to the binomial system

    c_i(a_i) y^(a_i) + c_i(b_i) y^(b_i) = 0,   i.e.   y^(v_i) = beta_i = -c_i(a_i) / c_i(b_i),

with v_i = b_i - a_i, the rows of the n x n integer matrix V. It has exactly |det V| solutions in
(C*)^n, the cell's volume. With a unimodular W such that V W = H is lower triangular (a column
Hermite form, built here by extended-gcd column operations on integers), the substitution
y = z^W (y_j = prod_k z_k^(W_jk)) turns the system into z_1^(H_11) = beta_1, z_1^(H_21)
z_2^(H_22) = beta_2, ...: |H_kk| roots for z_k given z_1..z_(k-1), prod |H_kk| = |det V| in all.
Everything is computed with logarithms (log y = W log z), so no power is formed explicitly;
in logarithms the system is linear (V log y = log beta + 2 pi i k), which polishes the roots.

Not wired into the tracker: `cell_start_solutions` gives the start points of one cell.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def hermite_lower(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(H, W) with v @ W = H lower triangular and W unimodular (integer, det +-1), for a
    nonsingular integer matrix v. Python integers throughout (no overflow)."""
    n = len(v)
    h = [[int(x) for x in row] for row in v]
    w = [[int(i == j) for j in range(n)] for i in range(n)]

    def colop(i: int, j: int, a: int, b: int, c: int, d: int) -> None:
        # columns (i, j) <- (a*col_i + b*col_j, c*col_i + d*col_j), ad - bc = +-1
        for m in (h, w):
            for row in m:
                x, y = row[i], row[j]
                row[i], row[j] = a * x + b * y, c * x + d * y

    for r in range(n):
        for k in range(r + 1, n):
            x, y = h[r][r], h[r][k]
            if y == 0:
                continue
            g, s, t = _egcd(x, y)                      # s x + t y = g
            # col_r <- s col_r + t col_k ; col_k <- (-y/g) col_r + (x/g) col_k
            colop(r, k, s, t, -y // g, x // g)
        if h[r][r] == 0:
            raise ValueError("singular exponent matrix")
    return np.array(h, dtype=object), np.array(w, dtype=object)


def _egcd(a: int, b: int) -> tuple[int, int, int]:
    """(g, s, t) with s a + t b = g = gcd(a, b) > 0."""
    s0, s1, t0, t1 = 1, 0, 0, 1
    while b:
        q = a // b
        a, b = b, a - q * b
        s0, s1 = s1, s0 - q * s1
        t0, t1 = t1, t0 - q * t1
    if a < 0:
        a, s0, t0 = -a, -s0, -t0
    return a, s0, t0


def solve_binomial(v: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """All |det v| solutions y in (C*)^n of y^(v_i) = beta_i (rows v_i of the integer matrix v,
    beta non-zero complex), shape (|det v|, n)."""
    v = np.asarray(v)
    beta = np.asarray(beta, dtype=complex)
    n = len(v)
    if (beta == 0).any():
        raise ValueError("binomial right-hand sides must be non-zero")
    h, w = hermite_lower(v)
    logb = np.log(beta)
    logz = np.zeros((1, 0), dtype=complex)             # partial solutions: log z_1..z_k
    for k in range(n):
        hk = int(h[k][k])
        known = np.array([int(h[k][j]) for j in range(k)], dtype=float)
        rest = logb[k] - logz @ known                  # log of z_k^(H_kk), per partial solution
        roots = (rest[:, None] + 2j * np.pi * np.arange(abs(hk))[None, :]) / hk
        logz = np.concatenate([np.repeat(logz, abs(hk), axis=0), roots.reshape(-1, 1)], axis=1)
    wf = np.array([[int(x) for x in row] for row in w], dtype=float)
    logy = logz @ wf.T
    # In logarithms the system is linear, V log y = log beta + 2 pi i k for an integer k: two
    # corrections with the nearest k undo the rounding that large entries of W amplify.
    vf = v.astype(float)
    for _ in range(2):
        r = logy @ vf.T - logb[None, :]
        r -= 2j * np.pi * np.round(r.imag / (2 * np.pi))
        logy -= np.linalg.solve(vf, r.T).T
    return np.exp(logy)


def cell_start_solutions(cell, supports: Sequence[np.ndarray],
                         coefficients: Sequence[np.ndarray]) -> np.ndarray:
    """The start solutions of one mixed cell: the |det| roots of its binomial system for the
    given coefficients (per support, one complex coefficient per row of supports[i])."""
    v = np.array([np.asarray(supports[i][b]) - np.asarray(supports[i][a])
                  for i, (a, b) in enumerate(cell.edges)], dtype=np.int64)
    beta = np.array([-coefficients[i][a] / coefficients[i][b]
                     for i, (a, b) in enumerate(cell.edges)], dtype=complex)
    return solve_binomial(v, beta)


def binomial_residuals(v: np.ndarray, beta: np.ndarray, y: np.ndarray) -> np.ndarray:
    """|y^(v_i) / beta_i - 1| per solution and equation (through logarithms)."""
    v = np.asarray(v, dtype=float)
    lhs = np.exp(np.log(np.asarray(y, dtype=complex)) @ v.T)
    return np.abs(lhs / np.asarray(beta, dtype=complex)[None, :] - 1.0)
