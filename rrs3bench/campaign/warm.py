"""The kernels every campaign worker needs, loaded once: numba's machine code of the
certificates and of the per-solution measures, and every registered solver's batch path
(Solver.warm_up_batch: sylvester's batched Newton polish, the homotopy's sweep), compiled on
first use and cached on disk by numba, in __pycache__.

Imported by the campaign forkserver (forkserver.py), so that the workers fork with them loaded;
there it never raises (a failure only means the workers load them themselves). `make setup`
runs it (through rrs3bench.solve.compile_kernels) so that the first campaign — and the test
suite — does not spend its first seconds compiling (about 15 s for the certificates)."""

from __future__ import annotations


def warm() -> None:
    import numpy as np

    from ..check.batch_certify import certify
    from ..model.batched import Geometry, measure
    from . import kernel  # noqa: F401

    z = np.zeros((1, 3, 3))
    g = Geometry(z, z, z, np.ones((1, 3)), np.ones((1, 3)), np.ones(1))
    certify(g, np.ones((1, 9), dtype=complex))
    # measure's kernel (its real and complex paths compile together)
    measure(g.take([0, 0]), np.array([[1j] * 9, [1.0] * 9]))
    # every registered solver's batch path (Solver.warm_up_batch: sylvester's Newton polish,
    # the homotopy's sweep)
    from ..solve.registry import entries
    from ..solve.solver import Solver

    for e in entries().values():
        if e.cls is not None and e.cls.solve_batch is not Solver.solve_batch:
            e.cls().warm_up_batch()


if __name__ == "__main__":
    import time

    t0 = time.perf_counter()
    warm()
    print(f"setup: numba kernels compiled or loaded from their cache "
          f"({time.perf_counter() - t0:.1f} s)")
else:
    try:
        warm()
    except Exception:       # noqa: BLE001 - see the module docstring
        pass
