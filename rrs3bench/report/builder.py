"""Assemble one case's report: cross-validate the runs of a result file, draw the figures, and
write the Markdown (Tables 1–4 like the source paper's, per-solver statistics, the merged list of
distinct solutions with certificates, published values, provenance)."""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from ..check.compare import (
    CrossValidation,
    Distinct,
    cross_validate,
)
from ..model import formats
from ..model.conditioning import Frame
from ..model.problem import build_system
from ..model.tidy import tidy_system
from ..store.atomic import publish, temp_beside
from ..store.result import ResultFile
from ..store.status import RunStatus
from ..tolerance import DIGITS_FLOOR, MATCH_TOL, REAL_TOL, RESIDUAL_TOL
from . import figures
from .markdown import cnum, count, dig, num, sci, secs, table, yes
from .published import ACCEPT_ULPS, MIN_DIGITS, match_column, match_vectors

SIG = 10          # significant digits of the values in the tables


@dataclass
class Written:
    markdown: Path
    json: Path | None
    figures: list[Path]
    verdict: Any = None          # the case's rrs3bench.check.verdict.Verdict, for indexes


# ----------------------------------------------------------------------------- sections

def _parameters(cv: CrossValidation) -> str:
    case = cv.case
    u = case.length_unit
    if not case.is_mechanism:
        sysm = build_system(case)
        rows = [["variables", ", ".join(case.variables)], ["equations", str(sysm.n)],
                ["degrees", ", ".join(map(str, sysm.degrees))],
                ["total degree (Bézout number)", str(sysm.total_degree)]]
        return "**Table # — the system.**\n\n" + table(["", "value"], rows, ["l", "l"])
    m = case.mechanism

    def vec(v: np.ndarray) -> str:
        return "(" + ", ".join(num(x, 8) for x in v) + ")"

    kind = m.kind_object
    rows = [
        ["base joint A_i", "A_i", *[vec(p) for p in m.base_points], u],
        ["joint axis u_i (unit)", "u_i", *[vec(p) for p in m.joint_axes], "–"],
        *kind.parameter_rows(m, u, num),
    ]
    head = ["parameter", "symbol", "limb 1", "limb 2", "limb 3", "unit"]
    what = "" if m.kind == "3-RRS" else f"a {m.kind}; "
    return (f"**Table # — parameters** ({what}explicit form; {kind.input_meaning}; "
            f"length scale {num(case.scale, 8)} {u}).\n\n"
            + table(head, rows, ["l", "l", "r", "r", "r", "l"]))


def _equations(cv: CrossValidation) -> str:
    case = cv.case
    sysm = build_system(case)
    out = []
    if case.is_mechanism:
        out.append("Closure equations (C_1 = (w_1, w_2, w_3), C_2 = (w_4, w_5, w_6), "
                   "C_3 = (w_7, w_8, w_9)):\n\n```math\n\\begin{aligned}\n"
                   "(C_i - A_i)\\cdot u_i &= 0, & i &= 1, 2, 3\\\\\n"
                   + case.mechanism.kind_object.leg_latex + "\\\\\n"
                   "\\lVert C_i - C_j\\rVert^2 &= s_{ij}^2, & (i, j) &= (1,2), (2,3), (3,1)\n"
                   "\\end{aligned}\n```\n")
        out.append("With this case's numbers (coefficients rounded to 8 significant digits "
                   "for display, round-off terms of the case's doubles dropped; the solvers and "
                   "the certificates use the full values; `rrs3bench system` prints them "
                   "whole):\n")
    else:
        out.append("The equations (float coefficients rounded to 8 significant digits for "
                   "display; the solvers use the full values):\n")
    out.append("```math\n" + formats.to_latex(tidy_system(case), sig=8).rstrip() + "\n```\n")
    out.append(f"Total degree {sysm.total_degree}. "
               + ("The six quadratics of the source paper (the three linear equations solved): "
                  f"`rrs3bench system {_case_arg(case)} --format latex --reduced`.\n"
                  if case.is_mechanism else "\n"))
    return "\n".join(out)


def _ref(d: Distinct, k: int) -> str:
    return f"S{k + 1}"


