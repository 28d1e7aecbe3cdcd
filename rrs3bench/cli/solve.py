"""`rrs3bench solve CASE`: every chosen solver on one case, the runs, the verdict and the merged
solutions (text, CSV, JSON)."""

from __future__ import annotations

import argparse
import json
import sys

from ..errors import InputError
from .options import CASE_HELP, add_solver_options


def add_command(sub) -> None:
    s = sub.add_parser("solve", help="solve a case with one or more solvers")
    s.add_argument("case", help=CASE_HELP)
    add_solver_options(s)
    s.add_argument("--json", metavar="FILE", help="write the result JSON here ('-': stdout)")
    s.add_argument("--all", action="store_true",
                   help="list the complex solutions too (default: the real ones)")
    s.add_argument("--csv", metavar="FILE",
                   help="write the listed solutions as CSV (one row each; '-': stdout)")
    s.add_argument("--phc", metavar="FILE",
                   help="write the system and every merged solution (complex ones too) in "
                        "PHCpack's format ('-': stdout)")
    s.set_defaults(func=cmd_solve)


def cmd_solve(args: argparse.Namespace) -> int:
    from ..store.outpath import output_file
    from .options import load_case_arg, solver_specs

    # Every check before the solve, and before the heavy imports (SymPy, SciPy: seconds), so
    # that bad input answers at once.
    outputs = (("--json", args.json), ("--csv", args.csv), ("--phc", args.phc))
    to_stdout = [flag for flag, val in outputs if val == "-"]
    if len(to_stdout) > 1:
        raise InputError("command line", to_stdout[-1],
                         f"{' and '.join(to_stdout)} cannot both go to stdout")
    for flag, val in outputs:
        if val and val != "-":
            output_file(val, flag)
    case = load_case_arg(args.case)
    specs = solver_specs(args)

    from ..check.verdict import summary_lines
    from ..report.listing import csv_text, format_solutions, merged
    from ..solve.progress import Progress
    from ..solve.runner import solve_case

    table_out = sys.stderr if to_stdout else sys.stdout
    progress = Progress("solve", len(specs))
    try:
        result = solve_case(case, specs, seed=args.seed, timeout=args.timeout,
                            on_done=lambda c, r: progress.done(c.name, r))
    finally:
        progress.close()
    cv = merged(result)               # certified: the verdict comes with it
    result.verdict = cv.verdict.to_json()
    phc = None
    if args.phc:
        from ..report.phcout import phc_text
        phc, notes = phc_text(result, cv)
        for note in notes:
            print(f"rrs3bench: --phc: {note}", file=sys.stderr)
    closed = None
    try:
        print(format_runs(case.name, result.runs, case.expected), file=table_out)
        print("\n".join(summary_lines(cv.verdict, result.runs)), file=table_out)
        print("\n" + format_solutions(result, cv, args.all), file=table_out)
        if args.csv == "-":
            sys.stdout.write(csv_text(result, cv, args.all))
        if args.json == "-":
            json.dump(result.to_json(), sys.stdout, indent=1, allow_nan=False)
            sys.stdout.write("\n")
        if args.phc == "-":
            sys.stdout.write(phc)
        sys.stdout.flush()
    except BrokenPipeError as exc:
        # the reader of stdout went away (`| head -3`): the files are written all the same,
        # then rrs3bench.cli.main ends quietly
        closed = exc
    if args.csv and args.csv != "-":
        from ..store.atomic import write_text_atomic
        write_text_atomic(args.csv, csv_text(result, cv, args.all))
        print(f"wrote {args.csv}", file=sys.stderr)
    if args.phc and args.phc != "-":
        from ..store.atomic import write_text_atomic
        write_text_atomic(args.phc, phc)
        print(f"wrote {args.phc}", file=sys.stderr)
    if args.json and args.json != "-":
        result.write(args.json)
        print(f"wrote {args.json}", file=sys.stderr)
    if closed is not None:
        raise closed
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
