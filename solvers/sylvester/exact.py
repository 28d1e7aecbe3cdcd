"""The exact path: rational data, shifted half-angle equations, Sylvester eliminations to P,
certified roots, back-substitution, the nine-equation check. Returns a SolveOutput."""

from __future__ import annotations

import time
from typing import Any

import numpy as np

from rrs3bench.solver import RawSolution, SolveOutput

from .backsub import back_substitute, check_closure
from .halfangle import draw_shifts, half_angle_system
from .polish import Circles
from .resultant import NAMES, eliminate
from .roots import clusters, isolate

FULL_DEGREE = 16
MAX_DRAWS = 5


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
    groups = clusters(rep.roots)
    circ = circles_of(h, case.scale)
    bs = back_substitute(h.float_coeffs(), h.alpha, var, groups, circ)
    kept, failed = check_closure(mech, bs.solutions)
    t3 = time.perf_counter()
    total = sum(s.multiplicity for s in kept)
    if total < deg:
        notes.append(f"{total} solutions (with multiplicity) for deg P = {deg}")
    raw = [RawSolution(s.w, s.multiplicity,
                       {"t": [[float(np.tan((th - al) / 2).real), float(np.tan((th - al) / 2).imag)]
                              for th, al in zip(s.theta, h.alpha, strict=True)],
                        "polish": s.precision})
           for s in kept]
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
        "clusters": [len(g) for g in groups if len(g) > 1],
        "candidates": bs.candidates, "pairs_failing_third_equation": bs.pairs_failing,
        "mp_polished": bs.mp_polished,
        "time_elimination_s": t1 - t0, "time_isolation_s": t2 - t1, "time_backsub_s": t3 - t2,
    }
    return SolveOutput(raw, None, seed=int(seed), info=info, removed=bs.removed + failed,
                       message="; ".join(notes) or None)
