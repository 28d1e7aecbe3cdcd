"""The interface every backend implements (scipy.integrate.solve_ivp's spirit: a name picks a class
with one small common interface). A backend returns raw candidate solutions; the core turns them
into a `Run` (residual, real flag, condition, pose, de-duplication) the same way for every solver.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any, ClassVar

import numpy as np

from ..model.case import SYSTEM_KIND
from ..store.status import RunStatus

if TYPE_CHECKING:
    from ..model.batched import BatchProblem
    from ..model.case import Case
    from ..model.problem import PolynomialSystem


@dataclass
class RawSolution:
    """One candidate finite solution, in the case's variable order (w1..w9 for a mechanism)."""

    w: np.ndarray                       # complex, shape (n,)
    multiplicity: int = 1
    extra: dict[str, Any] = field(default_factory=dict)   # solver's own numbers (rco, err, ...)


#: The path counts of a continuation run, in order (PathStats' fields; the campaign store's
#: paths_* columns).
PATH_KEYS = ("tracked", "success", "at_infinity", "singular", "failed")


@dataclass
class PathStats:
    """Path counts of a continuation run (None for a count the tool does not give)."""

    tracked: int | None = None
    success: int | None = None
    at_infinity: int | None = None
    singular: int | None = None
    failed: int | None = None

    def to_json(self) -> dict[str, int | None]:
        return {k: getattr(self, k) for k in PATH_KEYS}


@dataclass
class SolveOutput:
    """What a backend's `solve` returns."""

    solutions: list[RawSolution]
    paths: PathStats | None = None
    seed: int | None = None             # the seed actually used; None when the tool can't be seeded
    seed_note: str | None = None        # e.g. "Bertini 2 cannot be seeded from Python"
    info: dict[str, Any] = field(default_factory=dict)       # solver-specific, JSON-able
    removed: list[dict[str, Any]] = field(default_factory=list)   # candidates dropped, with why
    message: str | None = None
    #: An elimination backend's univariate polynomial degree (the report's "degree" column).
    univariate_degree: int | None = None


@dataclass
class BatchRun:
    """One problem's answer from `Solver.solve_batch`: status ok (`w`: its candidates (k, n),
    complex, in the case's variable order), error (`message` says why) or timeout (`message`:
    what the limit was applied to; `stuck`: the work could not be interrupted and goes on in a
    daemon thread). `time_s`: the problem's time in seconds (a batched one's share of the
    batch), None when not measured. `paths`: the PATH_KEYS counts of a continuation, when the
    solver has them."""

    status: RunStatus                    # OK | ERROR | TIMEOUT (a plain word is converted)
    w: np.ndarray | None = None
    message: str | None = None
    time_s: float | None = None
    paths: dict[str, int | None] | None = None
    stuck: bool = False

    def __post_init__(self) -> None:
        self.status = RunStatus(self.status)


@dataclass(frozen=True)
class Option:
    """A solver option: default value (its type is the option's type), help, allowed choices."""

    default: Any
    help: str
    choices: tuple[Any, ...] | None = None


class NotApplicable(Exception):
    """Raised by `check_applicable` (or `solve`) when a solver does not apply to a case."""


