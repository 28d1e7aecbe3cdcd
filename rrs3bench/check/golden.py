"""Golden results: regression references for the shipped cases, made only from agreement.

A golden file is a result file (same schema) holding the runs that agree, with a `meta.golden`
block saying which solvers agreed and how. It is made only when
- the ok runs come from at least two distinct solvers (two labels of one solver are not
  independent),
- every distinct solution is found by runs of at least two distinct solvers,
- the case's verdict is `verified` (rrs3bench.check.verdict: as many certified disjoint roots as the
  bound, each certified real or non-real), and every distinct solution is certified,
- the counts match the case's `[expected]` block, if it has one.
Runs that missed solutions the others agree on are left out of the file (and named in it).
"""

from __future__ import annotations

from ..store.result import ResultFile
from ..store.status import RunStatus
from ..tolerance import MATCH_TOL
from .compare import cross_validate


class GoldenRefused(Exception):
    """The runs do not justify a golden result; the message says why."""


def make_golden(result: ResultFile, tol: float = MATCH_TOL) -> tuple[ResultFile, str]:
    """The golden result file for one case, and a one-line note; GoldenRefused says why not."""
    name = result.case.get("name")
    failed = [r for r in result.runs if r.status.failed]
    if failed:
        r = failed[0]
        why = (r.message or "")[:120]
        raise GoldenRefused(f"{name}: run {r.label!r} ended in {r.status} ({why}); a golden "
                            "file's solvers are fixed by the command, not by how a run went: "
                            "raise --timeout, or leave the solver out")
    ok = [r for r in result.runs if r.status == RunStatus.OK]
    solvers = sorted({r.solver for r in ok})
    if len(solvers) < 2:
        raise GoldenRefused(f"{name}: ok runs of {len(solvers)} distinct solver(s) "
                            f"({', '.join(solvers) or 'none'}); at least two are needed")
    cv = cross_validate(result, tol, certify=True)
    if cv.verdict is not None and not cv.verdict.verified:
        raise GoldenRefused(f"{name}: the verdict is unverified ({cv.verdict.reason})")
    by_label = {r.label: r for r in ok}
    lonely = [k for k, d in enumerate(cv.distinct)
              if len({by_label[lab].solver for lab in d.members}) < 2]
    if lonely:
        raise GoldenRefused(f"{name}: {len(lonely)} distinct solution(s) found by one solver "
                            "only: the solvers do not agree")
    uncert = [k for k, d in enumerate(cv.distinct) if not d.distinct_certified]
    if uncert:
        raise GoldenRefused(f"{name}: {len(uncert)} distinct solution(s) not certified "
                            "(or not certified distinct)")
    exp = cv.case.expected or {}
    if "solutions" in exp and exp["solutions"] != len(cv.distinct):
        raise GoldenRefused(f"{name}: {len(cv.distinct)} solutions, expected "
                            f"{exp['solutions']}")
    if "real" in exp and exp["real"] != len(cv.real):
        raise GoldenRefused(f"{name}: {len(cv.real)} real solutions, expected {exp['real']}")
    agree = [r for r in ok if not cv.runs[r.label].missed and not cv.runs[r.label].spurious]
    left_out = {r.label: f"missed {len(cv.runs[r.label].missed)}, spurious "
                         f"{len(cv.runs[r.label].spurious)}"
                for r in ok if r not in agree}
    agree_solvers = sorted({r.solver for r in agree})
    if len(agree_solvers) < 2:
        raise GoldenRefused(f"{name}: only {', '.join(agree_solvers) or 'no solver'} found "
                            "every solution")
    meta = dict(result.meta)
    meta["golden"] = {"solvers": agree_solvers, "runs": [r.label for r in agree],
                      "left_out": left_out, "tol": tol, "solutions": len(cv.distinct),
                      "real": len(cv.real), "certified": len(cv.distinct),
                      "worst_digits": min((d.worst_digits for d in cv.distinct
                                           if d.worst_digits is not None), default=None),
                      "made_by": "rrs3bench golden (make golden)"}
    note = (f"{len(cv.distinct)} solutions, {len(cv.real)} real, all certified; agreed by "
            f"{', '.join(agree_solvers)}")
    return ResultFile(result.case, agree, meta, cv.verdict.to_json()), note
