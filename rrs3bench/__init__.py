"""rrs3bench: cross-validate polynomial-system solvers on the 3-RRS forward kinematic problem."""

__version__ = "0.1.0"
