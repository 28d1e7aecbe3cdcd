"""The polyhedral (BKK) start of the generic homotopy, as HomotopyContinuation.jl's
PolyhedralTracker: two stages.

1. A start system G with the target's supports and random complex coefficients (seeded), every
   support augmented by the origin (a random constant term in every equation of G), so that
   all roots of G lie in (C*)^n and their number is the mixed volume MV(A_1 u {0}, ...,
   A_n u {0}) — the Li-Wang bound, at least the stable mixed volume and equal to it on cyclic,
   katsura, noon and chemequ — and the coefficient-parameter homotopy below reaches every
   isolated root of the target in C^n, zero coordinates included. (The alternative, tracking
   only the stable cells of Huber-Sturmfels' subdivision with the zero coordinates dropped, is
   not done.) For each mixed cell of a random lifting w (rrs3bench.model.mixedvolume), the
   toric homotopy

       H_cell(y, t) = sum_a c_a y^a t^(<a, alpha> + w(a) - beta_i),   beta_i the minimum,

   is the cell's binomial system at t = 0 (its roots from polyhedral.solve_binomial) and G at
   t = 1. It is tracked in s = log t (t^e = exp(s e), the exponents scaled so the smallest
   non-zero one is 1), from s0 < 0 where the terms off the cell are below 1e-10 of the cell's
   on every start point, to s = 0, in affine coordinates y in (C*)^n; Newton at s = 0 on G.
   Roots that coincide (a path jump) are tracked again with careful settings.
2. The coefficient-parameter homotopy gamma (1 - t) G + t F from G's roots to the target F, in
   projective coordinates (each equation homogenised by its degree, one random affine chart)
   with the run_paths tracker and Cauchy endgame of the other starts.

Both homotopies are sums of terms coefficient(t) X^e: TermHomotopy evaluates them in numpy
(the reference) and, with numba, through compiled kernels (polyhedral_kernels.py).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .polyhedral import cell_start_solutions
from .tracker import TrackOptions, track

#: The terms off the cell at s0 are below this fraction of the cell's terms.
START_SMALL = 1e-10
CAREFUL = TrackOptions(step_target=1e-8, step_max_error=1e-5, h_max=0.02, h_init=0.002,
                       max_steps=20000)


class TermHomotopy:
    """H_i(X, t) = sum over the terms q of equation i of k_q(t) X^(e_q), then the chart rows
    chart . X - 1. mode "linear": k_q = (1 - t) a_q + t b_q (a = gamma G, b = F). mode
    "toric": k_q = a_q exp(Re t · L[j, q]) with L = b of shape (cells, terms), the cell j =
    round(Im t): every cell's paths are tracked together, each on its own horizontal line
    Im t = j of the t-plane (the tracker moves t along straight segments, dt real here)."""

    def __init__(self, teq: np.ndarray, texp: np.ndarray, a: np.ndarray, b: np.ndarray,
                 n_eq: int, mode: str, chart: np.ndarray | None = None,
                 compiled: bool = True) -> None:
        self.teq = np.ascontiguousarray(teq, dtype=np.int64)
        self.texp = np.ascontiguousarray(texp, dtype=np.int64)
        self.a = np.ascontiguousarray(a, dtype=np.complex128)
        # toric: the real exponents L (cells, terms)
        self.b = np.ascontiguousarray(b, dtype=np.complex128 if mode == "linear" else float)
        self.n_eq = n_eq
        self.mode = mode
        self.n = self.texp.shape[1]
        self.chart = (np.zeros((0, self.n), complex) if chart is None
                      else np.ascontiguousarray(np.atleast_2d(chart), dtype=np.complex128))
        self.onehot = np.zeros((len(self.teq), n_eq))
        self.onehot[np.arange(len(self.teq)), self.teq] = 1.0
        self.kernels = _kernels(self) if compiled else None

    # -- numpy reference
    def _coef(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tt = t[:, None]
        if self.mode == "toric":
            lev = self.b.real[np.rint(t.imag).astype(int)]
            k = self.a[None] * np.exp(tt.real * lev)
            return k, k * lev
        return (1.0 - tt) * self.a[None] + tt * self.b[None], np.broadcast_to(
            self.b - self.a, (len(t), len(self.a)))

    def _monomials(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        e = self.texp
        p, n = x.shape
        dmax = int(e.max()) if e.size else 0
        pw = np.ones((p, n, dmax + 1), dtype=complex)
        for k in range(1, dmax + 1):
            pw[:, :, k] = pw[:, :, k - 1] * x
        cols = np.arange(n)[None, :]
        g = pw[:, cols, e]                                            # (P, T, N)
        low = pw[:, cols, np.maximum(e - 1, 0)] * e[None]             # d/dx_j of x_j^e_j
        ones = np.ones((p, e.shape[0], 1), complex)
        pre = np.cumprod(np.concatenate([ones, g[:, :, :-1]], axis=2), axis=2)
        suf = np.cumprod(np.concatenate([ones, g[:, :, :0:-1]], axis=2), axis=2)[:, :, ::-1]
        return pre[:, :, -1] * g[:, :, -1], pre * suf * low

    def evaluate(self, x, t):
        mono, der = self._monomials(x)
        k, dk = self._coef(np.asarray(t, dtype=complex))
        h = (k * mono) @ self.onehot
        hx = np.einsum("pqv,qe->pev", k[..., None] * der, self.onehot)
        ht = (dk * mono) @ self.onehot
        m = self.chart.shape[0]
        if m:
            h = np.concatenate([h, x @ self.chart.T - 1.0], axis=1)
            hx = np.concatenate([hx, np.broadcast_to(self.chart, (x.shape[0], m, self.n))],
                                axis=1)
            ht = np.concatenate([ht, np.zeros((x.shape[0], m), complex)], axis=1)
        return h, hx, ht

    def evaluate_h(self, x, t):
        h, hx, _ = self.evaluate(x, t)
        return h, hx

    # -- compiled
    def rk4(self, x, t0, dt, h):
        return self.kernels.rk4(x, t0, dt, h)

    def newton(self, x, t, iters, tol):
        return self.kernels.newton(x, t, iters, tol)


def _kernels(hom):
    try:
        from .polyhedral_kernels import Kernels
    except ImportError:
        return None
    return Kernels(hom)


@dataclass
class PolyhedralStart:
    """The start system G (per equation: its support and coefficients), its roots, and what the
    run reports."""

    supports: list[np.ndarray]
    coefficients: list[np.ndarray]
    roots: np.ndarray                   # (P, n) in (C*)^n
    mixed_volume: int                   # of the augmented supports: the number of paths
    cells: int
    lifting_seed: int
    retracked: int                      # paths of stage 1 tracked again (careful settings)
    distinct: bool                      # G's roots came out distinct
    failed: int                         # stage-1 paths that did not reach t = 1
    seconds_cells: float


def augmented_supports(sups: list[np.ndarray]) -> list[np.ndarray]:
    """Each support with the origin added where missing (as its last row)."""
    return [s if (s == 0).all(axis=1).any() else
            np.vstack([s, np.zeros((1, s.shape[1]), dtype=np.int64)]) for s in sups]


def cell_levels(cell, supports, lifting) -> np.ndarray:
    """The exponents of t of the cell's toric homotopy, term by term (supports concatenated),
    scaled so that the smallest non-zero one is 1: 0 on the cell's two points per support."""
    alpha = np.asarray(cell.normal, dtype=float)
    lev = []
    for i, (sup, w) in enumerate(zip(supports, lifting, strict=True)):
        val = sup @ alpha + w
        a, b = cell.edges[i]
        e = val - 0.5 * (val[a] + val[b])
        e[[a, b]] = 0.0
        lev.append(np.maximum(e, 0.0))
    lev_all = np.concatenate(lev)
    pos = lev_all[lev_all > 0]
    return lev_all / (pos.min() if pos.size else 1.0)


