"""Misbehaving solvers for the isolation tests: they register, but never join the default set."""

from __future__ import annotations

import os
import time

from rrs3bench.solve.solver import SolveOutput, Solver


class HangSolver(Solver):
    name = "test-hang"
    summary = "test only: never returns"
    default = False
    test_only = True

    def solve(self, system, case, options, seed) -> SolveOutput:
        while True:
            time.sleep(3600)


class RaiseSolver(Solver):
    name = "test-raise"
    summary = "test only: raises an exception"
    default = False
    test_only = True

    def solve(self, system, case, options, seed) -> SolveOutput:
        raise RuntimeError("test-raise was asked to fail")


class AbortSolver(Solver):
    name = "test-abort"
    summary = "test only: aborts its process, as a C library may"
    default = False
    test_only = True

    def solve(self, system, case, options, seed) -> SolveOutput:
        os.abort()


class MissingDependencySolver(Solver):
    """Stands for a backend whose library is not installed (the module name does not exist)."""

    name = "test-missing"
    summary = "test only: its dependency is never installed"
    default = False
    test_only = True

    def availability(self) -> str | None:
        import importlib.util

        if importlib.util.find_spec("rrs3bench_no_such_backend") is None:
            return "rrs3bench_no_such_backend is not installed; pip install rrs3bench-no-such"
        return None

    def solve(self, system, case, options, seed) -> SolveOutput:
        raise AssertionError("never called: the solver is unavailable")
