"""Start systems with known solutions: total degree (any square system) and the 16-path
multihomogeneous linear-product start of the 3-RRS half-angle formulation."""

from __future__ import annotations

import itertools

import numpy as np

from .evaluator import MonomialSystem, PowerStart
from .homotopy import CoefficientHomotopy, ProjectiveLinearHomotopy


def _unit(rng: np.random.Generator, size=None) -> np.ndarray:
    return np.exp(2j * np.pi * rng.uniform(size=size))


def random_gamma(rng: np.random.Generator) -> complex:
    """The gamma trick's random complex constant (seeded)."""
    return complex(_unit(rng))


def total_degree(target: MonomialSystem, rng: np.random.Generator
                 ) -> tuple[ProjectiveLinearHomotopy, np.ndarray, complex]:
    """G_i = x_i^{d_i} − X0^{d_i}; start points: all products of roots of unity, put on a random
    affine chart. Returns (homotopy, start points (D, n+1), gamma)."""
    n = target.nvars - 1
    d = target.degrees
    start = PowerStart(np.asarray(d))
    gamma = random_gamma(rng)
    chart = rng.normal(size=n + 1) + 1j * rng.normal(size=n + 1)
    roots = [np.exp(2j * np.pi * np.arange(k) / k) for k in d]
    pts = np.array([(1.0, *c) for c in itertools.product(*roots)], dtype=complex)
    pts /= (pts @ chart)[:, None]
    return ProjectiveLinearHomotopy(target, start, gamma, chart), pts, gamma


def structured(target: np.ndarray, rng: np.random.Generator
               ) -> tuple[CoefficientHomotopy, np.ndarray, complex]:
    """Linear-product start for three bidegree-(2, 2) equations coupling (t1,t2), (t2,t3), (t3,t1):
    G_k = (t_i² − a_k)(t_j² − b_k), a_k, b_k random unit complex numbers. Its 16 solutions are
    the two cyclic assignments (equation k fixes t_i, or equation k fixes t_j) times the signs of
    the square roots. Returns (homotopy γG + t(F − γG), start points (16, 3), gamma)."""
    a, b = _unit(rng, 3), _unit(rng, 3)
    mg = np.einsum("ka,kb->kab", np.stack([-a, 0 * a, 1 + 0 * a], 1),
                   np.stack([-b, 0 * b, 1 + 0 * b], 1))
    gamma = random_gamma(rng)
    hom = CoefficientHomotopy(gamma * mg, target - gamma * mg)
    ra, rb = np.sqrt(a), np.sqrt(b)
    pts = []
    for signs in itertools.product((1.0, -1.0), repeat=3):
        sg = np.array(signs)
        pts.append(sg * ra)                      # equation k (pair i=k, j=k+1) fixes t_k
        pts.append(sg * np.roll(rb, 1))          # equation k fixes t_{k+1}: t_j = ±√b_{j-1}
    return hom, np.array(pts, dtype=complex), gamma