def start_levels(hom: TermHomotopy, j: int, y0: np.ndarray, small: float = START_SMALL
                 ) -> np.ndarray:
    """Per start point of cell j the s0 < 0 at which every term off the cell is below `small`
    times the largest cell term of its equation."""
    with np.errstate(all="ignore"):
        logmono = np.log(np.abs(y0)) @ hom.texp.T.astype(float)            # (P, T)
        logt = logmono + np.log(np.abs(hom.a))[None]
    lev = hom.b[j]
    on = lev == 0
    ref = np.full((y0.shape[0], hom.n_eq), -np.inf)
    for i in range(hom.n_eq):
        sel = on & (hom.teq == i)
        ref[:, i] = logt[:, sel].max(axis=1)
    rel = logt - ref[:, hom.teq]
    need = (np.log(small) - rel[:, ~on]) / lev[~on][None]                  # s0 <= need
    s0 = np.min(need, axis=1, initial=-1.0)
    return np.minimum(s0, -1.0)


def subdivision(system, seed: int, max_lps: int | None = None):
    """The mixed cells of the system's supports with the origin added (the polyhedral start's
    lifting, from `seed`); its mixed_volume is the number of paths. max_lps: the search's
    budget (rrs3bench.model.mixedvolume.CellSearchBudget when spent)."""
    from rrs3bench.model.mixedvolume import mixed_subdivision, supports_of

    return mixed_subdivision(augmented_supports(supports_of(system)), seed=int(seed),
                             max_lps=max_lps)


