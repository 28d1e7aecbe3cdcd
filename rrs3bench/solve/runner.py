"""Dispatch cases to solvers: one worker per solver for a whole batch of cases (a worker's start
costs about a second), a `ResultFile` per case. Solver specs are checked here, before anything
runs, so that bad names or options are input errors (exit 2), not failed runs.
"""

from __future__ import annotations

import os
import threading
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_EXCEPTION, ThreadPoolExecutor, wait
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
                on_done: Callable[[Case, Run], None] | None = None,
                jobs: int | None = None,
                on_start: Callable[[Case, str], None] | None = None) -> list[ResultFile]:
    """Every case with every solver; runs per case keep the order of `specs`. The solvers run
    side by side, each in its own worker process (at most `jobs` at once; default: one per
    core): each run is seeded and alone in its process, so the runs are the same as one after
    the other, only sooner. on_start(case, label) as a run begins and on_done(case, run) as it
    ends are called from one thread at a time."""
    entries = registry.entries()
    runs: dict[int, dict[str, Run]] = {k: {} for k in range(len(cases))}
    lock = threading.Lock()

    def record(case: Case, k: int, run: Run) -> None:
        with lock:
            runs[k][run.label] = run
            if on_done:
                on_done(case, run)

    def begin(k: int, label: str) -> None:
        if on_start:
            with lock:
                on_start(cases[k], label)

    batches: list[tuple[str, list[Job], list[int]]] = []
    for spec in specs:
        entry = entries[spec.name]
        opts = resolved_options(entry.cls, spec.options) if entry.cls else dict(spec.options)
        todo: list[int] = []
        for k, case in enumerate(cases):
            if entry.cls is not None:
                try:
                    entry.cls().check_applicable(case)
                except NotApplicable as exc:
                    record(case, k, Run(spec.name, spec.label, RunStatus.NOT_APPLICABLE,
                                        str(exc), seed, opts))
                    continue
            todo.append(k)
        if todo:
            batches.append((spec.name, [Job.of(cases[k], spec.label, opts, seed, timeout)
                                        for k in todo], todo))
    _run_side_by_side(batches, cases, record, begin, jobs)
    meta = provenance()
    return [ResultFile(case_block(c), [runs[k][s.label] for s in specs], dict(meta, seed=seed))
            for k, c in enumerate(cases)]


def default_jobs(n_batches: int) -> int:
    """Workers at once: one per core, at most one per solver."""
    return max(1, min(n_batches, os.cpu_count() or 1))


def _run_side_by_side(batches: list[tuple[str, list[Job], list[int]]], cases: Sequence[Case],
                      record: Callable[[Case, int, Run], None],
                      begin: Callable[[int, str], None], jobs: int | None) -> None:
    """run_batch of every (solver, jobs, case indices), `jobs` threads at a time (each thread
    only waits on its worker process). Ctrl-C here stops every worker before it is raised."""
    cancel = threading.Event()

    def one(name: str, batch: list[Job], todo: list[int]) -> None:
        it = iter(todo)

        def done(run: Run) -> None:
            k = next(it)
            record(cases[k], k, run)

        run_batch(name, batch, done, cancel, lambda j: begin(todo[j], batch[j].label))

    n = jobs or default_jobs(len(batches))
    if n <= 1 or len(batches) <= 1:
        for b in batches:
            one(*b)
        return
    pool = ThreadPoolExecutor(max_workers=n, thread_name_prefix="rrs3bench-solver")
    futures = [pool.submit(one, *b) for b in batches]
    try:
        pending = set(futures)
        while pending:      # in short waits, so that Ctrl-C reaches this thread at once
            _, pending = wait(pending, timeout=0.2, return_when=FIRST_EXCEPTION)
            for f in futures:
                if f.done() and f.exception() is not None:
                    raise f.exception()
    except BaseException:
        cancel.set()
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)


def solve_case(case: Case, specs: Sequence[SolverSpec], seed: int = 1,
               timeout: float = DEFAULT_TIMEOUT,
               on_done: Callable[[Case, Run], None] | None = None,
               jobs: int | None = None,
               on_start: Callable[[Case, str], None] | None = None) -> ResultFile:
    return solve_cases([case], specs, seed, timeout, on_done, jobs, on_start)[0]
