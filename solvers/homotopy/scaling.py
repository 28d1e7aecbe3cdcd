"""Coefficient scaling of a generic system before tracking (the ill-scaled coefficients of
electrochemistry's pb601: from 1 to 1e16, roots near 1e-5, where every path of the homotopy
fails at its first steps): equation i is multiplied by 2^e_i and variable j replaced by
2^v_j y_j, with e and v the least-squares solution of

    log2 |c_q| + e_(eq of q) + <a_q, v> = 0      over every term q (coefficient c_q, exponent a_q)

(the scaling of Meintjes and Morgan, as PHCpack's `scale` does it, in powers of two so that
the scaled coefficients are exact multiples of the originals). The roots of the scaled system
are y = x / 2^v; the solver maps them back. Applied only when the coefficients of the system
spread over more than SPREAD_MIN binary orders and the scaling shrinks that spread to less than
half; otherwise the system is tracked as given.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import sympy as sp

#: log2 of the largest over the smallest coefficient magnitude that calls for scaling (1e8)
SPREAD_MIN = 26.6


@dataclass
class Scaling:
    equation: np.ndarray        # e_i: equation i times 2^e_i
    variable: np.ndarray        # v_j: x_j = 2^v_j y_j
    spread_before: float        # log10 of max |c| / min |c| over all terms
    spread_after: float

    def unscale(self, y: np.ndarray) -> np.ndarray:
        return np.asarray(y) * np.exp2(self.variable)

    def scale(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x) / np.exp2(self.variable)

    def equations_only(self, system) -> Scaling:
        """Each equation by 2^(−mean log2 |c| of its terms), the variables as given: the large
        roots' view (a root at |x| ~ 20 is at |y| ~ 1e6 after the full scaling)."""
        eq, _, logc = _terms(system.polys)
        e = np.array([np.rint(-logc[eq == i].mean()) if np.any(eq == i) else 0.0
                      for i in range(len(self.equation))])
        return Scaling(e, np.zeros_like(self.variable), self.spread_before, self.spread_before)

    def describe(self) -> str:
        return (f"coefficients scaled (spread 1e{self.spread_before:.0f} -> "
                f"1e{self.spread_after:.0f}; variables by 2^{self.variable.astype(int).tolist()})")


def _terms(polys) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    eq, expo, logc = [], [], []
    for i, p in enumerate(polys):
        for mono, c in p.terms():
            a = abs(complex(c))
            if a == 0:
                continue
            eq.append(i)
            expo.append(mono)
            logc.append(np.log2(a))
    return np.array(eq), np.array(expo, dtype=float), np.array(logc)


def choose_scaling(system) -> Scaling | None:
    """The scaling of the module docstring, or None when the system does not need it."""
    polys = system.polys
    eq, expo, logc = _terms(polys)
    if logc.size == 0:
        return None
    before = float(logc.max() - logc.min())
    if before < SPREAD_MIN:
        return None
    n_eq, n = len(polys), expo.shape[1]
    a = np.zeros((len(logc), n_eq + n))
    a[np.arange(len(logc)), eq] = 1.0
    a[:, n_eq:] = expo
    sol, *_ = np.linalg.lstsq(a, -logc, rcond=None)
    sol = np.rint(sol)
    after_log = logc + a @ sol
    after = float(after_log.max() - after_log.min())
    if after > 0.5 * before:
        return None
    return Scaling(sol[:n_eq], sol[n_eq:], before * np.log10(2), after * np.log10(2))


def scaled_system(system, sc: Scaling):
    """The system in y = x / 2^v, equation i times 2^e_i (exact: powers of two)."""
    syms = system.symbols
    sub = {s: sp.Integer(2) ** int(v) * s for s, v in zip(syms, sc.variable, strict=True)}
    eqs = tuple(sp.expand(sp.Integer(2) ** int(e) * eq.xreplace(sub))
                for eq, e in zip(system.equations, sc.equation, strict=True))
    out = replace(system, equations=eqs)
    for attr in ("polys", "degrees", "_f", "_j"):     # cached_property values of the original
        out.__dict__.pop(attr, None)
    return out
