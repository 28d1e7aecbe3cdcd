"""`rrs3bench system CASE --format phc|bertini|latex|sympy`: the equations for another tool."""

from __future__ import annotations

import argparse
import sys

from ..errors import InputError
from .options import CASE_HELP, load_case_arg


def add_command(sub) -> None:
    y = sub.add_parser("system", help="print the case's equations for another tool")
    y.add_argument("case", help=CASE_HELP)
    y.add_argument("--format", choices=("phc", "bertini", "latex", "sympy"), default="sympy",
                   help="phc (PHCpack's input file), bertini (a Bertini input file), latex, or "
                        "sympy (default: sympy, the equations as SymPy expressions)")
    y.add_argument("--reduced", action="store_true",
                   help="the six quadratics left after solving the three linear equations")
    y.set_defaults(func=cmd_system)


def cmd_system(args: argparse.Namespace) -> int:
    case = load_case_arg(args.case)       # before the imports below (SymPy): errors at once
    from ..model import formats
    from ..model.tidy import eliminated, tidy_system

    if args.reduced and not case.is_mechanism:
        raise InputError(case.file, "system", "--reduced applies to mechanism cases only")
    system = tidy_system(case, reduced=args.reduced)
    if args.reduced:
        print(f"rrs3bench: --reduced: eliminated {', '.join(eliminated(case))} (solved from "
              "the three linear limb-plane equations)", file=sys.stderr)
    writer = {"phc": formats.to_phc, "bertini": formats.to_bertini,
              "latex": formats.to_latex, "sympy": formats.to_sympy}[args.format]
    sys.stdout.write(writer(system))
    mapping = {"phc": lambda: formats.phc_polynomials(system)[1],
               "bertini": lambda: formats.bertini_names(system)}.get(args.format)
    note = formats.renamed(mapping()) if mapping else None
    if note:
        print(f"rrs3bench: renamed variables for {args.format}: {note}", file=sys.stderr)
    return 0
