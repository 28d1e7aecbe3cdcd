"""Helpers of the floating-point back-substitution (fast.py) and of the tests: the side
equations' coefficient matrices in a given variable order and their relative value at points.
(The exact path back-substitutes in ball arithmetic: balls.py.)"""

from __future__ import annotations

import numpy as np

from .resultant import side_index

#: A pair (t_b, t_c) "satisfies the third equation" below this relative residual.
PAIR_TOL = 1e-6


def side_matrix(fc: np.ndarray, first: int, second: int) -> np.ndarray:
    """M[p][q] = coefficient of t_first^p t_second^q in the side equation joining the two."""
    k, swapped = side_index(first, second)
    return fc[k].T if swapped else fc[k]


def relative_value(m: np.ndarray, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """|F(x, y)| / Σ|terms| for F with coefficient matrix m (x^p y^q at [p][q]), elementwise."""
    px = np.stack([np.ones_like(x), x, x * x], axis=-1)
    py = np.stack([np.ones_like(y), y, y * y], axis=-1)
    val = np.abs(np.einsum("np,pq,nq->n", px, m, py))
    mag = np.einsum("np,pq,nq->n", np.abs(px), np.abs(m), np.abs(py))
    with np.errstate(all="ignore"):
        return np.where(mag > 0, val / mag, np.inf)