def _one_solution(cv: CrossValidation, result: ResultFile) -> str:
    real = [(k, d) for k, d in enumerate(cv.distinct) if d.real and d.trusted]
    if real:
        k, d = real[0]
        title = f"**Table # — one real solution in full** ({_ref(d, k)})"
    elif cv.distinct:
        k, d = 0, cv.distinct[0]
        title = f"**Table # — no real solution; one complex solution in full** ({_ref(d, k)})"
    else:
        return "**Table #** — no solution was found by any run.\n"
    labels = list(d.members)
    runs = {r.label: r for r in result.runs}
    head = ["variable", *labels, "agreement (digits)"]
    rows = []
    for i, var in enumerate(cv.case.variables):
        vals = [cnum(runs[lab].solutions[d.members[lab]].w[i], 16, REAL_TOL * cv.scale)
                for lab in labels]
        rows.append([var, *vals,
                     dig(d.coord_digits[i]) if d.coord_digits is not None else "–"])
    unit = f" (in {cv.case.length_unit})" if cv.case.is_mechanism else ""
    return f"{title}{unit}, as each run found it:\n\n" + table(head, rows)


def _poses(cv: CrossValidation) -> str:
    if not cv.case.is_mechanism:
        return ""
    u = cv.case.length_unit
    rows = []
    for k, d in enumerate(cv.distinct):
        if not d.real or d.pose is None:
            continue
        c = d.pose["centre"]
        rows.append([_ref(d, k), num(c[0], SIG), num(c[1], SIG), num(c[2], SIG),
                     num(d.pose["roll"], 8), num(d.pose["pitch"], 8), num(d.pose["yaw"], 8),
                     len(d.members), yes(d.certified_real) if cv.certified_checked else "–"])
    if not rows:
        return "**Table # — real poses**: none.\n"
    head = ["solution", f"C_x ({u})", f"C_y ({u})", f"C_z ({u})", "roll (deg)", "pitch (deg)",
            "yaw (deg)", "runs", "certified real"]
    return ("**Table # — every real pose**: centre C = (C1 + C2 + C3)/3 and the angles of "
            "Rot = [x_p y_p z_p] = Rz(yaw)·Ry(pitch)·Rx(roll), with y_p = unit(C1 − C), "
            "z_p = unit((C2 − C1) × (C3 − C1)), x_p = y_p × z_p.\n\n" + table(head, rows))


def _table4(cv: CrossValidation, result: ResultFile) -> tuple[str, list[str]]:
    """The last variable of every real solution from each run side by side; published columns.

    Returns the Markdown and the warnings (flagged or ambiguous published values)."""
    case = cv.case
    var = case.report_variable
    idx = case.variables.index(var)
    real = [(k, d) for k, d in enumerate(cv.distinct) if d.real and d.trusted]
    labels = [r.label for r in result.runs if r.status == RunStatus.OK]
    runs = {r.label: r for r in result.runs}
    pub_cols = (case.published or {}).get(var, {}) if case.published else {}
    computed = [float(d.w[idx].real) for _, d in real]
    matches = {tool: match_column(vals, computed, cv.scale) for tool, vals in pub_cols.items()}
    warnings: list[str] = []
    head = ["solution", *[f"{var}: {lab}" for lab in labels], "agreement (digits)"]
    for tool in pub_cols:
        head += [f"published {tool}", "digits"]
    rows = []
    for row, (k, d) in enumerate(real):
        cells = [_ref(d, k)]
        for lab in labels:
            i = d.members.get(lab)
            cells.append(num(runs[lab].solutions[i].w[idx].real, 16) if i is not None
                         else "*missed*")
        cells.append(dig(d.coord_digits[idx]) if d.coord_digits is not None else "–")
        for tool in pub_cols:
            hit = [m for m in matches[tool] if m.match == row]
            if hit:
                m = hit[0]
                cells += [num(m.value, 12) + (" (ambiguous)" if m.ambiguous else ""),
                          dig(m.digits)]
            else:
                cells += ["–", "–"]
        rows.append(cells)
    for tool, ms in matches.items():
        for m in ms:
            if m.match is None:
                near = (f"nearest computed {_ref(real[m.nearest][1], real[m.nearest][0])} = "
                        f"{num(computed[m.nearest], 12)}, {dig(m.digits)} digits"
                        if m.nearest is not None else "no computed real solution")
                warnings.append(f"published {tool} {var}[{m.index}] = {num(m.value, 12)} "
                                f"matches no computed real solution ({near})")
            elif m.ambiguous:
                warnings.append(f"published {tool} {var}[{m.index}] = {num(m.value, 12)}: "
                                "ambiguous match (more than one computed value within its "
                                "printed precision)")
        if len(pub_cols[tool]) != len(real):
            warnings.append(f"published {tool} lists {len(pub_cols[tool])} values of {var}; "
                            f"{len(real)} real solutions were computed")
    which = ("" if case.is_mechanism else
             f" ({var}: " + ("the case's `report_variable`" if case.system.report_variable
                             else "the last variable; `report_variable` in [system] picks "
                                  "another") + ")")
    text = (f"**Table # — {var} of every real solution, from each run side by side**"
            f"{which}; "
            "agreement = the worst pairwise agreement between the runs, in significant digits "
            f"(−log10(|a − b| / max(|a|, |b|, {DIGITS_FLOOR:g}·scale))).")
    if pub_cols:
        text += (f" Published values are matched to computed ones by an optimal one-to-one "
                 f"assignment on the distance, accepted within {ACCEPT_ULPS:g} units of their "
                 f"last printed digit and to at least {MIN_DIGITS:g} digits; digits = "
                 "agreement with the matched computed value.")
    text += "\n\n"
    if rows:
        text += table(head, rows)
    else:
        text += "No real solution.\n"
    for tool, ms in matches.items():
        unmatched = [m for m in ms if m.match is None]
        if unmatched:
            text += "\n" + table(
                [f"published {tool} ({var})", "status", "nearest computed", "digits"],
                [[num(m.value, 12), "**matches no computed solution**",
                  num(computed[m.nearest], 12) if m.nearest is not None else "–",
                  dig(m.digits)] for m in unmatched])
    if warnings:
        text += "\n" + "".join(f"- ⚠ {w}\n" for w in warnings)
    if case.published and case.published.get("source"):
        text += f"\nPublished values: {case.published['source']}.\n"
    return text, warnings


