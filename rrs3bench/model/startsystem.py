"""A case's own start system for the homotopy (`[start]` of a generic case), as
HomotopyContinuation.jl's `solve(G, F, start_solutions)`: a system G in the case's variables
and solutions of G, from which the straight-line homotopy γ(1 − t)G + tF tracks one path each
to the case's system F.

In a case file:

    [start]
    system = "g.phc"         # a PHCpack file with G (and its solutions, if listed), or
    equations = ["..."]      # G inline, in the case syntax
    solutions = "s.phc"      # optional: a PHCpack file with G's solutions, or inline
                             # [[[re, im], ...], ...] (one pair per variable, case order)
    source = "..."           # optional: where G comes from

File names are relative to the case file's folder. The canonical form (a result file's
`case.data.start`) holds G's equations (exact, case syntax) and the solutions inline, and
`source`: it is read again without the files. Every problem is an InputError naming the case
file and the `start.*` field: a missing or unreadable file (the PHCpack reader's line and
reason in the message), G's variables not the case's, no solutions, a solution with the wrong
number of coordinates, or a listed point that is not a solution of G (relative residual
above RESIDUAL_BAD).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..tolerance import RESIDUAL_BAD
from .validate import Validator, typename

START_KEYS = ("system", "equations", "solutions", "source")


def _folder(case_file: str) -> Path:
    """Where a case's relative start files are: its file's folder (the current folder for a
    case built in code, `<name>`)."""
    if case_file.startswith("<"):
        return Path(".")
    return Path(case_file).parent


def _located(exc: InputError, shown: str) -> str:
    """A start file's own error as the tail of a message about the case."""
    where = f"{exc.field}: " if exc.field else ""
    return f"{shown}: {where}{exc.message}"


def _file(v: Validator, s: dict[str, Any], key: str) -> tuple[Path, str]:
    fld = f"start.{key}"
    name = v.string(s[key], fld)
    if not name.strip():
        raise v.fail(fld, "must name a file")
    path = _folder(v.file) / name
    if not path.is_file():
        what = "is a folder, not a file" if path.is_dir() else "no such file"
        raise v.fail(fld, f"{what}: {str(path)!r} (file names are relative to the case "
                          f"file's folder)")
    return path, name


def relative_residual(polys, x: np.ndarray) -> float:
    """max_k |g_k(x)| / Σ |terms of g_k| with the terms at moduli max(|x_i|, 1)."""
    big = np.maximum(np.abs(x), 1.0)
    worst = 0.0
    for p in polys:
        coeffs = np.array([complex(c) for c in p.coeffs()])
        exps = np.array(p.monoms(), dtype=int)
        terms = coeffs * np.prod(x[None, :] ** exps, axis=1)
        denom = float(np.sum(np.abs(coeffs) * np.prod(big[None, :] ** exps, axis=1)))
        if denom > 0:
            worst = max(worst, abs(complex(np.sum(terms))) / denom)
    return worst


def parse_start(v: Validator, s: Any, variables: tuple[str, ...]) -> dict[str, Any]:
    """The canonical `start` block: equations (case syntax, exact), solutions ([re, im] pairs
    in the case's variable order), source."""
    import sympy as sp

    from .equations import parse_equations
    from .phccase import polynomial_text
    from .phcfile import read_phc, read_solutions

    s = v.table(s, "start")
    v.known_keys(s, START_KEYS, "start")
    n = len(variables)
    if ("system" in s) == ("equations" in s):
        raise v.fail("start", "give exactly one of system (a PHCpack file) and equations "
                              "(a list of the start system's equations)")
    points: list[list[complex]] | None = None
    listed_in = ""                  # the file the start solutions come from, for messages
    source: list[str] = []
    if "system" in s:
        path, name = _file(v, s, "system")
        try:
            pf = read_phc(path, name)
        except InputError as exc:
            raise v.fail("start.system", _located(exc, name)) from None
        if sorted(pf.variables) != sorted(variables):
            count = ("" if len(pf.variables) == n else
                     f" ({len(pf.variables)} variables, the case has {n})")
            raise v.fail("start.system", f"{name}: its variables {', '.join(pf.variables)} are "
                                         f"not the case's {', '.join(variables)}{count}")
        equations = [polynomial_text(e, tuple(sp.Symbol(x) for x in variables))
                     for e in pf.equations]
        source.append(name)
        if pf.has_solutions and "solutions" not in s:
            order = [pf.variables.index(x) for x in variables]
            points = [[sol.values[j] for j in order] for sol in pf.solutions]
            listed_in = f"{name}: "
    else:
        eqs = s["equations"]
        if not isinstance(eqs, list) or not eqs:
            raise v.fail("start.equations", "must be a non-empty list of strings")
        equations = [v.string(e, f"start.equations[{k}]") for k, e in enumerate(eqs)]
        if len(equations) != n:
            raise v.fail("start.equations", f"{len(equations)} equations, the case has {n} "
                                             f"variables (a start system is square too)")
    syms, exprs = parse_equations(variables, equations, v.file, table_name="start")
    if "solutions" in s:
        sols = s["solutions"]
        if isinstance(sols, str):
            path, name = _file(v, s, "solutions")
            try:
                listed = read_solutions(path, variables, name)
            except InputError as exc:
                raise v.fail("start.solutions", _located(exc, name)) from None
            points = [list(sol.values) for sol in listed]
            listed_in = f"{name}: "
            source.append(f"solutions: {name}")
        elif isinstance(sols, list):
            points = []
            for k, sol in enumerate(sols):
                points.append(v.complex_point(sol, f"start.solutions[{k}]", n))
        else:
            raise v.fail("start.solutions", f"must be a file name or a list of solutions, got "
                                            f"{typename(sols)}")
    if points is None:
        raise v.fail("start.solutions", f"missing: {source[0]} lists no solutions (no 'THE "
                                        f"SOLUTIONS :' section); give solutions = FILE or a "
                                        f"list")
    if not points:
        raise v.fail("start.solutions", "no start solutions: the homotopy would track no path")
    polys = [sp.Poly(e, *syms) for e in exprs]
    for k, p in enumerate(points):
        x = np.array(p, dtype=complex)
        if not np.all(np.isfinite(x)):
            raise v.fail("start.solutions", f"{listed_in}start solution {k + 1} has a "
                                            f"non-finite coordinate")
        r = relative_residual(polys, x)
        if not r <= RESIDUAL_BAD:
            raise v.fail("start.solutions", f"{listed_in}start solution {k + 1} is not a "
                                            f"solution of the start system (relative "
                                            f"residual {r:.1e} > {RESIDUAL_BAD:g})")
    out: dict[str, Any] = {"equations": equations,
                           "solutions": [[[float(z.real), float(z.imag)] for z in p]
                                         for p in points]}
    if "source" in s:
        out["source"] = v.string(s["source"], "start.source")
    elif source:
        out["source"] = "; ".join(source)
    return out
