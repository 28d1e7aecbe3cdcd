"""Homotopies H(x, t), t complex, evaluated for all paths at once: H (P, N), ∂H/∂x (P, N, N),
∂H/∂t (P, N). t = 0 is the start system, t = 1 the target.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Protocol

import numpy as np

from .evaluator import MonomialSystem, biquadratic


class Homotopy(Protocol):
    n: int

    def evaluate(self, x: np.ndarray, t: np.ndarray
                 ) -> tuple[np.ndarray, np.ndarray, np.ndarray]: ...

    def evaluate_h(self, x: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...


def linear(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return t, np.ones_like(t)


def gamma_arc(gamma: complex) -> Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]:
    """τ(t) = γt / (1 + (γ − 1)t): a circular arc from 0 to 1 through the complex plane, so that
    a parameter homotopy between two real systems avoids the (real codimension 2) discriminant."""
    def phi(t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        den = 1.0 + (gamma - 1.0) * t
        return gamma * t / den, gamma / (den * den)
    return phi


class CoefficientHomotopy:
    """Three half-angle biquadratics whose coefficients move on a line: M(t) = M0 + φ(t)·dM,
    φ(t) = t, or the gamma arc τ(t) when `arc_gamma` is given. `rk4` and `newton` are the
    compiled kernels (compiled.py) when numba is importable, else None."""

    n = 3

    def __init__(self, m0: np.ndarray, dm: np.ndarray, arc_gamma: complex | None = None,
                 compiled: bool = True) -> None:
        self.m0 = np.ascontiguousarray(m0, dtype=complex)
        self.dm = np.ascontiguousarray(dm, dtype=complex)
        self.arc = arc_gamma is not None
        self.gamma = complex(arc_gamma) if self.arc else 1.0 + 0j
        self.phi = gamma_arc(self.gamma) if self.arc else linear
        self.kernels = _kernels() if compiled else None

    def evaluate_h(self, x, t):
        p, _ = self.phi(t)
        return biquadratic(x, self.m0[None] + p[:, None, None, None] * self.dm[None])

    def evaluate(self, x, t):
        p, dp = self.phi(t)
        h, hx = biquadratic(x, self.m0[None] + p[:, None, None, None] * self.dm[None])
        d, _ = biquadratic(x, self.dm, jacobian=False)
        return h, hx, dp[:, None] * d

    def rk4(self, x, t0, dt, h):
        return self.kernels.rk4(x, t0, dt, h, self.m0, self.dm, self.gamma, self.arc)

    def newton(self, x, t, iters, tol):
        return self.kernels.newton(x, t, self.m0, self.dm, self.gamma, self.arc, iters, tol)


def _kernels():
    """compiled.py, or None without numba."""
    try:
        from . import compiled
    except ImportError:
        return None
    return compiled


class ProjectiveLinearHomotopy:
    """γ(1 − t)G(X) + tF(X) on homogeneous X = (X0, x), with the affine chart a·X = 1 as the
    last equation: paths that go to infinity in x stay finite here (X0 → 0)."""

    def __init__(self, target: MonomialSystem, start, gamma: complex,
                 chart: np.ndarray) -> None:
        self.f, self.g, self.gamma, self.chart = target, start, gamma, chart
        self.n = target.nvars

    def evaluate_h(self, x, t):
        h, hx, _ = self.evaluate(x, t)
        return h, hx

    def evaluate(self, x, t):
        return charted(self.f, self.g, self.gamma, self.chart[None, :], x, t)


def charted(f_sys, g_sys, gamma: complex, charts: np.ndarray, x: np.ndarray, t: np.ndarray):
    """(H, H_x, H_t) of γ(1 − t)G + tF on projective coordinates x, followed by the affine
    chart equations charts·x = 1 (one row per chart: one for total degree, one per variable
    group for a multi-homogeneous start)."""
    f, jf = f_sys.evaluate(x)
    g, jg = g_sys.evaluate(x)
    tt = t[:, None]
    s = gamma * (1.0 - tt)
    m = charts.shape[0]
    h = np.concatenate([s * g + tt * f, x @ charts.T - 1.0], axis=1)
    hx = np.concatenate([s[..., None] * jg + tt[..., None] * jf,
                         np.broadcast_to(charts, (x.shape[0], m, x.shape[1]))], axis=1)
    ht = np.concatenate([f - gamma * g, np.zeros((x.shape[0], m), complex)], axis=1)
    return h, hx, ht
