"""Cauchy endgame near t = 1: loops around t = 1 on circles of shrinking radius (regular K-gons
with vertices on the circle; the trapezoid rule over the vertices is Cauchy's integral formula
for x(1)), counting the winding number c (loops until the path closes up) and averaging the
samples. Handles singular endpoints (c > 1) and paths to infinity (in projective coordinates
X0 → 0; in affine ones |x| grows as the radius shrinks). A round whose loops fail or do not
close may move in to the next radius and try again (`retry`)."""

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
           tol: float = 1e-8, decided: Callable[[np.ndarray], np.ndarray] | None = None,
           accept: Callable[[np.ndarray], np.ndarray] | None = None,
           regular: Callable[[np.ndarray], np.ndarray] | None = None,
           retry: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None,
           turn: float = 0.0, max_misses: int = 3) -> EndgameResult:
    """x (Q, N) are points on the paths at t = 1 − r0. `decided(estimates)` may end the loops
    early for some paths (e.g. clearly at infinity). `accept(estimates)` tells which estimates
    solve the target: one that does not (a circle around a branch point of two paths that meet
    near, not at, t = 1 averages their two endpoints) is not final even if two radii agree.
    `regular(estimates)`: those that solve the target at a finite point; with winding 1 they
    are final at once (Newton at t = 1 finishes them).
    `retry(previous base points, base points)` tells which paths whose loops failed or did not
    close may move in and try again (None: none), up to max_misses failed rounds in a row.
    `turn` (radians) moves the loops' base point and the inward moves off the real segment to
    the ray t = 1 − r·e^{i·turn}: a way round a branch point on or near that segment."""
    q = x.shape[0]
    x = np.array(x, dtype=complex)
    careful = opts
    opts = replace(opts, h_max=1.0, h_init=0.5)     # a chord is short: allow one-step chords
    est = np.full(x.shape, np.nan, dtype=complex)
    prev = np.full(x.shape, np.nan, dtype=complex)
    wind = np.zeros(q, int)
    conv = np.zeros(q, bool)
    fail = np.zeros(q, bool)
    r = np.full(q, r0)
    todo = np.arange(q)
    xprev = x.copy()                # the base points one radius out (at first: the same)
    misses = np.zeros(q, int)       # failed rounds in a row
    ang = np.pi + turn + 2 * np.pi * np.arange(samples + 1) / samples
    ray = np.exp(1j * (np.pi + turn))
    if turn:                        # along the circle |t − 1| = r0 to the turned base point
        arc = np.pi + np.linspace(0.0, turn, max(2, int(abs(turn) / (np.pi / 4)) + 2))
        for a0, a1 in zip(arc[:-1], arc[1:], strict=True):
            res = track(hom, x[todo], 1.0 + r0 * np.exp(1j * a0) + 0 * r[todo],
                        1.0 + r0 * np.exp(1j * a1) + 0 * r[todo], careful)
            x[todo] = res.x
            fail[todo[~res.ok]] = True
            todo = todo[res.ok]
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
        if accept is not None and gi.size:
            conv[gi] &= accept(est[gi])
        if regular is not None and gi.size:
            # winding 1 and an estimate that solves the target: a regular endpoint, which
            # Newton at t = 1 finishes (circles closer to t = 1 only add tracking risk)
            conv[gi] |= (wind[gi] == 1) & regular(est[gi])
        if decided is not None and gi.size:
            conv[gi] |= decided(est[gi])
        fail[gi] = False
        # a circle that still encloses other branch points (outside the endgame's operating
        # zone) may not close within max_winding loops, or its chords may jump paths: such a
        # path may move in to the next radius and try again rather than fail outright
        again = todo[~good]
        misses[gi] = 0
        misses[again] += 1
        again = again[misses[again] < max_misses]
        if retry is not None and again.size:
            again = again[retry(xprev[again], x[again])]
        else:
            again = again[:0]
        todo = np.union1d(gi[~conv[gi]], again)
        if not todo.size:
            break
        # move in to the next radius along the ray (the real segment unless turned)
        xprev[todo] = x[todo]
        res = track(hom, x[todo], 1.0 + ray * r[todo], 1.0 + ray * shrink * r[todo], opts)
        x[todo] = res.x
        fail[todo[~res.ok]] = True
        r[todo] *= shrink
        todo = todo[res.ok]
    return EndgameResult(est, wind, conv, fail & ~conv, r)
