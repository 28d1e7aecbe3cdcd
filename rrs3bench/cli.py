"""The `rrs3bench` command (design.md § Command line). Bad input: one line on stderr, exit 2.

Nothing here imports a backend: solvers run in workers (rrs3bench.isolate), so stdout carries
only what the command means to print.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
from collections.abc import Sequence

import numpy as np

from .cli_options import add_solver_options
from .errors import InputError


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:     # one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _version() -> str:
    from . import __version__
    return __version__


def build_parser() -> argparse.ArgumentParser:
    p = _Parser(prog="rrs3bench", description="Cross-validate solvers of the 3-RRS forward "
                "kinematic problem (and of any square polynomial system).")
    p.add_argument("--version", action="version", version=f"rrs3bench {_version()}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)

    s = sub.add_parser("solve", help="solve a case with one or more solvers")
    s.add_argument("case", help="a case file, or the name of a file in cases/")
    add_solver_options(s)
    s.add_argument("--json", metavar="FILE", help="write the result JSON here ('-': stdout)")
    s.add_argument("--all", action="store_true",
                   help="list the complex solutions too (default: the real ones)")
    s.add_argument("--csv", metavar="FILE",
                   help="write the listed solutions as CSV (one row each; '-': stdout)")
    s.set_defaults(func=cmd_solve)

    y = sub.add_parser("system", help="print the case's equations for another tool")
    y.add_argument("case")
    y.add_argument("--format", choices=("phc", "bertini", "latex", "sympy"), default="sympy")
    y.add_argument("--reduced", action="store_true",
                   help="the six quadratics left after solving the three linear equations")
    y.set_defaults(func=cmd_system)

    k = sub.add_parser("ik", help="inverse kinematics: the inputs q_i that place C1..C3")
    k.add_argument("case")
    g = k.add_mutually_exclusive_group(required=True)
    g.add_argument("--w", metavar="w1,...,w9", help="the nine coordinates of C1, C2, C3")
    g.add_argument("--pose", metavar="cx,cy,cz,roll,pitch,yaw",
                   help="platform centre and roll/pitch/yaw in degrees")
    k.set_defaults(func=cmd_ik)

    v = sub.add_parser("solvers", help="list the solvers, available or not, and why")
    v.add_argument("--all", action="store_true",
                   help="also the test-only solvers (they exercise the worker isolation)")
    v.set_defaults(func=cmd_solvers)

    for extra in _EXTRA_COMMANDS:
        extra(sub)
    return p


#: Modules that add a subcommand register a function (subparsers) -> None here.
_EXTRA_COMMANDS: list = []


def main(argv: Sequence[str] | None = None) -> int:
    _load_extra_commands()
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


def _load_extra_commands() -> None:
    """Commands that live in their own modules (report, compare, bench) register themselves."""
    import importlib

    for mod in ("rrs3bench.report.command", "rrs3bench.compare_command", "rrs3bench.bench",
                "rrs3bench.import_command", "rrs3bench.campaign.command"):
        try:
            m = importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if exc.name == mod or (exc.name and mod.startswith(exc.name)):
                continue
            raise
        add = getattr(m, "add_command", None)
        if add is not None and add not in _EXTRA_COMMANDS:
            _EXTRA_COMMANDS.append(add)


# ----------------------------------------------------------------------------- solve

def cmd_solve(args: argparse.Namespace) -> int:
    from .case import load_case
    from .cli_options import solver_specs
    from .listing import csv_text, format_solutions, merged
    from .outpath import output_file
    from .progress import Progress
    from .runner import solve_case
    from .verdict import summary_lines

    if args.json == "-" and args.csv == "-":
        raise InputError("command line", "--csv", "--json and --csv cannot both go to stdout")
    for flag, val in (("--json", args.json), ("--csv", args.csv)):
        if val and val != "-":
            output_file(val, flag)
    case = load_case(args.case)
    specs = solver_specs(args)
    table_out = sys.stderr if "-" in (args.json, args.csv) else sys.stdout
    progress = Progress("solve", len(specs))
    try:
        result = solve_case(case, specs, seed=args.seed, timeout=args.timeout,
                            on_done=lambda c, r: progress.done(c.name, r))
    finally:
        progress.close()
    cv = merged(result)               # certified: the verdict comes with it
    result.verdict = cv.verdict.to_json()
    print(format_runs(case.name, result.runs, case.expected), file=table_out)
    print("\n".join(summary_lines(cv.verdict, result.runs)), file=table_out)
    print("\n" + format_solutions(result, cv, args.all), file=table_out)
    if args.csv == "-":
        sys.stdout.write(csv_text(result, cv, args.all))
    elif args.csv:
        from .atomic import write_text_atomic
        write_text_atomic(args.csv, csv_text(result, cv, args.all))
        print(f"wrote {args.csv}", file=sys.stderr)
    if args.json == "-":
        json.dump(result.to_json(), sys.stdout, indent=1, allow_nan=False)
        sys.stdout.write("\n")
    elif args.json:
        result.write(args.json)
        sys.stdout.flush()
        print(f"wrote {args.json}", file=sys.stderr)
    bad = [r for r in result.runs if r.status in ("error", "timeout")]
    return 1 if bad else 0


MESSAGE_WIDTH = 100     # a longer run message is cut, with an ellipsis; the JSON has it whole


def format_runs(name: str, runs, expected=None) -> str:
    """A short plain-text table: one row per run."""
    head = f"{'label':<18} {'status':<15} {'solutions':>9} {'real':>5} {'time_s':>9}  message"
    lines = [f"case {name}" + (f" (expected: {expected.get('solutions', '?')} solutions, "
                               f"{expected.get('real', '?')} real)" if expected else ""),
             head, "-" * len(head)]
    for r in runs:
        t = f"{r.time_s:.3f}" if r.time_s is not None else "-"
        n = str(len(r.solutions)) if r.status == "ok" else "-"
        real = str(len(r.real)) if r.status == "ok" else "-"
        msg = " ".join((r.message or "").split())
        if len(msg) > MESSAGE_WIDTH:
            msg = msg[:MESSAGE_WIDTH - 1].rstrip() + "…"
        lines.append(f"{r.label:<18} {r.status:<15} {n:>9} {real:>5} {t:>9}  {msg}")
    return "\n".join(lines)


# ----------------------------------------------------------------------------- system

def cmd_system(args: argparse.Namespace) -> int:
    from . import formats
    from .case import load_case
    from .tidy import eliminated, tidy_system

    case = load_case(args.case)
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


# ----------------------------------------------------------------------------- ik

def _floats(text: str, n: int, field: str) -> np.ndarray:
    try:
        vals = [float(x) for x in text.replace(" ", "").split(",") if x != ""]
    except ValueError:
        raise InputError("command line", field, f"{text!r} is not a list of numbers") from None
    if len(vals) != n or not np.all(np.isfinite(vals)):
        raise InputError("command line", field, f"needs {n} finite numbers, got {len(vals)}")
    return np.array(vals)


def cmd_ik(args: argparse.Namespace) -> int:
    from .case import load_case
    from .geometry import UnreachableError, inverse_kinematics, platform_points, rotation_rpy

    case = load_case(args.case)
    if not case.is_mechanism:
        raise InputError(case.file, "geometry", "ik needs a mechanism case")
    mech = case.mechanism
    if args.w is not None:
        w = _floats(args.w, 9, "--w")
    else:
        p = _floats(args.pose, 6, "--pose")
        w = platform_points(mech, p[:3], rotation_rpy(*p[3:]))
    try:
        q = inverse_kinematics(mech, w)
    except UnreachableError as exc:
        raise InputError("command line", "--w" if args.w is not None else "--pose",
                         f"unreachable for case {case.name!r}: {exc}") from None
    print(f"case {case.name} ({mech.kind}): inputs that place C1..C3 at "
          f"w = [{', '.join(f'{x:.12g}' for x in w)}]")
    kind = mech.kind_object
    units = [unit for unit, _ in kind.input_columns(0.0)]
    nb = q.shape[1]
    heads = [f"{kind.input_symbol}" + (f" branch {b + 1}" if nb > 1 else "") + f" ({unit})"
             for unit in units for b in range(nb)]
    print(f"{'limb':<5} " + " ".join(f"{h:>22}" for h in heads))
    for i in range(3):
        cols = [dict(kind.input_columns(x)) for x in q[i]]
        print(f"{i + 1:<5} " + " ".join(f"{cols[b][unit]:>22.14f}"
                                        for unit in units for b in range(nb)))
    return 0


# ----------------------------------------------------------------------------- solvers

def cmd_solvers(args: argparse.Namespace) -> int:
    from . import registry

    hidden = 0
    for e in registry.entries().values():
        if e.cls is not None and e.cls.test_only and not args.all:
            hidden += 1
            continue
        why = e.availability()
        state = "available" if why is None else "unavailable"
        role = "" if e.default else " [not in the default set]"
        summary = e.cls.summary if e.cls is not None else ""
        print(f"{e.name:<18} {state:<12} {summary}{role}")
        if why:
            print(f"{'':<18} why: {why}")
        elif e.cls is not None and e.cls.options:
            opts = ", ".join(f"{k}={o.default!r}" for k, o in e.cls.options.items())
            print(f"{'':<18} options: {opts}")
    if hidden:
        print(f"({hidden} test-only solvers not shown: `rrs3bench solvers --all`)")
    return 0
