"""Bertini 2 (PyPI `bertini` 2.0.0) as a backend: its zero-dimensional total-degree algorithms.

The system goes over as Bertini text written from SymPy (rrs3bench.model.formats), checked after
parsing (parsing.py); the projective endpoints are dehomogenised and classified (endpoints.py).
Bertini 2 cannot be seeded from Python (bertini._pybertini.seed changes nothing; repeated solves
in one process differ, fresh processes agree): every solve runs in a fresh worker, and the run
records seed null. The core computes residual and condition (the solution metadata cannot be
converted to Python objects).
"""

from __future__ import annotations

import importlib.util
from importlib.metadata import PackageNotFoundError
from importlib.metadata import version as dist_version
from typing import TYPE_CHECKING, Any

from rrs3bench.solve.solver import Option, PathStats, RawSolution, SolveOutput, Solver

if TYPE_CHECKING:
    from rrs3bench.model.problem import PolynomialSystem

INSTALL = "install it with `make setup` (extra [bertini]) or `pip install bertini==2.0.0`"
#: (precision, endgame) -> class of bertini.nag_algorithm
ALGORITHMS = {
    ("double", "cauchy"): "ZeroDimCauchyDoublePrecisionTotalDegree",
    ("adaptive", "cauchy"): "ZeroDimCauchyAdaptivePrecisionTotalDegree",
    ("double", "powerseries"): "ZeroDimPowerSeriesDoublePrecisionTotalDegree",
    ("adaptive", "powerseries"): "ZeroDimPowerSeriesAdaptivePrecisionTotalDegree",
}
SEED_NOTE = ("Bertini 2 cannot be seeded from Python: each solve ran in a fresh worker process "
             "(fresh processes give the same paths); the run's seed only picked the point at "
             "which the parsed system was checked against SymPy")


def unit_scaled(system: PolynomialSystem) -> PolynomialSystem:
    """The system in x = w/L (L = system.scale), equation k divided by L^deg_k: unit-sized
    coordinates and coefficients for Bertini's tracker."""
    import sympy as sp

    big_l = sp.Float(float(system.scale), 17)
    subs = {s: big_l * s for s in system.symbols}
    eqs = tuple(sp.expand(e.xreplace(subs) / big_l ** d)
                for e, d in zip(system.equations, system.degrees, strict=True))
    from rrs3bench.model.problem import PolynomialSystem

    return PolynomialSystem(system.name, system.symbols, eqs, 1.0, system.kind)


#: Bertini 2.0.0's Cauchy endgame stops with "trying to evaluate system, but number of input
#: variables (0) doesn't match ..." on some paths; the trigger is the path, not the text (it
#: parses and evaluates correctly): ["x^2 + y - 2", "y*z - 1", "x - z + 1"] stops, the same
#: equations in another order solve, and so does "x - 2*z + 1" for the last. Another order of
#: the equations changes the start system's pairing (the solutions are the same), so the solve
#: is retried with the equations rotated.
ENDGAME_BUG = "number of input variables (0)"


def set_final_tolerance(solver: Any, tol: float) -> float | None:
    """Set the endgame's final tolerance (Bertini 2.0.0's default 1e-11 limits its answers to
    about 11 significant digits); returns the value Bertini then reports, None if unsupported."""
    try:
        eg = solver.get_endgame()
        settings = eg.get_endgame_settings()
        settings.final_tolerance = tol
        eg.set_endgame_settings(settings)
        return float(eg.get_endgame_settings().final_tolerance)
    except (AttributeError, RuntimeError, TypeError):
        return None


def rotated(system: PolynomialSystem, turn: int) -> PolynomialSystem:
    """The same system with its equations rotated left by `turn` places."""
    eqs = system.equations[turn:] + system.equations[:turn]
    from rrs3bench.model.problem import PolynomialSystem

    return PolynomialSystem(system.name, system.symbols, eqs, system.scale, system.kind)


