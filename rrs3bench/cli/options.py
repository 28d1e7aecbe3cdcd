"""What the commands share: the parser class (one-line usage errors, exit 2) and the options of
every command that runs solvers (solve, report, golden, bench), declared once and checked
once: --solver, --option, --seed, --timeout."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from ..errors import InputError
from ..solve.runner import DEFAULT_TIMEOUT, SolverSpec, parse_specs


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line and exit status 2."""

    def error(self, message: str) -> None:
        self.exit(2, f"{self.prog}: error: {message}\n")


def add_solver_options(p: argparse.ArgumentParser, solvers: str = "every available one"
                       ) -> None:
    """--solver (repeatable; default: `solvers`), --option, --seed, --timeout."""
    p.add_argument("--solver", action="append", default=[], metavar="[LABEL=]NAME",
                   help=f"a solver to run (repeatable; default: {solvers})")
    p.add_argument("--option", action="append", default=[], metavar="LABEL.KEY=VALUE",
                   help="a solver option (repeatable)")
    p.add_argument("--seed", type=int, default=1, help="seed of every random choice (default 1)")
    p.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="S",
                   help=f"wall-clock limit per solver run in seconds (default "
                        f"{DEFAULT_TIMEOUT:g})")


def solver_specs(args: argparse.Namespace, names: Sequence[str] | None = None
                 ) -> list[SolverSpec]:
    """The runs asked for (`names` instead of --solver when the command picks its own
    default set), after the checks every such command makes: a positive timeout, known
    solvers and options, at least one solver available."""
    if not args.timeout > 0:
        raise InputError("command line", "--timeout", f"must be positive, got {args.timeout:g}")
    specs = parse_specs(args.solver if names is None else names, args.option)
    if not specs:
        raise InputError("command line", "--solver", "no solver is available "
                         "(see `rrs3bench solvers`)")
    return specs
