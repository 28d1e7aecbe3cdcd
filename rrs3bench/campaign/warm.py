"""The kernels every campaign worker needs, loaded once: the batched and continuation modes,
and numba's machine code of the certificates, of the per-solution measures, of sylvester's
batched Newton polish and of the homotopy's sweep (compiled on first use and cached on disk by
numba, in __pycache__).

Imported by the campaign forkserver (forkserver.py), so that the workers fork with them loaded;
there it never raises (a failure only means the workers load them themselves). `make setup`
runs it as `python -m rrs3bench.campaign.warm` so that the first campaign — and the test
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
    from solvers.homotopy.sweep import warm_up
    from solvers.sylvester.batched import warm_up as warm_up_batched

    warm_up_batched()
    warm_up()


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
