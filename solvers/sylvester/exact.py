"""The exact path: rational data, shifted half-angle equations, Sylvester eliminations to P,
certified roots, back-substitution in ball arithmetic (balls.py: every distinct root of P gives
its own solutions, no clustering), the nine-equation check, and an account of every root:
solutions with multiplicities, points at infinity, anything not recovered, and whether the
certified real solutions match the Sturm count. Returns a SolveOutput."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from rrs3bench.mechanisms.base import GENERIC_SOLUTIONS
from rrs3bench.solve.solver import RawSolution, SolveOutput
from rrs3bench.tolerance import REAL_TOL

from .balls import RootOutcome, lift_all
from .closure import AT_INFINITY, closure_failures
from .halfangle import draw_shifts, half_angle_system
from .polish import Circles
from .resultant import NAMES, eliminate
from .roots import isolate

FULL_DEGREE = GENERIC_SOLUTIONS
MAX_DRAWS = 5
#: A solution over a multiple root of P whose Jacobian (in the angles) has κ above this is
#: singular: it carries the root's remaining multiplicity.
SINGULAR_COND = 1e10


def circles_of(h, scale: float) -> Circles:
    return Circles(h.elbows, h.e, h.f, h.upper, h.sides, scale)


def solve_exact(system, case, var: int, backend: str, seed: int) -> SolveOutput:
    """The FKP of a mechanism case by exact elimination to P(t_var)."""
    mech = case.mechanism
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    draws: list[dict[str, Any]] = []
    best = None
    for _ in range(MAX_DRAWS):
        shifts = draw_shifts(rng)
        h = half_angle_system(mech, shifts)
        p = eliminate(h.coeffs, var, backend)
        deg = len(p) - 1
        draws.append({"shifts": [str(s) for s in shifts], "degree": deg})
        if best is None or deg > best[2]:
            best = (h, p, deg)
        if deg >= FULL_DEGREE:
            break
    h, p, deg = best
    t1 = time.perf_counter()
    notes = []
    if len(draws) > 1:
        notes.append(f"deg P < {FULL_DEGREE} with shifts {draws[0]['shifts']} (a solution at "
                     f"t = ∞); drew new shifts {len(draws) - 1} time(s)")
    if deg < 1:
        raise ArithmeticError(f"the eliminant P vanishes or is constant (degree {deg}) for "
                              f"{len(draws)} draws of shifts: the FKP is degenerate here")
    if deg < FULL_DEGREE:
        notes.append(f"deg P = {deg} < {FULL_DEGREE} for every draw of shifts")
    rep = isolate(p)
    t2 = time.perf_counter()
    if rep.real_distinct != rep.sturm:
        raise ArithmeticError(f"certified isolation found {rep.real_distinct} distinct real "
                              f"roots of P but the Sturm count is {rep.sturm}")
    circ = circles_of(h, case.scale)
    centre = np.mean(mech.base_points, axis=0)
    outcomes, lift_notes = lift_all(rep.factors, h, var, case.scale, rep.prec, centre)
    notes.extend(lift_notes)
    raw, removed, tally = account(mech, circ, h.alpha, outcomes, case.scale, centre)
    t3 = time.perf_counter()
    notes.extend(tally_notes(tally, deg, rep.sturm))
    info = {
        "method": "exact", "backend": backend, "variable": NAMES[var],
        "eliminated": [NAMES[(var + 2) % 3], NAMES[(var + 1) % 3]],
        "shifts": [str(s) for s in h.shifts], "shift_draws": draws,
        "degree": deg, "coefficients": [str(c) for c in p],
        "real_roots": rep.real_distinct, "sturm_count": rep.sturm,
        "real_roots_with_multiplicity": sum(r.multiplicity for r in rep.roots if r.real),
        "sturm_method": rep.sturm_method,
        "squarefree_factors": [list(x) for x in rep.squarefree],
        "root_multiplicities": sorted((r.multiplicity for r in rep.roots), reverse=True),
        "min_root_gap": _min_gap([r.value for r in rep.roots]),
        "solutions_returned": len(raw),
        "real_returned": sum(1 for r in raw if r.extra["certified_real"]),
        "certified_real": tally["certified_real"], "at_infinity": tally["at_infinity"],
        "not_recovered": tally["not_recovered"],
        "max_bits": max((s.prec for o in outcomes for s in o.solutions), default=rep.prec),
        "time_elimination_s": t1 - t0, "time_isolation_s": t2 - t1, "time_backsub_s": t3 - t2,
    }
    return SolveOutput(raw, None, seed=int(seed), info=info, removed=removed,
                       univariate_degree=deg,
                       message="; ".join(notes) or None)


def _min_gap(values: list[complex]) -> float | None:
    """The smallest relative distance |r − s| / (1 + |r|) between two distinct roots of P."""
    v = np.asarray(values, dtype=complex)
    if v.shape[0] < 2:
        return None
    d = np.abs(v[:, None] - v[None, :]) / (1 + np.abs(v[:, None]))
    np.fill_diagonal(d, np.inf)
    return float(np.min(d))


def _condition(circ: Circles, alpha: np.ndarray, t: np.ndarray) -> float:
    """κ of the side equations' Jacobian in the angles at t (double precision)."""
    theta = alpha + 2 * np.arctan(np.asarray(t, dtype=complex))
    with np.errstate(all="ignore"):
        _, jac = circ.residual_jacobian(theta[None, :])
        try:
            return float(np.linalg.cond(jac[0]))
        except np.linalg.LinAlgError:
            return float("inf")