def _published_solutions(cv: CrossValidation) -> tuple[str, list[str]]:
    pub = (cv.case.published or {}).get("solutions")
    if not pub or not cv.case.is_mechanism:
        return "", []
    real = [(k, d) for k, d in enumerate(cv.distinct) if d.real and d.trusted]
    ms = match_vectors(pub, [d.w.real for _, d in real], cv.scale)
    rows, warns = [], []
    for m in ms:
        if m.match is not None:
            k, d = real[m.match]
            rows.append([m.index + 1, _ref(d, k), dig(m.digits),
                         "ambiguous" if m.ambiguous else "matched"])
        else:
            rows.append([m.index + 1, "–", dig(m.digits), "**matches no computed solution**"])
            warns.append(f"published solution {m.index + 1} matches no computed real solution")
    return ("**Published solutions** (full vectors, matched by max-norm distance; digits = "
            "worst coordinate):\n\n" + table(["published", "computed", "digits", "status"],
                                             rows), warns)


def _published_other(cv: CrossValidation) -> tuple[str, list[str]]:
    """Published columns of coordinates other than the last one, and published poses."""
    pub = (cv.case.published or {}) if cv.case.is_mechanism else {}
    real = [(k, d) for k, d in enumerate(cv.distinct) if d.real and d.trusted]
    out, warns = [], []
    for var in cv.case.variables[:-1]:
        for tool, vals in pub.get(var, {}).items():
            i = cv.case.variables.index(var)
            computed = [float(d.w[i].real) for _, d in real]
            rows = []
            for m in match_column(vals, computed, cv.scale):
                j = m.match if m.match is not None else m.nearest
                ref = _ref(real[j][1], real[j][0]) if j is not None else "–"
                status = ("**matches no computed solution**" if m.match is None else
                          "ambiguous" if m.ambiguous else "matched")
                if m.match is None:
                    warns.append(f"published {tool} {var}[{m.index}] = {num(m.value, 12)} "
                                 "matches no computed real solution")
                rows.append([num(m.value, 12), ref if m.match is not None else f"(nearest {ref})",
                             num(computed[j], 16) if j is not None else "–", dig(m.digits),
                             status])
            out.append(f"**Published {var} ({tool})**:\n\n" + table(
                ["published", "computed solution", "computed", "digits", "status"], rows))
    poses = pub.get("poses")
    if poses and cv.case.is_mechanism:
        cents = [np.asarray(d.pose["centre"]) for _, d in real if d.pose is not None]
        ms = match_vectors([p[:3] for p in poses], cents, cv.scale)
        rows = []
        for m, p in zip(ms, poses, strict=True):
            j = m.match
            if j is None:
                warns.append(f"published pose {m.index + 1} (centre {p[:3]}) matches no "
                             "computed real pose")
            d = real[j][1] if j is not None else None
            rows.append([m.index + 1, ", ".join(num(x, 8) for x in p[:3]),
                         ", ".join(num(x, 6) for x in p[3:]),
                         _ref(d, real[j][0]) if d is not None else "**no match**",
                         dig(m.digits),
                         ", ".join(num(d.pose[a], 6) for a in ("roll", "pitch", "yaw"))
                         if d is not None else "–"])
        out.append("**Published poses** (matched by the centre; the published angles' "
                   "convention is the paper's, shown beside our roll, pitch, yaw without "
                   "comparison):\n\n" + table(
                       ["published", "centre", "angles", "computed", "digits (centre)",
                        "roll, pitch, yaw (deg)"], rows))
    return "\n".join(out), warns


