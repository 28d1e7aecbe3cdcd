"""`rrs3bench bench`: the same FKP cases (default, T2, N seeded random geometries) through several
solvers in one run (one worker per solver, so a time is the solve's `time_s`, without the
worker's start), per solver the median and worst time per FKP, the solutions found, and the
ratio to phcpy's median; the parameter homotopy on sweeps of neighbouring inputs; optionally
(--families) the total-degree homotopy against phcpy on cases/benchmarks.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

from ..errors import InputError
from ..store.status import RunStatus
from .options import add_solver_options, solver_specs

#: Cases per solver when not given by --limit (Bertini takes ~5 s a solve).
DEFAULT_LIMITS = {"bertini": 10}


def add_command(sub: argparse._SubParsersAction) -> None:
    b = sub.add_parser("bench", help="time solvers on the same FKP cases (and the parameter "
                                     "homotopy, and optionally the benchmark families)")
    add_solver_options(b, "every available default one")
    b.add_argument("--random", type=int, default=50, metavar="N",
                   help="number of seeded random geometries (default 50)")
    b.add_argument("--random-seed", type=int, default=2026, metavar="N",
                   help="seed of the random geometries (default 2026)")
    b.add_argument("--limit", action="append", default=[], metavar="LABEL=N",
                   help="solve only the first N cases with this solver (default bertini=10)")
    b.add_argument("--sweep", type=int, default=10, metavar="K",
                   help="parameter homotopy: K steps of neighbouring inputs per case")
    b.add_argument("--sweep-step", type=float, default=0.01, metavar="RAD",
                   help="parameter homotopy: input change per step, radians on each q_i")
    b.add_argument("--no-parameter", action="store_true", help="skip the parameter homotopy")
    b.add_argument("--families", action="store_true",
                   help="also total-degree homotopy vs phcpy on cases/benchmarks (cyclic-6 "
                        "included: slow)")
    b.add_argument("--corpus", action="store_true",
                   help="also the homotopy (multi-homogeneous start) against phcpy on "
                        "cases/phcpack-demo: per system paths, solutions, time, and the total")
    b.add_argument("--corpus-dir", metavar="DIR", help="with --corpus: the cases of DIR (e.g. "
                   "every demo system imported by tools/import_phcpack_demo.py --all) instead "
                   "of cases/phcpack-demo")
    b.add_argument("--start", default=None, help="with --corpus: the homotopy's start option "
                   "(default: its own default)")
    b.set_defaults(func=cmd_bench)


def _limits(args: argparse.Namespace, labels: Sequence[str], names: dict[str, str]
            ) -> dict[str, int | None]:
    out: dict[str, int | None] = {}
    for label in labels:
        out[label] = DEFAULT_LIMITS.get(names[label])
    for item in args.limit:
        label, eq, n = item.partition("=")
        if not eq or label not in out:
            raise InputError("command line", "--limit", f"{item!r} is not LABEL=N for a "
                                                        f"solver of this run")
        try:
            out[label] = int(n)
        except ValueError:
            raise InputError("command line", "--limit", f"{item!r}: N must be an integer"
                             ) from None
    return out


def _stats(times: list[float]) -> tuple[float, float]:
    return (statistics.median(times), max(times)) if times else (float("nan"), float("nan"))


def cmd_bench(args: argparse.Namespace) -> int:
    from ..model.case import load_case
    from ..model.randomcase import random_cases
    from ..solve.runner import SolverSpec, solve_cases

    specs = solver_specs(args)
    if not args.solver and any(s.name == "sylvester" for s in specs):
        # the default set also measures sylvester's floating-point fast path
        specs.append(SolverSpec("sylvester-float", "sylvester", {"method": "float"}))
    if args.random < 0:
        raise InputError("command line", "--random", "must be non-negative")
    limits = _limits(args, [s.label for s in specs], {s.label: s.name for s in specs})
    cases = [load_case("default"), load_case("t2")] + random_cases(args.random,
                                                                  args.random_seed)
    print(f"bench: {len(cases)} FKP cases (default, t2, {args.random} random geometries, "
          f"seed {args.random_seed}); solver seed {args.seed}", flush=True)
    rows: list[dict[str, Any]] = []
    from ..solve.progress import Progress

    total = sum(len(cases) if limits[s.label] is None else min(limits[s.label], len(cases))
                for s in specs)
    progress = Progress("bench", total)
    for spec in specs:
        todo = cases[:limits[spec.label]] if limits[spec.label] is not None else cases
        t0 = time.perf_counter()
        try:
            res = solve_cases(todo, [spec], seed=args.seed, timeout=args.timeout,
                              on_done=lambda c, r: progress.done(c.name, r))
        finally:
            progress.close()
        runs = [r.runs[0] for r in res]
        ok = [r for r in runs if r.status == RunStatus.OK]
        times = [r.time_s for r in ok if r.time_s is not None]
        med, worst = _stats(times)
        rows.append({"label": spec.label, "cases": len(todo), "ok": len(ok),
                     "median": med, "worst": worst,
                     "solutions": sum(len(r.solutions) for r in ok),
                     "all16": sum(len(r.solutions) == 16 for r in ok),
                     "dups": sum(r.duplicates for r in ok),
                     "status": _status_counts(runs), "wall": time.perf_counter() - t0})
        print(f"  {spec.label}: done in {rows[-1]['wall']:.1f} s", file=sys.stderr, flush=True)
    ref = next((r["median"] for r in rows if r["label"] == "phcpy"), None)
    print()
    print(f"{'solver':<18}{'cases':>6}{'ok':>5}{'median ms':>11}{'worst ms':>10}"
          f"{'solutions':>11}{'all 16':>8}{'dups':>6}{'/ phcpy':>9}  status")
    print("-" * 96)
    for r in rows:
        ratio = f"{r['median'] / ref:.4f}" if ref else "-"
        print(f"{r['label']:<18}{r['cases']:>6}{r['ok']:>5}{1e3 * r['median']:>11.1f}"
              f"{1e3 * r['worst']:>10.1f}{r['solutions']:>11}{r['all16']:>8}{r['dups']:>6}"
              f"{ratio:>9}  "
              f"{r['status']}")
    if ref:
        print("(all 16: cases with 16 distinct solutions; dups: path ends on a solution already "
              "found, summed;\n / phcpy: the solver's median time over phcpy's median time in "
              "this run)")
    if not args.no_parameter:
        _sweeps(cases, args)
    if args.families:
        _families(args)
    if args.corpus:
        _corpus(args)
    return 0


@runtime_checkable
class SweepBench(Protocol):
    """A solver that `bench` can time on a sweep: move each mechanism's solutions `steps`
    times by `step` on every input; lines to print, or None when it has nothing to show."""

    def sweep_report(self, mechanisms: list, steps: int, step: float,
                     seed: int) -> list[str] | None: ...


def _sweeps(cases, args: argparse.Namespace) -> None:
    """Each default solver that offers a sweep (a `sweep_report` method, see SweepBench:
    moving a case's solutions along neighbouring inputs, e.g. homotopy's parameter homotopy)
    prints its timing. The sweep is this bench's hook, not part of the Solver interface."""
    from ..solve import registry

    mechs = [c.mechanism for c in cases if c.is_mechanism]
    for entry in registry.entries().values():
        if entry.cls is None or not entry.default or entry.availability() is not None:
            continue
        solver = entry.cls()
        if not isinstance(solver, SweepBench):
            continue
        lines = solver.sweep_report(mechs, args.sweep, args.sweep_step, args.seed)
        if lines:
            print()
            print("\n".join(lines))


