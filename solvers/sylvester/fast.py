"""The floating-point fast path: the same eliminant P(t_a), but evaluated numerically at 17
points on the unit circle (the 4×4 resultant of two quadratics in closed form, then the 6×6
Sylvester determinant, batched) and interpolated by an FFT; its roots from the companion matrix;
back-substitution by the quadratic formula; Newton polish in the angles; the nine-equation check.

Where this cannot vouch for its answer — two roots of P closer than their conditioning allows
to tell apart (near a fold a close real pair and a near-real complex pair look the same in
double precision: the real count would be a guess), a root with two pairs (t_b, t_c) that
satisfy the third equation (T3), a Newton failure, an ill-conditioned solution, two roots giving
one solution, a closure equation failing, any exception — it returns the reason and the solver
falls back to the exact path.
"""

from __future__ import annotations

import numpy as np

from rrs3bench.mechanisms.halfangle import normalised, side_coefficients, turned_bases
from rrs3bench.solve.solver import RawSolution, SolveOutput
from rrs3bench.tolerance import REAL_TOL

from .backsub import PAIR_TOL, side_matrix
from .closure import CLOSURE_TOL, closure_residuals, worst_failure
from .halfangle import draw_shifts
from .polish import Circles, newton, to_w
from .resultant import NAMES, elimination_order

N_POINTS = 17
#: Roots of P closer than this (relative) count as clustered: the exact path takes over.
CLUSTER_TOL = 1e-6
ACCEPT_TOL = 1e-10
#: Relative error assumed for P's interpolated coefficients (round-off of the determinants and
#: the FFT, relative to Σ|c_k||t|^k), a floor under the measured error below.
COEFF_ETA = 1e-15
#: Two roots must be this many times their estimated errors apart, else fall back. With the
#: error measured by interpolating at a second set of points: the fold cases (seeds 1-10) are at
#: most 10; 3 of 200 random geometries fall below 100 (and fall back).
SEPARATION = 100.0
#: A complex solution with |Im w| between REAL_TOL and this (relative to the scale) is near a
#: fold: its conjugate pair could be a close real pair.
NEAR_REAL = 1e-6
#: A polished solution whose Jacobian (in the angles) has κ above this is near a fold.
MAX_COND = 1e8


def float_system(mech, shifts: np.ndarray) -> tuple[np.ndarray, Circles, np.ndarray]:
    """(3, 3, 3) float coefficients of the side equations (each scaled to max 1), the circles'
    data, the angles α_i — the float twin of halfangle.half_angle_system."""
    e, f = frames(mech.joint_axes)
    kind = mech.kind_object
    b = kind.centres(mech)
    l2 = np.asarray(kind.radii(mech), dtype=float)
    ca = (1 - shifts ** 2) / (1 + shifts ** 2)
    sa = 2 * shifts / (1 + shifts ** 2)
    av, bv = turned_bases(e, f, l2, ca, sa)
    s = np.asarray(mech.platform_sides, dtype=float)
    fc = normalised(side_coefficients(b, av, bv, l2 ** 2, s))    # (3 sides, 3, 3)
    return fc, Circles(b, e, f, l2, s, mech.scale), 2 * np.arctan(shifts)


