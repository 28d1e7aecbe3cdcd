"""sylvester's float path (fast.py) for many FKPs at once: the same steps, each a numpy
operation over the whole batch (eliminant values at 17 points and their FFT, companion-matrix
eigenvalues, back-substitution, Newton polish in the angles, the nine-equation check).

Every FKP of a batch uses the same random shifts (one seed), as solve_fast would with that
seed. Where solve_fast would decline (clustered roots, a shared C_a, a Newton failure, two roots
polished to one, a closure equation failing) the batch first tries a rescue (_rescue): on a
symmetric input two distinct solutions share an angle (q2 = q3 puts limb 1 on the mirror plane:
every mirror pair shares θ1, and the two solutions with θ2 = θ3 share θ2 and θ3), so P has
double roots in every variable and one (t_b, t_c) per root cannot be right. The rescue polishes
every back-substituted triple that nearly satisfies the third equation and keeps the result
only when exactly 16 distinct, well-conditioned solutions come out (the FKP has at most 16
isolated ones, so these are all of them). Otherwise the FKP comes back as None with the
reason, and the caller falls back to the exact path, as SylvesterSolver does. solve_fast (one
case) has no rescue: it falls back at once.
"""

from __future__ import annotations

import numpy as np

from rrs3bench.mechanisms.base import GENERIC_SOLUTIONS
from rrs3bench.mechanisms.halfangle import (
    PAIRS_I,
    PAIRS_J,
    normalised,
    side_coefficients,
    turned_bases,
)
from rrs3bench.store.status import RunStatus
from rrs3bench.tolerance import REAL_TOL

from .backsub import PAIR_TOL
from .closure import CLOSURE_TOL
from .fast import (
    ACCEPT_TOL,
    CLUSTER_TOL,
    COEFF_ETA,
    MAX_COND,
    N_POINTS,
    NEAR_REAL,
    SEPARATION,
)
from .halfangle import draw_shifts
from .resultant import elimination_order, side_index

NEWTON_ITERATIONS = 6
NEWTON_TOL = 1e-9
#: The rescue polishes a back-substituted triple whose relative value of F_ca is below this.
RESCUE_TOL = 1e-3
#: Two polished solutions closer than this (max-norm, relative to the scale) are one.
SAME_TOL = 1e-6
#: The rescue keeps a polished solution only when it is clear-cut: κ (angle Jacobian) within
#: this, and a further Newton step within RESCUE_STEP (radians). On the symmetric lines of the
#: default grid κ stays below 200 and the step below 1e-14; next to a fold (cases/stress/fold-*)
#: the near pair has κ ≈ 1e5 and steps of 1e-6 (a point between two roots, not a root).
RESCUE_MAX_COND = 1e4
RESCUE_STEP = 1e-12


