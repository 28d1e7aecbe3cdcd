"""Median solve time (the run's time_s: the solve in the worker, without process start or the
core's SymPy set-up) of the sylvester backend per FKP, exact and float paths, on seeded random
geometries batched through one worker each; and whether both give the same solution sets.

    .venv/bin/python tools/sylvester_timing.py [N] [SEED]     (defaults: 50 cases, seed 2026)
    .venv/bin/python tools/sylvester_timing.py --cpu [N] [SEED]

With --cpu: in this process, the CPU time (time.process_time) of the backend's solve alone, less
sensitive to other jobs on a shared machine than the wall-clock time_s of a worker.
A stop-gap until `rrs3bench bench` exists.
"""

from __future__ import annotations

import statistics
import sys

import numpy as np

from rrs3bench.model.randomcase import random_cases
from rrs3bench.solve.runner import SolverSpec, solve_cases


def same(a, b, tol: float) -> bool:
    if len(a) != len(b):
        return False
    left = list(b)
    for x in a:
        d = [float(np.max(np.abs(x - y))) for y in left]
        if min(d) > tol:
            return False
        left.pop(int(np.argmin(d)))
    return True


def cpu_times(cases) -> None:
    """Median and p90 CPU time of SylvesterSolver.solve per case, exact and float."""
    import time

    from solvers.sylvester import SylvesterSolver

    solver = SylvesterSolver()
    for method in ("exact", "float"):
        ts = []
        for case in cases:
            t = time.process_time()
            solver.solve(None, case, {"method": method}, 1)
            ts.append(time.process_time() - t)
        ts.sort()
        print(f"{method}: median CPU {statistics.median(ts) * 1e3:.2f} ms, "
              f"p90 {ts[int(0.9 * (len(ts) - 1))] * 1e3:.2f} ms over {len(ts)} cases")


def main() -> None:
    args = [a for a in sys.argv[1:] if a != "--cpu"]
    n = int(args[0]) if args else 50
    seed = int(args[1]) if len(args) > 1 else 2026
    cases = random_cases(n, seed=seed)
    if "--cpu" in sys.argv:
        cpu_times(cases)
        return
    specs = [SolverSpec("exact", "sylvester", {"method": "exact"}),
             SolverSpec("float", "sylvester", {"method": "float"})]
    res = solve_cases(cases, specs, seed=1)
    for label in ("exact", "float"):
        runs = [r.run(label) for r in res]
        ts = sorted(r.time_s for r in runs if r.status == "ok")
        fell = sum(1 for r in runs if str(r.info.get("method", "")).startswith("float, fell"))
        print(f"{label}: median {statistics.median(ts) * 1e3:.2f} ms, "
              f"p90 {ts[int(0.9 * (len(ts) - 1))] * 1e3:.2f} ms, max {ts[-1] * 1e3:.2f} ms "
              f"over {len(ts)}/{n} ok runs" + (f"; {fell} fell back to exact" if fell else ""))
    agree = sum(1 for c, r in zip(cases, res, strict=True)
                if same([s.w for s in r.run("exact").solutions],
                        [s.w for s in r.run("float").solutions], 1e-6 * c.scale))
    print(f"exact and float give the same solution set on {agree}/{n} cases")


if __name__ == "__main__":
    main()
