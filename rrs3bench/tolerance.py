"""Tolerances that the core and the backends share, in a module that imports nothing (so that a
backend's fast path does not pull in SymPy through rrs3bench.finalize)."""

#: A solution is real when every imaginary part is below REAL_TOL · scale.
REAL_TOL = 1e-8
