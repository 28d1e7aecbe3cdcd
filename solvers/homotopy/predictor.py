"""Runge–Kutta 4 predictor on the Davidenko equation ∂H/∂x · dx/ds = −∂H/∂t · dt/ds, for all
active paths at once (t = ta + s·(tb − ta) on a straight segment of the complex t-plane)."""

from __future__ import annotations

import numpy as np

from .corrector import linsolve
from .homotopy import Homotopy


def tangent(hom: Homotopy, x: np.ndarray, t: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """dx/ds at (x, t) (P, N); dt = dt/ds (P,)."""
    _, hx, ht = hom.evaluate(x, t)
    return -linsolve(hx, ht * dt[:, None])


def rk4(hom: Homotopy, x: np.ndarray, t: np.ndarray, dt: np.ndarray, h: np.ndarray,
        k1: np.ndarray | None = None) -> np.ndarray:
    """x at s + h along the segment, from x at s (t the current t, h per path)."""
    hh = h[:, None]
    if k1 is None:
        k1 = tangent(hom, x, t, dt)
    k2 = tangent(hom, x + 0.5 * hh * k1, t + 0.5 * h * dt, dt)
    k3 = tangent(hom, x + 0.5 * hh * k2, t + 0.5 * h * dt, dt)
    k4 = tangent(hom, x + hh * k3, t + h * dt, dt)
    return x + hh / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
