"""Neighbour continuation over a sequence of FKPs (the approach of Paramotopy): solve the
first point from scratch, then carry its 16 solutions to each next point by the parameter
homotopy between their half-angle coefficients along a gamma arc (a fresh random γ = exp(±iθ)
per step, θ in [0.3, 1.2], all drawn from one seeded generator), one compiled call per step
(sweep_kernel.py). Any mechanism kind: the half-angle system only needs the three circles
(centres B_i, radii r_i, Kind.batch_circles) and the platform sides.

A step is accepted only when all 16 paths reach t = 1, polish to rounding level, stay away from
t = ±i (the points at infinity of the complexified circles) and end pairwise distinct: 16
distinct regular roots of a system with 16 solutions are all of them. Anything else — a failed
or diverging path, two endpoints that meet (a path jumped: HomotopyContinuation.jl issue 492),
fewer than 16 starts — and the point is solved from scratch: first the parameter homotopy from
the generic complex instance (generic.generic_instance, shipped in generic_start.py) with the
same acceptance test, and when that is not clean either the complete tracker
(mechanism.solve_mechanism: endgame, judging on the nine closure equations, 140-bit
refinement of close pairs). Each point says how it was solved and why.

No SymPy and no Mechanism objects per point: the geometry arrives as arrays for the whole
sequence; frames and coefficients are computed vectorised (the arithmetic of
formulation.HalfAngle).
"""

from __future__ import annotations

import cmath
import gc
import time
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rrs3bench.mechanisms import DEFAULT_KIND, Mechanism, kind_named
from rrs3bench.mechanisms.base import GENERIC_SOLUTIONS, K
from rrs3bench.mechanisms.halfangle import normalised, side_coefficients, turned_bases
from rrs3bench.store.status import RunStatus

from .formulation import random_turns
from .generic import FAST, RECHART, generic_instance
from .start_systems import random_gamma
from .sweep_kernel import DIVERGED, FAILED, OK, track_arc
from .tracker import TrackOptions

PATHS = GENERIC_SOLUTIONS
DISTINCT = 1e-7        # relative max-norm distance below which two endpoints have met
AT_INF = 1e-6          # |1 + t²| / (1 + |t|²) below this: an endpoint at (or near) infinity
#: neighbour steps are short: try the whole step at once (a path that jumps is caught by the
#: distinct test)
NEAR = TrackOptions(step_target=FAST.step_target, step_max_error=FAST.step_max_error,
                    h_max=1.0, h_init=1.0, max_norm=FAST.max_norm)


