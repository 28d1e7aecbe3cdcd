"""Conditioning: the frame in which solvers and certificates see a mechanism case.

No backend should get 1e4 m offsets or 1e-12 m lengths: before any solver sees the equations, a
mechanism case is translated so that its base centroid is the origin and divided by a length
close to its scale. The length is a power of two, so dividing the case's lengths by it is exact
in floating point; only the translation rounds (by an ulp of the original coordinates, which is
the precision the case's data has anyway). Solutions come back by w = centre + length · x.

`Frame.exact_system` is the case's own system (its floats as exact rationals, its transcendental
coefficients as balls: rrs3bench.model.exact), rewritten in the local coordinates x by the exact
substitution w = centre + length · x and divided by length^degree per equation: its roots
correspond one to one, exactly, to the roots of the case's system, so a certificate in the local
frame is a certificate about the case.

Generic systems are left as they are (the identity frame).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from .case import Case, mechanism_data


@dataclass(frozen=True)
class Frame:
    """w = centre + length · x on each of the three points C1, C2, C3 (identity for generic)."""

    case: Case
    centre: np.ndarray          # (3,) for a mechanism, shape (0,) for the identity
    length: float

    @classmethod
    def of(cls, case: Case) -> Frame:
        if not case.is_mechanism:
            return cls(case, np.zeros(0), 1.0)
        mech = case.mechanism
        centre = np.mean(mech.base_points, axis=0)
        length = 2.0 ** round(math.log2(mech.scale))
        return cls(case, centre, length)

    @property
    def identity(self) -> bool:
        return self.centre.shape[0] == 0 and self.length == 1.0

    # --------------------------------------------------------------- points

    def _offset(self) -> np.ndarray:
        n = len(self.case.variables)
        return np.tile(self.centre, n // 3) if self.centre.shape[0] else np.zeros(n)

    @property
    def origin(self) -> np.ndarray:
        """The local origin in the case's coordinates (one entry per variable): sizes of points
        are measured from it, so that a tolerance relative to a point's size means the same
        wherever the case is written."""
        return self._offset()

    def size(self, w: np.ndarray) -> float:
        """max(scale, |w − origin|) for a point w in the case's coordinates."""
        return max(self.case.scale, float(np.max(np.abs(np.asarray(w) - self._offset()))))

    def to_world(self, x: np.ndarray) -> np.ndarray:
        """Local coordinates (..., n) to the case's coordinates."""
        return self._offset() + self.length * np.asarray(x)

    def to_local(self, w: np.ndarray) -> np.ndarray:
        return (np.asarray(w) - self._offset()) / self.length

    # --------------------------------------------------------------- case and systems

    @cached_property
    def local_case(self) -> Case:
        """The case in the local frame: what solvers see."""
        if self.identity:
            return self.case
        m = self.case.mechanism
        L = self.length
        mech = m.moved(self.centre, L)
        data = dict(self.case.data)
        data.update(mechanism_data(mech))
        return replace(self.case, mechanism=mech, data=data)

    def degree_scale(self, degrees: tuple[int, ...]) -> np.ndarray:
        """Per equation, (length / case scale)^degree: multiplies a local residual into the
        case's residual divided by scale^degree."""
        ratio = self.length / self.case.scale
        return np.array([ratio ** d for d in degrees], dtype=float)

    def exact_system(self):
        """The case's own system in local coordinates, with exact or enclosed coefficients
        (rrs3bench.model.exact): what certificates are about."""
        from .exact import from_polynomial_system, mechanism_exact
        from .problem import build_system

        if not self.case.is_mechanism:
            return from_polynomial_system(build_system(self.case, exact=True))
        return mechanism_exact(self.case.mechanism, self.centre, self.length, self.case.name)
