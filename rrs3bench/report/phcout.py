"""`solve --phc FILE`: the merged answer as a PHCpack file, the case's system (as `rrs3bench
system --format phc` writes it) followed by `THE SOLUTIONS :`.

Written: every distinct solution of the merged result (rrs3bench.report.listing.merged) that
is certified, or found where nothing could be checked — complex ones too, whatever `--all`
says, since a solution list is used whole (as a start system's solutions, by phc's root
refiner). A point no certificate confirms is left out and said so. Per solution: m = the
largest multiplicity a run gave it, err = the half-width of its certified box plus the
rounding of the box's centre to the written doubles (0 without a box), rco = 1/κ₁ of the
Jacobian at the written point, res = max |f_k| there (PHCpack's meanings, computed here for
every solver alike).
"""

from __future__ import annotations

import numpy as np

from ..check.compare import CrossValidation
from ..model.phcwrite import PhcPoint, phc_file
from ..store.result import ResultFile


def phc_points(result: ResultFile, cv: CrossValidation, system) -> tuple[list[PhcPoint], int]:
    """The points to write, and how many merged points were left out (uncertified)."""
    runs = {r.label: r for r in result.runs}
    out: list[PhcPoint] = []
    left_out = 0
    for d in cv.distinct:
        if not d.trusted:
            left_out += 1
            continue
        w = np.asarray(d.w, dtype=complex)
        mult = max((runs[lab].solutions[i].multiplicity for lab, i in d.members.items()),
                   default=1)
        with np.errstate(all="ignore"):
            res = float(np.max(np.abs(system.residual(w))))
            jac = system.jacobian(w)
            kappa = float(np.linalg.cond(jac, 1)) if np.all(np.isfinite(jac)) else np.inf
        rco = 0.0 if not np.isfinite(kappa) or kappa == 0 else 1.0 / kappa
        err = 0.0
        if d.certified and d.certificate.radius is not None:
            # the box's half-width plus the rounding of its centre to the written doubles
            parts = np.concatenate([w.real, w.imag])
            err = float(d.certificate.radius) + float(np.max(np.spacing(np.abs(parts))))
        out.append(PhcPoint(tuple(w), max(int(mult), 1), float(err), rco, res))
    return out, left_out


def phc_text(result: ResultFile, cv: CrossValidation) -> tuple[str, list[str]]:
    """The file's text and the notes for stderr (renamed variables, points left out)."""
    from ..model import formats
    from ..model.tidy import tidy_system

    case = cv.case
    system = tidy_system(case)
    pols, mapping = formats.phc_polynomials(system)
    points, left_out = phc_points(result, cv, system)
    ok = [r.label for r in result.runs if r.status == "ok"]
    notes: list[str] = []
    text = [f"TITLE : {case.name}: {len(points)} solutions merged over {len(ok)} ok "
            f"run{'s' if len(ok) != 1 else ''} ({', '.join(ok) or 'none'}), written by "
            f"rrs3bench"]
    ren = formats.renamed(mapping)
    if ren:
        text.append(f"variables renamed for PHCpack: {ren}")
        notes.append(f"renamed variables for PHCpack: {ren}")
    if left_out:
        what = f"{left_out} merged point{'s' if left_out != 1 else ''} that no certificate " \
               "confirms left out"
        text.append(what)
        notes.append(what)
    names = [mapping[v] for v in system.variables]
    return phc_file(pols, names, points, "\n\n".join(text)), notes
