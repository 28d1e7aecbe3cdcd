"""`sylvester`: the 3-RRS FKP by Sylvester dialytic elimination to one univariate polynomial of
degree 16, exactly (python-flint, or SymPy as the reference), with certified root isolation,
a Sturm count, back-substitution in ball arithmetic and a check of all nine closure equations;
and a floating-point fast path (fast.py) that falls back to the exact one where it cannot vouch.

Modules: halfangle (exact platform equations), resultant (eliminations), roots (isolation,
Sturm), balls (the exact back-substitution in arb ball arithmetic), backsub (the side matrices
in float), polish (Newton in the angles, float path), closure (the nine closure equations in
numpy), exact (the exact pipeline and its account of every root), fast (the float pipeline),
batched (the float pipeline over a campaign chunk; its Newton polish compiled: polish_kernel).
The case's SymPy system is not used: the backend works from the mechanism's numbers.
"""

from __future__ import annotations

import importlib.util
from typing import Any

from rrs3bench.mechanisms import KINDS
from rrs3bench.solve.solver import Option, SolveOutput, Solver

ORDERS = ("t1", "t2", "t3")


class SylvesterSolver(Solver):
    name = "sylvester"
    summary = ("Sylvester dialytic elimination to a degree-16 polynomial, exact (flint/SymPy), "
               "certified roots, back-substitution")
    kinds = tuple(KINDS)        # every mechanism kind, no generic system
    options = {
        "method": Option("exact", "exact (rational elimination, certified roots) or float "
                                  "(floating-point fast path, exact fallback)", ("exact", "float")),
        "backend": Option("flint", "exact resultants with python-flint or SymPy (reference)",
                          ("flint", "sympy")),
        "order": Option("t1", "the variable P is in (t3 then t2 eliminated for t1; cyclically "
                              "for the others)", ORDERS),
    }

    def availability(self) -> str | None:
        if importlib.util.find_spec("flint") is None:
            return "python-flint is not installed: pip install python-flint==0.9.0"
        if importlib.util.find_spec("mpmath") is None:
            return "mpmath is not installed (it comes with SymPy): pip install sympy"
        return None

    def version(self) -> str | None:
        # from the installed distributions: importing SymPy to ask would cost ~0.3 s at the
        # start of every campaign run
        from importlib.metadata import PackageNotFoundError, version

        try:
            return f"python-flint {version('python-flint')}, sympy {version('sympy')}"
        except PackageNotFoundError:
            return None

    @classmethod
    def batch_applies(cls, options: dict[str, Any], in_process: bool) -> bool:
        """The float method runs a campaign chunk at once (batched.py), in the Dask worker
        whatever `in_process` says; the exact one case by case."""
        return options.get("method", "exact") == "float"

    def warm_up(self) -> None:
        """Both paths solve the default case once (rrs3bench.solve.warm_instance): flint's and
        SymPy's first calls and the polish kernel are the worker's start-up, not a time_s."""
        from rrs3bench.solve.warm_instance import warm_instance

        system, case = warm_instance()
        for method in ("float", "exact"):
            SylvesterSolver.solve(self, system, case, {"method": method}, 1)

    def warm_up_batch(self) -> None:
        from .batched import warm_up

        warm_up()

    def solve_batch(self, problems, options: dict[str, Any], seed: int,
                    timeout: float) -> list:
        """The float path over the batch, each FKP it declines by the exact path
        (batched.solve_batch)."""
        from .batched import solve_batch

        return solve_batch(problems, ORDERS.index(options.get("order", "t1")),
                           options.get("backend", "flint"), seed, timeout)

    def solve(self, system, case, options: dict[str, Any], seed: int) -> SolveOutput:
        from .exact import solve_exact

        var = ORDERS.index(options.get("order", "t1"))
        backend = options.get("backend", "flint")
        if options.get("method", "exact") == "float":
            from .fast import solve_fast

            out, why = solve_fast(system, case, var, seed)
            if out is not None:
                return out
            exact = solve_exact(system, case, var, backend, seed)
            exact.info["method"] = "float, fell back to exact"
            exact.info["fallback_reason"] = why
            exact.message = "; ".join(x for x in (f"fast path fell back to exact: {why}",
                                                  exact.message) if x)
            return exact
        return solve_exact(system, case, var, backend, seed)
