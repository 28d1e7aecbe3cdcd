"""Solve one 3-RRS case with the 16-path half-angle homotopy and keep the answer honest.

Every endpoint is judged on the case's nine closure equations (closure.py), not on the
half-angle equations it was tracked on: an endpoint at t_i = ±i (1 + t_i² = 0) is a point at
infinity of limb i's complexified circle; a finite one is a root only once Newton on the nine
equations converges to a small normalised residual; an ill-conditioned one (a close pair, as
next to a fold) is split along the Jacobian's near-null vector and refined at 140 bits, and a
non-real root brings its conjugate (the data are real). Verified roots gather in a pool (union
over re-runs). While the pool plus the paths at infinity fall short of the 16 paths, the paths
that gave nothing new are re-tracked: careful steps straight to t = 1 (no endgame loop that could
circle a nearby branch point and return a midpoint), then careful with the endgame, then the
whole homotopy again in another chart (turns of the limb bases) with another gamma. Easy inputs
finish after the first run and pay only the judging (about 0.45 ms).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rrs3bench.mechanisms.base import GENERIC_SOLUTIONS
from rrs3bench.mechanisms.halfangle import normalised
from rrs3bench.model.case import Mechanism

from .closure import Closure, split_starts
from .formulation import HalfAngle, random_turns
from .generic import CAREFUL, FAST, generic_instance
from .homotopy import CoefficientHomotopy
from .path_result import PathCode, PathResults
from .run import run_paths
from .start_systems import random_gamma, structured
from .tracker import TrackOptions

PATHS = GENERIC_SOLUTIONS  # the number of solutions of the FKP, counted with infinity
MAX_CHARTS = 4
COND_SPLIT = 1e5           # row-equilibrated κ beyond which a root is refined at 140 bits
INF_T = 1e-8               # |1 + t²| / (1 + |t|²) below this: t = ±i, a point at infinity
INF_NEAR = 1e-4            # ... below this, and no finite root converges nearby: at infinity
INF_SIZE = 1e6             # |w| / scale beyond which an unconverged endpoint is at infinity
RES_OK = 1e-10             # largest normalised residual of an accepted root
NEAR = 1e-3                # a split must stay this close (relative) to the endpoint it came from


@dataclass
class Root:
    """A verified finite root in scaled coordinates w / scale."""

    x: np.ndarray
    residual: float
    cond: float
    err: float             # estimated relative error
    how: str               # "double Newton", "140-bit Newton", "conjugate"
    source: tuple[int, int]    # (chart, path)
    mult: int = 1


class Pool:
    """Distinct verified roots. Two are one when they agree within their error estimates; two
    that are close (1e-6, relative) but not that close are both refined at 140 bits first, so
    that an underestimated error never makes one root count twice."""

    def __init__(self, cl: Closure) -> None:
        self.cl = cl
        self.roots: list[Root] = []

    def add(self, r: Root) -> int:
        if self.roots:
            xs = np.array([q.x for q in self.roots])
            errs = np.array([q.err for q in self.roots])
            size = np.maximum(1.0 + np.max(np.abs(xs), axis=1), 1.0 + np.max(np.abs(r.x)))
            d = np.max(np.abs(xs - r.x), axis=1) / size
            tol = 100 * (errs + r.err) + 1e-14
            for k in np.flatnonzero((d > tol) & (d < 1e-6)):
                r, q = self._sharpen(r), self._sharpen(self.roots[k])
                self.roots[k] = q
                d[k] = np.max(np.abs(q.x - r.x)) / size[k]
                tol[k] = 100 * (q.err + r.err) + 1e-14
            same = np.flatnonzero(d <= tol)
            if same.size:
                k = int(same[np.argmin(d[same])])
                q = self.roots[k]
                if r.err < q.err:
                    r.source, r.mult = q.source, q.mult
                    self.roots[k] = r
                return k
        self.roots.append(r)
        return len(self.roots) - 1

    def add_many(self, rs: list[Root]) -> list[int]:
        """add() for each; one vectorised test when the pool is empty and the roots are far
        apart (the common case: the first run's 16 roots)."""
        if not self.roots and len(rs) > 1:
            xs = np.array([r.x for r in rs])
            size = 1.0 + np.max(np.abs(xs), axis=1)
            d = np.max(np.abs(xs[:, None] - xs[None]), axis=2) / np.maximum.outer(size, size)
            np.fill_diagonal(d, np.inf)
            if d.min() >= 1e-6:
                self.roots.extend(rs)
                return list(range(len(rs)))
        return [self.add(r) for r in rs]

    def _sharpen(self, r: Root) -> Root:
        """r refined at 140 bits (unchanged if that does not converge)."""
        if r.err <= 1e-17:
            return r
        y, ok, _ = self.cl.mp_newton(r.x)
        if not ok:
            return r
        return Root(y, float(self.cl.residual(y[None])[0]), r.cond, 1e-17, "140-bit Newton",
                    r.source, r.mult)

    def count(self) -> int:
        return sum(r.mult for r in self.roots)


@dataclass
class Outcome:
    """What one path gave: a pool index, or at infinity / failed with the reason."""

    code: PathCode
    root: int | None = None
    reason: str | None = None


@dataclass
class MechanismSolve:
    """The result: roots (pool), the final chart's paths and their outcomes, what was done."""

    frame: HalfAngle
    alpha: np.ndarray
    gamma: complex
    res: PathResults
    outcomes: list[Outcome]
    pool: Pool
    closure: Closure
    tries: list[dict[str, Any]] = field(default_factory=list)

    @property
    def at_infinity(self) -> int:
        return sum(o.code == PathCode.AT_INFINITY for o in self.outcomes)

    @property
    def complete(self) -> bool:
        return self.pool.count() + self.at_infinity == PATHS

    def w(self) -> np.ndarray:
        """The roots as w1..w9 (K, 9)."""
        if not self.pool.roots:
            return np.zeros((0, 9), complex)
        return np.array([r.x for r in self.pool.roots]) * self.closure.scale

    def message(self) -> str | None:
        n, inf = self.pool.count(), self.at_infinity
        if n + inf > PATHS:
            return (f"found {n} finite solutions and {inf} paths at infinity, more than the "
                    f"{PATHS} paths: some path counted at infinity is not")
        if n + inf == PATHS:
            return None
        return (f"found {n} finite solutions, fewer than the {PATHS - inf} that the {PATHS} "
                f"paths promise ({inf} at infinity): {PATHS - inf - n} missing after re-tracking "
                f"in {len(self.tries)} chart(s)")


def solve_mechanism(mech: Mechanism, rng: np.random.Generator, start: str = "structured",
                    opts: TrackOptions = FAST, radius: float = 0.05) -> MechanismSolve:
    """Charts until the 16 paths are accounted for (or MAX_CHARTS); see the module text."""
    cl = Closure.of(mech)
    pool = Pool(cl)
    best: MechanismSolve | None = None
    tries: list[dict[str, Any]] = []
    for chart in range(MAX_CHARTS):
        alpha = random_turns(rng)
        frame = HalfAngle.of(mech, alpha)
        m = normalised(frame.coefficients())
        gamma = random_gamma(rng)
        if start == "structured":
            m_g, x0 = generic_instance()
            hom = CoefficientHomotopy(m_g, m - m_g, gamma)
        else:
            hom, x0, gamma = structured(m, rng)
        res = run_paths(hom, x0, opts, endgame_radius=radius)
        out = judge(cl, frame, res, pool, chart, np.arange(PATHS))
        rec: dict[str, Any] = {"turns_rad": alpha.tolist(), "gamma": [gamma.real, gamma.imag]}
        here = MechanismSolve(frame, alpha, gamma, res, out, pool, cl, tries)
        for stage, (o, r) in (("careful straight to t = 1", (CAREFUL, 0.0)),
                              ("careful with endgame", (CAREFUL, radius))):
            if here.complete:
                break
            sus = unaccounted(out)
            if not sus.size:
                break
            again = run_paths(hom, x0[sus], o, endgame_radius=r)
            res.replace(sus, again)
            new = judge(cl, frame, again, pool, chart, sus)
            for j, k in enumerate(sus):
                if new[j].code != PathCode.FAILED or out[k].code == PathCode.FAILED:
                    out[k] = new[j]
            rec[stage] = int(sus.size)
        _patch_codes(res, out, pool)
        rec.update(found=pool.count(), at_infinity=here.at_infinity)
        tries.append(rec)
        if best is None or here.at_infinity <= best.at_infinity or here.complete:
            best = here
        if here.complete:
            break
    assert best is not None
    best.tries = tries
    return best


def judge(cl: Closure, frame: HalfAngle, res: PathResults, pool: Pool, chart: int,
          paths: np.ndarray) -> list[Outcome]:
    """Outcomes of the paths of `res` (whose indices in the chart are `paths`)."""
    t = res.x
    out: list[Outcome] = [Outcome(PathCode.FAILED, reason=res.reason[k] or "did not reach t = 1")
                          for k in range(len(t))]
    fin = np.all(np.isfinite(t), axis=1)
    with np.errstate(all="ignore"):
        rel = np.min(np.abs(1 + t * t) / (1 + np.abs(t) ** 2), axis=1)
    inf = fin & (rel < INF_T)
    for k in np.flatnonzero(inf):
        limbs = [i + 1 for i in range(3) if abs(1 + t[k, i] ** 2) < INF_T * (1 + abs(t[k, i]) ** 2)]
        out[k] = Outcome(PathCode.AT_INFINITY, reason=f"t = ±i on limb(s) {limbs}: a point at "
                                                      f"infinity of the complexified circle")
    live = np.flatnonzero(fin & ~inf)
    if not live.size:
        return out
    with np.errstate(all="ignore"):
        x_lift = frame.lift(t[live]) / cl.scale
    x, step = cl.newton(x_lift, 4)
    resid = cl.residual(x)
    cond = cl.condition(x)
    good = (resid <= RES_OK) & (cond <= COND_SPLIT) & (step <= 1e-10)
    idx = pool.add_many([Root(x[j], float(resid[j]), float(cond[j]), 1e-16 * float(cond[j]),
                              "double Newton", (chart, int(paths[live[j]])))
                         for j in np.flatnonzero(good)])
    for j, i in zip(np.flatnonzero(good), idx, strict=True):
        out[live[j]] = Outcome(PathCode.SUCCESS, i)
    for j in np.flatnonzero(~good):
        k = live[j]
        src = (chart, int(paths[k]))
        size = float(np.max(np.abs(x_lift[j])))
        heading = rel[live[j]] < INF_NEAR and (cond[j] > 1e12 or size > INF_SIZE)
        if not heading and np.isfinite(resid[j]) and (cond[j] > COND_SPLIT or resid[j] < 1e-3):
            idx = refine(cl, x_lift[j], x[j], pool, src)
            if idx:
                out[k] = Outcome(PathCode.SUCCESS, idx[0])
                continue
        if heading or rel[live[j]] < INF_NEAR or size > INF_SIZE:
            out[k] = Outcome(PathCode.AT_INFINITY, reason=(
                f"heading to t = ±i (|1 + t²| = {rel[live[j]]:.1e}, |w| = {size:.1e}·scale) "
                f"with no finite root nearby"))
        else:
            out[k] = Outcome(PathCode.FAILED, reason=(
                f"endpoint does not satisfy the closure equations (normalised residual "
                f"{resid[j]:.1e}, condition {cond[j]:.1e}) and 140-bit Newton does not converge"))
    return out


def refine(cl: Closure, x_lift: np.ndarray, x_newton: np.ndarray, pool: Pool,
           src: tuple[int, int]) -> list[int]:
    """The roots near an ill-conditioned or unconverged endpoint, at 140 bits: Newton from the
    endpoint, from its double Newton, and from the two roots of the close pair's quadratic model
    along the near-null vector (closure.split_starts). Adds them (and their conjugates) to the
    pool; returns their pool indices (the endpoint's own first)."""
    found: list[np.ndarray] = []
    size = 1.0 + np.max(np.abs(x_lift))
    starts = split_starts(cl, x_lift)
    if np.all(np.isfinite(x_newton)):
        starts.insert(1, x_newton)
    for s in starts:
        if len(found) >= 2:
            break
        if not np.all(np.isfinite(s)):
            continue
        y, ok, _ = cl.mp_newton(s)
        if not ok or np.max(np.abs(y - x_lift)) > NEAR * size:
            continue
        if any(np.max(np.abs(y - f)) <= 1e-14 * size for f in found):
            continue
        found.append(y)
    idx: list[int] = []
    for y in found:
        r = float(cl.residual(y[None])[0])
        c = float(cl.condition(y[None])[0])
        idx.append(pool.add(Root(y, r, c, 1e-17, "140-bit Newton", src)))
        if np.max(np.abs(y.imag)) > 1e-15 * size:
            pool.add(Root(y.conj(), r, c, 1e-17, "conjugate", src))
    return idx


def unaccounted(out: list[Outcome]) -> np.ndarray:
    """Paths to re-track: failed ones, and those that share a root with another path (one of
    them jumped)."""
    seen: dict[int, list[int]] = {}
    for k, o in enumerate(out):
        if o.root is not None:
            seen.setdefault(o.root, []).append(k)
    bad = {k for k, o in enumerate(out) if o.code == PathCode.FAILED}
    for ks in seen.values():
        if len(ks) > 1:
            bad.update(ks)
    return np.array(sorted(bad), dtype=int)


def _patch_codes(res: PathResults, out: list[Outcome], pool: Pool) -> None:
    """The chart's path records say what the judging found."""
    for k, o in enumerate(out):
        res.code[k] = int(o.code)
        if o.code == PathCode.SUCCESS:
            r = pool.roots[o.root]
            res.reason[k] = None if r.how == "double Newton" else f"refined by {r.how}"
            res.residual[k] = r.residual
            res.condition[k] = r.cond
        else:
            res.reason[k] = o.reason
