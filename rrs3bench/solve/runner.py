"""Dispatch cases to solvers: one worker per solver for a whole batch of cases (a worker's start
costs about a second), a `ResultFile` per case. Solver specs are checked here, before anything
runs, so that bad names or options are input errors (exit 2), not failed runs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any

from ..errors import InputError
from ..model.case import Case
from ..store.result import ResultFile, Run, case_block, provenance
from ..store.status import RunStatus
from . import registry
from .isolate import DEFAULT_TIMEOUT, Job, run_batch
from .solver import NotApplicable, coerce_option, resolved_options


@dataclass
class SolverSpec:
    """One run to make per case: a label, the solver's registered name, its options."""

    label: str
    name: str
    options: dict[str, Any] = field(default_factory=dict)


def parse_specs(solvers: Sequence[str], option_args: Sequence[str],
                where: str = "command line") -> list[SolverSpec]:
    """`--solver NAME` or `--solver LABEL=NAME`, and `--option LABEL.KEY=VALUE`.

    With no --solver, every default solver that is available. Options are coerced to the
    option's type; an unknown solver, label or option key is an InputError.
    """
    entries = registry.entries()
    names = list(solvers) or registry.default_names()
    specs: list[SolverSpec] = []
    for item in names:
        label, _, name = item.partition("=") if "=" in item else (item, "", item)
        if name not in entries:
            known = ", ".join(entries) or "none"
            raise InputError(where, "--solver", f"unknown solver {name!r} (known: {known})")
        if any(s.label == label for s in specs):
            raise InputError(where, "--solver", f"label {label!r} given twice; "
                                                f"use LABEL=NAME to tell two runs apart")
        specs.append(SolverSpec(label, name))
    by_label = {s.label: s for s in specs}
    for arg in option_args:
        head, eq, value = arg.partition("=")
        label, dot, key = head.partition(".")
        if not eq or not dot or not key:
            raise InputError(where, "--option", f"{arg!r} is not LABEL.KEY=VALUE")
        spec = by_label.get(label)
        if spec is None:
            raise InputError(where, "--option", f"{arg!r}: no solver labelled {label!r} "
                                                f"in this run")
        cls = entries[spec.name].cls
        if cls is None:     # cannot load: the run reports it unavailable; keep options raw
            spec.options[key] = value
            continue
        try:
            spec.options[key] = coerce_option(cls, key, value)
        except ValueError as exc:
            raise InputError(where, "--option", str(exc)) from None
    return specs


def solve_cases(cases: Sequence[Case], specs: Sequence[SolverSpec], seed: int = 1,
                timeout: float = DEFAULT_TIMEOUT,
                on_done: Callable[[Case, Run], None] | None = None) -> list[ResultFile]:
    """Every case with every solver; runs per case keep the order of `specs`."""
    entries = registry.entries()
    runs: dict[int, dict[str, Run]] = {k: {} for k in range(len(cases))}
    for spec in specs:
        entry = entries[spec.name]
        opts = resolved_options(entry.cls, spec.options) if entry.cls else dict(spec.options)
        todo: list[int] = []
        for k, case in enumerate(cases):
            if entry.cls is not None:
                try:
                    entry.cls().check_applicable(case)
                except NotApplicable as exc:
                    run = Run(spec.name, spec.label, RunStatus.NOT_APPLICABLE, str(exc), seed, opts)
                    runs[k][spec.label] = run
                    if on_done:
                        on_done(case, run)
                    continue
            todo.append(k)
        jobs = [Job.of(cases[k], spec.label, opts, seed, timeout) for k in todo]
        it = iter(todo)

        def done(run: Run, it=it) -> None:
            k = next(it)
            runs[k][run.label] = run
            if on_done:
                on_done(cases[k], run)

        run_batch(spec.name, jobs, done)
    meta = provenance()
    return [ResultFile(case_block(c), [runs[k][s.label] for s in specs], dict(meta, seed=seed))
            for k, c in enumerate(cases)]


def solve_case(case: Case, specs: Sequence[SolverSpec], seed: int = 1,
               timeout: float = DEFAULT_TIMEOUT,
               on_done: Callable[[Case, Run], None] | None = None) -> ResultFile:
    return solve_cases([case], specs, seed, timeout, on_done)[0]
