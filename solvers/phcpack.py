"""PHCpack's blackbox solver through phcpy (Debian's python3-phcpy 2.4.86).

phcpy is imported inside `solve` only, in the worker: importing it prints a banner to fd 1, and
bad input can abort the interpreter (the worker isolates both). The system goes over as PHCpack
text with misreadable variable names renamed (rrs3bench.model.formats); solutions come back as
PHCpack solution strings, read by variable name, since PHCpack orders variables by appearance.
"""

from __future__ import annotations

import contextlib
import importlib.util
import io
import re
from typing import Any

import numpy as np

from rrs3bench.solve.solver import (
    NotApplicable,
    Option,
    PathStats,
    RawSolution,
    SolveOutput,
    Solver,
)

INSTALL = ("install Debian's phcpy: `apt-get install python3-phcpy phcpack`, then `make setup` "
           "links it into the virtual environment")
_FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[EeDd][-+]?\d+)?"
_COORD = re.compile(rf"^\s*(\S+)\s*:\s*({_FLOAT})\s+({_FLOAT})\s*$")
_DIAG = re.compile(rf"err\s*:\s*({_FLOAT}).*rco\s*:\s*({_FLOAT}).*res\s*:\s*({_FLOAT})")
_MULT = re.compile(r"^m\s*:\s*(\d+)", re.M)
_COUNT = re.compile(r"^\s*([a-z][a-z \-]*?)\s*:\s*(\d+)\s*$", re.M)


def parse_solution(text: str, mapping: dict[str, str], order: tuple[str, ...]) -> RawSolution:
    """One PHCpack solution string to a RawSolution in the case's variable order."""
    back = {new: old for old, new in mapping.items()}
    coords: dict[str, complex] = {}
    started = False
    for line in text.splitlines():
        if line.startswith("the solution"):
            started = True
            continue
        if not started:
            continue
        m = _COORD.match(line)
        if m and m.group(1) in back:
            coords[back[m.group(1)]] = complex(float(m.group(2)), float(m.group(3)))
    missing = [n for n in order if n not in coords]
    if missing:
        raise ValueError(f"PHCpack solution lacks variable(s) {', '.join(missing)}")
    mm = _MULT.search(text)
    extra: dict[str, Any] = {}
    d = _DIAG.search(text)
    if d:
        extra = {"phc_err": float(d.group(1)), "phc_rco": float(d.group(2)),
                 "phc_res": float(d.group(3))}
    return RawSolution(np.array([coords[n] for n in order]), int(mm.group(1)) if mm else 1, extra)


def parse_root_counts(printout: str) -> dict[str, int]:
    """'total degree : 64' ... from the blackbox solver's printout."""
    return {k.strip().replace(" ", "_").replace("-", "_"): int(v)
            for k, v in _COUNT.findall(printout)}


class PhcpySolver(Solver):
    name = "phcpy"
    summary = "PHCpack blackbox solver (polyhedral or total-degree homotopy) through phcpy"
    options = {
        "precision": Option("d", "d (double), dd (double double) or qd (quad double)",
                            ("d", "dd", "qd")),
        "tasks": Option(0, "threads for path tracking (0: none)"),
        "system": Option("full", "full: the nine closure equations; reduced: the six quadratics "
                         "left after solving the linear ones (mechanism cases)",
                         ("full", "reduced")),
    }

    def availability(self) -> str | None:
        if importlib.util.find_spec("phcpy") is None:
            return f"phcpy is not importable; {INSTALL}"
        return None

    def version(self) -> str | None:
        with contextlib.redirect_stdout(io.StringIO()):
            from phcpy.phcpy2c3 import py2c_PHCpack_version_string
        return py2c_PHCpack_version_string().strip()

    def solve(self, system, case, options, seed) -> SolveOutput:
        from phcpy.phcpy2c3 import py2c_set_seed
        from phcpy.solver import solve

        target = system
        if options["system"] == "reduced":
            if not case.is_mechanism:
                raise NotApplicable("system=reduced applies to mechanism cases only")
            from rrs3bench.model.problem import reduced_system

            target = reduced_system(case)
        from rrs3bench.model.formats import phc_polynomials

        pols, mapping = phc_polynomials(target)
        py2c_set_seed(int(seed))
        printout = io.StringIO()
        # verbose=True: with verbose=False this build returns no solutions; the root counts
        # it prints through Python's print are captured here.
        with contextlib.redirect_stdout(printout):
            sols = solve(pols, verbose=True, tasks=int(options["tasks"]),
                         precision=options["precision"])
        if sols is None:
            raise RuntimeError(f"phcpy refused the system: {printout.getvalue().strip()[:300]}")
        raw = [parse_solution(s, mapping, target.variables) for s in sols]
        if target is not system:     # back to w1..w9 through the solved linear equations
            for r in raw:
                r.w = target.lift(r.w)
        counts = parse_root_counts(printout.getvalue())
        info: dict[str, Any] = {"root_counts": counts, "renamed": {
            k: v for k, v in mapping.items() if k != v}}
        tracked = counts.get("stable_mixed_volume") or counts.get("mixed_volume")
        paths = PathStats(tracked=tracked, success=len(raw))
        return SolveOutput(raw, paths, seed=int(seed), info=info)
