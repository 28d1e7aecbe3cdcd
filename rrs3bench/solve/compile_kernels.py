"""What `make setup` compiles: every numba kernel a first solve or a first campaign needs, so
that neither spends its first seconds compiling (numba caches the machine code on disk, in
__pycache__). Run as `python -m rrs3bench.solve.compile_kernels`.

- the campaign's kernels (rrs3bench.campaign.warm: certificates, measures, batch paths);
- the mixed-cell search (the polyhedral start and the verdict's stable mixed volume, ~16 s);
- the homotopy's generic tracking at its default and polyhedral starts (~8 s and ~5 s), on a
  small system of two circles.
"""

from __future__ import annotations

import time


def compile_kernels() -> None:
    import numpy as np

    from ..campaign.warm import warm
    from ..model.case import case_from_data
    from ..model.mixedvolume import stable_mixed_volume
    from ..model.problem import build_system

    warm()
    stable_mixed_volume([np.array([[0, 0], [1, 0], [0, 1], [1, 1]]),
                         np.array([[0, 0], [2, 0], [0, 1]])])
    from .registry import get

    case = case_from_data({"name": "two-circles", "system": {
        "variables": ["x", "y"], "equations": ["x^2 + y^2 - 4", "x^2 - 2*x + y^2 - 1"]}},
        "compile_kernels")
    system = build_system(case)
    for start in ("default", "polyhedral"):
        get("homotopy").cls().solve(system, case, {"start": start}, 1)


if __name__ == "__main__":
    t0 = time.perf_counter()
    compile_kernels()
    print(f"setup: numba kernels compiled or loaded from their cache "
          f"({time.perf_counter() - t0:.1f} s)")
