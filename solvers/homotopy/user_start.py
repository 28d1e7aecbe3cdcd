"""The homotopy from the case's own start system (`[start]`, rrs3bench.model.startsystem): the
straight-line homotopy γ(1 − t)G + tF from the given solutions of G to the case's system F,
as HomotopyContinuation.jl's `solve(G, F, start_solutions)`.

It is the second stage of the polyhedral start (polyhedral_homotopy.track_to_target) with G
the user's system instead of a random one: each equation homogenised by the larger of its
degrees in G and F, one random affine chart, the compiled term kernels, run_paths' tracker
and Cauchy endgame, failed paths again with careful steps and another γ. One path per start
solution: the answer is complete when G is a generic member of a family that F belongs to
(e.g. the same supports with other coefficients) and the start solutions are all of G's.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass
class UserStart:
    """G as terms per equation (what polyhedral_homotopy.parameter_homotopy reads), and its
    solutions."""

    supports: list[np.ndarray]
    coefficients: list[np.ndarray]
    roots: np.ndarray


def user_start(start: dict[str, Any], variables: tuple[str, ...], file: str) -> UserStart:
    """The case's `start` block as G's terms and the start points (P, n)."""
    import sympy as sp

    from rrs3bench.model.equations import parse_equations

    syms, exprs = parse_equations(variables, start["equations"], file, table_name="start")
    supports, coefficients = [], []
    for e in exprs:
        p = sp.Poly(e, *syms)
        supports.append(np.array(p.monoms(), dtype=np.int64).reshape(-1, len(syms)))
        coefficients.append(np.array([complex(c) for c in p.coeffs()]))
    roots = np.array([[complex(re, im) for re, im in s] for s in start["solutions"]],
                     dtype=complex).reshape(-1, len(syms))
    return UserStart(supports, coefficients, roots)


def solve_user(system, case, rng: np.random.Generator, opts, radius: float, seed: int,
               compiled: bool = True):
    """Track one path from each start solution of the case's start system to its system;
    the solver's SolveOutput."""
    from rrs3bench.solve.solver import SolveOutput

    from .path_result import path_stats, raw_solutions
    from .polyhedral_homotopy import track_to_target

    st = user_start(case.start, tuple(system.variables), case.file)
    res, x0, gamma, retracked = track_to_target(system.polys, st, rng, opts, radius, compiled)
    sols, stats = raw_solutions(res), path_stats(res)
    source = case.start.get("source") or "the case's [start]"
    info = {"start": "user", "seed": int(seed), "gamma": [gamma.real, gamma.imag],
            "start_system": source, "start_solutions": int(len(x0)),
            "retracked": retracked, "total_degree": int(system.total_degree),
            "coordinates": "projective, each equation homogenised by its larger degree in "
                           "G and F, random affine chart",
            **res.summary()}
    msg = f"start user: {len(x0)} paths from the case's start system ({source})"
    if retracked:
        msg += f"; {retracked} paths tracked again (careful steps, another gamma)"
    return SolveOutput(sols, stats, seed=int(seed), info=info, message=msg)