def _solver_table(cv: CrossValidation, result: ResultFile) -> str:
    head = ["run", "solver", "status", "paths tracked", "finite", "at infinity", "failed",
            "solutions", "real", "missed", "spurious", "duplicates", "time (s)", "degree"]
    rows = []
    notes = []
    for r in result.runs:
        s = cv.runs[r.label]
        p = r.paths or {}
        deg = r.univariate_degree
        okr = r.status == RunStatus.OK
        rows.append([r.label, r.solver, r.status, count(p.get("tracked")),
                     count(p.get("success")), count(p.get("at_infinity")),
                     count(p.get("failed")),
                     count(s.found), count(s.real),
                     str(len(s.missed)) if okr else "–", str(len(s.spurious)) if okr else "–",
                     str(s.duplicates), secs(r.time_s), count(deg)])
        if r.message:
            notes.append(f"- `{r.label}` ({r.status}): {r.message.strip().splitlines()[0][:300]}")
        if okr and s.missed:
            notes.append(f"- `{r.label}` missed " + ", ".join(
                _ref(cv.distinct[k], k) for k in s.missed))
        if okr and s.spurious:
            notes.append(f"- `{r.label}` spurious: " + ", ".join(
                _ref(cv.distinct[k], k) for k in s.spurious))
    text = ("**Per solver.** finite = paths ending at a finite solution; missed = distinct "
            "solutions found by other runs (or certified) but not by this one; spurious = found "
            "only by this run and failing the closure equations (residual above "
            f"{RESIDUAL_TOL:g}·scale²) or the certificate; duplicates = the run's own repeated "
            "solutions; time = one run of the solve itself in the worker (a single timing on "
            "this machine, not a median: `rrs3bench bench` measures speed), without the "
            "worker's start, its one-time warm-up (imports, compiled kernels, start instances) "
            "and the SymPy set-up, which are `info.setup_s` in the result JSON.\n\n")
    text += table(head, rows)
    if notes:
        text += "\n" + "\n".join(notes) + "\n"
    if cv.pairs:
        agree = _pair_digits(cv, result)
        text += ("\nPairs of runs (optimal one-to-one matching, tolerance "
                 f"{cv.tol:g}·scale; agreement = the worst coordinate of the matched solutions, "
                 "in significant digits):\n\n")
        text += table(["run A", "run B", "matched", "only A", "only B", "max distance / scale",
                       "agreement (digits)"],
                      [[p.a, p.b, p.matched, p.only_a, p.only_b, sci(p.max_distance),
                        dig(agree.get((p.a, p.b)))] for p in cv.pairs])
        limit = _limiting_run(agree)
        if limit:
            text += "\n" + limit + "\n"
    return text


def _pair_digits(cv: CrossValidation, result: ResultFile) -> dict[tuple[str, str], float]:
    """For each pair of ok runs, the worst agreement (digits) over matched solutions and
    coordinates."""
    from ..check.compare import assign, digits

    ok = [r for r in result.runs if r.status == RunStatus.OK]
    floor = DIGITS_FLOOR * cv.scale
    origin = Frame.of(cv.case).origin
    out: dict[tuple[str, str], float] = {}
    for a in range(len(ok)):
        for b in range(a + 1, len(ok)):
            ra, rb = ok[a], ok[b]
            pairs = assign([s.w for s in ra.solutions], [s.w for s in rb.solutions], cv.scale,
                           cv.tol, origin)
            if pairs:
                out[(ra.label, rb.label)] = min(
                    digits(ra.solutions[i].w[k], rb.solutions[j].w[k], floor)
                    for i, j, _ in pairs for k in range(len(cv.case.variables)))
    return out


