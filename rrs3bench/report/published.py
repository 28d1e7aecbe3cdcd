"""Published values (a case's `[published]` block) matched to computed real solutions.

A column of one coordinate (e.g. `w9 = {maple16 = [...]}`) is matched to the real distinct
solutions by an optimal one-to-one assignment on |published − computed|. A published value is
accepted when it lies within ACCEPT_ULPS units of its own last printed digit of the computed value
(a value printed as 0.2346 has unit 1e-4) and agrees to at least MIN_DIGITS significant digits;
otherwise it is flagged as matching no computed solution. A match is ambiguous when another
computed value is also within that window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..check.compare import digits
from ..tolerance import DIGITS_FLOOR

ACCEPT_ULPS = 5.0
MIN_DIGITS = 2.0


def last_digit_unit(x: float) -> float:
    """The unit of the last printed digit of x (its shortest repr): 0.2346 -> 1e-4."""
    if x == 0 or not math.isfinite(x):
        return 0.0
    mant, _, exp = repr(float(x)).lower().partition("e")
    mant = mant.lstrip("-")
    frac = mant.split(".")[1] if "." in mant else ""
    frac = frac.rstrip("0") if "." in mant else ""
    decimals = len(frac)
    if not frac:      # an integer mantissa such as 12.0 or 1e-05: unit of its last non-zero
        whole = mant.split(".")[0]
        decimals = -(len(whole) - len(whole.rstrip("0")))
    return 10.0 ** (-decimals + (int(exp) if exp else 0))


@dataclass
class PubMatch:
    """One published value and what it matched."""

    index: int                  # position in the published list
    value: float
    match: int | None           # index into the computed list, None when flagged
    nearest: int | None         # nearest computed value (also for flagged ones)
    digits: float | None        # agreement with the nearest/matched value
    ambiguous: bool = False


def match_column(published: list[float], computed: list[float], scale: float) -> list[PubMatch]:
    """Match a published column to computed values (both real numbers)."""
    out: list[PubMatch] = []
    if not published:
        return out
    floor = DIGITS_FLOOR * scale
    c = np.asarray(computed, dtype=float)
    p = np.asarray(published, dtype=float)
    assigned: dict[int, int] = {}
    if c.size:
        d = np.abs(p[:, None] - c[None, :])
        rows, cols = linear_sum_assignment(d)
        assigned = {int(i): int(j) for i, j in zip(rows, cols, strict=True)}
    for i, v in enumerate(published):
        if not c.size:
            out.append(PubMatch(i, v, None, None, None))
            continue
        window = ACCEPT_ULPS * max(last_digit_unit(v), 1e-15 * scale)
        j = assigned.get(i)
        near = int(np.argmin(np.abs(c - v)))
        if j is None or abs(c[j] - v) > window or digits(v, c[j], floor) < MIN_DIGITS:
            out.append(PubMatch(i, v, None, near, digits(v, c[near], floor)))
            continue
        within = int(np.sum(np.abs(c - v) <= window))
        out.append(PubMatch(i, v, j, near, digits(v, c[j], floor), ambiguous=within > 1))
    return out


def match_vectors(published: list[list[float]], computed: list[np.ndarray], scale: float
                  ) -> list[PubMatch]:
    """Match published solution vectors to computed real ones by max-norm distance; accepted
    within ACCEPT_ULPS units of the coarsest last digit of the published vector."""
    out: list[PubMatch] = []
    floor = DIGITS_FLOOR * scale
    if not computed:
        return [PubMatch(i, math.nan, None, None, None) for i in range(len(published))]
    c = np.stack([np.asarray(x, dtype=float) for x in computed])
    p = np.asarray(published, dtype=float)
    d = np.max(np.abs(p[:, None, :] - c[None, :, :]), axis=-1)
    rows, cols = linear_sum_assignment(d)
    assigned = {int(i): int(j) for i, j in zip(rows, cols, strict=True)}
    for i in range(len(published)):
        window = ACCEPT_ULPS * max(max(last_digit_unit(v) for v in p[i]), 1e-15 * scale)
        near = int(np.argmin(d[i]))
        j = assigned.get(i)
        worst = min(digits(a, b, floor) for a, b in zip(p[i], c[near], strict=True))
        if j is None or d[i, j] > window or min(
                digits(a, b, floor) for a, b in zip(p[i], c[j], strict=True)) < MIN_DIGITS:
            out.append(PubMatch(i, math.nan, None, near, worst))
            continue
        worst = min(digits(a, b, floor) for a, b in zip(p[i], c[j], strict=True))
        within = int(np.sum(d[i] <= window))
        out.append(PubMatch(i, math.nan, j, near, worst, ambiguous=within > 1))
    return out