def account(mech, circ: Circles, alpha: np.ndarray, outcomes: list[RootOutcome], scale: float,
            centre: np.ndarray) -> tuple[list[RawSolution], list[dict], dict]:
    """Solutions with multiplicities, removed entries with reasons, and the tally of every
    root's multiplicity: found, at infinity, not recovered, certified real."""
    raw: list[RawSolution] = []
    removed: list[dict] = []
    tally = {"found": 0, "at_infinity": 0, "not_recovered": 0, "certified_real": 0,
             "below_real_tol": 0, "closure_failed": 0}
    every = [s.w for o in outcomes for s in o.solutions]
    fails = iter(closure_failures(mech, np.array(every), scale, centre) if every else [])
    judge = _CaseSystem(mech, centre, scale)
    for o in outcomes:
        sols = list(o.solutions)
        ts = [np.array([complex(x.mid()) for x in s.t]) for s in sols]
        why = [next(fails) for _ in sols]
        for k, y in enumerate(why):
            if y == AT_INFINITY and judge.vouch(sols[k]):
                why[k] = None
        keep = [k for k, y in enumerate(why) if y is None]
        for k, y in enumerate(why):
            if y == AT_INFINITY:
                size = float(np.max(np.abs(sols[k].w - np.tile(centre, 3)))) / scale
                removed.append({"w9": [float(sols[k].w[8].real), float(sols[k].w[8].imag)],
                                "reason": f"at infinity: |w| = {size:.2g}·scale, the closure "
                                          "equations hold only relative to that size"})
                o.at_infinity += 1
            elif y is not None:
                removed.append({"w9": [float(sols[k].w[8].real), float(sols[k].w[8].imag)],
                                "reason": y})
                tally["closure_failed"] += 1
        mults = [1] * len(keep)
        # the points at infinity found here are among sols and now in o.at_infinity too
        rest = o.multiplicity - len(sols) - o.at_infinity + why.count(AT_INFINITY)
        if rest > 0 and keep:
            # the singular solutions share what is left, the worst-conditioned first
            conds = [_condition(circ, alpha, ts[k]) for k in keep]
            singular = [j for j in np.argsort(conds)[::-1] if not conds[j] <= SINGULAR_COND]
            for n in range(rest if singular else 0):
                mults[singular[n % len(singular)]] += 1
            rest = 0 if singular else rest
        for m, k in zip(mults, keep, strict=True):
            s = sols[k]
            raw.append(RawSolution(s.w, m, {
                "t": [[float(x.real), float(x.imag)] for x in ts[k]],
                "polish": f"none: arb balls at {s.prec} bits", "certified_real": s.real,
                "enclosure_radius": s.radius,
                "root": [o.value.real, o.value.imag]}))
            tally["found"] += m
            tally["certified_real"] += int(s.real)
            if not s.real and not o.real and np.max(np.abs(s.w.imag)) <= REAL_TOL * scale:
                tally["below_real_tol"] += 1
        tally["at_infinity"] += o.at_infinity
        tally["not_recovered"] += max(rest, 0)
        if o.at_infinity or rest > 0:
            removed.append({"root": [o.value.real, o.value.imag],
                            "multiplicity": o.multiplicity, "found": len(keep),
                            "at_infinity": o.at_infinity, "reason": o.reason})
    return raw, removed, tally


