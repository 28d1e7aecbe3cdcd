"""Seeded random 3-RRS cases for tests and benchmarks: symmetric ones and explicit ones with
per-limb lengths, moved base points and tilted joint axes. Same seed, same cases.
"""

from __future__ import annotations

import numpy as np

from .case import Case, Mechanism, mechanism_case


def random_mechanism(rng: np.random.Generator, symmetric: bool) -> Mechanism:
    """One random geometry with random inputs (generic: 16 complex solutions, some may be real)."""
    big_r = rng.uniform(0.5, 1.5)
    small_r = big_r * rng.uniform(0.3, 1.0)
    l1 = big_r * rng.uniform(0.2, 0.8)
    l2 = big_r * rng.uniform(0.9, 2.0)
    phi = np.radians([90.0, 210.0, 330.0])
    if symmetric:
        base_r = np.full(3, big_r)
        axis_tilt = np.zeros(3)
        axis_turn = np.zeros(3)
        l1s, l2s = np.full(3, l1), np.full(3, l2)
        sides = np.full(3, small_r * np.sqrt(3.0))
    else:
        phi = phi + np.radians(rng.uniform(-15, 15, 3))
        base_r = big_r * rng.uniform(0.85, 1.15, 3)
        axis_tilt = np.radians(rng.uniform(-20, 20, 3))
        axis_turn = np.radians(rng.uniform(-15, 15, 3))
        l1s = l1 * rng.uniform(0.8, 1.2, 3)
        l2s = l2 * rng.uniform(0.8, 1.2, 3)
        while True:
            sides = small_r * np.sqrt(3.0) * rng.uniform(0.75, 1.25, 3)
            if all(sides[i] < sides[(i + 1) % 3] + sides[(i + 2) % 3] - 0.05 * sides.max()
                   for i in range(3)):
                break
    base = np.stack([base_r * np.cos(phi), base_r * np.sin(phi),
                     np.zeros(3) if symmetric else rng.uniform(-0.05, 0.05, 3) * big_r], axis=1)
    az = phi + axis_turn
    axes = np.stack([-np.sin(az) * np.cos(axis_tilt), np.cos(az) * np.cos(axis_tilt),
                     np.sin(axis_tilt)], axis=1)
    q = rng.uniform(-np.pi, np.pi, 3)
    return Mechanism(base, axes, l1s, l2s, sides, q)


def random_cases(n: int, seed: int = 2026, symmetric_share: float = 0.5) -> list[Case]:
    """n cases named random-<seed>-<k>; the first round(n·share) symmetric, the rest explicit."""
    rng = np.random.default_rng(seed)
    n_sym = int(round(n * symmetric_share))
    out = []
    for k in range(n):
        sym = k < n_sym
        mech = random_mechanism(rng, sym)
        kind = "symmetric" if sym else "explicit"
        out.append(mechanism_case(mech, f"random-{seed}-{k}",
                                  f"seeded random {kind} geometry {k} (seed {seed})",
                                  expected={"solutions": 16}))
    return out
