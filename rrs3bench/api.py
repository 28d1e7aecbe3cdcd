"""The Python API: solve a case from a notebook, read the verdict, get the solutions as arrays
and tables.

    >>> import rrs3bench
    >>> res = rrs3bench.solve("default", solvers=["sylvester", "homotopy"])
    >>> res.verdict.status, res.verdict.real
    ('verified', 6)
    >>> res.solutions(real=True).shape
    (6, 9)

`solve` runs the same pipeline as `rrs3bench solve` (each solver in its own worker process, the
case's local frame, the verdict by certificate) and returns a `Result`.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np

from .model.case import Case
from .store.status import RunStatus


def case(spec: Any, name: str | None = None) -> Case:
    """A Case from a path, the name of a shipped case, a Case, or a dict laid out as a case
    file (`{"name": ..., "geometry": ..., "inputs": ...}` or `{"system": {"variables": [...],
    "equations": [...]}}`)."""
    from .model.case import case_from_data, load_case

    if isinstance(spec, Case):
        return spec
    if isinstance(spec, Mapping):
        data = dict(spec)
        data.setdefault("name", name or "python")
        return case_from_data(data, f"{data['name']}.toml")
    return load_case(str(spec))


def system(variables: Sequence[str], equations: Sequence[str], name: str = "system") -> Case:
    """A generic polynomial system as a case: variable names and equations as text
    (`"x^2 + y^2 - 1"`), each meaning `= 0`."""
    return case({"name": name, "system": {"variables": list(variables),
                                          "equations": list(equations)}})


def _specs(solvers: Sequence[str] | None, options: Mapping[str, Mapping[str, Any]] | None):
    from .solve.runner import parse_specs

    args = [f"{label}.{k}={v}" for label, opts in (options or {}).items()
            for k, v in opts.items()]
    return parse_specs(list(solvers) if solvers else [], args, where="rrs3bench.solve")


def solve(case_spec: Any, solvers: Sequence[str] | None = None,
          options: Mapping[str, Mapping[str, Any]] | None = None, seed: int = 1,
          timeout: float | None = None) -> Result:
    """Solve a case with each solver and judge it.

    `solvers`: names or "LABEL=NAME" (default: the registry's default set); `options`:
    {label: {key: value}}; `seed`: every random choice of every solver; `timeout`: seconds per
    run (default: the command line's). Bad input raises rrs3bench.errors.InputError.
    """
    from .solve.runner import DEFAULT_TIMEOUT, solve_case

    c = case(case_spec)
    specs = _specs(solvers, options)
    result = solve_case(c, specs, seed=seed,
                        timeout=DEFAULT_TIMEOUT if timeout is None else timeout)
    return Result(c, result)


def report(result_or_case: Any, path: str | Path, solvers: Sequence[str] | None = None,
           seed: int = 1) -> Path:
    """Write the Markdown report (tables, verdict, figures) of a Result, or of a case solved
    here first; returns the path written."""
    from .report.builder import write_report

    res = result_or_case if isinstance(result_or_case, Result) else solve(
        result_or_case, solvers=solvers, seed=seed)
    res.file.verdict = res.verdict.to_json()
    write_report(res.file, path)
    return Path(path)


@dataclass
class Result:
    """What `solve` returns: the case, every run, the verdict and the merged solutions."""

    case: Case
    file: Any = field(repr=False)               # rrs3bench.store.result.ResultFile

    @property
    def runs(self) -> list:
        """The runs (rrs3bench.store.result.Run): status, message, seed, times, solutions."""
        return self.file.runs

    @cached_property
    def cross_validation(self):
        """Every run matched to the certified roots (rrs3bench.check.compare.CrossValidation)."""
        from .check.compare import cross_validate

        return cross_validate(self.file)

    @property
    def verdict(self):
        """What is proven (rrs3bench.check.verdict.Verdict): status, solutions, real, bound,
        reason."""
        return self.cross_validation.verdict

    def _distinct(self, real: bool | None, certified: bool | None) -> list:
        out = []
        for d in self.cross_validation.distinct:
            if real is not None and d.real != real:
                continue
            if certified is not None and d.certified != certified:
                continue
            out.append(d)
        return out

    def solutions(self, real: bool | None = None, certified: bool | None = True) -> np.ndarray:
        """The merged distinct solutions as a complex array (k, n) in the case's variables;
        `real` and `certified` filter (None: both kinds). By default only certified roots."""
        rows = [d.w for d in self._distinct(real, certified)]
        return np.array(rows, dtype=complex).reshape(len(rows), len(self.case.variables))

    def dataframe(self, real: bool | None = None, certified: bool | None = None):
        """The merged solutions as a pandas DataFrame: one row per solution, the variables
        (complex), real, certified, residual and the labels of the runs that found it."""
        import pandas as pd

        rows = []
        for d in self._distinct(real, certified):
            row: dict[str, Any] = dict(zip(self.case.variables, d.w.tolist(), strict=True))
            row.update(real=d.real, certified=d.certified, residual=d.residual,
                       found_by=",".join(sorted(d.members)))
            rows.append(row)
        cols = [*self.case.variables, "real", "certified", "residual", "found_by"]
        return pd.DataFrame(rows, columns=cols)

    def poses(self):
        """Poses of the certified real solutions of a mechanism (centre, roll, pitch, yaw in
        degrees) as a pandas DataFrame."""
        import pandas as pd

        rows = []
        for d in self._distinct(True, None):
            if d.pose is None or not d.trusted:
                continue
            cx, cy, cz = d.pose["centre"]
            rows.append({"x": cx, "y": cy, "z": cz, "roll": d.pose["roll"],
                         "pitch": d.pose["pitch"], "yaw": d.pose["yaw"]})
        return pd.DataFrame(rows, columns=["x", "y", "z", "roll", "pitch", "yaw"])

    def to_json(self) -> dict[str, Any]:
        """The result file's JSON (the schema of rrs3bench/store/schema), with the verdict."""
        self.file.verdict = self.verdict.to_json()
        return self.file.to_json()

    def write(self, path: str | Path) -> None:
        """Write the result file (JSON), as `rrs3bench solve --json` does."""
        self.file.verdict = self.verdict.to_json()
        self.file.write(path)

    def __repr__(self) -> str:
        v = self.verdict
        real = "" if v.real is None else f", {v.real} real"
        lines = [f"Result: {self.case.name} ({self.case.kind}), {len(self.runs)} run(s), "
                 f"seed {self.file.meta.get('seed')}",
                 f"  verdict: {v.status}: {v.solutions} certified solutions{real} (bound "
                 f"{v.bound}: {v.bound_source})"]
        for r in self.runs:
            s = self.cross_validation.runs.get(r.label)
            ok = r.status == RunStatus.OK
            found = f"{len(r.solutions)} solutions" if ok else (r.message or "")
            extra = ""
            if s is not None and ok and (s.missed or s.spurious):
                extra = f"; missed {len(s.missed)}, spurious {len(s.spurious)}"
            t = f", {r.time_s:.3g} s" if r.time_s is not None else ""
            lines.append(f"  {r.label:<14} {r.status:<14} {found[:60]}{extra}{t}")
        return "\n".join(lines)
