"""Imported by the campaign forkserver (forkserver.py): the kernels every worker needs, loaded
once before the workers fork from it — the batched and continuation modes, and numba's cached
machine code of the certificates and of the homotopy's sweep. Never raises: a failure here
only means the workers load these themselves, as they would without it."""

from __future__ import annotations


def _warm() -> None:
    import numpy as np

    from . import kernel  # noqa: F401
    from .closure import Geometry
    from .krawczyk import certify

    z = np.zeros((1, 3, 3))
    certify(Geometry(z, z, z, np.ones((1, 3)), np.ones((1, 3)), np.ones(1)),
            np.ones((1, 9), dtype=complex))
    import solvers.sylvester.batched  # noqa: F401
    from solvers.homotopy.sweep import warm_up

    warm_up()


try:
    _warm()
except Exception:       # noqa: BLE001 - see the module docstring
    pass
