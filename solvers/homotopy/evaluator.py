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


def biquadratic(x: np.ndarray, mats: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Values (P, K, 3) and Jacobians (P, K, 3, 3) of K coefficient sets `mats` (K, 3, 3, 3)
    at points x (P, 3)."""
    p = x.shape[0]
    one = np.ones_like(x)
    v = np.stack([one, x, x * x], axis=-1)                      # (P, 3 vars, 3 powers)
    dv = np.stack([np.zeros_like(x), one, 2.0 * x], axis=-1)
    vi, vj, dvi, dvj = v[:, PAIRS_I], v[:, PAIRS_J], dv[:, PAIRS_I], dv[:, PAIRS_J]
    # w[p, k, e, b] = sum_a vi[p, e, a] mats[k, e, a, b]
    w = np.einsum("pea,keab->pkeb", vi, mats)
    wd = np.einsum("pea,keab->pkeb", dvi, mats)
    val = np.einsum("pkeb,peb->pke", w, vj)
    d_i = np.einsum("pkeb,peb->pke", wd, vj)
    d_j = np.einsum("pkeb,peb->pke", w, dvj)
    jac = np.zeros((p, mats.shape[0], 3, 3), dtype=val.dtype)
    jac[:, :, _EQ, PAIRS_I] = d_i
    jac[:, :, _EQ, PAIRS_J] = d_j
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
        der = np.empty(g.shape, dtype=complex)
        lower = pw[:, cols, np.maximum(e - 1, 0)] * e[None]       # d/dX_j of X_j^e_j
        for j in range(self.nvars):
            gj = g.copy()
            gj[:, :, j] = lower[:, :, j]
            der[:, :, j] = gj.prod(axis=-1)
        f = mono @ self.coeffs.T
        jac = np.einsum("pmv,em->pev", der, self.coeffs)
        return f, jac
