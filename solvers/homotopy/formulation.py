"""The 3-RRS FKP as three biquadratic equations in half-angle coordinates t1, t2, t3.

C_i = B_i + l2_i (cos φ_i e'_i + sin φ_i f'_i), where (e'_i, f'_i) is limb i's in-plane basis
turned by a random angle α_i (so that no solution sits at φ_i = π, i.e. t_i = ∞), and
t_i = tan(φ_i / 2). Using cos² + sin² = 1, |C_i − C_j|² − s_ij² is affine in (cos φ_i, sin φ_i)
and in (cos φ_j, sin φ_j); times (1 + t_i²)(1 + t_j²) it is [1, t_i, t_i²] M_ij [1, t_j, t_j²]ᵀ,
bidegree (2, 2). The multihomogeneous Bézout number of the three equations is 16, the true count.
The coefficients are computed in numpy from the Mechanism (no SymPy at solve time).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rrs3bench.mechanisms import Mechanism
from rrs3bench.mechanisms.halfangle import PAIRS_I, PAIRS_J, side_coefficients, turned_bases
from rrs3bench.mechanisms.kinematics import elbow_points, limb_frames

#: Equation k couples variables PAIRS_I[k] and PAIRS_J[k]: sides C1C2, C2C3, C3C1.
__all__ = ["PAIRS_I", "PAIRS_J", "HalfAngle", "random_turns"]


@dataclass(frozen=True)
class HalfAngle:
    """Frame data of one mechanism at given inputs: B_i, turned basis (l2-scaled), scale."""

    b: np.ndarray      # (3, 3) elbow points
    u: np.ndarray      # (3, 3) l2_i e'_i
    v: np.ndarray      # (3, 3) l2_i f'_i
    sides: np.ndarray  # (3,)
    scale: float
    radii: np.ndarray  # (3,) l2_i

    @classmethod
    def of(cls, mech: Mechanism, alpha: np.ndarray) -> HalfAngle:
        e, f = limb_frames(mech)
        l2 = np.asarray(mech.kind_object.radii(mech), dtype=float)
        u, v = turned_bases(e, f, l2, np.cos(alpha), np.sin(alpha))
        return cls(elbow_points(mech), u, v, np.asarray(mech.platform_sides), mech.scale, l2)

    def coefficients(self) -> np.ndarray:
        """M (3 equations, 3, 3), real, divided by scale² so that entries are O(1)."""
        r2 = np.einsum("ij,ij->i", self.u, self.u)
        return side_coefficients(self.b, self.u, self.v, r2, self.sides) / self.scale ** 2

    def lift(self, t: np.ndarray) -> np.ndarray:
        """Half-angle points t (P, 3) complex to w1..w9 (P, 9)."""
        t = np.asarray(t, dtype=complex)
        den = 1.0 + t * t
        c, s = (1.0 - t * t) / den, 2.0 * t / den
        pts = self.b[None] + c[..., None] * self.u[None] + s[..., None] * self.v[None]
        return pts.reshape(t.shape[0], 9)

    def project(self, w: np.ndarray) -> np.ndarray:
        """w1..w9 (P, 9) on the closure variety back to half-angle coordinates (P, 3)."""
        pts = np.asarray(w, dtype=complex).reshape(-1, 3, 3) - self.b[None]
        l2sq = np.einsum("ij,ij->i", self.u, self.u)
        c = np.einsum("pij,ij->pi", pts, self.u) / l2sq
        s = np.einsum("pij,ij->pi", pts, self.v) / l2sq
        return s / (1.0 + c)


def random_turns(rng: np.random.Generator) -> np.ndarray:
    """Angles α_i for the turned bases, away from 0 (seeded)."""
    return rng.uniform(0.3, 2.8, 3) * rng.choice([-1.0, 1.0], 3)
