"""Bertini 2's endpoints (projective: the first entry is the homogenising coordinate) to finite
solutions, with each endpoint classified as finite, at infinity, or failed.

Let x = s[1:] / s[0] be the dehomogenised point and L the case's length scale. With
rho = 1 / sqrt(1 + |x / L|²), an endpoint is at infinity when rho < infinity_tol (the coordinates
exceed about L / infinity_tol; Bertini's metadata, which would say so directly, cannot be read
from Python). Otherwise it is finite when its normalised residual (max over equations of
|f_k(x)| / sum of |terms of f_k| at the point of moduli max(|x_i|, L)) is below residual_tol,
and failed when not: a path that stopped short of both.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

import numpy as np

from rrs3bench.model.problem import PolynomialSystem

from .parsing import abs_values

_PAIR = re.compile(r"^\(\s*([^,\s]+)\s*,\s*([^)\s]+)\s*\)$")


def as_complex(point: Any) -> np.ndarray:
    """A Bertini solution vector as complex128. Double-precision algorithms give numpy complex
    arrays; adaptive precision gives arrays of bertini.multiprec.Complex, which numpy cannot cast
    and whose str() keeps six digits, but whose repr() is "(re, im)" at full precision."""
    try:
        return np.asarray(point, dtype=complex).reshape(-1)
    except (TypeError, ValueError):
        out = []
        for z in point:
            m = _PAIR.match(repr(z).strip())
            if m is None:
                raise ValueError(f"cannot read Bertini number {z!r}") from None
            out.append(complex(float(m.group(1)), float(m.group(2))))
        return np.array(out, dtype=complex)


@dataclass
class Endpoint:
    index: int
    kind: str                   # "finite", "infinity" or "failed"
    x: np.ndarray | None        # dehomogenised point (None when not finite)
    rho: float                  # 1 / sqrt(1 + |x/L|²), 0 for a zero homogenising coordinate
    eta: float | None           # normalised residual (finite candidates only)


def classify(points: list[np.ndarray], system: PolynomialSystem, infinity_tol: float,
             residual_tol: float) -> list[Endpoint]:
    out: list[Endpoint] = []
    for k, s in enumerate(points):
        s = as_complex(s)
        if s.shape[0] != system.n + 1 or not np.all(np.isfinite(s)):
            out.append(Endpoint(k, "failed", None, float("nan"), None))
            continue
        h = s[0]
        if h == 0:
            out.append(Endpoint(k, "infinity", None, 0.0, None))
            continue
        x = s[1:] / h
        rho = float(1.0 / np.sqrt(1.0 + np.sum(np.abs(x / system.scale) ** 2)))
        if rho < infinity_tol:
            out.append(Endpoint(k, "infinity", None, rho, None))
            continue
        with np.errstate(all="ignore"):
            f = np.abs(system.residual(x))
            size = abs_values(system, np.maximum(np.abs(x), system.scale))
            eta = float(np.max(f / np.maximum(size, 1e-300)))
        kind = "finite" if np.isfinite(eta) and eta <= residual_tol else "failed"
        out.append(Endpoint(k, kind, x, rho, eta))
    return out
