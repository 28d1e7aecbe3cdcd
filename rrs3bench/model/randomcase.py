"""Seeded random cases for tests and benchmarks: symmetric ones and explicit ones with per-limb
lengths, moved base points and tilted joint axes, of any mechanism kind. Same seed, same cases.
"""

from __future__ import annotations

import numpy as np

from ..mechanisms import DEFAULT_KIND, Mechanism, kind_named
from .case import Case, mechanism_case


def random_mechanism(rng: np.random.Generator, symmetric: bool,
                     kind: str = DEFAULT_KIND) -> Mechanism:
    """One random geometry with random inputs (generic: 16 complex solutions, some may be real)."""
    return kind_named(kind).random(rng, symmetric)


def random_cases(n: int, seed: int = 2026, symmetric_share: float = 0.5,
                 kind: str = DEFAULT_KIND) -> list[Case]:
    """n cases named random-<seed>-<k> (random-<kind>-<seed>-<k> for kinds other than 3-RRS);
    the first round(n·share) symmetric, the rest explicit."""
    rng = np.random.default_rng(seed)
    n_sym = int(round(n * symmetric_share))
    prefix, label = (("random", "") if kind == DEFAULT_KIND
                     else (f"random-{kind.lower()}", f" {kind}"))
    out = []
    for k in range(n):
        sym = k < n_sym
        mech = random_mechanism(rng, sym, kind)
        form = "symmetric" if sym else "explicit"
        out.append(mechanism_case(mech, f"{prefix}-{seed}-{k}",
                                  f"seeded random {form}{label} geometry {k} (seed {seed})",
                                  expected={"solutions": 16}))
    return out
