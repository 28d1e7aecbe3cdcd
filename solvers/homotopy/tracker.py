"""Adaptive-step predictor–corrector tracking of all paths together along straight segments
t = ta + s·(tb − ta), s ∈ [0, 1], of the complex t-plane (per-path endpoints, so the same code
tracks the main path and the endgame's loops). Every step advances every active path at once
with batched linear algebra; finished or failed paths drop out of the active set."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .corrector import Correction, newton
from .homotopy import Homotopy
from .predictor import rk4, tangent


@dataclass(frozen=True)
class TrackOptions:
    step_target: float = 1e-5      # wanted relative predictor error (first Newton update)
    step_max_error: float = 1e-3   # reject a step whose predictor error exceeds this (relative)
    corrector_tol: float = 1e-9    # relative size of the last Newton update
    newton_iters: int = 3
    h_init: float = 0.05
    h_min: float = 1e-9
    h_max: float = 0.25
    max_steps: int = 2000
    max_norm: float = np.inf       # |x| beyond this: the path diverges (affine tracking)


@dataclass
class TrackResult:
    x: np.ndarray
    ok: np.ndarray                  # reached tb
    diverged: np.ndarray            # left the ball |x| < max_norm
    accepted: np.ndarray
    rejected: np.ndarray
    reason: list[str | None] = field(default_factory=list)


def track(hom: Homotopy, x: np.ndarray, ta: np.ndarray, tb: np.ndarray,
          opts: TrackOptions) -> TrackResult:
    """Track x (P, N) from t = ta to t = tb (both (P,) complex)."""
    p = x.shape[0]
    x = np.array(x, dtype=complex)
    ta, tb = np.broadcast_to(ta, (p,)).astype(complex), np.broadcast_to(tb, (p,)).astype(complex)
    dt_all = tb - ta
    s = np.zeros(p)
    h = np.full(p, opts.h_init)
    acc_n = np.zeros(p, int)
    rej_n = np.zeros(p, int)
    ok = np.zeros(p, bool)
    div = np.zeros(p, bool)
    reason: list[str | None] = [None] * p
    run = np.arange(p)
    steps = 0
    while run.size:
        steps += 1
        if steps > opts.max_steps:
            for k in run:
                reason[k] = "too many steps"
            break
        xs, ss, dt = x[run], s[run], dt_all[run]
        hs = np.minimum(h[run], 1.0 - ss)
        t0 = ta[run] + ss * dt
        last = ss + hs >= 1.0 - 1e-14
        t1 = np.where(last, tb[run], ta[run] + (ss + hs) * dt)
        if getattr(hom, "kernels", None) is not None:      # compiled kernels (numba)
            xp = hom.rk4(xs, t0, dt, hs)
            c = Correction(*hom.newton(xp, t1, opts.newton_iters, opts.corrector_tol))
        else:
            xp = rk4(hom, xs, t0, dt, hs, tangent(hom, xs, t0, dt))
            c = newton(hom, xp, t1, opts.newton_iters, opts.corrector_tol)
        size = 1.0 + np.max(np.abs(c.x), axis=1)
        err = c.first / size
        good = c.converged & (err <= opts.step_max_error)
        good &= np.all(np.isfinite(c.x), axis=1)
        with np.errstate(divide="ignore", invalid="ignore"):
            grow = np.clip(0.8 * (opts.step_target / np.maximum(err, 1e-300)) ** 0.2, 0.6, 2.5)
        grow = np.where(np.isfinite(grow), grow, 0.5)
        hn = np.where(good, hs * grow, hs * np.minimum(grow, 0.5))
        hn = np.minimum(hn, opts.h_max)
        idx_g = run[good]
        x[idx_g] = c.x[good]
        s[idx_g] = np.where(last[good], 1.0, ss[good] + hs[good])
        acc_n[idx_g] += 1
        rej_n[run[~good]] += 1
        h[run] = np.where(good & last, h[run], hn)
        done = good & last
        ok[run[done]] = True
        far = good & (size > opts.max_norm)
        div[run[far]] = True
        small = ~good & (hn < opts.h_min)
        for k in run[small]:
            reason[k] = "step size below minimum"
        run = run[~(done | far | small)]
    return TrackResult(x, ok, div, acc_n, rej_n, reason)
