"""`rrs3bench report CASE... [--solver [LABEL=]NAME]... [--option ...] [--seed N] [--timeout S]
[--from RESULTS.json]... [--tol X] [-o FILE.md | -o DIR]`.

Runs the solvers on the cases (one worker per solver for all cases, rrs3bench.solve.runner) or reads
result files, and writes one Markdown report per case with its figures and its result JSON
beside it (FILE.json), so that `--from FILE.json` regenerates it. Exit 0 when every report was
written (failed runs are shown in it), 2 for bad input.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ..errors import InputError
from .options import CASE_HELP, add_solver_options, load_case_arg, solver_specs

DEFAULT_DIR = Path("reports")


def add_command(subparsers) -> None:
    r = subparsers.add_parser("report", help="run the solvers (or read results) and write a "
                              "Markdown report with tables, certificates and figures")
    r.add_argument("case", nargs="*", help=CASE_HELP + " (repeatable; optional with "
                   "--from), or one folder of cases (then -o OUT/ is a folder with one report "
                   "per case and index.md)")
    add_solver_options(r)
    r.add_argument("--from", dest="from_", action="append", default=[], metavar="RESULTS.json",
                   help="report on a result file instead of running solvers (repeatable)")
    r.add_argument("--tol", type=float, default=None, metavar="X",
                   help="matching tolerance relative to the length scale (default 1e-6)")
    r.add_argument("-o", "--output", metavar="FILE.md|DIR",
                   help="the report file (one case) or folder (default: reports/CASE.md)")
    r.set_defaults(func=cmd_report)


def _targets(names: list[str], output: str | None) -> list[Path]:
    """The report file of each case (named by rrs3bench.report.corpus.report_name), its
    folder checked: it exists or can be made, and is writable."""
    from ..report.corpus import report_name
    from ..store.outpath import output_dir, output_file

    if output is None:
        output_dir(str(DEFAULT_DIR), "-o")
        return [DEFAULT_DIR / f"{report_name(n)}.md" for n in names]
    out = Path(output)
    if len(names) == 1 and out.suffix.lower() == ".md":
        return [output_file(output, "-o")]
    if out.suffix.lower() == ".md":
        raise InputError("command line", "-o", f"{len(names)} cases need a folder, not "
                         f"the file {output!r}")
    output_dir(output, "-o")
    return [out / f"{report_name(n)}.md" for n in names]


def _check_folder_output(args: argparse.Namespace) -> None:
    """`report FOLDER`: the output folder (the one rrs3bench.report.corpus.output_folder
    picks: -o, else the --from folder, else reports/FOLDERNAME) is checked before anything
    is loaded or solved."""
    from ..store.outpath import output_dir

    if args.output:
        output_dir(args.output, "-o")
    elif args.from_:
        if Path(args.from_[0]).is_dir():
            output_dir(args.from_[0], "--from")
    else:
        output_dir(str(DEFAULT_DIR / Path(args.case[0]).resolve().name), "-o")


def cmd_report(args: argparse.Namespace) -> int:
    from ..store.result import ResultFile
    from ..tolerance import MATCH_TOL

    tol = MATCH_TOL if args.tol is None else args.tol
    if not (tol > 0):
        raise InputError("command line", "--tol", "must be positive")
    if len(args.case) == 1 and Path(args.case[0]).is_dir():
        from ..report.corpus import report_dir
        _check_folder_output(args)
        return report_dir(args, tol, None if args.from_ else solver_specs(args))
    if args.from_:
        if args.solver or args.option:
            raise InputError("command line", "--from", "takes no --solver or --option "
                             "(the runs are in the file)")
        results = [ResultFile.read(p) for p in args.from_]
        if args.case:
            if len(args.case) != len(results):
                raise InputError("command line", "case", f"{len(args.case)} case(s) for "
                                 f"{len(results)} --from file(s)")
            for arg, res, path in zip(args.case, results, args.from_, strict=True):
                name = load_case_arg(arg).name
                if name != res.case.get("name"):
                    raise InputError(path, "case.name", f"is {res.case.get('name')!r}, "
                                     f"not the case {name!r} given on the command line")
        sources = [Path(p).resolve() for p in args.from_]
    else:
        if not args.case:
            raise InputError("command line", "case", "give a case (or --from RESULTS.json)")
        cases = [load_case_arg(c) for c in args.case]
        names = [c.name for c in cases]
        if len(set(names)) != len(names):
            raise InputError("command line", "case", "the same case twice: " + ", ".join(names))
        targets = dict(zip(names, _targets(names, args.output), strict=True))  # before solving
        specs = solver_specs(args)
        from ..solve.progress import Progress
        from ..solve.runner import solve_cases
        from ..store.result import case_block, provenance

        progress = Progress("report", len(cases) * len(specs))
        pending: dict[str, dict[str, object]] = {n: {} for n in names}
        meta = dict(provenance(), seed=args.seed)

        def done(case, run) -> None:
            progress.done(case.name, run)
            runs = pending[case.name]
            runs[run.label] = run
            if len(runs) == len(specs):        # the case is complete: its report now
                res = ResultFile(case_block(case), [runs[s.label] for s in specs], meta)
                progress.close()
                _write_one(res, targets[case.name], None, tol)

        try:
            solve_cases(cases, specs, seed=args.seed, timeout=args.timeout, on_done=done,
                        on_start=lambda c, label: progress.started(c.name, label))
        finally:
            progress.close()
        return 0
    names = [str(r.case.get("name")) for r in results]
    if len(set(names)) != len(names):
        raise InputError("command line", "case", "the same case twice: " + ", ".join(names))
    for res, target, src in zip(results, _targets(names, args.output), sources, strict=True):
        _write_one(res, target, src, tol)
    return 0


def _write_one(res, target: Path, src: Path | None, tol: float) -> None:
    """One case's report, figures and JSON (the JSON not when it is the --from file itself)."""
    from ..report.builder import write_report

    same = src is not None and target.with_suffix(".json").resolve() == src
    written, warnings = write_report(res, target, tol, write_json=not same)
    for w in warnings:
        print(f"report: {res.case.get('name')}: warning: {w}", file=sys.stderr)
    extra = [str(p) for p in written.figures] + ([str(written.json)] if written.json else [])
    print(f"wrote {written.markdown} ({', '.join(extra)})", file=sys.stderr)
