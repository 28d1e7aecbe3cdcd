"""`rrs3bench golden CASE... [-o DIR]`: golden results (rrs3bench.check.golden) from runs that two
independent solvers agree on, all certified; refused for an unverified case."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence

from ..errors import InputError
from .options import CASE_HELP, add_solver_options, load_case_arg, solver_specs

#: Default solvers that make golden files only when named with --solver, and why: the set of
#: solvers behind a golden file must follow from the command, not from the machine's speed.
ONLY_WHEN_NAMED = {"bertini": "its time on T3 is close to the default timeout (300 s), so "
                              "whether it finishes depends on the machine"}


def golden_solver_names(named: Sequence[str]) -> list[str]:
    """The solvers of `golden`: those named, else every available default solver except
    ONLY_WHEN_NAMED."""
    from ..solve import registry

    if named:
        return list(named)
    return [n for n in registry.default_names() if n not in ONLY_WHEN_NAMED]


def check_solvers(specs: Sequence) -> None:
    """Refuse before running anything when fewer than two distinct solvers are available.
    (check.golden is imported here and in cmd_golden: check.compare loads SciPy, ~0.7 s.)"""
    from ..check.golden import GoldenRefused
    from ..solve import registry

    entries = registry.entries()
    names = sorted({s.name for s in specs
                    if s.name in entries and entries[s.name].availability() is None})
    if len(names) < 2:
        others = [n for n in registry.default_names() if n not in names]
        fix = (f"Name a second one with --solver (available here: {', '.join(others)})."
               if others else "Install or merge another solver and run `make golden` again.")
        raise GoldenRefused(
            f"golden results need runs of at least two distinct solvers; given: "
            f"{', '.join(names) or 'none'} (two labels of one solver are not independent). "
            + fix)


def add_command(subparsers) -> None:
    g = subparsers.add_parser("golden", help="write golden results (tests/golden/CASE.json) "
                              "from runs that two independent solvers agree on, all certified")
    g.add_argument("case", nargs="+", help=CASE_HELP)
    add_solver_options(g, "the default set, bertini only when named")
    g.add_argument("--tol", type=float, default=None, metavar="X",
                   help="matching tolerance relative to the length scale (default 1e-6)")
    g.add_argument("-o", "--output", default="tests/golden", metavar="DIR",
                   help="the folder of the golden files (default tests/golden)")
    g.set_defaults(func=cmd_golden)


def cmd_golden(args: argparse.Namespace) -> int:
    from ..tolerance import MATCH_TOL

    tol = MATCH_TOL if args.tol is None else args.tol
    if not (tol > 0):
        raise InputError("command line", "--tol", "must be positive")
    from ..store.outpath import output_dir

    out = output_dir(args.output, "-o")
    cases = [load_case_arg(c) for c in args.case]
    specs = solver_specs(args, golden_solver_names(args.solver))
    from ..check.golden import GoldenRefused, make_golden
    from ..solve.runner import solve_cases

    print("golden: solvers: " + ", ".join(s.label for s in specs)
          + ("" if args.solver else " (the default set; bertini only with --solver bertini)"),
          file=sys.stderr)
    try:
        check_solvers(specs)
    except GoldenRefused as exc:
        print(f"golden: refused: {exc}", file=sys.stderr)
        return 1
    from ..solve.progress import Progress

    progress = Progress("golden", len(cases) * len(specs))
    try:
        results = solve_cases(cases, specs, seed=args.seed, timeout=args.timeout,
                              on_done=lambda c, r: progress.done(c.name, r),
                              on_start=lambda c, label: progress.started(c.name, label))
    finally:
        progress.close()
    out.mkdir(exist_ok=True)
    refused = 0
    for res in results:
        name = res.case["name"]
        try:
            golden, note = make_golden(res, tol)
        except GoldenRefused as exc:
            print(f"golden: {name}: refused: {exc}", file=sys.stderr)
            refused += 1
            continue
        path = out / f"{name}.json"
        golden.write(path)
        print(f"golden: {name}: wrote {path} ({note})", file=sys.stderr)
    return 1 if refused else 0
