"""Cross-validation (rrs3bench.check.compare), the `compare` command and golden results, on real
phcpy runs and synthetic runs made from them (one solution removed = a solver that missed it;
one solution moved = a spurious one)."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pytest
from xval_runs import combined, independent_runs, relabelled

from rrs3bench.check.compare import (
    MATCH_TOL,
    assign,
    cross_validate,
    diff_results,
    digits,
)
from rrs3bench.check.golden import GoldenRefused, make_golden
from rrs3bench.cli.golden import check_solvers
from rrs3bench.cli.main import main
from rrs3bench.errors import InputError
from rrs3bench.model.case import case_of, load_case
from rrs3bench.model.conditioning import Frame
from rrs3bench.model.problem import build_system
from rrs3bench.solve.finalize import measure
from rrs3bench.solve.runner import parse_specs
from rrs3bench.store.result import ResultFile

GOLDEN = Path(__file__).resolve().parent / "golden"


@pytest.fixture(scope="module")
def default3(phcpy_shipped) -> ResultFile:
    """default: phcpy (seed 1), phcpy (seed 7), phcpy in double-double."""
    return combined(phcpy_shipped["default"], independent_runs()["default"])


def test_digits():
    assert digits(1.0, 1.0, 1e-3) == 16.0
    assert digits(0.123456, 0.123457, 1e-3) == pytest.approx(-np.log10(1e-6 / 0.123457))
    # tiny coordinates are measured against the floor, not against themselves
    assert digits(1e-17, -1e-18, 1e-3) == pytest.approx(-np.log10(1.1e-17 / 1e-3))
    assert digits(1.0, 2.0, 1e-3) == pytest.approx(-np.log10(0.5))


def test_assignment_recovers_a_permutation(phcpy_shipped):
    run = phcpy_shipped["t2"].runs[0]
    pts = [s.w for s in run.solutions]
    perm = np.random.default_rng(3).permutation(len(pts))
    pairs = assign(pts, [pts[k] for k in perm], case_of(phcpy_shipped["t2"]).scale, MATCH_TOL)
    assert len(pairs) == 16
    assert all(perm[j] == i and d == 0 for i, j, d in pairs)


@pytest.mark.slow
def test_independent_runs_agree(default3):
    cv = cross_validate(default3)
    assert [r.label for r in default3.runs] == ["phcpy", "phcpy-s7", "phcpy-dd"]
    assert len(cv.distinct) == 16 and len(cv.real) == 6          # design notes: 16, 6 real
    assert all(len(d.members) == 3 for d in cv.distinct)
    assert all(d.worst_digits is not None and d.worst_digits >= 10 for d in cv.distinct)
    assert all(d.certified and d.distinct_certified for d in cv.distinct)
    assert sum(d.certified_real for d in cv.distinct) == 6
    for s in cv.runs.values():
        assert (s.found, s.real, s.missed, s.spurious) == (16, 6, [], [])
    assert all(p.matched == 16 and p.only_a == p.only_b == 0 for p in cv.pairs)
    for d in cv.real:
        assert d.pose is not None and len(d.pose["centre"]) == 3


@pytest.mark.slow
def test_missing_solution_is_reported_missed(default3):
    res = copy.deepcopy(default3)
    short = relabelled(res.runs[0], "phcpy-short")
    gone = short.solutions.pop(4)
    res.runs.append(short)
    cv = cross_validate(res)
    s = cv.runs["phcpy-short"]
    assert s.found == 15 and len(s.missed) == 1 and s.spurious == []
    d = cv.distinct[s.missed[0]]
    assert np.max(np.abs(d.w - gone.w)) <= MATCH_TOL * cv.scale
    assert "phcpy-short" not in d.members and len(d.members) == 3
    assert all(not cv.runs[lab].missed for lab in ("phcpy", "phcpy-s7", "phcpy-dd"))


@pytest.mark.slow
def test_spurious_solution(default3):
    """A run whose solution is moved by 1e-3·scale: it fails the equations (residual measured
    honestly) and the certificate, so it is spurious, and the true one is missed by that run."""
    res = copy.deepcopy(default3)
    case = case_of(res)
    frame = Frame.of(case)
    system = build_system(frame.local_case)
    bad = relabelled(res.runs[0], "phcpy-bad")
    sol = bad.solutions[2]
    sol.w = sol.w + 1e-3 * case.scale
    sol.residual, sol.condition = measure(system, frame, frame.to_local(sol.w))
    res.runs.append(bad)
    cv = cross_validate(res)
    s = cv.runs["phcpy-bad"]
    assert len(s.spurious) == 1 and len(s.missed) == 1
    sp = cv.distinct[s.spurious[0]]
    assert list(sp.members) == ["phcpy-bad"] and not sp.certified and not sp.residual_ok()
    assert len(cv.distinct) == 17
    assert all(not cv.runs[lab].spurious for lab in ("phcpy", "phcpy-s7", "phcpy-dd"))


@pytest.mark.slow
def test_duplicates_counted_from_the_run(default3):
    res = copy.deepcopy(default3)
    res.runs[1].duplicates = 2
    assert cross_validate(res, certify=False).runs["phcpy-s7"].duplicates == 2
    res.runs.append(copy.deepcopy(res.runs[0]))
    with pytest.raises(InputError, match="appears twice"):
        cross_validate(res)


@pytest.mark.slow
def test_generic_system_runs_agree(phcpy_shipped):
    cv = cross_validate(independent_runs()["noon-3"])
    assert len(cv.distinct) == 21                                # noon-3: 21 solutions
    assert all(len(d.members) == 2 and d.certified for d in cv.distinct)


# ----------------------------------------------------------------------------- compare command

def _write(tmp: Path, name: str, data: dict) -> str:
    p = tmp / name
    p.write_text(json.dumps(data))
    return str(p)


@pytest.mark.slow
def test_compare_exit_codes(default3, phcpy_shipped, tmp_path, capsys):
    base = default3.to_json()
    old = _write(tmp_path, "old.json", base)
    assert main(["compare", old, _write(tmp_path, "same.json", base)]) == 0

    moved = copy.deepcopy(base)
    moved["runs"][1]["solutions"][5]["w"][8][0] += 1e-4 * 0.6
    mv = _write(tmp_path, "moved.json", moved)
    assert main(["compare", old, mv]) == 1
    out = capsys.readouterr().out
    assert "phcpy-s7: ok: 15 same, 1 moved, 0 lost, 0 new" in out
    assert main(["compare", old, mv, "--tol", "1e-3"]) == 0     # within a looser tolerance

    lost = copy.deepcopy(base)
    del lost["runs"][2]["solutions"][0]
    assert main(["compare", old, _write(tmp_path, "lost.json", lost)]) == 1
    assert "phcpy-dd: ok: 15 same, 0 moved, 1 lost, 0 new" in capsys.readouterr().out
    # new solutions alone are no regression
    assert main(["compare", _write(tmp_path, "lost.json", lost), old]) == 0

    failed = copy.deepcopy(base)
    failed["runs"][0].update(status="error", message="boom", solutions=[])
    assert main(["compare", old, _write(tmp_path, "failed.json", failed)]) == 1

    other = _write(tmp_path, "t2.json", phcpy_shipped["t2"].to_json())
    assert main(["compare", old, other]) == 2                    # different cases
    assert "different cases" in capsys.readouterr().err
    (tmp_path / "broken.json").write_text("{")
    assert main(["compare", old, str(tmp_path / "broken.json")]) == 2
    assert main(["compare", old, str(tmp_path / "absent.json")]) == 2
    nons = copy.deepcopy(base)
    del nons["runs"][0]["status"]
    assert main(["compare", old, _write(tmp_path, "noschema.json", nons)]) == 2
    assert main(["compare", old, old, "--tol", "0"]) == 2


@pytest.mark.slow
def test_diff_results_moved_vs_lost(default3):
    new = copy.deepcopy(default3)
    s = new.runs[0].solutions
    s[0].w = s[0].w + 1e-5 * 0.6           # moved: beyond 1e-6, within the 1e-2 window
    s[1].w = s[1].w + 0.1 * 0.6            # far: lost + new
    d = diff_results(default3, new)[0]
    assert d.label == "phcpy" and d.same == 14
    assert [(i, j) for i, j, _ in d.moved] == [(0, 0)]
    assert d.lost == [1] and d.new == [1] and d.regressed


# ----------------------------------------------------------------------------- golden results

@pytest.mark.slow
def test_golden_refuses_one_solver(default3):
    with pytest.raises(GoldenRefused, match="distinct solver"):
        make_golden(default3)
    with pytest.raises(GoldenRefused, match="two distinct solvers"):
        check_solvers(parse_specs(["phcpy", "phcpy-dd=phcpy"], ["phcpy-dd.precision=dd"]))


def test_golden_command_refuses_without_two_solvers(capsys, tmp_path):
    rc = main(["golden", "t2", "--solver", "phcpy", "--solver", "phcpy-dd=phcpy",
               "-o", str(tmp_path)])
    assert rc == 1 and "refused" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


def test_golden_refuses_an_unverified_case():
    """noon-3 with the same real solution dropped from both runs: phcpy and homotopy agree on
    20 certified solutions, below the bound 21 (the stable mixed volume): agreement is no
    proof, so no golden file."""
    from rrs3bench.solve.runner import SolverSpec, solve_cases

    (res,) = solve_cases([load_case("noon-3")], [SolverSpec("phcpy", "phcpy"),
                                                 SolverSpec("homotopy", "homotopy")])
    first = next(s for s in res.runs[0].solutions if s.real)
    for run in res.runs:
        k = int(np.argmin([np.max(np.abs(s.w - first.w)) for s in run.solutions]))
        del run.solutions[k]
    with pytest.raises(GoldenRefused, match="unverified"):
        make_golden(res)


@pytest.mark.parametrize("name", ["default", "t2", "t3",
                                  pytest.param("katsura-5", marks=pytest.mark.slow)])
def test_fresh_phcpy_matches_golden(name, phcpy_shipped):
    path = GOLDEN / f"{name}.json"
    if not path.is_file():
        pytest.skip(f"{path} is absent: golden results need two independent solvers; "
                    "generate them with `make golden` once a second solver is merged")
    golden = ResultFile.read(path)
    if name in phcpy_shipped:
        fresh = phcpy_shipped[name]
    else:
        res = independent_runs()[name]
        fresh = ResultFile(res.case, [relabelled(res.runs[0], "phcpy")], res.meta)
    problems = golden_problems(golden, fresh)
    assert problems == [], problems


def golden_problems(golden: ResultFile, fresh: ResultFile) -> list[str]:
    """Why a fresh phcpy run disagrees with a golden file (empty when it agrees)."""
    out = []
    if golden.case["data"] != fresh.case["data"]:
        return ["different case data"]
    if len(golden.meta.get("golden", {}).get("solvers", [])) < 2:
        out.append("the golden file was not made by two distinct solvers")
    scale = case_of(golden).scale
    new = [s.w for s in fresh.runs[0].solutions]
    for run in golden.runs:
        ref = [s.w for s in run.solutions]
        pairs = assign(ref, new, scale, MATCH_TOL)
        if not len(ref) == len(new) == len(pairs):
            out.append(f"{run.label}: {len(ref)} golden, {len(new)} fresh, {len(pairs)} matched")
    if golden.run("phcpy") is not None:
        d = [x for x in diff_results(golden, fresh) if x.label == "phcpy"][0]
        if d.regressed:
            out.append(f"phcpy: {len(d.lost)} lost, {len(d.moved)} moved")
    return out


def test_assignment_is_optimal_where_a_greedy_match_fails():
    """a = (0, 0.5), b = (0.4, -0.4), tol 0.45: nearest-first pairs 0 with 0.4 (a tie with -0.4)
    and leaves 0.5 with -0.4 (0.9 apart); the optimal pairing is 0 - -0.4, 0.5 - 0.4."""
    from helpers import same_solution_set

    a = [np.array([0.0 + 0j]), np.array([0.5 + 0j])]
    b = [np.array([0.4 + 0j]), np.array([-0.4 + 0j])]
    pairs = sorted(assign(a, b, 1.0, 0.45))
    assert [(i, j) for i, j, _ in pairs] == [(0, 1), (1, 0)]
    assert np.allclose([d for _, _, d in pairs], [0.4, 0.1])
    assert same_solution_set(a, b, 0.45)[0]
    assert not same_solution_set(a, b, 0.35)[0]
