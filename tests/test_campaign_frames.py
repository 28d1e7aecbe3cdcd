"""Campaign verdicts in the local frame (issue 19): a q1 line 0.27°–3° from a fold on the geometry
of verdict-far-fold-T4e4 (4e4 m from the origin) and the same line on verdict-far-fold-T0 (the
same mechanism translated exactly back) verify the same points with the same counts, and those
agree with `solve`'s verdict on the same inputs (an independent path: SymPy's system, flint's
Krawczyk on the case's exact system)."""

from __future__ import annotations

import copy

import pyarrow.dataset as ds
import pytest

from helpers import ROOT, cli
from rrs3bench.check.verdict import verdict_of
from rrs3bench.model.case import case_from_data, load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases

LINE = """
name = "far-fold-NAME"
case = "CASE"
solvers = ["sf=sylvester", "homotopy"]
options = ["sf.method=float"]
seeds = [1]
chunk = 6
[grid]
q1_rad = [-0.8029294, -0.7552816, 12]
"""


def _points(tmp_path, name: str) -> dict[int, tuple]:
    case = ROOT / "cases" / "stress" / f"verdict-far-fold-{name}.toml"
    camp = tmp_path / f"{name}.toml"
    camp.write_text(LINE.replace("NAME", name).replace("CASE", str(case)))
    store = tmp_path / f"store-{name}"
    r = cli("campaign", "run", str(camp), "--store", str(store), "--workers", "2",
            "--no-progress")
    assert r.returncode == 0, r.stderr[-2000:]
    rows = ds.dataset(store / "points").to_table(
        columns=["point", "q1_rad", "verdict", "n_certified", "n_real"]).to_pylist()
    return {r["point"]: (r["q1_rad"], r["verdict"], r["n_certified"], r["n_real"]) for r in rows}


@pytest.fixture(scope="module")
def lines(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("frames")
    return _points(tmp, "T4e4"), _points(tmp, "T0")


def test_far_and_near_campaigns_verify_the_same_points(lines):
    far, near = lines
    assert far.keys() == near.keys() and len(far) == 12
    assert [v[1:] for _, v in sorted(far.items())] == [v[1:] for _, v in sorted(near.items())]
    verified = [v for v in far.values() if v[1] == "verified"]
    assert len(verified) >= 0.8 * len(far)
    assert all(v[2] == 16 for v in verified)


def test_campaign_counts_agree_with_solve(lines):
    far, _ = lines
    base = load_case("verdict-far-fold-T4e4")
    picks = [far[0], far[11]]
    cases = []
    for q1, *_ in picks:
        data = copy.deepcopy(base.data)
        data["inputs"]["q_rad"][0] = q1
        data.pop("expected", None)
        cases.append(case_from_data(data, "point.toml"))
    res = solve_cases(cases, [SolverSpec("sylvester", "sylvester"),
                              SolverSpec("homotopy", "homotopy")], seed=1)
    for (q1, status, n, n_real), case, r in zip(picks, cases, res, strict=True):
        v = verdict_of(case, r.runs)
        assert (v.status, v.solutions, v.real) == (status, n, n_real), (q1, v.reason)
