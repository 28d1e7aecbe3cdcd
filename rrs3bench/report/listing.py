"""The answer of `solve`: the distinct solutions merged over the ok runs (rrs3bench.check.compare),
each with the runs that found it, printed as text and optionally written as CSV.

Values carry 12 significant digits (a user wants the pose, not the table's counts); poses are the
core's (centre, roll, pitch, yaw in degrees, design.md § Conventions).
"""

from __future__ import annotations

import csv
import io

from ..check.compare import CrossValidation, Distinct, cross_validate
from ..store.result import ResultFile
from ..store.status import RunStatus

SIG = 12


def _g(x: float) -> str:
    return f"{x:.{SIG}g}"


def _c(z: complex, tol: float) -> str:
    if abs(z.imag) <= tol:
        return _g(z.real)
    sign = "+" if z.imag >= 0 else "-"
    return f"{_g(z.real)}{sign}{_g(abs(z.imag))}i"


def chosen(cv: CrossValidation, complex_too: bool) -> list[Distinct]:
    """The distinct solutions to list: the real ones, and the complex ones with `--all`."""
    return [d for d in cv.distinct if d.real or complex_too]


def merged(result: ResultFile, tol: float | None = None) -> CrossValidation:
    """Merge the ok runs onto the case's certified roots (the verdict, a fraction of a second);
    points that no certificate confirms are listed too, marked uncertified."""
    return cross_validate(result) if tol is None else cross_validate(result, tol=tol)


def format_solutions(result: ResultFile, cv: CrossValidation, complex_too: bool = False) -> str:
    """The merged solutions as text: one block per solution, with the runs that found it."""
    ok = [r.label for r in result.runs if r.status == RunStatus.OK]
    if not ok:
        return "no run succeeded: no solutions to show"
    names = cv.case.variables
    shown = chosen(cv, complex_too)
    n_real = len(cv.real)
    what = "solutions" if complex_too else "real solutions"
    head = (f"{len(shown)} {what} ({n_real} real of {len(cv.distinct)} distinct), merged over "
            f"{len(ok)} ok run{'s' if len(ok) != 1 else ''}: {', '.join(ok)}")
    lines = [head]
    tol = 1e-8 * cv.scale
    width = max(len(n) for n in names)
    for k, d in enumerate(shown, 1):
        by = [lab for lab in ok if lab in d.members]
        kind = ("real" if d.real else "complex") + (
            "" if d.certificate is None else ", certified" if d.certified else
            ", UNCERTIFIED: no certificate confirms this point")
        lines.append(f"#{k} ({kind}) found by {len(by)} of {len(ok)}: {', '.join(by)}")
        if cv.case.is_mechanism:
            for i in range(3):
                vals = "  ".join(f"{names[3 * i + j]} = {_c(d.w[3 * i + j], tol)}"
                                 for j in range(3))
                lines.append(f"    C{i + 1}: {vals}")
        else:
            for name, z in zip(names, d.w, strict=True):
                lines.append(f"    {name:<{width}} = {_c(z, tol)}")
        if d.pose is not None:
            c = d.pose["centre"]
            lines.append(f"    pose: centre = ({_g(c[0])}, {_g(c[1])}, {_g(c[2])})  "
                         f"roll = {_g(d.pose['roll'])}°  pitch = {_g(d.pose['pitch'])}°  "
                         f"yaw = {_g(d.pose['yaw'])}°")
    if not shown:
        lines.append("(none; `--all` lists the complex ones)" if cv.distinct and not complex_too
                     else "(none)")
    return "\n".join(lines)


def csv_text(result: ResultFile, cv: CrossValidation, complex_too: bool = False) -> str:
    """One row per listed solution: index, real, the runs that found it, every variable (real
    part; with `--all` also the imaginary part), the pose for real mechanism solutions, and the
    best residual."""
    ok = [r.label for r in result.runs if r.status == RunStatus.OK]
    names = list(cv.case.variables)
    shown = chosen(cv, complex_too)
    cols: list[str] = ["solution", "real", "found_by", "runs"]
    for n in names:
        cols += [n, f"{n}_im"] if complex_too else [n]
    mech = cv.case.is_mechanism
    if mech:
        cols += ["centre_x", "centre_y", "centre_z", "roll_deg", "pitch_deg", "yaw_deg"]
    cols.append("residual")
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(cols)
    for k, d in enumerate(shown, 1):
        by = [lab for lab in ok if lab in d.members]
        row: list[object] = [k, "yes" if d.real else "no", ";".join(by), len(by)]
        for z in d.w:
            row += [repr(float(z.real)), repr(float(z.imag))] if complex_too else \
                [repr(float(z.real))]
        if mech:
            if d.pose is not None:
                row += [repr(float(x)) for x in d.pose["centre"]]
                row += [repr(float(d.pose[a])) for a in ("roll", "pitch", "yaw")]
            else:
                row += [""] * 6
        row.append("" if d.residual is None else repr(float(d.residual)))
        w.writerow(row)
    return buf.getvalue()

