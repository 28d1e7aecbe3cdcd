"""`rrs3bench report DIR [-o OUT/]`: every case in a folder (not recursive), one report per case
written as soon as its runs are in, and OUT/index.md: the published table (n, D, bz, mv, #sols,
as PHCpack's Demo READ_ME prints them) side by side with the toolkit's numbers (D and an
m-homogeneous Bézout number computed here, phcpy's mixed volume) and, per solver, the finite
solutions found, the real ones, how many published solutions it matched and to how many digits,
and its time; a count that differs from the published one is flagged with the reason found.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.case import Case, load_case
from ..model.phcfile import looks_like_phc
from ..store.result import ResultFile, Run, case_block, provenance
from .markdown import table
from .published_solutions import (
    PUBLISHED_TOL,
    RCO_REGULAR,
    flags,
    match_run,
)

# ----------------------------------------------------------------------------- names

#: Suffixes of PHCpack input files that a case named after its file carries in its name.
PHC_SUFFIXES = (".phc",)


def report_name(case_name: str) -> str:
    """The stem of a case's report files (STEM.md, STEM-<var>.png, STEM.json): its name,
    without the suffix of the PHCpack file it is named after (circ.phc: circ.md, not
    circ.phc.md)."""
    for suffix in PHC_SUFFIXES:
        if case_name.lower().endswith(suffix) and len(case_name) > len(suffix):
            return case_name[:-len(suffix)]
    return case_name


def folder_title(folder: Path) -> str:
    """The name an index calls a folder of cases by (`report .` names the current folder)."""
    return folder.resolve().name or str(folder.resolve())


# ----------------------------------------------------------------------------- the folder

def case_files(folder: Path) -> list[Path]:
    """The regular files of the folder that are cases: *.toml, or PHCpack files."""
    if not folder.is_dir():
        raise InputError(str(folder), None, "not a folder")
    out = []
    for p in sorted(folder.iterdir()):
        if p.is_file() and not p.name.startswith(".") and (
                p.suffix.lower() == ".toml" or looks_like_phc(p)):
            out.append(p)
    if not out:
        raise InputError(str(folder), None, "no case files (*.toml or PHCpack files) in it")
    return out


def output_folder(folder: Path, output: str | None) -> Path:
    """OUT (created when its parent exists), default reports/DIRNAME/."""
    out = Path(output) if output else Path("reports") / folder.resolve().name
    if out.exists() and not out.is_dir():
        raise InputError("command line", "-o", f"{str(out)!r} exists and is not a folder")
    if not out.exists():
        if not out.parent.is_dir():
            raise InputError("command line", "-o", f"no folder {str(out.parent)!r} to create "
                                                   f"{out.name!r} in")
        out.mkdir()
    return out


# ----------------------------------------------------------------------------- matching

_TERMS: dict[tuple, list[tuple[np.ndarray, np.ndarray]]] = {}


# ----------------------------------------------------------------------------- index

def _ours(case: Case) -> dict[str, Any]:
    from ..model.bezout import best_partition
    from ..model.problem import build_system

    system = build_system(case)
    bz, part = best_partition(system.polys, system.n)
    return {"n": system.n, "D": system.total_degree, "bz": bz,
            "partition": [[system.variables[k] for k in g] for g in part]}


def index_markdown(folder: Path, entries: list[tuple[Case, list[Run] | None, dict, Any]],
                   labels: list[str]) -> str:
    """OUT/index.md: PHCpack's table beside ours when the cases publish counts or solutions,
    else (a folder of the toolkit's own cases) the expected counts beside each run's and the
    verdict."""
    if not any((c.published or {}).get("counts") or (c.published or {}).get("solutions")
               for c, _, _, _ in entries if not c.is_mechanism):
        return _own_index(folder, entries, labels)
    head = ["case", "n", "D", "bz (published)", "bz (ours)", "mv (published)", "mv (phcpy)",
            "#sols (published)"]
    with_msolve = _any_msolve(entries)
    if with_msolve:
        head.append("msolve degree")
    for lab in labels:
        head += [f"{lab} found", f"{lab} real", f"{lab} matched", f"{lab} digits",
                 f"{lab} time_s"]
    head += ["verdict"]
    rows, notes = [], []
    for case, runs, ours, verdict in entries:
        pub = (case.published or {}).get("counts", {})
        mv = None
        by = {r.label: r for r in runs or []}
        ph = by.get("phcpy")
        if ph is not None and ph.info:
            mv = (ph.info.get("root_counts") or {}).get("mixed_volume")
        gen = (case.published or {}).get("generating")
        sols = pub.get("sols")
        row = [f"[{case.name}]({report_name(case.name)}.md)", ours.get("n", "–"),
               ours.get("D", "–"),
               pub.get("bz", "–"), ours.get("bz", "–"), pub.get("mv", "–"),
               "–" if mv is None else mv,
               ("–" if sols is None else sols) if not gen else
               f"{sols if sols is not None else '?'} ({len(case.published['solutions'])} "
               f"generating listed)"]
        if with_msolve:
            row.append(msolve_cell(runs or []))
        for lab in labels:
            r = by.get(lab)
            if r is None or r.status != "ok":
                row += [r.status if r is not None else "–", "", "", "", ""]
                continue
            m = match_run(case, r)
            row += [len(r.solutions), len(r.real),
                    "–" if m is None else f"{m.matched}/{m.required}",
                    "–" if m is None or m.digits is None else f"{m.digits:.1f}",
                    "–" if r.time_s is None else f"{r.time_s:.2f}"]
        row.append(verdict_text(verdict, runs or []))
        rows.append(row)
        fl = flags(case, runs or [])
        note = (case.published or {}).get("note")
        # a homotopy run that tracked the multi-homogeneous start's paths, at least twice the
        # mixed volume (its default start takes the polyhedral one when that has fewer, unless
        # the mixed-cell search spent its budget)
        far_runs = [r for r in runs or [] if r.solver == "homotopy" and r.status == "ok"
                    and (r.info or {}).get("start") == "multihomogeneous" and mv is not None
                    and ((r.paths or {}).get("tracked") or 0) >= 2 * mv]
        far = bool(far_runs)
        if note or fl or far or ("bz" in pub and "bz" in ours and ours["bz"] < pub["bz"]):
            lines = [f"- **{case.name}**:"]
            for r in far_runs:
                tracked = r.paths["tracked"]
                lines.append(f"  - {r.label} tracked the multi-homogeneous start's {tracked} "
                             f"paths, {tracked / mv:.1f}× the mixed volume {mv} (a polyhedral "
                             f"start would track {mv})")
            if note:
                lines.append(f"  - source: {note}")
            if "bz" in pub and "bz" in ours and ours["bz"] < pub["bz"]:
                lines.append(f"  - our m-homogeneous Bézout number {ours['bz']} (partition "
                             f"{_part(ours['partition'])}) is below the published {pub['bz']} "
                             f"(PHCpack's heuristic)")
            lines += [f"  - ⚠ {f}" for f in fl]
            notes.append("\n".join(lines))
    text = [f"# {folder_title(folder)}: published counts and solutions reproduced\n",
            "n, D (total degree) and bz (m-homogeneous Bézout number, the smallest over every "
            "partition of the variables, for n ≤ 8) are computed here; mv is the mixed volume "
            "phcpy reports; the published columns are the source's table (PHCpack's Demo "
            "READ_ME) — #sols counts isolated solutions in (C*)^n. Per solver: distinct finite "
            "solutions found, real ones, published regular solutions (PHCpack's rco > "
            f"{RCO_REGULAR:g}) matched within {PUBLISHED_TOL:g} relative, the worst agreement "
            "of the matched ones in significant digits, and the solve time."
            + (MSOLVE_NOTE if with_msolve else "") + VERDICT_NOTE + "\n",
            table(head, rows), ""]
    if notes:
        text += ["## Differences and notes\n", "\n".join(notes), ""]
    return "\n".join(text)


def _own_index(folder: Path, entries: list[tuple[Case, list[Run] | None, dict, Any]],
               labels: list[str]) -> str:
    head = ["case", "expected (real)"]
    with_msolve = _any_msolve(entries)
    if with_msolve:
        head.append("msolve degree")
    for lab in labels:
        head += [f"{lab} found (real)", f"{lab} missed", f"{lab} time_s"]
    head += ["verdict"]
    rows = []
    for case, runs, _, v in entries:
        from ..check.verdict import verdict_of

        exp = case.expected or {}
        v = v if v is not None else verdict_of(case, runs or [])
        by = {r.label: r for r in runs or []}
        row = [f"[{case.name}]({report_name(case.name)}.md)",
               f"{exp['solutions']} ({exp.get('real', '?')})" if "solutions" in exp else "–"]
        if with_msolve:
            row.append(msolve_cell(runs or []))
        for lab in labels:
            r = by.get(lab)
            if r is None or r.status != "ok":
                row += [r.status if r is not None else "–", "", ""]
                continue
            row += [f"{len(r.solutions)} ({len(r.real)})", str(len(v.missed_by(lab))),
                    "–" if r.time_s is None else f"{r.time_s:.2f}"]
        real = "" if v.real is None else f", {v.real} real"
        row.append(f"{v.status} ({v.solutions} certified{real}; bound {v.bound}"
                   f"{_bound_name(v)})")
        rows.append(row)
    text = [f"# {folder_title(folder)}: every case, every run, and the verdict\n",
            "Per run: distinct finite solutions (real ones), the certified solutions it missed, "
            "and the solve time; the verdict certifies what any run reported "
            "(see the README, Verdicts). Expected counts are each case's `[expected]`."
            + (MSOLVE_NOTE if with_msolve else "") + VERDICT_NOTE + "\n",
            table(head, rows), ""]
    return "\n".join(text)


def _part(groups: list[list[str]]) -> str:
    return "".join("{" + " ".join(g) + "}" for g in groups)


def verdict_text(v: Any, runs: list[Run]) -> str:
    """The per-case verdict (the report's rrs3bench.check.verdict.Verdict): verified or not,
    certified roots / bound, and which bound."""
    if v is None or not any(r.status == "ok" for r in runs):
        return "–"
    return f"{v.status} ({v.solutions} certified; bound {v.bound}{_bound_name(v)})"


#: Short names of the bounds (rrs3bench.check.bounds.Bound.kind) for the index.
BOUND_NAMES = {"bezout": "total degree", "multihomogeneous": "m-homogeneous Bézout",
               "stable_mixed_volume": "stable mixed volume", "msolve_degree": "msolve degree",
               "mechanism": "half-angle Bézout",
               "mechanism_beyond_far": "half-angle Bézout less those beyond far"}
MSOLVE_NOTE = (" msolve degree: the degree of the ideal msolve computed (solutions in C^n "
               "with multiplicity; for a mechanism of its rational data, the case's doubles), "
               "'dim k' for a positive-dimensional ideal; for a mechanism, the solutions it "
               "removed beyond far (rrs3bench.tolerance.FAR) in parentheses.")
VERDICT_NOTE = (" The verdict names the bound it used: total degree, m-homogeneous Bézout, "
                "stable mixed volume, msolve degree (probabilistic), half-angle Bézout (16 for "
                "a mechanism), or half-angle Bézout less the roots proven beyond far or at "
                "infinity (docs/verdicts.md).")


def _bound_name(v: Any) -> str:
    name = BOUND_NAMES.get(getattr(v, "bound_kind", "") or "")
    return f", {name}" if name else ""


def _any_msolve(entries: list[tuple[Case, list[Run] | None, dict, Any]]) -> bool:
    return any(r.solver == "msolve" for _, runs, _, _ in entries for r in runs or [])


def msolve_cell(runs: list[Run]) -> str:
    """The index's msolve column: the degree of the ideal (or 'dim k'), for a mechanism with
    the solutions removed beyond far; the status of a run that did not succeed."""
    ms = [r for r in runs if r.solver == "msolve"]
    if not ms:
        return "–"
    r = ms[0]
    if r.status != "ok":
        return str(r.status)
    info = r.info or {}
    dim = info.get("dimension")
    if dim is not None and dim > 0:
        return f"dim {dim}"
    deg = info.get("degree")
    if deg is None:
        return "dim > 0" if dim is None else "–"
    far = info.get("far_removed")
    return f"{deg} ({far} beyond far)" if far else str(deg)


# ----------------------------------------------------------------------------- the command

def report_dir(args, tol: float, specs: list | None) -> int:
    """Load every case of the folder (any bad one: exit 2 before solving), solve them with one
    worker per solver, write each case's report when its last run is in, then the index.
    With `--from OUT/` (a folder of NAME.json from an earlier run) nothing is solved: the
    reports and the index are written again from those results. `specs`: the runs, checked by
    the command (rrs3bench.cli.options), None with --from."""
    from ..solve.runner import solve_cases
    from .builder import write_report

    folder = Path(args.case[0])
    files = case_files(folder)
    cases = [load_case(p) for p in files]
    names = [report_name(c.name) for c in cases]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise InputError(str(folder), None, f"two cases named {dup[0]!r}")
    if args.from_:
        return _from_results(folder, cases, args, tol)
    out = output_folder(folder, args.output)
    meta = dict(provenance(), seed=args.seed)
    got: dict[str, dict[str, Run]] = {c.name: {} for c in cases}
    done_runs: dict[str, list[Run]] = {}
    verdicts: dict[str, Any] = {}

    def on_done(case: Case, run: Run) -> None:
        got[case.name][run.label] = run
        t = f", {run.time_s:.2f} s" if run.time_s is not None else ""
        what = (f"{len(run.solutions)} solutions{t}" if run.status == "ok"
                else f"{run.status}: {(run.message or '').strip()[:120]}")
        print(f"report: {case.name}: {run.label}: {what}", file=sys.stderr)
        if len(got[case.name]) == len(specs):
            runs = [got[case.name][s.label] for s in specs]
            done_runs[case.name] = runs
            res = ResultFile(case_block(case), runs, meta)
            written, warnings = write_report(res, out / f"{report_name(case.name)}.md", tol)
            verdicts[case.name] = written.verdict
            for w in warnings:
                print(f"report: {case.name}: warning: {w}", file=sys.stderr)
            print(f"wrote {written.markdown}", file=sys.stderr)

    solve_cases(cases, specs, seed=args.seed, timeout=args.timeout, on_done=on_done)
    entries = [(c, done_runs.get(c.name), _ours(c) if not c.is_mechanism else {},
                verdicts.get(c.name)) for c in cases]
    index = out / "index.md"
    index.write_text(index_markdown(folder, entries, [s.label for s in specs]),
                     encoding="utf-8")
    print(f"wrote {index}", file=sys.stderr)
    return 0


def _from_results(folder: Path, cases: list[Case], args, tol: float) -> int:
    from ..store.result import ResultFile
    from .builder import write_report

    if len(args.from_) != 1 or not Path(args.from_[0]).is_dir():
        raise InputError("command line", "--from", "with a folder of cases, give one folder of "
                                                   "results (OUT/ of an earlier run)")
    if args.solver or args.option:
        raise InputError("command line", "--from", "takes no --solver or --option")
    src = Path(args.from_[0])
    out = output_folder(folder, args.output or str(src))
    results = {}
    for c in cases:
        p = src / f"{report_name(c.name)}.json"
        if not p.is_file():
            raise InputError(str(p), None, f"no results for case {c.name!r}")
        res = ResultFile.read(p)
        if res.case.get("name") != c.name:
            raise InputError(str(p), "case.name", f"is {res.case.get('name')!r}, not {c.name!r}")
        results[c.name] = res
    labels: list[str] = []
    verdicts: dict[str, Any] = {}
    for c in cases:
        res = results[c.name]
        for r in res.runs:
            if r.label not in labels:
                labels.append(r.label)
        stem = report_name(c.name)
        same = (out / f"{stem}.json").resolve() == (src / f"{stem}.json").resolve()
        written, _ = write_report(res, out / f"{stem}.md", tol, write_json=not same)
        verdicts[c.name] = written.verdict
        print(f"wrote {written.markdown}", file=sys.stderr)
    entries = [(c, results[c.name].runs, _ours(c) if not c.is_mechanism else {},
                verdicts[c.name]) for c in cases]
    index = out / "index.md"
    index.write_text(index_markdown(folder, entries, labels), encoding="utf-8")
    print(f"wrote {index}", file=sys.stderr)
    return 0
