"""`rrs3bench bench`'s sweep for homotopy: each mechanism solved once, then moved K times by a
small step on every input with the parameter homotopy (parameter.ParameterHomotopy), in this
process; time per move (one FKP) and whether it kept 16 distinct solutions."""

from __future__ import annotations

import statistics
import time

from rrs3bench.mechanisms.base import GENERIC_SOLUTIONS

from .generic import distinct, generic_instance
from .parameter import ParameterHomotopy


def _stats(times: list[float]) -> tuple[float, float]:
    return (statistics.median(times), max(times)) if times else (float("nan"), float("nan"))


def sweep_report(mechanisms: list, steps: int, step: float, seed: int) -> list[str]:
    generic_instance()      # solved once per process (not part of any per-FKP time)
    times: list[float] = []
    first: list[float] = []
    kept = total = 0
    for k, mech in enumerate(mechanisms):
        t0 = time.perf_counter()
        ph = ParameterHomotopy(mech, seed=seed + k)
        first.append(time.perf_counter() - t0)
        for j in range(1, steps + 1):
            t0 = time.perf_counter()
            w = ph.move_to(mech.with_inputs(mech.inputs + j * step))
            times.append(time.perf_counter() - t0)
            total += 1
            kept += len(w) == GENERIC_SOLUTIONS and distinct(w)
    med, worst = _stats(times)
    fmed, fworst = _stats(first)
    return [f"parameter homotopy (in process): {len(mechanisms)} cases x {steps} steps of "
            f"{step} rad on each q_i",
            f"  per FKP between neighbouring inputs: median {1e3 * med:.2f} ms, worst "
            f"{1e3 * worst:.2f} ms; 16 distinct solutions in {kept} of {total} moves",
            f"  first solve of each case from the generic instance: median {1e3 * fmed:.2f} "
            f"ms, worst {1e3 * fworst:.2f} ms"]
