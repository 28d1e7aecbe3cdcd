"""Krawczyk certificates for the closure system, for many solutions at once.

The nine complex equations are written as 18 real ones in x = (Re w, Im w). Around a refined
centre x̃ take the box X = x̃ ± r (every real coordinate) and Y = J(x̃)⁻¹ (floating point, used as
an exact matrix). Because f is quadratic, J(X) = J(x̃) + ΔJ with |ΔJ| ≤ D·r entrywise (D = 2 on
the leg rows, 4 on the side rows, 0 on the limb-plane rows), so

    |K(X) − x̃| ≤ |Y f(x̃)| + (|I − Y J(x̃)| + r |Y| D) · r·1,

each term bounded from above with the rounding errors of its floating-point evaluation (a
multiple of eps times the same expression in absolute values) and then rounded outward with
nextafter. Bound < r in every coordinate proves that X holds exactly one root (Krawczyk).
A box around a real centre is conjugation-symmetric, so its unique root is real (the system has
real coefficients); a box whose imaginary interval excludes 0 in some coordinate holds a
non-real root. This is the float twin of rrs3bench.check.certify (python-flint, ~tens of ms a
solution); the compiled kernels (batch_certify_kernel.py) do a chunk of thousands of solutions in
milliseconds.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.batched import Geometry


@dataclass
class Certificates:
    """Per solution: certified, real, nonreal, radius (NaN if not certified), centre (n, 9)."""

    certified: np.ndarray
    real: np.ndarray
    nonreal: np.ndarray
    radius: np.ndarray
    centre: np.ndarray

    def boxes(self) -> np.ndarray:
        """Centres as (n, 18) real vectors (Re w, Im w)."""
        return np.concatenate([self.centre.real, self.centre.imag], axis=1)


def certify(g: Geometry, w: np.ndarray) -> Certificates:
    """Certify every row w (n, 9) of the closure system with geometry rows g: refined by
    Newton, then a real box when the refined point is near the reals, else a complex one.

    The certificate is made in each row's local frame (g's data; a world-frame bound at 4e4 m
    drowns in rounding). Centres come back in the case's coordinates; each box's radius grows
    by twice the spacing of the doubles at its centre, so that the rounded box still holds its
    root (enlarged boxes that are disjoint still hold distinct roots; real and non-real are
    decided in the local frame, which a real translation does not change)."""
    # numba is imported where the kernels run (Dask workers), not by the main process
    from .batch_certify_kernel import certify_rows

    n = w.shape[0]
    x = np.ascontiguousarray(g.to_local(np.asarray(w, dtype=complex)), dtype=complex)
    centre = np.zeros((n, 9), dtype=complex)
    radius = np.full(n, np.nan)
    real = np.zeros(n, dtype=bool)
    if n:
        f64 = [np.ascontiguousarray(v, dtype=float)
               for v in (g.a, g.u, g.b, g.l2, g.s, g.local_scale)]
        certify_rows(*f64, x, centre, radius, real)
    certified = np.isfinite(radius)
    nonreal = certified & ~real & (np.max(np.abs(centre.imag), axis=1, initial=0.0)
                                   > radius * (1 + 1e-9))
    if g.length is not None:
        centre = g.to_world(centre)
        spacing = np.spacing(np.max(np.abs(centre), axis=1, initial=0.0))
        radius = radius * g.length + 2 * spacing
    return Certificates(certified, real, nonreal, radius, centre)


def disjoint(ca: np.ndarray, ra: np.ndarray, cb: np.ndarray, rb: np.ndarray) -> np.ndarray:
    """Whether boxes a (k, 18) ± ra and b (m, 18) ± rb are disjoint: a (k, m) bool matrix."""
    gap = np.abs(ca[:, None, :] - cb[None, :, :])
    return np.any(gap > (ra[:, None] + rb[None, :])[..., None] * (1 + 1e-12), axis=2)