class BertiniSolver(Solver):
    name = "bertini"
    summary = "Bertini 2 zero-dimensional total-degree homotopy (Python bindings)"
    #: opt-in (`--solver bertini`): 5-7 s on a mechanism and minutes on T3, where the other
    #: solvers answer in a second or less
    default = False
    fresh_worker_per_solve = True
    options = {
        "precision": Option("double", "double or adaptive precision path tracking",
                            ("double", "adaptive")),
        "endgame": Option("cauchy", "endgame: cauchy or powerseries", ("cauchy", "powerseries")),
        "rotations": Option(2, "retries with the equations rotated when Bertini 2.0.0's endgame "
                               "stops with 'number of input variables (0)' (each a full solve)"),
        "final_tol": Option(1e-14, "the endgame's final tolerance (Bertini 2.0.0's own default "
                                   "is 1e-11, which limits agreement to ~11 digits)"),
        "infinity_tol": Option(1e-4, "an endpoint with 1/sqrt(1+|x/L|^2) below this is at "
                                     "infinity (L: the case's length scale)"),
        "residual_tol": Option(1e-8, "a finite endpoint whose normalised residual exceeds this "
                                     "is a failed path"),
        "rescale": Option(True, "solve in x = w/L with each equation divided by L^degree "
                                "(L: the case's length scale); at L = 85 (T3) Bertini 2.0.0 "
                                "otherwise stops with 'number of input variables (0)'"),
    }

    def availability(self) -> str | None:
        if importlib.util.find_spec("bertini") is None:
            return f"the Python package bertini (Bertini 2) is not installed; {INSTALL}"
        return None

    def version(self) -> str | None:
        try:
            return dist_version("bertini")
        except PackageNotFoundError:
            return None

    def solve(self, system, case, options, seed) -> SolveOutput:
        import bertini

        from .capture import captured_fds
        from .endpoints import classify
        from .parsing import parse_checked, system_text

        algo = ALGORITHMS[(options["precision"], options["endgame"])]
        scale = float(system.scale) if options["rescale"] else 1.0
        target = unit_scaled(system) if scale != 1.0 else system
        tries = min(target.n, 1 + int(options["rotations"]))
        for turn in range(tries):       # see ENDGAME_BUG: rotate the equations and retry
            order = rotated(target, turn)
            text, mapping = system_text(order)
            parsed, check = parse_checked(text, order, seed)
            solver = getattr(bertini.nag_algorithm, algo)(parsed)
            final_tol = set_final_tolerance(solver, float(options["final_tol"]))
            try:
                with captured_fds() as out:
                    solver.solve()
                    points = list(solver.solutions())
                break
            except RuntimeError as exc:
                if ENDGAME_BUG not in str(exc) or turn == tries - 1:
                    raise
        ends = classify(points, target, float(options["infinity_tol"]),
                        float(options["residual_tol"]))
        raw = [RawSolution(e.x * scale, 1, {"bertini_path": e.index, "bertini_eta": e.eta})
               for e in ends if e.kind == "finite"]
        count = {k: sum(e.kind == k for e in ends) for k in ("finite", "infinity", "failed")}
        removed = [{"index": e.index, "reason": "path failed: endpoint neither at infinity nor "
                    f"a solution (normalised residual {e.eta:.2g})" if e.eta is not None
                    else "path failed: non-finite endpoint"}
                   for e in ends if e.kind == "failed"]
        info: dict[str, Any] = {
            "algorithm": algo, "equations_rotated_by": turn, "final_tolerance": final_tol,
            "total_degree": system.total_degree, "rescaled_by": scale, **check,
            "renamed": {k: v for k, v in mapping.items() if k != v},
            "solver_output": out.text.strip()[-300:] or None,
        }
        notes = []
        if turn:
            notes.append(f"equations rotated by {turn} (Bertini 2.0.0's endgame stopped with "
                         f"'{ENDGAME_BUG}' in the given order)")
        if len(points) != system.total_degree:
            notes.append(f"Bertini returned {len(points)} endpoints for total degree "
                         f"{system.total_degree}")
        msg = "; ".join(notes) or None
        paths = PathStats(tracked=len(points), success=count["finite"],
                          at_infinity=count["infinity"], failed=count["failed"])
        return SolveOutput(raw, paths, seed=None, seed_note=SEED_NOTE, info=info,
                           removed=removed, message=msg)