def _cross(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Row-wise cross product (numpy's np.cross costs tens of microseconds)."""
    return np.stack([x[:, 1] * y[:, 2] - x[:, 2] * y[:, 1], x[:, 2] * y[:, 0] - x[:, 0] * y[:, 2],
                     x[:, 0] * y[:, 1] - x[:, 1] * y[:, 0]], axis=1)


def frames(axes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """e_i = unit(u_i × k), f_i = e_i × u_i, as rrs3bench.mechanisms.kinematics.limb_frames
    computes them."""
    e = _cross(axes, np.broadcast_to(np.array([0.0, 0.0, 1.0]), axes.shape))
    e = e / np.sqrt(np.sum(e * e, axis=1))[:, None]
    return e, _cross(e, axes)


def _polymul(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Row-wise product of polynomials (..., m) and (..., n), coefficients lowest first."""
    out = np.zeros(x.shape[:-1] + (x.shape[-1] + y.shape[-1] - 1,), dtype=complex)
    for i in range(x.shape[-1]):
        out[..., i:i + y.shape[-1]] += x[..., i:i + 1] * y
    return out


def eliminant_values(fc: np.ndarray, var: int, z: np.ndarray) -> np.ndarray:
    """P(z) at the points z: Res_{t_b}(F_ab(z, ·), Res_{t_c}(F_bc, F_ca(·, z)))."""
    a, b, c = elimination_order(var)
    m_ab, m_bc, m_ca = side_matrix(fc, a, b), side_matrix(fc, b, c), side_matrix(fc, c, a)
    zp = np.stack([np.ones_like(z), z, z * z], axis=1)             # (n, 3)
    d = zp @ m_ca.T                 # d[:, p] = coefficient of t_c^p in F_ca(t_c, z)
    al = m_bc.T                     # al[q] = polynomial in t_b (coeffs p) of t_c^q in F_bc
    n = z.shape[0]

    def comb(q: int, r: int) -> np.ndarray:   # α_q δ_r − α_r δ_q as polynomials in t_b
        return al[q][None, :] * d[:, r:r + 1] - al[r][None, :] * d[:, q:q + 1]

    res = _polymul(comb(2, 0), comb(2, 0)) - _polymul(comb(2, 1), comb(1, 0))   # (n, 5)
    g = zp @ m_ab                   # g[:, q] = coefficient of t_b^q in F_ab(z, t_b)
    syl = np.zeros((n, 6, 6), dtype=complex)
    for r in range(4):              # rows of F_ab (degree 2), highest coefficient first
        syl[:, r, r:r + 3] = g[:, ::-1]
    for r in range(2):              # rows of R (degree 4)
        syl[:, 4 + r, r:r + 5] = res[:, ::-1]
    return np.linalg.det(syl)


def eliminant_coeffs(fc: np.ndarray, var: int, phase: float) -> np.ndarray:
    """Coefficients (lowest first) of P from its values at 17 points of the unit circle (real:
    the imaginary parts are interpolation round-off)."""
    k = np.arange(N_POINTS)
    z = np.exp(1j * (phase + 2 * np.pi * k / N_POINTS))
    vals = eliminant_values(fc, var, z)
    c = np.fft.fft(vals) / N_POINTS
    return (c * np.exp(-1j * phase * k)).real     # P has real coefficients


def root_separation(coeffs: np.ndarray, other: np.ndarray, roots: np.ndarray) -> float:
    """min over pairs of |r_i − r_j| / (δ_i + δ_j): δ_i = Σ δc_k |r_i|^k / |P'(r_i)|, the
    first-order error of root i, with δc_k the larger of |c_k − c'_k| (c' interpolated at the
    17 points rotated by half a step: a measure of the round-off actually made) and
    COEFF_ETA |c_k|."""
    k = np.arange(coeffs.shape[0])
    dc = np.maximum(np.abs(coeffs - other), COEFF_ETA * np.abs(coeffs))
    with np.errstate(all="ignore"):
        size = np.sum(dc[None, :] * np.abs(roots)[:, None] ** k[None, :], axis=1)
        slope = np.abs(np.polyval(np.polyder(coeffs[::-1]), roots))
        err = size / slope
        d = np.abs(roots[:, None] - roots[None, :]) / (err[:, None] + err[None, :])
    np.fill_diagonal(d, np.inf)
    out = float(np.min(d))
    return out if not np.isnan(out) else 0.0


def solve_fast(system, case, var: int, seed: int) -> tuple[SolveOutput | None, str | None]:
    """(output, None) when the fast path vouches for its answer, else (None, why not). Never
    raises: an exception is a reason to fall back."""
    try:
        with np.errstate(all="ignore"):
            return _solve_fast(case, var, seed)
    except Exception as exc:  # noqa: BLE001 - any failure means "cannot vouch"
        return None, f"{type(exc).__name__}: {exc}"


def _solve_fast(case, var: int, seed: int) -> tuple[SolveOutput | None, str | None]:
    rng = np.random.default_rng(seed)
    shifts_q = draw_shifts(rng)
    shifts = np.array([float(s) for s in shifts_q])
    fc, circ, alpha = float_system(case.mechanism, shifts)
    coeffs = eliminant_coeffs(fc, var, phase=0.5)
    # A small leading coefficient only means a root of large |t| (θ near α + π), which the
    # Newton polish in θ handles; an exact zero loses a root, caught here.
    roots = np.roots(coeffs[::-1])
    if roots.shape[0] != N_POINTS - 1 or not np.all(np.isfinite(roots)):
        return None, f"P has {roots.shape[0]} finite roots, not {N_POINTS - 1} (t = ∞)"
    dist = np.abs(roots[:, None] - roots[None, :]) / (1 + np.abs(roots[:, None]))
    np.fill_diagonal(dist, np.inf)
    if np.min(dist) < CLUSTER_TOL:
        return None, f"roots of P cluster (relative distance {np.min(dist):.1g})"
    sep = root_separation(coeffs, eliminant_coeffs(fc, var, phase=0.5 + np.pi / N_POINTS),
                          roots)
    if not sep >= SEPARATION:
        return None, (f"two roots of P are only {sep:.2g} times their estimated errors apart "
                      f"(double precision cannot tell a close real pair from a near-real "
                      f"complex pair, as near a fold)")
    a, b, c = elimination_order(var)
    m_ab, m_bc, m_ca = side_matrix(fc, a, b), side_matrix(fc, b, c), side_matrix(fc, c, a)
    ta = roots
    tb = _quad_roots(np.stack([np.ones_like(ta), ta, ta * ta], axis=1) @ m_ab)    # (16, 2)
    if tb is None:
        return None, "F_ab has a vanishing leading coefficient at a root"
    tb = tb.reshape(-1)
    tc = _quad_roots(np.stack([np.ones_like(tb), tb, tb * tb], axis=1) @ m_bc)    # (32, 2)
    if tc is None:
        return None, "F_bc has a vanishing leading coefficient at a root"
    ta4 = np.repeat(ta, 4)
    tb4 = np.repeat(tb, 2)
    tc4 = tc.reshape(-1)
    pc = np.stack([np.ones_like(tc4), tc4, tc4 * tc4], axis=1)
    pa = np.stack([np.ones_like(ta4), ta4, ta4 * ta4], axis=1)
    val = np.abs(np.einsum("np,pq,nq->n", pc, m_ca, pa))
    mag = np.einsum("np,pq,nq->n", np.abs(pc), np.abs(m_ca), np.abs(pa))
    rel = (val / mag).reshape(-1, 4)
    order = np.argsort(rel, axis=1)
    best = order[:, 0]
    nroot = ta.shape[0]
    if np.any(rel[np.arange(nroot), order[:, 1]] < PAIR_TOL):
        return None, "a root of P carries two (t_b, t_c) pairs (shared C_a)"
    pick = np.arange(nroot) * 4 + best
    t = np.empty((nroot, 3), dtype=complex)
    t[:, a], t[:, b], t[:, c] = ta, tb4[pick], tc4[pick]
    theta, res, cond = newton(circ, alpha + 2 * np.arctan(t), iterations=6, tol=1e-9)
    if not np.all(res <= ACCEPT_TOL):
        return None, f"Newton did not converge on every root (worst residual {np.max(res):.1g})"
    if not np.max(cond) <= MAX_COND:
        return None, f"an ill-conditioned solution (κ = {np.max(cond):.2g}, near a fold)"
    w = to_w(circ, theta)
    im = np.max(np.abs(w.imag), axis=1) / circ.scale
    if np.any((im > REAL_TOL) & (im < NEAR_REAL)):
        return None, (f"a near-real complex solution (|Im w| = {np.min(im[im > REAL_TOL]):.1g}"
                      f"·scale): real or not is not decided in double precision")
    dw = np.max(np.abs(w[:, None, :] - w[None, :, :]), axis=2)
    np.fill_diagonal(dw, np.inf)
    if np.min(dw) < 1e-6 * circ.scale:
        return None, "two roots of P polished to one solution"
    r9 = closure_residuals(case.mechanism, w, circ.elbows, circ.scale)
    if not np.max(r9) <= CLOSURE_TOL:
        return None, worst_failure(r9[int(np.argmax(np.max(r9, axis=1)))])
    raw = [RawSolution(w[k], 1, {"polish": "double"}) for k in range(nroot)]
    info = {"method": "float", "variable": NAMES[var],
            "eliminated": [NAMES[c], NAMES[b]], "shifts": [str(s) for s in shifts_q],
            "degree": int(len(coeffs) - 1),
            "coefficients_float": [float(x) for x in coeffs],
            "solutions_returned": nroot,
            "real_returned": int(np.sum(np.max(np.abs(w.imag), axis=1) <= REAL_TOL * case.scale)),
            "min_root_distance": float(np.min(dist)), "root_separation": sep,
            "max_condition": float(np.max(cond))}
    return SolveOutput(raw, None, seed=int(seed), info=info,
                       univariate_degree=info["degree"]), None


def _quad_roots(c: np.ndarray) -> np.ndarray | None:
    """Both roots of c0 + c1 x + c2 x² per row (n, 2), stable formula; None when some c2
    (nearly) vanishes."""
    c0, c1, c2 = c[:, 0], c[:, 1], c[:, 2]
    if np.any(np.abs(c2) <= 1e-12 * np.max(np.abs(c), axis=1)):
        return None
    disc = np.sqrt(c1 * c1 - 4 * c2 * c0 + 0j)
    sgn = np.where((np.conj(c1) * disc).real >= 0, 1.0, -1.0)
    qq = -0.5 * (c1 + sgn * disc)
    with np.errstate(all="ignore"):
        r1 = qq / c2
        r2 = np.where(qq != 0, c0 / qq, 0)
    if not (np.all(np.isfinite(r1)) and np.all(np.isfinite(r2))):
        return None
    return np.stack([r1, r2], axis=1)
