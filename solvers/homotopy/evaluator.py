"""Batched evaluators: value and Jacobian at many points at once (one numpy pass for all paths).

- `biquadratic`: the fused evaluator of the 3-RRS half-angle formulation (formulation.py): three
  equations [1, t_i, t_i²] M_k [1, t_j, t_j²]ᵀ for a stack of coefficient sets at once.
- `MonomialSystem`: any polynomial system from its SymPy polynomials, homogenised, as a table of
  exponents and a coefficient matrix (total-degree tracking in projective coordinates).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .formulation import PAIRS_I, PAIRS_J

_EQ = np.arange(3)


def biquadratic(x: np.ndarray, c: np.ndarray, jacobian: bool = True
                ) -> tuple[np.ndarray, np.ndarray | None]:
    """Values (P, 3) and Jacobians (P, 3, 3) at points x (P, 3) of the three equations
    Σ_ab c[k, a, b] t_i^a t_j^b, coefficients c (3, 3, 3) shared or (P, 3, 3, 3) per path.
    Written out by hand (Horner in t_i, then t_j): a few elementwise numpy operations."""
    xi, xj = x[:, PAIRS_I], x[:, PAIRS_J]
    xi_ = xi[..., None]
    if c.ndim == 3:
        c = c[None]
    r = c[:, :, 0, :] + (c[:, :, 1, :] + c[:, :, 2, :] * xi_) * xi_        # (P, 3, 3b)
    val = r[..., 0] + (r[..., 1] + r[..., 2] * xj) * xj
    if not jacobian:
        return val, None
    dr = c[:, :, 1, :] + 2.0 * c[:, :, 2, :] * xi_
    d_i = dr[..., 0] + (dr[..., 1] + dr[..., 2] * xj) * xj
    d_j = r[..., 1] + 2.0 * r[..., 2] * xj
    jac = np.zeros((x.shape[0], 3, 3), dtype=val.dtype)
    jac[:, _EQ, PAIRS_I] = d_i
    jac[:, _EQ, PAIRS_J] = d_j
    return val, jac


@dataclass
class MonomialSystem:
    """A homogenised square system F(X) in X = (X0, x1..xn): monomial exponents (m, n+1),
    coefficients (n, m), degrees (n,)."""

    exponents: np.ndarray
    coeffs: np.ndarray
    degrees: np.ndarray

    @classmethod
    def from_polys(cls, polys) -> MonomialSystem:
        """From SymPy Polys (in the system's variables)."""
        degs = np.array([p.total_degree() for p in polys])
        table: dict[tuple[int, ...], int] = {}
        entries: list[tuple[int, int, complex]] = []
        for k, (poly, d) in enumerate(zip(polys, degs, strict=True)):
            for mono, c in poly.terms():
                key = (int(d) - sum(mono), *map(int, mono))
                col = table.setdefault(key, len(table))
                entries.append((k, col, complex(c)))
        coeffs = np.zeros((len(polys), len(table)), dtype=complex)
        for k, col, c in entries:
            coeffs[k, col] += c
        exps = np.array(list(table), dtype=int).reshape(len(table), -1)
        return cls(exps, coeffs, degs)

    @property
    def nvars(self) -> int:
        return self.exponents.shape[1]

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """F (P, n) and dF/dX (P, n, n+1) at homogeneous points x (P, n+1)."""
        e = self.exponents
        dmax = int(e.max()) if e.size else 0
        pw = np.ones((x.shape[0], x.shape[1], dmax + 1), dtype=complex)
        for k in range(1, dmax + 1):
            pw[:, :, k] = pw[:, :, k - 1] * x
        cols = np.arange(self.nvars)[None, :]
        g = pw[:, cols, e]                                        # (P, m, nv)
        mono = g.prod(axis=-1)                                    # (P, m)
        with np.errstate(all="ignore"):
            der = mono[..., None] * e[None] / x[:, None, :]       # ∂/∂X_j = e_j·mono/X_j
        zero = np.flatnonzero(np.any(x == 0, axis=1))
        if zero.size:                                             # exact zeros: the long way
            lower = pw[zero][:, cols, np.maximum(e - 1, 0)] * e[None]
            for j in range(self.nvars):
                gj = g[zero].copy()
                gj[:, :, j] = lower[:, :, j]
                der[zero, :, j] = gj.prod(axis=-1)
        f = mono @ self.coeffs.T
        jac = np.einsum("pmv,em->pev", der, self.coeffs)
        return f, jac


@dataclass
class PowerStart:
    """The total-degree start system G_i = x_i^{d_i} − X0^{d_i}, evaluated directly."""

    degrees: np.ndarray

    @property
    def nvars(self) -> int:
        return len(self.degrees) + 1

    def evaluate(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        d = self.degrees
        x0, xs = x[:, :1], x[:, 1:]
        a, b = xs ** (d - 1), x0 ** (d - 1)
        f = a * xs - b * x0
        jac = np.zeros((x.shape[0], len(d), len(d) + 1), dtype=complex)
        idx = np.arange(len(d))
        jac[:, idx, idx + 1] = d * a
        jac[:, :, 0] = -d * b
        return f, jac