def _limiting_run(agree: dict[tuple[str, str], float]) -> str | None:
    """Which run limits the agreement: the one whose best partner agrees least, said when at
    least three runs agree and that run is clearly (by a digit) behind the others."""
    labels = sorted({lab for pair in agree for lab in pair})
    if len(labels) < 3:
        return None
    best = {lab: max(v for p, v in agree.items() if lab in p) for lab in labels}
    worst = min(best, key=best.get)
    without = [v for p, v in agree.items() if worst not in p]
    if not without or min(without) < best[worst] + 1.0:
        return None
    return (f"The agreement is limited by `{worst}`: it agrees with the other runs to at most "
            f"{best[worst]:.1f} digits, the other runs among themselves to at least "
            f"{min(without):.1f}.")


def _distinct_table(cv: CrossValidation) -> str:
    var = cv.case.report_variable
    idx = cv.case.variables.index(var)
    head = ["solution", "kind", var, "found by", "agreement (digits)", "residual",
            "certified", "certified real", "certified distinct", "box radius / scale"]
    rows = []
    for k, d in enumerate(cv.distinct):
        c = d.certificate
        rows.append([_ref(d, k), "real" if d.real else "complex",
                     cnum(d.w[idx], SIG, REAL_TOL * cv.scale),
                     ", ".join(d.members), dig(d.worst_digits), sci(d.residual),
                     yes(d.certified) if c is not None else "not checked",
                     yes(d.certified_real) if (c is not None and d.real) else
                     ("non-real" if (c is not None and c.nonreal) else "–"),
                     yes(d.distinct_certified) if c is not None else "–",
                     sci(c.radius / cv.scale) if (c is not None and c.radius) else "–"])
    n_cert = sum(d.certified for d in cv.distinct)
    text = (f"**All distinct solutions** ({len(cv.distinct)}, of which {len(cv.real)} real; "
            f"{n_cert} certified). Merged over the runs with an optimal one-to-one matching "
            f"within {cv.tol:g}·scale (max-norm); real = every imaginary part below "
            f"{REAL_TOL:g}·scale; residual = max-norm of the equations / scale². "
            "Certified: the Krawczyk test in interval arithmetic (python-flint acb, "
            "exact rational coefficients) proves a unique root in a box around the point; "
            "certified real: the box is symmetric under conjugation, so that root is real; "
            "certified distinct: its box meets no other certified box. An uncertified "
            "solution is listed all the same.\n\n")
    return text + table(head, rows)


def _verdict(cv: CrossValidation) -> str:
    """The verdict, before Table 1: what is proven, which runs missed a certified solution, and
    which points no certificate confirms."""
    v = cv.verdict
    if v is None:
        return "**Verdict: not computed** (certification was skipped).\n"
    real = "" if v.real is None else f", {v.real} real"
    lines = [f"**Verdict: {v.status}** — {v.solutions} certified solutions{real}, bound "
             f"{v.bound}. {v.reason}\n"]
    for label, s in cv.runs.items():
        if s.status != RunStatus.OK:
            continue
        missed = [k for k in s.missed if cv.distinct[k].certified]
        bits = []
        if missed:
            bits.append(f"missed {len(missed)} certified solution(s) "
                        f"({', '.join(_ref(cv.distinct[k], k) for k in missed)})")
        if s.spurious:
            bits.append(f"reported {len(s.spurious)} point(s) that no certificate confirms "
                        f"({', '.join(_ref(cv.distinct[k], k) for k in s.spurious)})")
        if bits:
            lines.append(f"- `{label}` " + "; ".join(bits) + ".")
    return "\n".join(lines) + "\n"


