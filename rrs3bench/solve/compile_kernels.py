"""What `make setup` compiles: every numba kernel a first solve or a first campaign needs, so
that neither spends its first seconds compiling (numba caches the machine code on disk, in
__pycache__). Run as `python -m rrs3bench.solve.compile_kernels`.

- the campaign's kernels (rrs3bench.campaign.warm: certificates, measures, batch paths);
- the mixed-cell search (the polyhedral start and the verdict's stable mixed volume, ~16 s),
  fully mixed and semi-mixed (repeated supports: tree search, and pivots for one support);
- the homotopy's warm_up: its mechanism tracking, and its generic tracking at the default and
  polyhedral starts (~8 s and ~5 s) on a small system of two circles.
"""

from __future__ import annotations

import time


def compile_kernels() -> None:
    import numpy as np

    from ..campaign.warm import warm
    from ..model.mixedvolume import stable_mixed_volume

    warm()
    stable_mixed_volume([np.array([[0, 0], [1, 0], [0, 1], [1, 1]]),
                         np.array([[0, 0], [2, 0], [0, 1]])])
    square = np.array([[0, 0], [1, 0], [0, 1], [1, 1], [2, 1]])
    stable_mixed_volume([square, square])                  # one support twice: pivots
    cube = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [1, 1, 1]])
    stable_mixed_volume([cube, cube, np.array([[1, 0, 0], [0, 2, 0], [0, 0, 1]])])   # a group
    from .registry import get

    get("homotopy").cls().warm_up()      # mechanism tracking, then two circles at both starts

if __name__ == "__main__":
    t0 = time.perf_counter()
    compile_kernels()
    print(f"setup: numba kernels compiled or loaded from their cache "
          f"({time.perf_counter() - t0:.1f} s)")
