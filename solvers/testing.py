"""Solvers for the tests: misbehaving ones for the isolation tests, and a toy with a batch path
(test-batch, tests/test_solve_batch.py). They are no entry points: the registry adds them when
RRS3BENCH_TEST_SOLVERS is set (tests/conftest.py), and they never join the default set."""

from __future__ import annotations

import os
import time

from rrs3bench.solve.solver import BatchRun, Option, SolveOutput, Solver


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


class BatchToySolver(Solver):
    """The least a solver needs for a fast campaign path (docs/solvers.md § A fast campaign
    path): `solve_batch` answers a whole chunk in one call. A toy: its one candidate per FKP is
    the mechanism's base points A_1, A_2, A_3 (no solution; it lets a test follow candidates
    from solve_batch into the store). Case by case (`solve`, or batch=false) it finds none."""

    name = "test-batch"
    summary = "test only: a toy batch path (its candidate: the base points)"
    default = False
    test_only = True
    options = {"batch": Option(True, "in a campaign, solve each chunk by solve_batch")}

    @classmethod
    def batch_applies(cls, options, in_process) -> bool:
        return bool(options.get("batch", True))

    def solve(self, system, case, options, seed) -> SolveOutput:
        return SolveOutput([], seed=seed, message="case by case")

    def solve_batch(self, problems, options, seed, timeout) -> list[BatchRun]:
        a = problems.arrays.a.reshape(len(problems), 1, 9).astype(complex)
        return [BatchRun("ok", a[k], f"a batch of {len(problems)}, seed {seed}")
                for k in range(len(problems))]
