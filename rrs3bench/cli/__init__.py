"""The command line: `main` builds the parser from one module per subcommand (solve, system,
ik, solvers, report, compare, golden, bench, import_case, campaign), each with
`add_command(subparsers)`; `options` holds the parser class and the solver options they share."""

from .main import main

__all__ = ["main"]