class _CaseSystem:
    """The case's exact system (rrs3bench.model.exact), built on first need. A point too large
    for double precision to judge (it satisfies the closure equations only relative to its size)
    is a solution when Newton and Krawczyk on the case's own system certify a root from it — a
    genuine large solution (nearpar6: |w| up to 1e6·scale) — and at infinity otherwise (equal
    axes: the rounding of the limb frames in the rational data brings the case's points at
    infinity in to |w| ~ 1e8·scale)."""

    def __init__(self, mech, centre: np.ndarray, scale: float) -> None:
        self.mech, self.centre = mech, np.asarray(centre, dtype=float)
        self.length = 2.0 ** round(math.log2(scale))
        self._isys = None

    def vouch(self, s) -> bool:
        """Whether a certified root of the case lies at the lifted solution s; if so s.w becomes
        that root (and s.real its certified realness)."""
        from rrs3bench.check.certify import IntervalSystem, certify_start
        from rrs3bench.model.exact import mechanism_exact

        if self._isys is None:
            self._isys = IntervalSystem(mechanism_exact(self.mech, self.centre, self.length))
        off = np.tile(self.centre, 3)
        root = certify_start(self._isys, (np.asarray(s.w) - off) / self.length)
        if root is None:
            return False
        w = off + self.length * root.x
        size = float(np.max(np.abs(np.asarray(s.w) - off)))
        # the rational data's root moves with the rounding of the frames (nearpar6: 2e-5·|w|
        # at |w| = 1.4e6·scale); a root farther than that is another point's
        if float(np.max(np.abs(w - np.asarray(s.w)))) > 1e-3 * size:
            return False
        s.w = w.real.astype(complex) if root.real else w
        s.real = bool(root.real)
        return True


def tally_notes(tally: dict, deg: int, sturm: int) -> list[str]:
    """Sentences for the run's message: fewer solutions than deg P promises, and why; real
    solutions that do not match the Sturm count, and why."""
    notes = []
    if tally["found"] < deg:
        parts = []
        if tally["at_infinity"]:
            parts.append(f"{tally['at_infinity']} at infinity")
        if tally["not_recovered"]:
            parts.append(f"{tally['not_recovered']} not recovered (see removed)")
        if tally["closure_failed"]:
            parts.append(f"{tally['closure_failed']} failed the closure equations")
        notes.append(f"{tally['found']} finite solutions (with multiplicity) of deg P = {deg}"
                     + (": " + ", ".join(parts) if parts else ""))
    if tally["certified_real"] != sturm:
        notes.append(f"{tally['certified_real']} certified real solutions for a Sturm count of "
                     f"{sturm} (a real root of P that is multiple, at infinity or not recovered "
                     f"has no certified real solution)")
    if tally["below_real_tol"]:
        notes.append(f"{tally['below_real_tol']} certified non-real solution(s) have |Im w| "
                     f"below {REAL_TOL:g}·scale (the real-tolerance would call them real)")
    return notes