def _expected(cv: CrossValidation) -> str:
    e = cv.case.expected
    if not e:
        return ""
    parts = []
    genuine = [d for d in cv.distinct if d.genuine()]
    if "solutions" in e:
        ok = len(genuine) == e["solutions"]
        parts.append(f"{e['solutions']} solutions expected, {len(genuine)} found"
                     + ("" if ok else " — **differs**"))
    if "real" in e:
        nr = sum(d.real for d in genuine)
        parts.append(f"{e['real']} real expected, {nr} found" + ("" if nr == e["real"]
                                                                   else " — **differs**"))
    src = f" (expected counts: {e['source']})" if e.get("source") else ""
    return "Expected: " + "; ".join(parts) + src + ".\n"


def _case_arg(case) -> str:
    """How to name the case on a command line: its name when that finds this very file in
    cases/, else its path (quoted for the shell)."""
    import shlex

    from ..errors import InputError
    from ..model.case import resolve_case_path

    try:
        same = resolve_case_path(case.name).resolve() == Path(case.file).resolve()
    except (InputError, OSError):
        same = False
    return case.name if same else shlex.quote(_shown_path(case.file))


def _shown_path(file: str | None) -> str:
    """A shipped case file relative to the repository (the report is committed), else as is."""
    from ..model.case import CASES_DIR

    if not file:
        return "–"
    try:
        return str(Path(file).resolve().relative_to(CASES_DIR.parent))
    except ValueError:
        return file


def _provenance(result: ResultFile, case_sha: str | None) -> str:
    meta = result.meta or {}
    c = result.case
    rows = [["created", meta.get("created", "–")],
            ["case file", f"`{_shown_path(c.get('file'))}`"],
            ["case sha256", f"`{case_sha or '–'}`"],
            ["rrs3bench", meta.get("rrs3bench", "–")], ["Python", meta.get("python", "–")],
            ["platform", meta.get("platform", "–")], ["seed", str(meta.get("seed", "–"))]]
    if meta.get("argv"):
        rows.append(["command", "`rrs3bench " + " ".join(meta["argv"]) + "`"])
    text = table(["", ""], rows, ["l", "l"])
    runs = [[r.label, r.solver, r.version or "–", f"`{json.dumps(r.options, sort_keys=True)}`",
             str(r.seed) if r.seed is not None else "none", r.seed_note or "",
             secs(r.wall_s)] for r in result.runs]
    text += "\n" + table(["run", "solver", "version", "options", "seed", "seed note",
                          "wall (s)"], runs, ["l"] * 7)
    return text


# ----------------------------------------------------------------------------- assembly

def render(result: ResultFile, figure_names: dict[str, str] | None = None,
           tol: float = MATCH_TOL, cv: CrossValidation | None = None) -> tuple[str, list[str]]:
    """The report's Markdown, and its warnings (published values flagged)."""
    cv = cv or cross_validate(result, tol)
    case = cv.case
    ok = [r for r in result.runs if r.status == RunStatus.OK]
    n_unc = sum(not d.trusted for d in cv.distinct)
    found = (f"{len(cv.distinct) - n_unc} certified solutions ({len(cv.real)} real)"
             + (f" and {n_unc} uncertified point{'s' if n_unc != 1 else ''}" if n_unc else "")
             if cv.verdict is not None else
             f"{len(cv.distinct)} distinct solutions ({len(cv.real)} real)")
    summary = (f"{found} from {len(ok)} successful run{'s' if len(ok) != 1 else ''}: "
               + (", ".join(f"`{r.label}`" for r in ok) or "none") + ".")
    others = {}
    for r in result.runs:
        if r.status != RunStatus.OK:
            others.setdefault(r.status.replace("_", " "), []).append(f"`{r.label}`")
    if others:
        summary += " Not counted: " + "; ".join(f"{k}: {', '.join(v)}"
                                                for k, v in others.items()) + "."
    if len(ok) == 1:
        summary += (" Only one successful run: nothing to cross-validate it against (the "
                    "agreement columns are empty); the certificates still check every solution.")
    parts = [f"# {_title(case)}\n", (case.description + "\n") if case.description else "",
             (f"Source: {case.source}.\n" if case.source else ""), summary + "\n",
             _verdict(cv), _expected(cv), "## Parameters\n", _parameters(cv),
             "## Closure equations\n" if case.is_mechanism else "## Equations\n",
             _equations(cv), "## Solutions\n",
             _one_solution(cv, result), _poses(cv)]
    t4, warnings = _table4(cv, result)
    ps, w2 = _published_solutions(cv)
    po, w3 = _published_other(cv)
    warnings += w2 + w3
    if not case.is_mechanism and case.published:
        from .published_solutions import published_section
        ps, w2 = published_section(case, result.runs)
        warnings += w2
    parts += [t4, ps, po, _distinct_table(cv), "## Solvers\n", _solver_table(cv, result)]
    if figure_names:
        parts.append("## Figures\n")
        if "poses" in figure_names:
            parts.append(f"![real poses]({figure_names['poses']})\n")
        if "plane" in figure_names:
            parts.append(f"![{case.report_variable} in the complex plane]"
                         f"({figure_names['plane']})\n")
    parts += ["## Provenance\n", _provenance(result, result.case.get("sha256"))]
    return _number_tables("\n".join(p for p in parts if p)), warnings


