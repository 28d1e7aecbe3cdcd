"""`rrs3bench compare OLD.json NEW.json [--tol X]`: regressions between two result files of one
case.

compare lists, per run label, the solutions lost, new and moved; exit 0 when nothing was lost or
moved beyond X (relative to max(scale, |w|)) and the verdict did not go from verified to
unverified, 1 otherwise, 2 for bad input (unreadable or invalid files, different cases).
"""

from __future__ import annotations

import argparse

from ..errors import InputError


def add_command(subparsers) -> None:
    c = subparsers.add_parser("compare", help="regressions between two result files: lost, "
                              "new and moved solutions per run label")
    c.add_argument("old", metavar="OLD.json", help="the earlier result file (solve --json)")
    c.add_argument("new", metavar="NEW.json", help="the later result file of the same case")
    c.add_argument("--tol", type=float, default=None, metavar="X",
                   help="a solution moved when it is farther than X·scale (default 1e-6)")
    c.set_defaults(func=cmd_compare)
def _fmt_w(w) -> str:
    z = complex(w[-1])
    return f"{z.real:.12g}" + (f"{z.imag:+.3g}i" if abs(z.imag) > 0 else "")


def cmd_compare(args: argparse.Namespace) -> int:
    from ..check.compare import check_same_case, diff_results
    from ..model.case import case_of
    from ..store.result import ResultFile
    from ..tolerance import MATCH_TOL

    tol = MATCH_TOL if args.tol is None else args.tol
    if not (tol > 0):
        raise InputError("command line", "--tol", "must be positive")
    old, new = ResultFile.read(args.old), ResultFile.read(args.new)
    check_same_case(old, new, args.old, args.new)
    case = case_of(old)
    var = case.variables[-1]
    diffs = diff_results(old, new, tol)
    print(f"case {case.name}: {args.old} -> {args.new} (tolerance {tol:g}·scale, "
          f"scale {case.scale:g} {case.length_unit if case.is_mechanism else ''})".rstrip())
    bad = False
    for d in diffs:
        ro, rn = old.run(d.label), new.run(d.label)
        status = (d.old_status or "absent") if d.old_status == d.new_status else \
            f"{d.old_status or 'absent'} -> {d.new_status or 'absent'}"
        print(f"{d.label}: {status}: {d.same} same, {len(d.moved)} moved, {len(d.lost)} lost, "
              f"{len(d.new)} new")
        for i, j, dist in d.moved:
            print(f"  moved: old #{i + 1} -> new #{j + 1} by {dist:.3g}·scale "
                  f"({var} {_fmt_w(ro.solutions[i].w)} -> {_fmt_w(rn.solutions[j].w)})")
        for i in d.lost:
            print(f"  lost:  old #{i + 1} ({var} = {_fmt_w(ro.solutions[i].w)})")
        for j in d.new:
            print(f"  new:   new #{j + 1} ({var} = {_fmt_w(rn.solutions[j].w)})")
        bad = bad or d.regressed
    v_old, v_new = _verdict(old), _verdict(new)
    print(f"verdict: {v_old['status']} ({v_old['solutions']} certified) -> {v_new['status']} "
          f"({v_new['solutions']} certified)")
    if v_old["status"] == "verified" and v_new["status"] != "verified":
        print(f"regression: the case is no longer verified: {v_new['reason']}")
        return 1
    print("regression: solutions lost or moved" if bad else "same (within the tolerance)")
    return 1 if bad else 0


def _verdict(result) -> dict:
    """The file's verdict block, computed from its runs when the file has none."""
    if result.verdict is None:
        from ..check.verdict import judge

        judge(result)
    return result.verdict
