"""Cauchy endgame near t = 1: loops around t = 1 on circles of shrinking radius (regular K-gons
with vertices on the circle; the trapezoid rule over the vertices is Cauchy's integral formula
for x(1)), counting the winding number c (loops until the path closes up) and averaging the
samples. Handles singular endpoints (c > 1) and paths to infinity (in projective coordinates
X0 → 0; in affine ones |x| grows as the radius shrinks)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from .homotopy import Homotopy
from .tracker import TrackOptions, track


@dataclass
class EndgameResult:
    x: np.ndarray            # estimate of x(1) (Q, N)
    winding: np.ndarray      # int (Q,), 0 where unknown
    converged: np.ndarray    # two consecutive radii agreed
    failed: np.ndarray       # tracking failed (loop or radius shrink)
    radius: np.ndarray


def cauchy(hom: Homotopy, x: np.ndarray, r0: float, opts: TrackOptions, samples: int = 8,
           max_winding: int = 8, rounds: int = 6, shrink: float = 0.25,
           tol: float = 1e-8, decided: Callable[[np.ndarray], np.ndarray] | None = None
           ) -> EndgameResult:
    """x (Q, N) are points on the paths at t = 1 − r0. `decided(estimates)` may end the loops
    early for some paths (e.g. clearly at infinity)."""
    q = x.shape[0]
    x = np.array(x, dtype=complex)
    opts = replace(opts, h_max=1.0, h_init=0.5)     # a chord is short: allow one-step chords
    est = np.full(x.shape, np.nan, dtype=complex)
    prev = np.full(x.shape, np.nan, dtype=complex)
    wind = np.zeros(q, int)
    conv = np.zeros(q, bool)
    fail = np.zeros(q, bool)
    r = np.full(q, r0)
    todo = np.arange(q)
    ang = np.pi + 2 * np.pi * np.arange(samples + 1) / samples
    for rnd in range(rounds):
        if not todo.size:
            break
        start = x[todo].copy()
        cur = start.copy()
        acc = np.zeros_like(cur)
        closed = np.zeros(todo.size, bool)
        wnd = np.zeros(todo.size, int)
        bad = np.zeros(todo.size, bool)
        rr = r[todo]
        for loop in range(max_winding):
            open_ = np.flatnonzero(~closed & ~bad)
            if not open_.size:
                break
            for k in range(samples):
                ta = 1.0 + rr[open_] * np.exp(1j * ang[k])
                tb = 1.0 + rr[open_] * np.exp(1j * ang[k + 1])
                res = track(hom, cur[open_], ta, tb, opts)
                cur[open_] = res.x
                bad[open_[~res.ok]] = True
                acc[open_] += res.x
            back = np.max(np.abs(cur[open_] - start[open_]), axis=1)
            size = 1.0 + np.max(np.abs(start[open_]), axis=1)
            shut = (back < 1e-6 * size) & ~bad[open_]
            closed[open_[shut]] = True
            wnd[open_[shut]] = loop + 1
        e = acc / np.maximum(wnd, 1)[:, None] / samples
        fail[todo[bad | ~closed]] = True
        good = closed & ~bad
        gi = todo[good]
        prev[gi] = est[gi]
        est[gi] = e[good]
        wind[gi] = wnd[good]
        if rnd > 0:
            diff = np.max(np.abs(est[gi] - prev[gi]), axis=1)
            conv[gi] = diff < tol * (1.0 + np.max(np.abs(est[gi]), axis=1))
        if decided is not None and gi.size:
            conv[gi] |= decided(est[gi])
        fail[gi] = False
        todo = gi[~conv[gi]]
        if not todo.size:
            break
        # move in to the next radius along the real segment
        res = track(hom, x[todo], 1.0 - r[todo], 1.0 - shrink * r[todo], opts)
        x[todo] = res.x
        fail[todo[~res.ok]] = True
        r[todo] *= shrink
        todo = todo[res.ok]
    return EndgameResult(est, wind, conv, fail & ~conv, r)