def _cross(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    return np.stack([x[..., 1] * y[..., 2] - x[..., 2] * y[..., 1],
                     x[..., 2] * y[..., 0] - x[..., 0] * y[..., 2],
                     x[..., 0] * y[..., 1] - x[..., 1] * y[..., 0]], axis=-1)


def mechanism_arrays(mechs) -> tuple[np.ndarray, ...]:
    """(A, u, l1, l2, s, q) stacked over N 3-RRS mechanisms: from a list of rrs3bench
    Mechanisms, or from an object that already holds them as arrays a, u, l1, l2, s, q (leading
    axis N; rrs3bench.model.batched.PointArrays)."""
    if hasattr(mechs, "q"):
        return mechs.a, mechs.u, mechs.l1, mechs.l2, mechs.s, mechs.q
    return tuple(np.array([getattr(m, k) for m in mechs], dtype=float).reshape((len(mechs),) + sh)
                 for k, sh in (("base_points", (3, 3)), ("joint_axes", (3, 3)),
                               ("lower_links", (3,)), ("upper_links", (3,)),
                               ("platform_sides", (3,)), ("q_rad", (3,))))


class Batch:
    """Float data of N mechanisms (leading axis N), as fast.float_system makes for one."""

    def __init__(self, mechs, shifts: np.ndarray) -> None:
        arrays = hasattr(mechs, "q")
        rrs = (getattr(mechs, "kind", "3-RRS") == "3-RRS" if arrays
               else all(m.kind == "3-RRS" for m in mechs))
        if rrs:                                  # the common case, vectorised
            self.a, u, l1, self.l2, self.s, q = mechanism_arrays(mechs)
        elif arrays:                             # other kinds as arrays: their circles
            self.a, u, self.s = mechs.a, mechs.u, mechs.s
        else:                                    # other kinds: each one's circles
            self.a = np.array([m.base_points for m in mechs], dtype=float).reshape(-1, 3, 3)
            u = np.array([m.joint_axes for m in mechs], dtype=float).reshape(-1, 3, 3)
            self.s = np.array([m.platform_sides for m in mechs], dtype=float).reshape(-1, 3)
        self.u = u
        e = _cross(u, np.broadcast_to(np.array([0.0, 0.0, 1.0]), u.shape))
        self.e = e / np.sqrt(np.sum(e * e, axis=2))[..., None]
        self.f = _cross(self.e, u)
        if rrs:
            self.b = self.a + l1[..., None] * (np.cos(q)[..., None] * self.e
                                               + np.sin(q)[..., None] * self.f)
            sides_b = np.sqrt(np.sum((self.a - self.a[:, [1, 2, 0]]) ** 2, axis=2))
            self.scale = np.max(np.concatenate([l1, self.l2, self.s, sides_b], axis=1), axis=1)
        elif arrays:
            self.b, self.l2 = (np.asarray(x, dtype=float) for x in mechs.circles())
            self.scale = np.asarray(mechs.scale, dtype=float)
        else:
            self.b = np.array([m.kind_object.centres(m) for m in mechs], dtype=float)
            self.l2 = np.array([m.kind_object.radii(m) for m in mechs], dtype=float)
            self.scale = np.array([m.scale for m in mechs], dtype=float)
        ca = (1 - shifts ** 2) / (1 + shifts ** 2)
        sa = 2 * shifts / (1 + shifts ** 2)
        av, bv = turned_bases(self.e, self.f, self.l2, ca[None, :], sa[None, :])
        self.fc = normalised(side_coefficients(self.b, av, bv, self.l2 ** 2, self.s))
        self.alpha = 2 * np.arctan(shifts)

    def side(self, first: int, second: int) -> np.ndarray:
        k, swapped = side_index(first, second)
        m = self.fc[:, k]
        return np.swapaxes(m, 1, 2) if swapped else m

    def contiguous(self) -> tuple[np.ndarray, ...]:
        """(B, e, f, r, s, scale) as C-contiguous float arrays, for the compiled polish."""
        if not hasattr(self, "_contiguous"):
            self._contiguous = tuple(np.ascontiguousarray(x, dtype=float) for x in
                                     (self.b, self.e, self.f, self.l2, self.s, self.scale))
        return self._contiguous


def _polymul(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    out = np.zeros(x.shape[:-1] + (x.shape[-1] + y.shape[-1] - 1,), dtype=complex)
    for i in range(x.shape[-1]):
        out[..., i:i + y.shape[-1]] += x[..., i:i + 1] * y
    return out


def eliminant_coeffs(bt: Batch, var: int, phase: float = 0.5) -> np.ndarray:
    """(N, 17) coefficients (lowest first) of P for every FKP."""
    a, b, c = elimination_order(var)
    m_ab, m_bc, m_ca = bt.side(a, b), bt.side(b, c), bt.side(c, a)
    k = np.arange(N_POINTS)
    z = np.exp(1j * (phase + 2 * np.pi * k / N_POINTS))
    zp = np.stack([np.ones_like(z), z, z * z], axis=1)                  # (17, 3)
    d = np.einsum("zp,nqp->nzq", zp, m_ca)         # d[n, z, p]: coeff of t_c^p in F_ca(t_c, z)
    al = np.swapaxes(m_bc, 1, 2)                   # al[n, q, p]

    def comb(q: int, r: int) -> np.ndarray:
        return (al[:, None, q, :] * d[:, :, r, None] - al[:, None, r, :] * d[:, :, q, None])

    res = _polymul(comb(2, 0), comb(2, 0)) - _polymul(comb(2, 1), comb(1, 0))   # (N, 17, 5)
    g = np.einsum("zp,npq->nzq", zp, m_ab)
    n = m_ab.shape[0]
    syl = np.zeros((n, N_POINTS, 6, 6), dtype=complex)
    for r in range(4):
        syl[:, :, r, r:r + 3] = g[..., ::-1]
    for r in range(2):
        syl[:, :, 4 + r, r:r + 5] = res[..., ::-1]
    vals = np.linalg.det(syl)
    coef = np.fft.fft(vals, axis=1) / N_POINTS
    return (coef * np.exp(-1j * phase * k)).real


def _roots(coeffs: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Companion-matrix eigenvalues (N, 16) as numpy.roots computes them; ok flag per FKP."""
    lead = coeffs[:, -1]
    ok = np.isfinite(lead) & (lead != 0) & np.all(np.isfinite(coeffs), axis=1)
    n, deg = coeffs.shape[0], coeffs.shape[1] - 1
    comp = np.zeros((n, deg, deg))
    comp[:, 1:, :-1] = np.eye(deg - 1)
    safe = np.where(ok, lead, 1.0)
    comp[:, 0, :] = -(coeffs[:, -2::-1]) / safe[:, None]
    comp[~ok] = np.eye(deg)
    return np.linalg.eigvals(comp), ok


def _quad(c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Both roots (r, 2) of c0 + c1 x + c2 x² per row, and whether the row is usable."""
    c0, c1, c2 = c[:, 0], c[:, 1], c[:, 2]
    ok = np.abs(c2) > 1e-12 * np.max(np.abs(c), axis=1)
    disc = np.sqrt(c1 * c1 - 4 * c2 * c0 + 0j)
    sgn = np.where((np.conj(c1) * disc).real >= 0, 1.0, -1.0)
    qq = -0.5 * (c1 + sgn * disc)
    with np.errstate(all="ignore"):
        r1 = qq / np.where(ok, c2, 1.0)
        r2 = np.where(qq != 0, c0 / np.where(qq != 0, qq, 1.0), 0)
    out = np.stack([r1, r2], axis=1)
    return out, ok & np.all(np.isfinite(out), axis=1)


def solve_fast_batch(mechs, var: int, seed: int) -> list[tuple[np.ndarray | None, str | None]]:
    """Per FKP: (w (16, 9), None) when the float path vouches for its answer, (w, note) when
    the rescue found them (the note says why it was needed), else (None, why not) — the
    batched twin of fast.solve_fast. `mechs`: a list of Mechanisms or arrays (see
    mechanism_arrays)."""
    rng = np.random.default_rng(seed)
    shifts = np.array([float(s) for s in draw_shifts(rng)])
    bt = Batch(mechs, shifts)
    n = bt.a.shape[0]
    if n == 0:
        return []
    why: list[str | None] = [None] * n

    def decline(mask: np.ndarray, reason: str) -> None:
        for k in np.flatnonzero(mask):
            if why[k] is None:
                why[k] = reason

    with np.errstate(all="ignore"):
        coeffs = eliminant_coeffs(bt, var)
        roots, ok = _roots(coeffs)
        decline(~ok | ~np.all(np.isfinite(roots), axis=1),
                f"P has fewer than {N_POINTS - 1} finite roots (t = ∞)")
        dist = np.abs(roots[:, :, None] - roots[:, None, :]) / (1 + np.abs(roots[:, :, None]))
        dist[:, np.arange(16), np.arange(16)] = np.inf
        mind = np.min(dist, axis=(1, 2))
        decline(mind < CLUSTER_TOL, "roots of P cluster")
        sep = _separation(coeffs, eliminant_coeffs(bt, var, 0.5 + np.pi / N_POINTS), roots)
        decline(~(sep >= SEPARATION), "two roots of P are closer than 100 times their estimated "
                                      "errors (a close real pair or a near-real complex pair, "
                                      "as near a fold)")
        a, b, c = elimination_order(var)
        m_ab, m_bc, m_ca = bt.side(a, b), bt.side(b, c), bt.side(c, a)
        ta = np.where(np.isfinite(roots), roots, 0)
        pa = np.stack([np.ones_like(ta), ta, ta * ta], axis=2)           # (N, 16, 3)
        tb, okb = _quad(np.einsum("nkp,npq->nkq", pa, m_ab).reshape(-1, 3))
        decline(~np.all(okb.reshape(n, 16), axis=1),
                "F_ab has a vanishing leading coefficient at a root")
        tb = np.where(np.isfinite(tb), tb, 0).reshape(n, 32)
        pb = np.stack([np.ones_like(tb), tb, tb * tb], axis=2)
        tc, okc = _quad(np.einsum("nkp,npq->nkq", pb, m_bc).reshape(-1, 3))
        decline(~np.all(okc.reshape(n, 32), axis=1),
                "F_bc has a vanishing leading coefficient at a root")
        tc = np.where(np.isfinite(tc), tc, 0).reshape(n, 64)
        ta4 = np.repeat(ta, 4, axis=1)
        tb4 = np.repeat(tb, 2, axis=1)
        pc = np.stack([np.ones_like(tc), tc, tc * tc], axis=2)
        pa4 = np.stack([np.ones_like(ta4), ta4, ta4 * ta4], axis=2)
        val = np.abs(np.einsum("nkp,npq,nkq->nk", pc, m_ca, pa4))
        mag = np.einsum("nkp,npq,nkq->nk", np.abs(pc), np.abs(m_ca), np.abs(pa4))
        rel = (val / mag).reshape(n, 16, 4)
        order = np.argsort(rel, axis=2)
        second = np.take_along_axis(rel, order[:, :, 1:2], axis=2)[..., 0]
        decline(np.any(second < PAIR_TOL, axis=1),
                "a root of P carries two (t_b, t_c) pairs (shared C_a)")
        pick = np.arange(16)[None, :] * 4 + order[:, :, 0]
        t = np.empty((n, 16, 3), dtype=complex)
        t[:, :, a] = ta
        t[:, :, b] = np.take_along_axis(tb4, pick, axis=1)
        t[:, :, c] = np.take_along_axis(tc, pick, axis=1)
        rows = np.repeat(np.arange(n), 16)
        res, cond, _, w = _polish(bt, rows, bt.alpha[None, :] + 2 * np.arctan(t.reshape(-1, 3)))
        res = res.reshape(n, 16)
        decline(~np.all(res <= ACCEPT_TOL, axis=1), "Newton did not converge on every root")
        decline(~np.all(cond.reshape(n, 16) <= MAX_COND, axis=1),
                "an ill-conditioned solution (near a fold)")
        w = w.reshape(n, 16, 9)
        im = np.max(np.abs(w.imag), axis=2) / bt.scale[:, None]
        decline(np.any((im > REAL_TOL) & (im < NEAR_REAL), axis=1),
                "a near-real complex solution: real or not is not decided in double precision")
        dw = np.max(np.abs(w[:, :, None, :] - w[:, None, :, :]), axis=3)
        dw[:, np.arange(16), np.arange(16)] = np.inf
        decline(np.min(dw, axis=(1, 2)) < SAME_TOL * bt.scale, "two roots of P polished to "
                                                               "one solution")
        r9 = _closure(bt, w)
        decline(~(np.max(r9, axis=1) <= CLOSURE_TOL), "a closure equation fails")
        out = [(w[k], None) if why[k] is None else (None, why[k]) for k in range(n)]
        usable = (ok & np.all(np.isfinite(roots), axis=1) & np.all(okb.reshape(n, 16), axis=1)
                  & np.all(okc.reshape(n, 32), axis=1))
        ks = np.flatnonzero(np.array([y is not None for y in why]) & usable)
        if ks.size:
            for k, (wk, tried) in zip(ks, _rescue(bt, ks, (a, b, c), ta, tb4, tc, rel),
                                      strict=True):
                if wk is not None:
                    out[k] = (wk, f"float path rescued ({why[k]}): {tried} back-substituted "
                                  f"triples polished, 16 distinct solutions")
    return out


def _polish(bt: Batch, rows: np.ndarray, theta: np.ndarray
            ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Newton in the angles (at most NEWTON_ITERATIONS, to a step below NEWTON_TOL) for the FKP
    of each row, compiled (polish_kernel.py): per row the residual |g| / scale², the Jacobian's
    ‖J‖_F ‖J⁻¹‖_F (an upper bound of κ₂ within a factor 3), the size of one more step, and the
    points w (r, 9)."""
    from .polish_kernel import polish_rows

    n = len(rows)
    theta = np.array(theta, dtype=complex, order="C")
    res, cond, last = np.empty(n), np.empty(n), np.empty(n)
    w = np.empty((n, 9), dtype=complex)
    if n:
        polish_rows(*bt.contiguous(), np.ascontiguousarray(rows, dtype=np.int64), theta,
                    NEWTON_ITERATIONS, NEWTON_TOL, res, cond, last, w)
    return res, cond, last, w


_WARM: list[bool] = []


def warm_up() -> None:
    """Once per process: compile (or load from numba's cache) the polish kernel, so that no
    timed batch pays for it (SylvesterSolver.warm_up_batch)."""
    if _WARM:
        return
    _WARM.append(True)
    from .polish_kernel import polish_rows

    z = np.zeros((1, 3, 3))
    polish_rows(z, z, z, np.ones((1, 3)), np.ones((1, 3)), np.ones(1), np.zeros(1, np.int64),
                np.zeros((1, 3), complex), 1, NEWTON_TOL, np.empty(1), np.empty(1),
                np.empty(1), np.empty((1, 9), complex))


def _separation(coeffs: np.ndarray, other: np.ndarray, roots: np.ndarray) -> np.ndarray:
    """fast.root_separation per FKP: min over pairs of |r_i − r_j| / (δ_i + δ_j), δ_i the
    first-order error of root i from the coefficients' differences between two interpolations
    (at least COEFF_ETA relative). 0 where it is not defined."""
    k = np.arange(coeffs.shape[1])
    dc = np.maximum(np.abs(coeffs - other), COEFF_ETA * np.abs(coeffs))          # (N, 17)
    ar = np.abs(roots)[..., None] ** k                                             # (N, 16, 17)
    size = np.einsum("nk,nrk->nr", dc, ar)
    der = coeffs[:, 1:] * k[1:]                                      # P', lowest first
    rp = roots[..., None] ** k[:-1]
    slope = np.abs(np.einsum("nk,nrk->nr", der, rp))
    err = size / slope
    d = np.abs(roots[:, :, None] - roots[:, None, :]) / (err[:, :, None] + err[:, None, :])
    d[:, np.arange(16), np.arange(16)] = np.inf
    out = np.min(d, axis=(1, 2))
    return np.where(np.isnan(out), 0.0, out)


def _rescue(bt: Batch, ks: np.ndarray, order: tuple[int, int, int], ta: np.ndarray,
            tb4: np.ndarray, tc: np.ndarray, rel: np.ndarray
            ) -> list[tuple[np.ndarray | None, int]]:
    """For each declined FKP k of ks: every triple (t_a, t_b, t_c) of its back-substitution with
    rel < RESCUE_TOL, polished; the 16 solutions (16, 9) when exactly 16 distinct ones converge
    (residual within ACCEPT_TOL, κ within RESCUE_MAX_COND, a last step within RESCUE_STEP, no
    near-real complex one, every closure equation within CLOSURE_TOL), else None; with the
    number of triples."""
    a, b, c = order
    pick = rel[ks].reshape(len(ks), 64) < RESCUE_TOL
    slot, j = np.nonzero(pick)
    fkp = ks[slot]
    t = np.empty((len(fkp), 3), dtype=complex)
    t[:, a], t[:, b], t[:, c] = ta[fkp, j // 4], tb4[fkp, j], tc[fkp, j]
    res, cond, last, w = _polish(bt, fkp, bt.alpha[None, :] + 2 * np.arctan(t))
    good = (res <= ACCEPT_TOL) & (cond <= RESCUE_MAX_COND) & (last <= RESCUE_STEP)
    # per FKP (row m of ks) its candidates, best residual first, padded to the widest
    tried = np.bincount(slot, minlength=len(ks))
    order_ = np.lexsort((res, slot))
    first = np.r_[0, np.cumsum(tried)[:-1]]
    width = max(1, int(tried.max(initial=0)))
    pad = np.full((len(ks), width), -1)
    pad[slot[order_], np.arange(len(fkp)) - first[slot[order_]]] = order_
    live = pad >= 0
    live[live] = good[pad[live]]
    wp = np.where(live[..., None], w[np.maximum(pad, 0)], np.nan)
    with np.errstate(invalid="ignore"):
        same = (np.max(np.abs(wp[:, :, None, :] - wp[:, None, :, :]), axis=3)
                < SAME_TOL * bt.scale[ks][:, None, None])
    kept = np.zeros_like(live)
    for i in range(width):          # greedy over all FKPs at once: keep i unless it meets a kept
        kept[:, i] = live[:, i] & ~np.any(same[:, i, :] & kept, axis=1)
    out: list[tuple[np.ndarray | None, int]] = [(None, int(t)) for t in tried]
    full = np.flatnonzero(kept.sum(axis=1) == GENERIC_SOLUTIONS)
    if full.size:
        wk = wp[full][kept[full]].reshape(len(full), GENERIC_SOLUTIONS, 9)
        im = np.max(np.abs(wk.imag), axis=2) / bt.scale[ks[full]][:, None]
        fine = (~np.any((im > REAL_TOL) & (im < NEAR_REAL), axis=1)
                & (np.max(_closure(bt, wk, ks[full]), axis=1) <= CLOSURE_TOL))
        for m, w16, ok in zip(full, wk, fine, strict=True):
            if ok:
                out[m] = (w16, int(tried[m]))
    return out


def _closure(bt: Batch, w: np.ndarray, rows: np.ndarray | slice = slice(None)) -> np.ndarray:
    """Max over the nine equations of |f| / scale², per FKP and solution (N, 16): w holds the
    solutions of the FKPs `rows` of the batch (default: all)."""
    c = w.reshape(w.shape[0], 16, 3, 3)
    a, u, b, l2, s = bt.a[rows], bt.u[rows], bt.b[rows], bt.l2[rows], bt.s[rows]
    lin = np.abs(np.sum((c - a[:, None]) * u[:, None], axis=3))
    d = c - b[:, None]
    leg = np.abs(np.sum(d * d, axis=3) - l2[:, None] ** 2)
    e = c[:, :, PAIRS_I] - c[:, :, PAIRS_J]
    side = np.abs(np.sum(e * e, axis=3) - s[:, None] ** 2)
    worst = np.maximum(np.max(lin, axis=2), np.maximum(np.max(leg, axis=2),
                                                      np.max(side, axis=2)))
    return worst / (bt.scale[rows] ** 2)[:, None]


# ----------------------------------------------------------------------------- a campaign chunk

def solve_batch(problems, var: int, backend: str, seed: int, timeout: float) -> list:
    """SylvesterSolver.solve_batch: the float path over the whole batch at once; the FKPs it
    declines go to the exact path one by one, as SylvesterSolver.solve does. time_s of a
    batched FKP is its share of the batch. Time limits: the batch gets timeout × FKPs; past
    that, each FKP is solved alone within `timeout` (float path, then exact if declined), and
    so is each exact fallback: an FKP over its limit is a timeout run."""
    import time

    from rrs3bench.solve.solver import BatchRun
    from rrs3bench.solve.watchdog import call_with_timeout

    n, limit = len(problems), timeout
    t0 = time.perf_counter()
    out = call_with_timeout(lambda: solve_fast_batch(problems.arrays, var, seed), limit * n)
    if out.status == RunStatus.TIMEOUT:
        return _solve_alone(problems, var, backend, seed, limit,
                            f"the batch of {n} took more than {limit * n:g} s")
    if out.status == RunStatus.OK:
        fast = out.value
    else:
        exc = out.error
        fast = [(None, f"batched float path raised {type(exc).__name__}: {exc}")] * n
    share = (time.perf_counter() - t0) / max(1, n)
    runs = []
    for k, (w, why) in enumerate(fast):
        if w is not None:
            runs.append(BatchRun(RunStatus.OK, w, why, share))     # why: a rescue's note, or None
            continue
        run = _exact_within(problems, k, var, backend, seed, why, limit)
        if run.time_s is not None:
            run.time_s += share
        runs.append(run)
    return runs


def _solve_alone(problems, var: int, backend: str, seed: int, limit: float,
                 why_alone: str) -> list:
    """Each FKP of a batch that overran its limit on its own, within the campaign's timeout."""
    import time

    from rrs3bench.solve.solver import BatchRun
    from rrs3bench.solve.watchdog import call_with_timeout

    runs = []
    for k in range(len(problems)):
        t0 = time.perf_counter()
        out = call_with_timeout(
            lambda k=k: solve_fast_batch(problems.arrays.take([k]), var, seed)[0], limit)
        if out.status == RunStatus.TIMEOUT:
            runs.append(BatchRun(RunStatus.TIMEOUT, message=why_alone, stuck=out.stuck))
            continue
        w, why = out.value if out.status == RunStatus.OK else (None, f"float path raised "
                                                             f"{type(out.error).__name__}")
        if w is not None:
            msg = "; ".join(x for x in (why, f"solved alone: {why_alone}") if x)
            runs.append(BatchRun(RunStatus.OK, w, msg, time.perf_counter() - t0))
            continue
        runs.append(_exact_within(problems, k, var, backend, seed, why,
                                  max(1e-9, limit - (time.perf_counter() - t0))))
    return runs


def _exact_within(problems, k: int, var: int, backend: str, seed: int, why: str | None,
                  limit: float):
    """_solve_exact_one within `limit` seconds (else a timeout run)."""
    from rrs3bench.solve.solver import BatchRun
    from rrs3bench.solve.watchdog import call_with_timeout

    out = call_with_timeout(lambda: _solve_exact_one(problems, k, var, backend, seed, why),
                            limit)
    if out.status == RunStatus.OK:
        return out.value
    if out.status == RunStatus.TIMEOUT:
        return BatchRun(RunStatus.TIMEOUT, message=f"exact path after: {why}", stuck=out.stuck)
    return BatchRun(RunStatus.ERROR, message=f"{type(out.error).__name__}: {out.error}")


def _solve_exact_one(problems, k: int, var: int, backend: str, seed: int, why: str | None):
    """FKP k, which the float path declined, by the exact path (its Case from the point's
    canonical data: BatchProblem.case)."""
    import time

    from rrs3bench.solve.solver import BatchRun

    from .exact import solve_exact

    t1 = time.perf_counter()
    try:
        out = solve_exact(None, problems.case(k), var, backend, seed)
        w = (np.array([np.asarray(r.w, dtype=complex).reshape(9) for r in out.solutions])
             if out.solutions else np.zeros((0, 9), dtype=complex))
        msg = "; ".join(x for x in (f"fast path fell back to exact: {why}", out.message) if x)
        return BatchRun(RunStatus.OK, w, msg, time.perf_counter() - t1)
    except Exception as exc:
        return BatchRun(RunStatus.ERROR, message=f"{type(exc).__name__}: {exc}",
                        time_s=time.perf_counter() - t1)
