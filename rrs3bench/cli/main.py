"""The `rrs3bench` command (design.md § Command line): one module per subcommand (COMMANDS), each
with `add_command(subparsers)`. Bad input: one line on stderr, exit 2.

Nothing here imports a backend: solvers run in workers (rrs3bench.solve.isolate), so stdout carries
only what the command means to print. Importing this module loads nothing else (the subcommand
modules load with the parser): the `rrs3bench` script imports it, and so does every Dask worker
that `campaign run` starts from the script.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from collections.abc import Sequence

from ..errors import InputError

#: Every subcommand module, in the order `rrs3bench --help` lists them: each adds its parser.
COMMANDS = ("solve", "system", "ik", "solvers", "report", "compare", "golden", "bench",
            "import_case", "campaign")


def _version() -> str:
    from .. import __version__
    return __version__


def build_parser() -> argparse.ArgumentParser:
    from .options import Parser

    p = Parser(prog="rrs3bench", description="Cross-validate solvers of the 3-RRS forward "
                "kinematic problem (and of any square polynomial system).")
    p.add_argument("--version", action="version", version=f"rrs3bench {_version()}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=Parser)

    for name in COMMANDS:
        importlib.import_module(f"{__package__}.{name}").add_command(sub)
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except InputError as exc:
        print(f"rrs3bench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        # Workers are killed and temporary files removed on the way here (isolate, the atomic
        # writers); the interpreter's own shutdown with SymPy and matplotlib loaded takes 1-2 s
        # on a busy machine, so the command itself (argv None) leaves at once.
        print("rrs3bench: interrupted", file=sys.stderr)
        if argv is None:
            sys.stdout.flush()
            sys.stderr.flush()
            os._exit(130)
        return 130
