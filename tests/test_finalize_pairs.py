"""finalize's duplicate rule: two candidates are one solution only when certificates say so."""

from __future__ import annotations

import numpy as np

from rrs3bench.check.certify import IntervalSystem, certify_start, pair_starts
from rrs3bench.model.case import load_case
from rrs3bench.model.conditioning import Frame
from rrs3bench.model.problem import build_system
from rrs3bench.solve.finalize import finalize
from rrs3bench.solve.solver import RawSolution
from rrs3bench.tolerance import DISTINCT_TOL


def _fold_pair(name: str):
    """The two roots of the close pair of a near-fold case, from the pair model at a point
    between them (independent of any solver), in local coordinates."""
    case = load_case(name)
    frame = Frame.of(case)
    isys = IntervalSystem(frame.exact_system())
    # The real solution of the default geometry that merges at this fold: w9 near -0.1036.
    from rrs3bench.solve.runner import SolverSpec, solve_case

    res = solve_case(case, [SolverSpec("phcpy", "phcpy")], seed=1)
    ill = max(res.runs[0].solutions, key=lambda s: s.condition or 0)
    roots = [certify_start(isys, s) for s in pair_starts(isys, frame.to_local(ill.w))]
    roots = [r for r in roots if r is not None]
    return case, frame, roots


def test_close_certified_pair_stays_two_solutions():
    case, frame, roots = _fold_pair("fold-m12")
    assert len(roots) == 2 and all(r.real for r in roots)
    gap = float(np.max(np.abs(roots[0].x - roots[1].x))) * frame.length
    assert gap < DISTINCT_TOL * case.scale            # closer than the old distance rule
    system = build_system(frame.local_case)
    raw = [RawSolution(r.x.copy()) for r in roots]
    raw.append(RawSolution(roots[0].x * (1 + 1e-14)))  # a copy of the first: a duplicate
    sols, dups, removed = finalize(system, frame, raw)
    assert len(sols) == 2 and dups == 1
    for s, r in zip(sorted(sols, key=lambda s: s.w[-1].real),
                    sorted(roots, key=lambda r: r.x[-1].real), strict=True):
        assert np.max(np.abs(s.w - frame.to_world(r.x))) < 1e-12 * case.scale


def test_uncertified_midpoint_gives_way_to_a_certified_root():
    case, frame, roots = _fold_pair("fold-m12")
    system = build_system(frame.local_case)
    mid = (roots[0].x + roots[1].x) / 2
    sols, dups, removed = finalize(system, frame, [RawSolution(mid), RawSolution(roots[0].x)])
    assert len(sols) == 1 and dups == 1
    assert np.max(np.abs(sols[0].w - frame.to_world(roots[0].x))) < 1e-12 * case.scale
    assert any("uncertified" in r["reason"] for r in removed)