#: A section's table title: numbered by _number_tables in the order the report shows them
#: (a mechanism's four tables are the source paper's 1-4; a generic system has no table of
#: poses, so its table of the report variable is Table 3).
TABLE_MARK = "**Table #"


def _number_tables(text: str) -> str:
    parts = text.split(TABLE_MARK)
    return parts[0] + "".join(f"**Table {k}{p}" for k, p in enumerate(parts[1:], start=1))


def _title(case) -> str:
    """The report's title: the case and what kind of problem it is."""
    if case.is_mechanism:
        return (f"{case.name}: forward kinematics of a {case.kind} parallel manipulator, "
                "cross-validated")
    n = len(case.variables)
    return (f"{case.name}: a polynomial system of {n} equation{'s' if n != 1 else ''} in "
            f"{n} variable{'s' if n != 1 else ''}, cross-validated")


def _centre_text(centre: list[float], scale: float) -> str:
    """A pose centre to 4 digits for a figure title; round-off (below 1e-9·scale) shown as 0."""
    return ", ".join(num(0.0 if abs(x) < 1e-9 * scale else x, 4) for x in centre)


def write_report(result: ResultFile, md_path: str | Path, tol: float = MATCH_TOL,
                 write_json: bool = True) -> tuple[Written, list[str]]:
    """Write FILE.md, its figures (FILE-poses.png, FILE-<var>.png) and FILE.json beside it.

    Everything goes to temporary files in the target folder first and is renamed at the end,
    so a failure leaves no partial report."""
    md = Path(md_path)
    folder = md.parent
    folder.mkdir(exist_ok=True)     # its parent exists: the command checked (store/outpath.py)
    cv = cross_validate(result, tol)
    if cv.verdict is not None:
        result.verdict = cv.verdict.to_json()
    case = cv.case
    var = case.report_variable
    idx = case.variables.index(var)
    names: dict[str, str] = {}
    targets: dict[str, Path] = {}
    if case.is_mechanism:
        names["poses"] = f"{md.stem}-poses.png"
    names["plane"] = f"{md.stem}-{var}.png"
    temps: list[tuple[Path, Path]] = []
    try:
        for key, nm in names.items():
            targets[key] = folder / nm
            tmp = temp_beside(folder / ".report", ".png")
            temps.append((tmp, targets[key]))
            if key == "poses":
                poses = [(f"{_ref(d, k)}: C = ({_centre_text(d.pose['centre'], cv.scale)})",
                          d.w.real) for k, d in enumerate(cv.distinct) if d.real and d.trusted]
                figures.draw_poses(case, poses, tmp)
            else:
                series = [(r.label, np.array([s.w[idx] for s in r.solutions]))
                          for r in result.runs if r.status == RunStatus.OK]
                pub = ((case.published or {}).get(var) if case.published and case.is_mechanism
                       else None)
                figures.draw_complex_plane(case, var, series, tmp, pub)
        text, warnings = render(result, names, tol, cv)
        tmp_md = temp_beside(folder / ".report", ".md")
        tmp_md.write_text(text, encoding="utf-8")
        temps.append((tmp_md, md))
        json_path = md.with_suffix(".json") if write_json else None
        if json_path is not None:
            tmp_json = temp_beside(folder / ".report", ".json")
            result.write(tmp_json)
            temps.append((tmp_json, json_path))
        for tmp, final in temps:
            publish(tmp, final)
        temps = []
    finally:
        for tmp, _ in temps:
            tmp.unlink(missing_ok=True)
    return Written(md, json_path, list(targets.values()), cv.verdict), warnings


__all__ = ["render", "write_report", "Written"]
