"""rrs3bench: cross-validate polynomial-system solvers on the forward kinematics of the 2R1T
parallel manipulators (3-RRS, 3-RPS, 3-PRS) and on generic polynomial systems, with verdicts by
certificate.

The Python API (docs/python.md):

- `solve(case, solvers=None, options=None, seed=1, timeout=None)` -> `Result`: a case given as
  a path, a shipped name, a dict laid out as a case file, or `system(variables, equations)`;
- `Result.verdict`, `.runs`, `.solutions(real=..., certified=...)` (numpy), `.dataframe()`,
  `.poses()` (pandas), `.to_json()`, `.write(path)`;
- `report(result_or_case, path)`: the Markdown report;
- `case(spec)`, `system(variables, equations)`: cases without a file.

Importing the package loads none of these modules: each is imported on first use.
"""

__version__ = "0.1.0"

# The subpackages rrs3bench.solve and rrs3bench.report share their names with the API's
# functions. Loading the two packages first (their __init__ files import nothing) and binding
# the functions afterwards keeps `rrs3bench.solve(...)` a function: a later import of
# rrs3bench.solve.runner finds the package in sys.modules and leaves the name alone.
from . import report as _report_package  # noqa: E402,F401
from . import solve as _solve_package  # noqa: E402,F401

__all__ = ["Result", "case", "report", "solve", "system"]


def solve(case, solvers=None, options=None, seed=1, timeout=None):
    """Solve a case with each solver and judge it: see rrs3bench.api.solve."""
    from .api import solve as run

    return run(case, solvers=solvers, options=options, seed=seed, timeout=timeout)


def report(result_or_case, path, solvers=None, seed=1):
    """Write the Markdown report of a Result or a case: see rrs3bench.api.report."""
    from .api import report as write

    return write(result_or_case, path, solvers=solvers, seed=seed)


def __getattr__(name: str):
    if name in ("Result", "case", "system"):
        from . import api

        return getattr(api, name)
    raise AttributeError(f"module 'rrs3bench' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