def _status_counts(runs) -> str:
    counts: dict[str, int] = {}
    for r in runs:
        counts[r.status] = counts.get(r.status, 0) + 1
    return ", ".join(f"{k} {v}" for k, v in counts.items())


def _families(args: argparse.Namespace) -> None:
    from ..model.case import list_cases, load_case
    from ..solve.runner import SolverSpec, solve_cases

    cases = [load_case(p) for p in list_cases() if p.parent.name == "benchmarks"]
    specs = [SolverSpec("homotopy", "homotopy"), SolverSpec("phcpy", "phcpy")]
    from ..solve.progress import Progress

    progress = Progress("bench", len(cases) * len(specs))
    try:
        res = solve_cases(cases, specs, seed=args.seed, timeout=max(args.timeout, 900.0), jobs=1,
                          on_done=lambda c, r: progress.done(c.name, r))
    finally:
        progress.close()
    print()
    print("benchmark families (homotopy: total degree, projective; phcpy: blackbox)")
    print(f"{'case':<12}{'paths':>7}{'homotopy':>10}{'time s':>9}{'phcpy':>8}{'time s':>9}")
    for case, rf in zip(cases, res, strict=True):
        h, p = rf.run("homotopy"), rf.run("phcpy")

        def cell(r) -> tuple[str, str]:
            if r.status != RunStatus.OK:
                return r.status, "-"
            return str(len(r.solutions)), f"{r.time_s:.2f}"

        paths = (h.paths or {}).get("tracked") if h.status == RunStatus.OK else None
        hc, ht = cell(h)
        pc, pt = cell(p)
        print(f"{case.name:<12}{paths or '-':>7}{hc:>10}{ht:>9}{pc:>8}{pt:>9}")


