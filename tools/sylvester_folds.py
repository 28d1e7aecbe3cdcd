"""Scan random geometries for folds of q1 (where two real solutions merge), bisect each to one
ulp with the exact eliminant's Sturm count, and run both sylvester paths just either side (and
1e-13, 1e-12, 1e-11 rad away) for seeds 1-3: each run must return 16 solutions with certified
real solutions equal to the Sturm count, and the float path, where it does not fall back, the
same real count. Prints every disagreement and a summary.

    .venv/bin/python tools/sylvester_folds.py [N_CASES] [SEED]     (defaults: 40, 5; every 4th)
"""

from __future__ import annotations

import sys

import numpy as np

from rrs3bench.model.case import mechanism_case
from rrs3bench.model.randomcase import random_cases
from solvers.sylvester.exact import solve_exact
from solvers.sylvester.fast import solve_fast
from solvers.sylvester.halfangle import draw_shifts, half_angle_system
from solvers.sylvester.resultant import eliminate
from solvers.sylvester.roots import isolate


def at(case, q1: float):
    q = case.mechanism.q_rad.copy()
    q[0] = q1
    return mechanism_case(case.mechanism.with_inputs(q), f"{case.name}-q1", "near a fold")


def sturm(case) -> int:
    h = half_angle_system(case.mechanism, draw_shifts(np.random.default_rng(1)))
    return isolate(eliminate(h.coeffs)).sturm


def bisect(case, lo: float, hi: float) -> tuple[float, float]:
    n_lo = sturm(at(case, lo))
    while np.nextafter(lo, hi) != hi:
        mid = 0.5 * (lo + hi)
        if mid in (lo, hi):
            break
        if sturm(at(case, mid)) == n_lo:
            lo = mid
        else:
            hi = mid
    return lo, hi


def check(case, seed: int) -> str | None:
    out = solve_exact(None, case, 0, "flint", seed)
    info = out.info
    if info["solutions_returned"] != 16 or info["certified_real"] != info["sturm_count"]:
        return (f"exact: {info['solutions_returned']} solutions, {info['certified_real']} "
                f"certified real, Sturm {info['sturm_count']}: {out.message}")
    fast, _why = solve_fast(None, case, 0, seed)
    if fast is not None and (len(fast.solutions) != 16
                             or fast.info["real_returned"] != info["sturm_count"]):
        return f"float: {len(fast.solutions)} solutions, {fast.info['real_returned']} real"
    return None


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 40
    seed = int(sys.argv[2]) if len(sys.argv) > 2 else 5
    folds = runs = bad = 0
    for case in random_cases(n, seed=seed)[::4]:
        grid = case.mechanism.q_rad[0] + np.linspace(0, 2 * np.pi, 25)
        counts = [sturm(at(case, q)) for q in grid]
        for k in [i for i in range(24) if counts[i] != counts[i + 1]][:2]:
            lo, hi = bisect(case, grid[k], grid[k + 1])
            folds += 1
            for d in (0.0, 1e-13, 1e-12, 1e-11):
                for q1 in (lo - d, hi + d):
                    for s in (1, 2, 3):
                        runs += 1
                        why = check(at(case, q1), s)
                        if why:
                            bad += 1
                            print(f"{case.name} q1 = {q1!r} seed {s}: {why}")
    print(f"{folds} folds, {runs} inputs x seeds, {bad} wrong")


if __name__ == "__main__":
    main()