def target_magnitudes(polys, supports: list[np.ndarray]) -> list[np.ndarray]:
    """|coefficient| in the target polys of each row of the augmented supports; an added
    origin gets the geometric mean of its equation's magnitudes."""
    out = []
    for p, s in zip(polys, supports, strict=True):
        mag = {tuple(int(v) for v in m): abs(complex(c)) for m, c in p.terms()}
        known = [v for v in mag.values() if v > 0]
        mean = float(np.exp(np.mean(np.log(known)))) if known else 1.0
        out.append(np.array([mag.get(tuple(int(v) for v in row), 0.0) or mean for row in s]))
    return out


def solve_start(supports: list[np.ndarray], rng: np.random.Generator, opts: TrackOptions,
                compiled: bool = True, sub=None, polys=None) -> PolyhedralStart:
    """G and all its roots in (C*)^n, by the toric homotopy of every mixed cell of a random
    lifting (all cells' paths at once). G's coefficients on the augmented supports: the
    target's magnitudes (`polys`; `target_magnitudes`) with random phases, or, without
    `polys`, random complex numbers. Random phases keep G generic (the real torus of phases is
    Zariski-dense) while its roots keep the target's sizes (they follow log|c|, as the
    tropical picture says), so that stage 2 moves them less far: with standard normal
    coefficients the start roots of eco10 and butemb3 spread over 27 and 18 orders of
    magnitude (docs/benchmarks.md)."""
    import time

    from rrs3bench.model.mixedvolume import mixed_subdivision

    from .corrector import newton

    aug = augmented_supports([np.asarray(s, dtype=np.int64) for s in supports])
    if polys is not None:
        coeffs = [m * np.exp(2j * np.pi * rng.random(len(m)))
                  for m in target_magnitudes(polys, aug)]
    else:
        coeffs = [rng.normal(size=len(s)) + 1j * rng.normal(size=len(s)) for s in aug]
    lift_seed = int(rng.integers(1, 2**31 - 1))
    t0 = time.perf_counter()
    if sub is None:
        sub = mixed_subdivision(aug, seed=lift_seed)
    elif [s.tolist() for s in sub.supports] != [s.tolist() for s in aug]:
        raise ValueError("the subdivision is not of these supports with the origin added")
    t_cells = time.perf_counter() - t0 if sub.seconds == 0 else sub.seconds
    n = len(aug)
    teq = np.concatenate([np.full(len(s), i) for i, s in enumerate(sub.supports)])
    levels = np.array([cell_levels(c, sub.supports, sub.lifting) for c in sub.cells])
    hom = TermHomotopy(teq, np.vstack(sub.supports), np.concatenate(coeffs), levels, n,
                       "toric", compiled=compiled)
    y0, s0, cell = [], [], []
    for j, c in enumerate(sub.cells):
        y = cell_start_solutions(c, sub.supports, coeffs)
        y0.append(y)
        s0.append(start_levels(hom, j, y))
        cell.append(np.full(len(y), j))
    y0, s0, cell = np.vstack(y0), np.concatenate(s0), np.concatenate(cell)

    def run(idx: np.ndarray, o: TrackOptions) -> tuple[np.ndarray, np.ndarray]:
        ta = s0[idx] + 1j * cell[idx]
        tb = 0.0 + 1j * cell[idx]
        c = newton(hom, y0[idx], ta, 4, 1e-12)
        y = np.where(np.all(np.isfinite(c.x), axis=1)[:, None], c.x, y0[idx])
        res = track(hom, y, ta, tb, o)
        fin = newton(hom, res.x, tb, 3, 1e-13)
        return fin.x, res.ok & np.all(np.isfinite(fin.x), axis=1)

    roots, ok = run(np.arange(len(y0)), opts)
    retracked = 0
    for _ in range(2):
        again = np.flatnonzero(~ok | _duplicates(roots))
        if not again.size:
            break
        retracked += len(again)
        roots[again], ok[again] = run(again, replace(CAREFUL, max_norm=opts.max_norm))
    dup = _duplicates(roots)
    return PolyhedralStart(list(sub.supports), coeffs, roots, sub.mixed_volume, len(sub.cells),
                           sub.seed, retracked, not dup[ok].any(), int((~ok).sum()), t_cells)