def _corpus(args: argparse.Namespace) -> None:
    """PHCpack's demo systems: the homotopy (its default start, or --start) next to phcpy, and
    the totals."""
    from pathlib import Path

    from ..check.regular_missed import regular_missed
    from ..model.case import CASES_DIR, load_case
    from ..solve.runner import SolverSpec, solve_cases

    folder = Path(args.corpus_dir) if getattr(args, "corpus_dir", None) else (
        CASES_DIR / "phcpack-demo")
    cases = [load_case(p) for p in sorted(folder.glob("*.toml"))]
    hopts = {"start": args.start} if getattr(args, "start", None) else {}
    specs = [SolverSpec("homotopy", "homotopy", hopts), SolverSpec("phcpy", "phcpy")]
    res = solve_cases(cases, specs, seed=args.seed, timeout=max(args.timeout, 300.0),
                      jobs=1)     # one at a time: the times are compared
    print()
    start = getattr(args, "start", None) or ("default (the fewest paths: multi-homogeneous or "
                                             "polyhedral)")
    print(f"PHCpack demo corpus (homotopy: start {start}, compiled; phcpy: blackbox)")
    print(f"{'case':<11}{'D':>6}{'paths':>7}{'homotopy':>10}{'time s':>9}{'phcpy':>8}"
          f"{'time s':>9}{'published':>10}{'missed':>7}  start")
    missed_in: list[str] = []
    tot_h = tot_p = 0.0
    times_h: list[float] = []
    times_p: list[float] = []
    for case, rf in zip(cases, res, strict=True):
        h, p = rf.run("homotopy"), rf.run("phcpy")
        paths = (h.paths or {}).get("tracked") if h.status == RunStatus.OK else None
        deg = (h.info or {}).get("total_degree", "-")
        hc = str(len(h.solutions)) if h.status == RunStatus.OK else h.status
        pc = str(len(p.solutions)) if p.status == RunStatus.OK else p.status
        ht = h.time_s if h.time_s is not None else float("nan")
        pt = p.time_s if p.time_s is not None else float("nan")
        tot_h += 0.0 if ht != ht else ht
        tot_p += 0.0 if pt != pt else pt
        sols = ((case.published or {}).get("counts") or {}).get("sols", "-")
        start = (h.info or {}).get("start", "-")
        if ht == ht:
            times_h.append(ht)
        if pt == pt:
            times_p.append(pt)
        missed = "-"
        if h.status == RunStatus.OK and p.status == RunStatus.OK:
            missed = str(len(regular_missed(h, p)))
            if missed != "0":
                missed_in.append(f"{case.name} ({missed})")
        print(f"{case.name:<11}{deg:>6}{paths or '-':>7}{hc:>10}{ht:>9.2f}{pc:>8}{pt:>9.2f}"
              f"{sols:>10}{missed:>7}  {start}")
    ratio = tot_h / tot_p if tot_p else float("nan")
    print(f"{'total':<11}{'':>6}{'':>7}{'':>10}{tot_h:>9.2f}{'':>8}{tot_p:>9.2f}"
          f"   homotopy/phcpy = {ratio:.2f}")
    med_h = statistics.median(times_h) if times_h else float("nan")
    med_p = statistics.median(times_p) if times_p else float("nan")
    print(f"{'median':<11}{'':>6}{'':>7}{'':>10}{med_h:>9.2f}{'':>8}{med_p:>9.2f}"
          f"   homotopy/phcpy = {med_h / med_p if med_p else float('nan'):.2f}")
    print("missed: phcpy's regular solutions (condition < 1e8, judged by the core) that the "
          "homotopy did not find; " + (", ".join(missed_in) if missed_in
                                       else "none on any system where both ran"))