class Solver:
    """Base class of a backend. Subclasses set `name`, `options`, and implement `solve`."""

    name: ClassVar[str] = ""
    summary: ClassVar[str] = ""
    default: ClassVar[bool] = True          # joins the default set of `solve` (test solvers: False)
    test_only: ClassVar[bool] = False       # `rrs3bench solvers` lists it only with --all
    #: The case kinds it solves (rrs3bench.model.case.Case.kind: a mechanism kind such as
    #: "3-RRS", or "system" for a generic polynomial system); None: every case. Others are
    #: not_applicable.
    kinds: ClassVar[tuple[str, ...] | None] = None
    fresh_worker_per_solve: ClassVar[bool] = False   # Bertini: repeatable only in a new process
    options: ClassVar[dict[str, Option]] = {}

    def availability(self) -> str | None:
        """None when usable, else why not and how to install. Must not import the backend's
        module (use importlib.util.find_spec): it runs in the main process."""
        return None

    def version(self) -> str | None:
        return None

    def warm_up(self) -> None:
        """One-time work of a worker before its first solve (importing and compiling a backend,
        a cached start instance). The worker calls it once, before the first job, and counts its
        time in that job's `info.setup_s` (and `info.warm_up_s`), not in `time_s`, so that no
        one solve carries the worker's start-up. Default: nothing."""

    # ------------------------------------------------------------------ the batch path
    @classmethod
    def batch_applies(cls, options: dict[str, Any], in_process: bool) -> bool:
        """Whether a campaign runs these (resolved) options through `solve_batch` rather than
        case by case (in an isolate worker, or in the Dask worker when the campaign's
        `in_process` names the label: `in_process`). Default: when the class implements
        solve_batch and the campaign did not ask for in_process."""
        return cls.solve_batch is not Solver.solve_batch and not in_process

    def warm_up_batch(self) -> None:
        """One-time work of a process before its first `solve_batch` (numba's kernels loaded),
        outside every batch's time; also called when campaign workers start
        (rrs3bench.campaign.warm). Default: nothing."""

    def solve_batch(self, problems: BatchProblem, options: dict[str, Any], seed: int,
                    timeout: float) -> list[BatchRun]:
        """Optional: solve many problems of one kind at once (a campaign chunk: `problems`,
        rrs3bench.model.batched.BatchProblem, its mechanisms as arrays, a single case being a
        batch of one), one BatchRun per problem, in order. `timeout` is each problem's limit
        in seconds: the batch may take timeout × len(problems) (rrs3bench.solve.watchdog);
        past a limit a problem is a timeout run. The caller measures, de-duplicates and
        certifies the candidates as it does every run's. A solver without it is run case by
        case."""
        raise NotImplementedError

    def check_applicable(self, case: Case) -> None:
        if self.kinds is not None and case.kind not in self.kinds:
            what = ("a generic polynomial system" if case.kind == SYSTEM_KIND
                    else f"a {case.kind} mechanism")
            solves = ", ".join("generic systems" if k == SYSTEM_KIND else k for k in self.kinds)
            raise NotApplicable(f"{self.name} solves {solves} cases only; {case.name!r} is "
                                f"{what}")

    def solve(self, system: PolynomialSystem, case: Case, options: dict[str, Any],
              seed: int) -> SolveOutput:
        raise NotImplementedError


_KIND = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}


def coerce_option(solver: type[Solver] | Solver, key: str, text: str) -> Any:
    """Parse VALUE of `--option NAME.KEY=VALUE` to the option's type; ValueError says why."""
    spec = solver.options.get(key)
    if spec is None:
        known = ", ".join(sorted(solver.options)) or "none"
        raise ValueError(f"unknown option {key!r} for solver {solver.name!r} (known: {known})")
    d = spec.default
    try:
        if isinstance(d, bool):
            low = text.strip().lower()
            if low not in ("true", "false", "1", "0", "yes", "no"):
                raise ValueError
            value: Any = low in ("true", "1", "yes")
        elif isinstance(d, int):
            value = int(text)
        elif isinstance(d, float):
            value = float(text)
        else:
            value = text
    except ValueError:
        raise ValueError(f"option {solver.name}.{key} takes {_KIND[type(d)]}, "
                         f"got {text!r}") from None
    if spec.choices is not None and value not in spec.choices:
        raise ValueError(f"option {solver.name}.{key} must be one of "
                         f"{', '.join(map(str, spec.choices))}; got {text!r}")
    return value


def resolved_options(solver: type[Solver] | Solver, given: dict[str, Any]) -> dict[str, Any]:
    """Defaults overlaid with the given options (already coerced)."""
    out = {k: o.default for k, o in solver.options.items()}
    out.update(given)
    return out