def _duplicates(x: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    """Rows within tol (relative) of another row (both flagged); NaN rows are flagged."""
    bad = ~np.all(np.isfinite(x), axis=1)
    if len(x) < 2:
        return bad
    xs = np.where(bad[:, None], 1, x)
    # coordinate by coordinate: the roots are in (C*)^n and may spread over many orders
    # (cassou: two distinct roots equal to 1e-6 of their largest coordinate)
    with np.errstate(all="ignore"):
        d = (np.abs(xs[:, None] - xs[None]) / np.maximum(np.abs(xs[:, None]), np.abs(xs[None]))
             ).max(-1)
    d[np.arange(len(x)), np.arange(len(x))] = np.inf
    d[bad] = np.inf
    d[:, bad] = np.inf
    return bad | (d.min(axis=1) < tol)


def _one(res, j: int):
    """Path j of a PathResults as a one-path PathResults."""
    from .path_result import PathResults

    sl = slice(j, j + 1)
    return PathResults(res.x[sl], res.code[sl], [res.reason[j]], res.accepted[sl],
                       res.rejected[sl], res.accuracy[sl], res.residual[sl],
                       res.condition[sl], res.winding[sl], res.endgame[sl])


def parameter_homotopy(polys, start: PolyhedralStart, gamma: complex, rng: np.random.Generator,
                       compiled: bool = True) -> tuple[TermHomotopy, np.ndarray]:
    """gamma (1 - t) G + t F on X = (X0, x) (each equation homogenised by its degree), with a
    random affine chart; start points: G's roots on that chart."""
    n = len(polys)
    teq, texp, a, b = [], [], [], []
    for i, p in enumerate(polys):
        terms: dict[tuple[int, ...], list[complex]] = {}
        for mono, c in p.terms():
            terms.setdefault(tuple(int(v) for v in mono), [0j, 0j])[1] += complex(c)
        for row, c in zip(start.supports[i], start.coefficients[i], strict=True):
            terms.setdefault(tuple(int(v) for v in row), [0j, 0j])[0] += gamma * c
        d = max(sum(m) for m in terms)
        for mono, (ga, fb) in terms.items():
            teq.append(i)
            texp.append((d - sum(mono), *mono))
            a.append(ga)
            b.append(fb)
    chart = rng.normal(size=n + 1) + 1j * rng.normal(size=n + 1)
    hom = TermHomotopy(np.array(teq), np.array(texp), np.array(a), np.array(b), n, "linear",
                       chart, compiled)
    x = np.concatenate([np.ones((len(start.roots), 1)), start.roots], axis=1)
    with np.errstate(all="ignore"):
        x = x / (x @ chart)[:, None]
    return hom, x


def track_to_target(polys, st, rng: np.random.Generator, opts: TrackOptions,
                    radius: float, compiled: bool = True):
    """gamma (1 - t) G + t F from the roots of G (`st`: supports, coefficients, roots) to
    the target polys F, with run_paths' tracker and endgame; a few failed paths again with
    careful steps, then (still failed) all paths with another gamma and chart. Returns the
    PathResults, the start points on the chart, gamma and the number of paths tracked
    again."""
    from .path_result import PathCode
    from .run import run_paths
    from .start_systems import random_gamma

    gamma = random_gamma(rng)
    hom, x0 = parameter_homotopy(polys, st, gamma, rng, compiled)
    usable = np.all(np.isfinite(x0), axis=1)

    def to_affine(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        with np.errstate(all="ignore"):
            return x[:, 1:] / x[:, :1], np.abs(x[:, 0]) / np.max(np.abs(x), axis=1)

    res = run_paths(hom, np.where(usable[:, None], x0, 1.0), opts, endgame_radius=radius,
                    to_affine=to_affine)
    res.code[~usable] = PathCode.FAILED
    # failed paths once more with careful steps (an ill-conditioned root the fast steps
    # approached from the wrong side; the endgame's estimate then does not solve F)
    # (only a few: many failed paths are a positive-dimensional component's, e.g. fourbar's)
    # (not those seen heading to a singular end: rcyc8emb1's 48 took 20 000 steps each)
    again = np.flatnonzero((res.code == PathCode.FAILED) & usable)
    again = again[~_seen_singular(res, again)]
    few = max(3, len(x0) // 10)
    retracked = int(again.size) if again.size <= few else 0
    careful = replace(CAREFUL, max_steps=max(opts.max_steps, CAREFUL.max_steps))
    if again.size and again.size <= few:
        res.replace(again, run_paths(hom, x0[again], careful, endgame_radius=radius,
                                     to_affine=to_affine))
    # still failed (an endgame circle round two close roots near t = 1): all paths again with
    # another gamma and chart (a failed start need not lead to the missing root then); a root
    # no path had found fills a failed path's slot. Not for paths whose end is seen to be
    # singular (loops closing with winding > 1, or the Jacobian there near rank-deficient:
    # rcyc8emb1's 44, 2 x 953 paths for no new root), and a second round only after the
    # first found a new regular root.
    found = 0
    for rnd in range(2):
        again = np.flatnonzero((res.code == PathCode.FAILED) & usable)
        seen = _seen_singular(res, again)
        if not (~seen).any() or np.sum(~seen) > few or (rnd and not found):
            break
        found = 0
        g2 = random_gamma(rng)
        hom2, x2 = parameter_homotopy(polys, st, g2, rng, compiled)
        live = np.flatnonzero(usable)
        retracked += int(live.size)
        # only its regular roots are wanted: no endgame (most of a run's time goes to the
        # singular and infinite ends, which the first run has classified already)
        r2 = run_paths(hom2, x2[live], opts, endgame_radius=radius, to_affine=to_affine,
                       endgame=False)
        slots = list(again[~seen]) + list(again[seen])     # the unexplained ones first
        for j in np.flatnonzero(r2.code == PathCode.SUCCESS):
            if not slots:
                break
            xk = r2.x[j]
            got = res.finite()
            scale = 1.0 + np.abs(xk).max()
            if got.size and np.min(np.abs(res.x[got] - xk).max(axis=1)) < 1e-6 * scale:
                continue
            k = slots.pop(0)
            found += 1
            res.replace(np.array([k]), _one(r2, j))
            res.reason[k] = (f"found by path {int(live[j])} with another gamma "
                             f"({g2.real:.3f}{g2.imag:+.3f}i)")
    return res, x0, gamma, retracked


#: a failed path whose end point's Jacobian is this ill-conditioned heads to no regular root
#: (rco < 1e-8, the measure by which phcpy's solutions are called regular)
SINGULAR_END_COND = 1e8
#: a failed path's end beyond this |x| is not judged singular (see _seen_singular)
SEEN_FAR = 1e8


def _seen_singular(res, idx: np.ndarray) -> np.ndarray:
    """Of the failed paths idx: those whose end point solves the target (as run_paths tests an
    endgame estimate) and is singular there (winding > 1, or a near rank-deficient Jacobian);
    another try would not make them regular. An estimate that does not solve the target (the
    average of two roots round which a loop closed: sendra, sparse5) says nothing, nor does a
    path that broke down (condition not finite), nor an end far out (|x| > SEEN_FAR: eco10's
    path stopped at |x| ~ 2e12 on the solutions at infinity, which solve every system of the
    homotopy)."""
    # the residual is H's at the point on the chart (coordinates of order 1), not at the
    # affine x (butemb3's two unfinished paths: |x| ~ 1e7, residual 1.3)
    cond = res.condition[idx]
    with np.errstate(invalid="ignore"):
        solves = res.residual[idx] <= 1e-6
        near = np.max(np.abs(res.x[idx]), axis=1, initial=0.0) <= SEEN_FAR
    return solves & near & ((res.winding[idx] > 1)
                            | (np.isfinite(cond) & (cond >= SINGULAR_END_COND)))


def solve_polyhedral(system, rng: np.random.Generator, opts: TrackOptions, radius: float,
                     seed: int, compiled: bool = True, sub=None, why: str = ""):
    """The two-stage polyhedral homotopy; the solver's SolveOutput. `sub`: the subdivision
    (`subdivision`) when already computed; `why`: appended to the run's message."""
    import time

    from rrs3bench.model.mixedvolume import supports_of
    from rrs3bench.solve.solver import SolveOutput

    from .large_roots import rescue_large_roots, rescue_note
    from .path_result import path_stats, raw_solutions

    t0 = time.perf_counter()
    st = solve_start(supports_of(system), rng, opts, compiled, sub, system.polys)
    t1 = time.perf_counter()
    res, x0, gamma, retracked = track_to_target(system.polys, st, rng, opts, radius, compiled)
    rescued = rescue_large_roots(system, res)
    sols, stats = raw_solutions(res), path_stats(res)
    info = {"start": "polyhedral", "seed": int(seed), "gamma": [gamma.real, gamma.imag],
            "mixed_volume_augmented": int(st.mixed_volume), "cells": st.cells,
            "lifting_seed": st.lifting_seed, "start_system": "the target's coefficient "
            "magnitudes with random phases on the supports with the origin added (a constant "
            "term of the equation's mean magnitude in every equation)",
            "stage1_retracked": st.retracked, "stage1_failed": st.failed,
            "stage1_distinct": st.distinct, "stage2_retracked": retracked,
            "seconds_cells": round(st.seconds_cells, 3),
            "seconds_stage1": round(t1 - t0, 3),
            "coordinates": "stage 1 toric in (C*)^n, log t; stage 2 projective, random chart",
            "total_degree": int(system.total_degree), "large_roots_rescued": rescued,
            **res.summary()}
    msg = (f"start polyhedral: {len(x0)} paths (mixed volume with the origin added, "
           f"{st.cells} cells; total degree {system.total_degree}{why})")
    if retracked:
        msg += f"; {retracked} paths tracked again (careful steps, another gamma)"
    msg += rescue_note(rescued)
    if st.failed or not st.distinct:
        msg += (f"; stage 1: {st.failed} paths failed"
                + ("" if st.distinct else ", roots of the start system not distinct"))
    return SolveOutput(sols, stats, seed=int(seed), info=info, message=msg)
