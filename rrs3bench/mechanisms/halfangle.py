"""The side equations of the 2R1T family in half-angle coordinates, for any number of
mechanisms at once: the one place the biquadratic coefficients are written (sylvester's float
paths, single and batched, and the homotopy's formulation and sweep use it).

C_i = B_i + cos φ_i u_i + sin φ_i v_i with (u_i, v_i) = r_i × limb i's in-plane basis turned by
α_i (turned_bases), t_i = tan(φ_i / 2). With cos² + sin² = 1, |C_i − C_j|² − s_ij² is affine in
(1, cos φ_i, sin φ_i) and in (1, cos φ_j, sin φ_j); times (1 + t_i²)(1 + t_j²) it is
[1, t_i, t_i²] M_ij [1, t_j, t_j²]ᵀ. The exact (rational and ball) twin is
solvers/sylvester/halfangle.py.
"""

from __future__ import annotations

import numpy as np

from .base import PAIRS

#: (1 + t², 1 − t², 2t) in the monomial basis (1, t, t²), as rows.
HALF_ANGLE_BASIS = np.array([[1.0, 0.0, 1.0], [1.0, 0.0, -1.0], [0.0, 2.0, 0.0]])
#: Side k joins C_PAIRS_I[k] and C_PAIRS_J[k]: C1C2, C2C3, C3C1.
PAIRS_I = np.array([i for i, _ in PAIRS])
PAIRS_J = np.array([j for _, j in PAIRS])


def turned_bases(e: np.ndarray, f: np.ndarray, r: np.ndarray, cos_a: np.ndarray,
                 sin_a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(u, v) (..., 3, 3): u_i = r_i (cos α_i e_i + sin α_i f_i), v_i = r_i (−sin α_i e_i +
    cos α_i f_i); e, f (..., 3, 3) the limbs' in-plane bases, r (..., 3) the circles' radii,
    cos_a and sin_a broadcastable to r."""
    r3, ca, sa = (np.asarray(x, dtype=float)[..., None] for x in (r, cos_a, sin_a))
    return r3 * (ca * e + sa * f), r3 * (-sa * e + ca * f)


def side_coefficients(b: np.ndarray, u: np.ndarray, v: np.ndarray, r2: np.ndarray,
                      sides: np.ndarray) -> np.ndarray:
    """M (..., 3 sides, 3, 3) of [1, t_i, t_i²] M [1, t_j, t_j²]ᵀ = (|C_i − C_j|² − s²)
    (1 + t_i²)(1 + t_j²): b (..., 3, 3) the circles' centres, (u, v) from turned_bases, r2
    (..., 3) the squared radii (sylvester: r_i² of the data; the homotopy: |u_i|², so that
    its lift B + cos u + sin v satisfies the equations to rounding), sides (..., 3). Not
    normalised."""
    r2 = np.asarray(r2, dtype=float)
    d = b[..., PAIRS_I, :] - b[..., PAIRS_J, :]
    ui, vi, uj, vj = u[..., PAIRS_I, :], v[..., PAIRS_I, :], u[..., PAIRS_J, :], v[..., PAIRS_J, :]
    q = np.empty(d.shape[:-1] + (3, 3))
    q[..., 0, 0] = r2[..., PAIRS_I] + r2[..., PAIRS_J] + np.sum(d * d, axis=-1) \
        - np.asarray(sides, dtype=float) ** 2
    q[..., 0, 1] = -2 * np.sum(uj * d, axis=-1)
    q[..., 0, 2] = -2 * np.sum(vj * d, axis=-1)
    q[..., 1, 0] = 2 * np.sum(ui * d, axis=-1)
    q[..., 2, 0] = 2 * np.sum(vi * d, axis=-1)
    q[..., 1, 1] = -2 * np.sum(ui * uj, axis=-1)
    q[..., 1, 2] = -2 * np.sum(ui * vj, axis=-1)
    q[..., 2, 1] = -2 * np.sum(vi * uj, axis=-1)
    q[..., 2, 2] = -2 * np.sum(vi * vj, axis=-1)
    return HALF_ANGLE_BASIS.T @ q @ HALF_ANGLE_BASIS


def normalised(m: np.ndarray) -> np.ndarray:
    """Each side's matrix divided by its largest |entry| (the equations' own scale)."""
    return m / np.max(np.abs(m), axis=(-2, -1), keepdims=True)
