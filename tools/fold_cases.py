"""Find folds (inputs where two real assembly modes merge) and write near-fold stress cases.

Usage: .venv/bin/python tools/fold_cases.py CASE INPUT LO HI [--offsets D1,D2] [-o DIR]

Along input q_INPUT (1, 2 or 3, radians) of CASE between LO and HI, the certified real count of
the verdict (on sylvester's and homotopy's answers) is tracked on a grid; each change of it is
bisected to the float where it happens (the fold). For each OFFSET (radians,
default +-1e-11) a case at fold + OFFSET is written, with `[expected]` from the truth of that
side: the real count of the FKP at fold +- 1e-4, where the inputs are far enough from the fold
for every solver to agree (the real count is constant between folds). The tests then compare
the verdict with that independent count.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from rrs3bench.model.case import load_case, mechanism_case
from rrs3bench.model.problem import build_system


def certified_real(case) -> int:
    """The verdict's certified real count from sylvester's and homotopy's answers, in process
    (a proof when verified; bisection needs one where the solvers are least reliable)."""
    from rrs3bench.check.verdict import verdict_of
    from rrs3bench.model.conditioning import Frame
    from rrs3bench.solve.finalize import finalize
    from rrs3bench.store.result import Run
    from solvers.homotopy import HomotopySolver
    from solvers.sylvester import SylvesterSolver

    frame = Frame.of(case)
    system = build_system(frame.local_case)
    runs = []
    for solver in (SylvesterSolver(), HomotopySolver()):
        out = solver.solve(system, frame.local_case, {}, 1)
        sols, _, _ = finalize(system, frame, out.solutions)
        runs.append(Run(solver.name, solver.name, "ok", solutions=sols))
    v = verdict_of(case, runs)
    if not v.verified:
        raise SystemExit(f"unverified at q = {case.mechanism.q_rad.tolist()}: {v.reason}")
    return int(v.real)


def real_count(case) -> int:
    """Real solutions where every solver agrees (away from folds): phcpy and sylvester."""
    from rrs3bench.solve.runner import SolverSpec, solve_case

    res = solve_case(case, [SolverSpec("sylvester", "sylvester"), SolverSpec("phcpy", "phcpy")])
    counts = {len(r.real) for r in res.runs if r.status == "ok"}
    if len(counts) != 1:
        raise SystemExit(f"solvers disagree at {case.mechanism.q_rad}: {counts}")
    return counts.pop()


def at(base, k: int, q: float):
    qs = np.array(base.mechanism.q_rad, dtype=float)
    qs[k] = q
    return mechanism_case(base.mechanism.with_inputs(qs), base.name)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("input", type=int, choices=(1, 2, 3))
    ap.add_argument("lo", type=float)
    ap.add_argument("hi", type=float)
    ap.add_argument("--offsets", type=lambda t: [float(x) for x in t.split(",")],
                    default=[1e-11, -1e-11], help="comma-separated, e.g. 1e-11,-1e-11")
    ap.add_argument("--grid", type=int, default=40)
    ap.add_argument("--max-folds", type=int, default=1)
    ap.add_argument("-o", "--output", default="cases/stress")
    a = ap.parse_args()
    base = load_case(a.case)
    k = a.input - 1
    qs = np.linspace(a.lo, a.hi, a.grid)
    counts = [certified_real(at(base, k, q)) for q in qs]
    folds = []
    for i in range(len(qs) - 1):
        if counts[i] == counts[i + 1]:
            continue
        lo, hi, clo = qs[i], qs[i + 1], counts[i]
        while np.nextafter(lo, hi) < hi:
            mid = lo + (hi - lo) / 2
            if mid in (lo, hi):
                break
            if certified_real(at(base, k, mid)) == clo:
                lo = mid
            else:
                hi = mid
        folds.append(lo)
        if len(folds) >= a.max_folds:
            break
    for f in folds:
        below, above = real_count(at(base, k, f - 1e-4)), real_count(at(base, k, f + 1e-4))
        print(f"fold of q{a.input} at {float(f)!r} rad: {below} real below, {above} above")
        for off in a.offsets:
            q = f + off
            c = at(base, k, q)
            m = c.mechanism
            truth = above if off > 0 else below
            name = f"{base.name}-fold-q{a.input}{'p' if off > 0 else 'm'}{abs(off):.0e}"
            name = name.replace("e-", "e").replace("+", "")
            text = (f"# probes: {base.name} with q{a.input} = fold {'+' if off > 0 else '-'} "
                    f"{abs(off):g} rad (fold at {float(f)!r}, found by tools/fold_cases.py)\n"
                    f'name = "{name}"\n'
                    f'description = "{base.name} geometry, q{a.input} {abs(off):g} rad '
                    f'{"above" if off > 0 else "below"} a fold ({below} -> {above} real)"\n\n'
                    "[geometry]\n"
                    f"base_points = {m.base_points.tolist()}\n"
                    f"joint_axes = {m.joint_axes.tolist()}\n"
                    f"lower_links = {m.lower_links.tolist()}\n"
                    f"upper_links = {m.upper_links.tolist()}\n"
                    f"platform_sides = {m.platform_sides.tolist()}\n\n"
                    f"[inputs]\nq_rad = {[float(x) for x in m.q_rad]}\n\n"
                    f"[expected]\nsolutions = 16\nreal = {truth}\n"
                    f'source = "real count on this side of the fold at q{a.input} +- 1e-4 rad '
                    f'(phcpy and sylvester agree there; tools/fold_cases.py)"\n')
            path = Path(a.output) / f"{name}.toml"
            path.write_text(text)
            print(f"  wrote {path} (truth {truth} real)")
    if not folds:
        print("no fold in the range; Sturm counts:", sorted(set(counts)))


if __name__ == "__main__":
    main()
