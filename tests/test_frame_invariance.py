"""A verdict is about the case's own system, in whatever frame the case is written (issue 19).

Each mechanism case is snapped to the grid on which a translation by 1e6 m is exact, then
translated by 1e2, 1e4 and 1e6 m and rescaled by 2^5 and 2^-7 (all exact in floating point: the
same mechanism). Every variant must get the same verdict, the same counts and the same certified
roots up to the translation or the scale, through the solvers and the verdict (`solve`) and the
cross-validation (`report`). The independent truth: the snapped case's own answer, and the stress
cases' [expected] counts, which come from exact resultants (see each file's `source`).

The one limit is the doubles of the case's own coordinates: a result file writes solutions
where the case is, so a translate whose spacing of doubles exceeds HOLDS · scale cannot carry
the solutions (pico, 1e-12 m, moved by 1e2 m: the spacing is 1.4e-14 m, 1% of the mechanism);
such translates are left out, and roots are compared to 64 spacings of the translate.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest
from frames import rescaled, snapped, to_original, translated

from rrs3bench.check.compare import cross_validate
from rrs3bench.check.verdict import verdict_of
from rrs3bench.model.case import CASES_DIR, case_from_data, load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases

SHIFTS = (1e2, 1e4, 1e6)
#: a translate must hold the mechanism's points to this fraction of its scale (see above)
HOLDS = 1e-8
SCALES = (5, -7)
FAST = ("default", "stress/verdict-far-fold-T0", "stress/verdict-prs-rail-perp8e-10")
ALL = tuple(sorted({*FAST, *(f"stress/{p.stem}" for p in (CASES_DIR / "stress").glob("*.toml")),
                    "t2", "t3", "3prs-16-real", "3prs-tilted", "3rps-16-real"}))
SPECS = [SolverSpec("homotopy", "homotopy"), SolverSpec("sylvester", "sylvester")]


def variants(name: str, shifts=SHIFTS, scales=SCALES) -> list[tuple[str, object, float, int]]:
    base = snapped(load_case(f"cases/{name}.toml"), max(SHIFTS))
    out = [("snapped", base, 0.0, 0)]
    out += [(f"+{t:g} m", translated(base, t), t, 0) for t in shifts]
    out += [(f"x2^{k}", rescaled(base, k), 0.0, k) for k in scales]
    return out


def check_invariance(name: str, specs: list[SolverSpec], shifts=SHIFTS, scales=SCALES
                     ) -> list[str]:
    scale0 = load_case(f"cases/{name}.toml").scale
    vs = [v for v in variants(name, shifts, scales) if np.spacing(v[2]) <= HOLDS * scale0]
    results = solve_cases([c for _, c, _, _ in vs], specs, seed=1)
    bad: list[str] = []
    ref = None
    for (label, case, t, k), res in zip(vs, results, strict=True):
        failed = [f"{r.label}: {r.status} {r.message}" for r in res.runs if r.status != "ok"]
        if failed:
            bad.append(f"{name} {label}: {failed}")
        v = verdict_of(case, res.runs)
        cv = cross_validate(res)
        counts = {r: (s.found, s.real, len(s.missed), len(s.spurious))
                  for r, s in cv.runs.items()}
        roots = np.array([to_original(w, t, k) for w in v.points]) if v.points else np.zeros(0)
        got = (v.status, v.solutions, v.real, counts)
        if ref is None:
            ref, ref_roots, scale = got, roots, case.scale
            continue
        if got != ref:
            bad.append(f"{name} {label}: {got} but the snapped case gives {ref}")
            continue
        if len(roots):
            d = np.max(np.abs(roots[:, None, :] - ref_roots[None, :, :]), axis=2)
            worst = float(np.max(np.min(d, axis=1))) / scale
            if worst > max(1e-9, 64 * float(np.spacing(t)) / scale):
                bad.append(f"{name} {label}: a certified root {worst:.1e}·scale from the "
                           "snapped case's")
    return bad


@pytest.mark.parametrize("name", FAST)
def test_verdict_counts_and_roots_do_not_depend_on_the_frame(name):
    """The fast tier: the farthest translate and the smallest rescaling (the slow tier runs
    every variant of every case)."""
    bad = check_invariance(name, SPECS, shifts=(1e6,), scales=(-7,))
    assert not bad, "\n".join(bad)


@pytest.mark.slow
@pytest.mark.parametrize("name", ALL)
def test_every_mechanism_case_is_frame_invariant_with_phcpy_too(name):
    bad = check_invariance(name, SPECS + [SolverSpec("phcpy", "phcpy")])
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("name", [pytest.param("verdict-far-fold-T4e4", marks=pytest.mark.slow),
                                  "verdict-far-fold-T0", "verdict-prs-rail-perp8e-10",
                                  pytest.param("verdict-prs-rail-perp8e-10-twin",
                                               marks=pytest.mark.slow)])
def test_far_and_rail_cases_verified_with_the_resultant_truth(name):
    """The issue's cases: the truth in [expected] is from exact resultants, not from the
    verdict. Every solver's own run, judged alone, is never verified with another count."""
    case = load_case(name)
    exp = case.expected
    res = solve_cases([case], SPECS + [SolverSpec("phcpy", "phcpy")], seed=1)[0]
    v = verdict_of(case, res.runs)
    assert v.verified, v.reason
    assert (v.solutions, v.real) == (exp["solutions"], exp["real"]), v.reason
    for run in res.runs:
        alone = verdict_of(case, [run])
        if alone.verified:
            assert (alone.solutions, alone.real) == (exp["solutions"], exp["real"]), run.label


@pytest.mark.parametrize("tilt", [1e-10, pytest.param(4e-10, marks=pytest.mark.slow), 9e-10])
def test_rail_off_perpendicular_and_its_twin_are_one_mechanism(tilt):
    """A 3-PRS whose rail 1 is `tilt` off perpendicular to its joint axis, and its twin: rail 1
    starting at the slider P_1 with h_1 = 0 (the same joint, the same limb plane through it).
    Their certified roots coincide to rounding; a limb plane through A_1 would move them by
    about tilt · h_1."""
    base = load_case("3prs-tilted")
    data = copy.deepcopy(base.data)
    g = data["geometry"]
    u = np.array(g["joint_axes"][0])
    r = np.array(g["rail_directions"][0]) + tilt * u
    r /= np.linalg.norm(r)
    g["rail_directions"][0] = r.tolist()
    tilted = case_from_data(data, "tilted.toml")
    assert abs(float(tilted.mechanism.joint_axes[0] @ tilted.mechanism.links[
        "rail_directions"][0]) - tilt) < 1e-11
    twin_data = copy.deepcopy(tilted.data)
    p1 = tilted.mechanism.kind_object.centres(tilted.mechanism)[0]
    twin_data["geometry"]["base_points"][0] = p1.tolist()
    twin_data["inputs"]["h"][0] = 0.0
    twin = case_from_data(twin_data, "twin.toml")
    res = solve_cases([tilted, twin], SPECS, seed=1)
    va, vb = (verdict_of(c, r.runs) for c, r in zip((tilted, twin), res, strict=True))
    assert va.verified and vb.verified, (va.reason, vb.reason)
    assert (va.solutions, va.real) == (vb.solutions, vb.real)
    a, b = np.array(va.points), np.array(vb.points)
    d = np.max(np.abs(a[:, None, :] - b[None, :, :]), axis=2)
    assert float(np.max(np.min(d, axis=1))) < 1e-13 * tilted.scale