@dataclass
class Geometries:
    """n FKPs of one mechanism kind as arrays: A (n, 3, 3), unit axes U (n, 3, 3), platform
    sides s and inputs q (n, 3), the kind's Mechanism.links (leading axis n); from these the
    limb frames, the circles B_i (n, 3, 3), r_i (n, 3) and the length scale."""

    a: np.ndarray
    u: np.ndarray
    s: np.ndarray
    q: np.ndarray
    links: dict[str, np.ndarray]
    kind: str = DEFAULT_KIND
    e: np.ndarray = field(init=False)
    f: np.ndarray = field(init=False)
    b: np.ndarray = field(init=False)
    r: np.ndarray = field(init=False)
    scale: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.u = self.u / np.linalg.norm(self.u, axis=2, keepdims=True)
        e = np.cross(self.u, K)
        self.e = e / np.linalg.norm(e, axis=2, keepdims=True)
        self.f = np.cross(self.e, self.u)
        kind = kind_named(self.kind)
        self.b, self.r = kind.batch_circles(self.a, self.u, self.e, self.f, self.links, self.q)
        base = np.linalg.norm(self.a - np.roll(self.a, -1, axis=1), axis=2)
        lengths = [self.links[k] for k in kind.length_links]
        self.scale = np.max(np.concatenate([*lengths, self.s, base], axis=1), axis=1)

    @classmethod
    def of(cls, datas: list[dict[str, Any]]) -> Geometries:
        """From canonical case data blocks (explicit geometry and inputs) of one kind."""
        kinds = {d.get("kind", DEFAULT_KIND) for d in datas}
        if len(kinds) > 1:
            raise ValueError(f"a sweep takes points of one mechanism kind, got {sorted(kinds)}")
        kind = kind_named(kinds.pop() if kinds else DEFAULT_KIND)
        n = len(datas)

        def arr(key: str) -> np.ndarray:
            x = np.array([d["geometry"][key] for d in datas], dtype=float)
            return x.reshape((n,) + x.shape[1:]) if n else x.reshape(0, 3)

        return cls(arr("base_points").reshape(n, 3, 3), arr("joint_axes").reshape(n, 3, 3),
                   arr("platform_sides").reshape(n, 3),
                   np.array([d["inputs"][kind.canonical_input] for d in datas],
                            dtype=float).reshape(n, 3),
                   {k: arr(k) for k in kind.link_keys}, kind.name)

    def __len__(self) -> int:
        return self.a.shape[0]

    def mechanism(self, k: int) -> Mechanism:
        return Mechanism(self.kind, self.a[k], self.u[k], self.s[k], self.q[k],
                         {n: v[k] for n, v in self.links.items()})

    def basis(self, idx: np.ndarray, alpha: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The turned, radius-scaled bases (u', v') (len(idx), 3, 3) of formulation.HalfAngle."""
        return turned_bases(self.e[idx], self.f[idx], self.r[idx], np.cos(alpha)[None, :],
                            np.sin(alpha)[None, :])

    def coefficients(self, idx: np.ndarray, alpha: np.ndarray) -> np.ndarray:
        """Normalised half-angle coefficients (len(idx), 3, 3, 3) complex: HalfAngle's M / scale²,
        each equation divided by its largest entry (halfangle.normalised)."""
        u, v = self.basis(idx, alpha)
        m = side_coefficients(self.b[idx], u, v, np.einsum("nij,nij->ni", u, u), self.s[idx])
        return normalised(m).astype(complex)

    def lift(self, k: int, u: np.ndarray, v: np.ndarray, t: np.ndarray) -> np.ndarray:
        """Half-angle points t (P, 3) of point k to w1..w9 (P, 9) (formulation.HalfAngle.lift)."""
        den = 1.0 + t * t
        c, s = (1.0 - t * t) / den, 2.0 * t / den
        pts = self.b[k][None] + c[..., None] * u[None] + s[..., None] * v[None]
        return pts.reshape(t.shape[0], 9)

    def project(self, k: int, u: np.ndarray, v: np.ndarray, w: np.ndarray) -> np.ndarray:
        pts = np.asarray(w, dtype=complex).reshape(-1, 3, 3) - self.b[k][None]
        l2sq = np.einsum("ij,ij->i", u, u)
        c = np.einsum("pij,ij->pi", pts, u) / l2sq
        s = np.einsum("pij,ij->pi", pts, v) / l2sq
        return s / (1.0 + c)


@dataclass
class PointSolve:
    """One FKP of a sweep: its roots w1..w9 (K, 9), how it was solved, its 16 paths' stats."""

    w: np.ndarray
    how: str                 # "neighbour", "scratch" (generic instance), "complete"
    message: str | None
    paths: dict[str, int]
    time_s: float
    steps: int = 0           # accepted steps over all paths tracked for this point
    error: str | None = None     # the exception, when solving this point raised
    gamma: complex | None = None  # the gamma of a solve from scratch that was accepted


def _track(x0: np.ndarray, m0: np.ndarray, m1: np.ndarray, gamma: complex,
           o: TrackOptions) -> tuple:
    return track_arc(np.ascontiguousarray(x0, dtype=complex), np.ascontiguousarray(m0),
                     np.ascontiguousarray(m1 - m0), complex(gamma), o.h_init, o.h_max, o.h_min,
                     o.step_target, o.step_max_error, o.corrector_tol, o.newton_iters,
                     o.max_steps, o.max_norm)


def _verdict(x: np.ndarray, code: np.ndarray, dmin: float) -> str | None:
    """None when the endpoints are 16 distinct regular finite roots; else why not."""
    if len(code) < PATHS:
        return f"only {len(code)} starts"
    if np.any(code != OK):
        for c, what in ((FAILED, "failed"), (DIVERGED, "diverged")):
            bad = np.flatnonzero(code == c)
            if bad.size:
                return f"path(s) {', '.join(str(k + 1) for k in bad[:4])} {what}"
    rel = np.abs(1 + x * x) / (1 + np.abs(x) ** 2)          # x is finite: every path is OK
    if rel.min() < AT_INF:
        bad = np.flatnonzero(rel.min(axis=1) < AT_INF)
        return f"path(s) {', '.join(str(k + 1) for k in bad[:4])} ended at infinity (t = ±i)"
    if not dmin > DISTINCT:
        size = 1 + np.abs(x).max(-1)
        d = np.abs(x[:, None] - x[None]).max(-1) / np.maximum.outer(size, size)
        np.fill_diagonal(d, np.inf)
        i, j = np.unravel_index(np.argmin(d), d.shape)
        return f"endpoints of paths {min(i, j) + 1} and {max(i, j) + 1} coincide ({dmin:.1e})"
    return None


def neighbour_gamma(rng: np.random.Generator) -> complex:
    """γ = exp(±iθ), θ uniform in [0.3, 1.2]: random and never real (the arc leaves the real
    parameter space, so it misses the discriminant with probability one), but never near −1,
    where the arc τ(t) = γt / (1 + (γ − 1)t) swings far out (τ = ∞ at t = 1/2 for γ = −1) and a
    neighbour step that needs one predictor step on a short arc needs several. (The draws of
    rng.choice((-1.0, 1.0)), which costs 16 µs more.)"""
    theta = rng.uniform(0.3, 1.2)
    return cmath.exp(1j * (theta * (-1.0, 1.0)[int(rng.integers(0, 2, dtype=np.int64))]))


_CLEAN = {"tracked": PATHS, "success": PATHS, "at_infinity": 0, "singular": 0, "failed": 0}


class Sweep:
    """The state carried along a sequence: current point, chart (turns α), its coefficients
    and its 16 roots in half-angle coordinates."""

    def __init__(self, geo: Geometries, rng: np.random.Generator) -> None:
        self.geo = geo
        self.rng = rng
        self._chart(0, random_turns(rng))
        self.k = -1
        self.x = np.zeros((0, 3), complex)

    def _chart(self, k: int, alpha: np.ndarray) -> None:
        """Turns α from point k on: coefficients and bases of points k, k + 1, ..."""
        self.alpha = np.asarray(alpha, dtype=float)
        idx = np.arange(k, len(self.geo))
        m = self.geo.coefficients(idx, self.alpha)
        u, v = self.geo.basis(idx, self.alpha)
        if k == 0:
            self.m_all, self.u_all, self.v_all = m, u, v
        else:
            self.m_all[k:], self.u_all[k:], self.v_all[k:] = m, u, v

    def run(self) -> list[PointSolve]:
        out = []
        for k in range(len(self.geo)):
            t0 = time.perf_counter()
            try:
                r = self.step(k)
            except Exception as exc:          # this point only; the next starts afresh
                r = PointSolve(np.zeros((0, 9), complex), "error", None, {}, 0.0,
                               error=f"{type(exc).__name__}: {exc}")
                self.k, self.x = -1, np.zeros((0, 3), complex)
            r.time_s = time.perf_counter() - t0
            out.append(r)
        return out

    def step(self, k: int) -> PointSolve:
        """Point k from the current one (neighbour), or from scratch."""
        why = "first point of the sequence" if self.k < 0 else None
        if why is None and len(self.x) < PATHS:
            why = f"point {self.k} left only {len(self.x)} roots to carry"
        steps = 0
        if why is None:
            x, code, acc, _, _, dmin = _track(self.x, self.m_all[self.k], self.m_all[k],
                                              neighbour_gamma(self.rng), NEAR)
            steps = int(acc.sum())
            why = _verdict(x, code, dmin)
            if why is None:
                return self._accept(k, x, PointSolve(self._w(k, x), "neighbour", None,
                                                     dict(_CLEAN), 0.0, steps))
            why = f"neighbour continuation from point {self.k}: {why}"
        r = self._scratch(k, why)
        r.steps += steps
        return r

    def _scratch(self, k: int, why: str) -> PointSolve:
        m_g, x_g = generic_instance()
        gamma = random_gamma(self.rng)
        x, code, acc, _, _, dmin = _track(x_g, m_g, self.m_all[k], gamma, FAST)
        fast_why = _verdict(x, code, dmin)
        if fast_why is None:
            return self._accept(k, x, PointSolve(self._w(k, x), "scratch",
                                                 f"solved from scratch ({why})", dict(_CLEAN),
                                                 0.0, int(acc.sum()), gamma=complex(gamma)))
        return self._complete(k, f"solved from scratch ({why}); generic start: {fast_why}; "
                                 f"complete tracker used")

    def _complete(self, k: int, msg: str) -> PointSolve:
        from .mechanism import solve_mechanism

        sol = solve_mechanism(self.geo.mechanism(k), self.rng, opts=FAST)
        w = sol.w()
        n_inf = sol.at_infinity
        paths = {"tracked": PATHS, "success": len(sol.pool.roots), "at_infinity": n_inf,
                 "singular": 0, "failed": max(PATHS - n_inf - sol.pool.count(), 0)}
        extra = sol.message()
        # continue in this point's chart: the turns the complete tracker ended with
        self._chart(k, sol.alpha)
        self.x = (self.geo.project(k, self.u_all[k], self.v_all[k], w) if len(w)
                  else np.zeros((0, 3), complex))
        self.k = k
        self._maybe_rechart(k, w)
        return PointSolve(w, "complete", msg + (f"; {extra}" if extra else ""), paths, 0.0,
                          int(sol.res.accepted.sum()))

    def _accept(self, k: int, x: np.ndarray, r: PointSolve) -> PointSolve:
        self.k, self.x = k, x
        self._maybe_rechart(k, r.w)
        return r

    def _w(self, k: int, x: np.ndarray) -> np.ndarray:
        return self.geo.lift(k, self.u_all[k], self.v_all[k], x)

    def _maybe_rechart(self, k: int, w: np.ndarray) -> None:
        """A root near φ_i = π (|t_i| large, ill-conditioned): turn the bases anew."""
        if not self.x.size or np.abs(self.x).max() <= RECHART:
            return
        self._chart(k, random_turns(self.rng))
        self.x = self.geo.project(k, self.u_all[k], self.v_all[k], w)


_WARM: list[bool] = []


def warm_up() -> None:
    """The first numba call of a process starts LLVM (~0.4 s, whatever the function); the
    kernels themselves load from numba's disk cache and the generic instance is shipped."""
    if not _WARM:
        m, x = generic_instance()
        _track(x[:1], m, m, 1.0 + 0j, NEAR)
        _WARM.append(True)


def sweep(geo: Geometries, seed: Any) -> list[PointSolve]:
    """Solve the FKPs of geo in order, each from its predecessor (see the module text); all
    random choices (turns, gammas, re-solves) from numpy's default_rng(seed). The garbage
    collector is off meanwhile (a step makes no reference cycles; a collection of the Dask
    worker's heap would cost more than hundreds of steps)."""
    was = gc.isenabled()
    gc.disable()
    try:
        return Sweep(geo, np.random.default_rng(seed)).run()
    finally:
        if was:
            gc.enable()


# ----------------------------------------------------------------------------- a campaign chunk

def solve_batch(problems, seed: int, timeout: float) -> list:
    """HomotopySolver.solve_batch: the FKPs of the batch in order, the first from scratch,
    each next one from its predecessor's 16 solutions, re-solved from scratch (and the run's
    message says why) whenever a path fails, two endpoints meet or fewer than 16 arrive.
    Gammas and turns come from default_rng([seed, id of the first problem]), named in the
    first run's message. Time limits: the sweep gets timeout × FKPs; past that, each FKP is
    solved alone from scratch within `timeout` (an FKP over it is a timeout run)."""
    from rrs3bench.solve.solver import BatchRun
    from rrs3bench.solve.watchdog import call_with_timeout

    n, limit = len(problems), timeout
    rng_seed = [int(seed), int(problems.ids[0])]
    out = call_with_timeout(lambda: sweep(Geometries.of(problems.datas), rng_seed), limit * n)
    if out.status == RunStatus.ERROR:
        raise out.error
    if out.status == RunStatus.TIMEOUT:
        return _solve_alone(problems, seed, limit,
                            f"the chunk of {n} took more than {limit * n:g} s")
    runs = []
    for k, r in enumerate(out.value):
        if r.error is not None:
            runs.append(BatchRun(RunStatus.ERROR, message=r.error, time_s=r.time_s))
            continue
        msg = r.message
        if k == 0:
            msg = f"{msg}; gammas and turns from numpy default_rng({rng_seed})"
        runs.append(BatchRun(RunStatus.OK, r.w, msg, r.time_s, r.paths))
    return runs


def _solve_alone(problems, seed: int, limit: float, why_alone: str) -> list:
    """Each FKP of a sweep that overran its limit solved from scratch on its own (gammas from
    default_rng([seed, id])), within the campaign's timeout."""
    from rrs3bench.solve.solver import BatchRun
    from rrs3bench.solve.watchdog import call_with_timeout

    runs = []
    for p, data in zip(problems.ids, problems.datas, strict=True):
        s = [int(seed), int(p)]
        out = call_with_timeout(lambda d=data, s=s: sweep(Geometries.of([d]), s)[0], limit)
        if out.status == RunStatus.TIMEOUT:
            runs.append(BatchRun(RunStatus.TIMEOUT, message=why_alone, stuck=out.stuck))
        elif out.status == RunStatus.ERROR or out.value.error is not None:
            why = (f"{type(out.error).__name__}: {out.error}" if out.status == RunStatus.ERROR
                   else out.value.error)
            runs.append(BatchRun(RunStatus.ERROR, message=f"{why}; solved alone: {why_alone}"))
        else:
            r = out.value
            runs.append(BatchRun(RunStatus.OK, r.w, f"{r.message}; gammas and turns from numpy "
                                            f"default_rng({s}); solved alone: {why_alone}",
                                 r.time_s, r.paths))
    return runs
