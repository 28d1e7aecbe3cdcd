"""What the commands share: the parser class (one-line usage errors, exit 2), the CASE argument
(a path, else a bare name: ./NAME, ./NAME.toml, then cases/) and the options of every command
that runs solvers (solve, report, golden, bench), declared once and checked once: --solver,
--option, --seed, --timeout."""

from __future__ import annotations

import argparse
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import InputError
from ..solve.isolate import DEFAULT_TIMEOUT

if TYPE_CHECKING:
    from ..model.case import Case
    from ..solve.runner import SolverSpec

#: The help of every CASE argument.
CASE_HELP = ("a case file (TOML or PHCpack), or a name: NAME or NAME.toml in the current "
             "folder, else a shipped case in cases/ (e.g. default, t2)")


class Parser(argparse.ArgumentParser):
    """An argument parser whose usage errors are one line and exit status 2."""

    def error(self, message: str) -> None:
        self.exit(2, f"{self.prog}: error: {message}\n")


def case_arg(arg: str) -> str:
    """CASE as given, or NAME.toml when NAME is a bare name (no folder in it) that is not a
    file itself but NAME.toml is one in the current folder: the user's own case comes before
    a shipped one (rrs3bench.model.case.resolve_case_path looks in cases/ next)."""
    p = Path(arg)
    if p.exists() or len(p.parts) != 1 or p.suffix.lower() == ".toml":
        return arg
    mine = Path(f"{arg}.toml")
    return str(mine) if mine.is_file() else arg


def load_case_arg(arg: str) -> Case:
    """The case a CASE argument names (case_arg, then the case loader). A .toml file is read
    here as rrs3bench.model.case.load_case reads it, without importing the PHCpack reader
    (it loads SymPy, a second), so that a bad case answers at once."""
    import hashlib
    import tomllib

    from ..model.case import case_from_data, load_case, resolve_case_path

    try:
        path = resolve_case_path(case_arg(arg))
    except InputError as exc:
        if exc.field is None and exc.message.startswith("no such case file") and \
                len(Path(arg).parts) == 1:
            hint = exc.message.partition(" (")[2]
            raise InputError(arg, None, f"no file {arg} or {arg}.toml in the current folder "
                             "and no shipped case of that name in cases/"
                             + (f" ({hint}" if hint else "")) from None
        raise
    if path.suffix.lower() != ".toml":
        return load_case(path)
    try:
        raw = path.read_bytes()
        data = tomllib.loads(raw.decode("utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError):
        return load_case(path)          # its one-line message for each of these
    if not data:
        return load_case(path)
    return case_from_data(data, file=str(path), sha256=hashlib.sha256(raw).hexdigest())


def add_solver_options(p: argparse.ArgumentParser, solvers: str = "every available one"
                       ) -> None:
    """--solver (repeatable; default: `solvers`), --option, --seed, --timeout."""
    p.add_argument("--solver", action="append", default=[], metavar="[LABEL=]NAME",
                   help=f"a solver to run (repeatable; default: {solvers}; "
                        "`rrs3bench solvers` lists them)")
    p.add_argument("--option", action="append", default=[], metavar="LABEL.KEY=VALUE",
                   help="a solver option (repeatable)")
    p.add_argument("--seed", type=int, default=1, help="seed of every random choice (default 1)")
    p.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="S",
                   help=f"wall-clock limit per solver run in seconds (default "
                        f"{DEFAULT_TIMEOUT:g})")


def check_solver_names(names: Sequence[str], where: str = "command line") -> None:
    """Every --solver [LABEL=]NAME names a registered solver; else one line with a did you
    mean and the production solvers (the test-only ones are accepted when named, never
    offered)."""
    from ..solve import registry

    entries = registry.entries()
    for item in names:
        name = item.partition("=")[2] if "=" in item else item
        if name not in entries:
            raise InputError(where, "--solver", registry.unknown_solver_message(name, entries))


def solver_specs(args: argparse.Namespace, names: Sequence[str] | None = None
                 ) -> list[SolverSpec]:
    """The runs asked for (`names` instead of --solver when the command picks its own
    default set), after the checks every such command makes: a positive timeout, known
    solvers and options, at least one solver available."""
    from ..solve.runner import parse_specs

    if not args.timeout > 0:
        raise InputError("command line", "--timeout", f"must be positive, got {args.timeout:g}")
    check_solver_names(args.solver if names is None else names)
    specs = parse_specs(args.solver if names is None else names, args.option)
    if not specs:
        raise InputError("command line", "--solver", "no solver is available "
                         "(see `rrs3bench solvers`)")
    return specs
