"""Bertini 2's time per FKP beside phcpy's, until `rrs3bench bench` includes it:
`.venv/bin/python tools/bertini_timing.py [N_RANDOM] [SEED]` solves default, T2 and N_RANDOM
seeded random geometries (rrs3bench.model.randomcase) with both, and prints per-case time_s
(the solve in the worker), counts, and the medians."""

from __future__ import annotations

import statistics
import sys

from rrs3bench.model.case import load_case
from rrs3bench.model.randomcase import random_cases
from rrs3bench.solve.runner import SolverSpec, solve_cases


def main(n_random: int = 6, seed: int = 2026) -> None:
    cases = [load_case("default"), load_case("t2")] + random_cases(n_random, seed=seed)
    specs = [SolverSpec("bertini", "bertini"), SolverSpec("phcpy", "phcpy")]
    results = solve_cases(cases, specs, seed=1)
    times: dict[str, list[float]] = {s.label: [] for s in specs}
    print(f"{'case':28s} {'solver':8s} {'status':8s} {'sols':>4s} {'time_s':>7s}  paths")
    for res in results:
        for run in res.runs:
            if run.status == "ok":
                times[run.label].append(run.time_s)
            t = f"{run.time_s:7.2f}" if run.time_s is not None else "      -"
            print(f"{res.case['name'][:28]:28s} {run.label:8s} {run.status:8s} "
                  f"{len(run.solutions):4d} {t}  {run.paths}")
    for label, ts in times.items():
        if ts:
            print(f"median time_s {label}: {statistics.median(ts):.2f} s over {len(ts)} cases "
                  f"(min {min(ts):.2f}, max {max(ts):.2f})")


if __name__ == "__main__":
    main(*(int(a) for a in sys.argv[1:3]))
