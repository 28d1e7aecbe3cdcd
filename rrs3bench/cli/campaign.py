"""`rrs3bench campaign run|report|diff|export` (registered with rrs3bench.cli.main)."""

from __future__ import annotations

import argparse
import sys
import time
import warnings
from pathlib import Path

from ..errors import InputError, InputWarning


def add_command(sub) -> None:
    from .options import Parser

    c = sub.add_parser("campaign", help="campaigns: many FKPs x solvers x seeds on Dask")
    cs = c.add_subparsers(dest="campaign_command", required=True, parser_class=Parser)

    r = cs.add_parser("run", help="run (or resume) a campaign into a Parquet store")
    r.add_argument("file", help="a campaign file (campaigns/*.toml)")
    r.add_argument("--store", metavar="DIR", help="store directory (default: stores/NAME)")
    r.add_argument("--scheduler", metavar="ADDRESS",
                   help="an existing Dask scheduler, e.g. tcp://HOST:8786")
    r.add_argument("--workers", type=int, metavar="N",
                   help="LocalCluster worker processes (default: the number of cores)")
    r.add_argument("--no-progress", action="store_true", help="no progress bars")
    r.set_defaults(func=cmd_run)

    p = cs.add_parser("report", help="Markdown report (and PNG figures) of a store, or an "
                                     "HTML page to explore it")
    p.add_argument("store", help="a campaign store (the --store of campaign run)")
    p.add_argument("-o", "--output", metavar="FILE.md",
                   help="default: stdout, no figures (none with --html alone)")
    p.add_argument("--html", metavar="FILE.html",
                   help="also (or only) one self-contained HTML page with interactive maps")
    p.set_defaults(func=cmd_report)

    d = cs.add_parser("diff", help="compare two stores point by point (exit 1 on changes)")
    d.add_argument("store_a", help="a campaign store")
    d.add_argument("store_b", help="another store of the same campaign's points")
    d.add_argument("--tol", type=float, default=1e-6,
                   help="distance (max-norm, relative to the length scale) within which two "
                        "solutions are the same (default 1e-6)")
    d.set_defaults(func=cmd_diff)

    e = cs.add_parser("export", help="one point of a store as a case file")
    e.add_argument("store", help="a campaign store")
    e.add_argument("point", type=int, help="the point's number (the `point` column)")
    e.add_argument("-o", "--output", required=True, metavar="CASE.toml",
                   help="the case file to write")
    e.set_defaults(func=cmd_export)


def cmd_run(args: argparse.Namespace) -> int:
    if not args.scheduler:      # before the imports below, so that the two overlap
        from ..campaign.forkserver import start_early

        start_early()
    from ..campaign.execute import run_campaign, start_client
    from ..campaign.spec import load_campaign
    from ..store.parquet import Store

    if args.scheduler and args.workers is not None:
        raise InputError("command line", "--workers", "not with --scheduler (the cluster's "
                                                      "workers are used)")
    if args.workers is not None and args.workers < 1:
        raise InputError("command line", "--workers", "must be at least 1")
    from ..store.outpath import output_tree

    camp = load_campaign(args.file)         # the base case's warnings show here, once
    store_path = args.store or str(Path("stores") / camp.name)
    output_tree(store_path, "--store")
    store = Store(store_path)
    store.open_for(camp, _versions(camp))
    t0 = time.perf_counter()
    client, cluster = start_client(args.scheduler, args.workers)
    try:
        with warnings.catch_warnings():
            # every point is a case validated on its own: one warning of the base case
            # (above) is enough, not one per point
            warnings.simplefilter("ignore", InputWarning)
            summary = run_campaign(camp, store, client, progress=not args.no_progress,
                                   cluster=cluster)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - t0
    counts = _status_counts(store)
    print(f"campaign {camp.name}: {camp.n_points} points, {summary.runs_done} runs made now "
          f"in {summary.tasks} tasks ({wall:.1f} s), store {store.path}", file=sys.stderr)
    line = "runs in the store: " + (", ".join(f"{k} {v}" for k, v in sorted(counts.items()))
                                    or "none")
    skipped = _invalid_points(store)
    if skipped:
        line += f"; {skipped}"
    print(line, file=sys.stderr)
    return 1 if counts.get("error", 0) or counts.get("timeout", 0) else 0


def _invalid_points(store) -> str | None:
    """`15 invalid points skipped (first: point 3: FIELD: why; ...)`, or None: the points
    whose case failed validation have no runs, and the summary must not hide them."""
    t = store.read("points", ["point", "status", "reason"])
    if t.num_rows == 0:
        return None
    bad = [(p, r) for p, s, r in zip(t["point"].to_pylist(), t["status"].to_pylist(),
                                     t["reason"].to_pylist(), strict=True) if s == "invalid"]
    if not bad:
        return None
    p, why = min(bad, key=lambda x: x[0])
    n = len(bad)
    return (f"{n} invalid point{'s' if n != 1 else ''} skipped (first: point {p}: {why}; "
            "`campaign report` lists them)")


def _status_counts(store) -> dict[str, int]:
    t = store.read("runs", ["status"])
    if t.num_rows == 0:
        return {}
    vals = t["status"].value_counts().to_pylist()
    return {v["values"]: v["counts"] for v in vals}


def _versions(camp) -> dict[str, str | None]:
    """Each label's solver version, asked in the main process where that is safe (no backend
    import: phcpy prints a banner), else None."""
    from ..solve.registry import get

    out: dict[str, str | None] = {}
    for s in camp.specs:
        entry = get(s.name)
        out[s.label] = None
        if entry is None or entry.cls is None or s.name == "phcpy":
            continue
        try:
            out[s.label] = entry.cls().version() if entry.availability() is None else None
        except Exception:
            out[s.label] = None
    return out


def cmd_report(args: argparse.Namespace) -> int:
    from ..campaign.report import write_report
    from ..store.outpath import output_file

    if args.output:
        output_file(args.output, "-o")
    if args.html:
        html = output_file(args.html, "--html")
        if args.output and html.resolve() == Path(args.output).resolve():
            raise InputError("command line", "--html", f"{args.html!r} is also the -o file; "
                             "give the page another name")
    return write_report(args.store, args.output, args.html)


def cmd_diff(args: argparse.Namespace) -> int:
    from ..check.store_diff import diff_stores

    if not args.tol > 0:
        raise InputError("command line", "--tol", "must be positive")
    return diff_stores(args.store_a, args.store_b, args.tol)


def cmd_export(args: argparse.Namespace) -> int:
    from ..campaign.export import export_point
    from ..store.outpath import output_file

    output_file(args.output, "-o")
    export_point(args.store, args.point, args.output)
    print(f"wrote {args.output}", file=sys.stderr)
    return 0


