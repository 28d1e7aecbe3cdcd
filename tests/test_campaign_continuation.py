"""homotopy in a campaign by neighbour continuation (solvers/homotopy/sweep.py): on a 6 × 6 grid
that crosses an assembly-mode boundary, homotopy alone gives every point 16 certified roots
and the real count of the single-case path (sylvester's exact elimination through `solve`'s
runner) point by point; a sampled campaign (the neighbour is just the previous point); a
neighbour step whose starts are broken is re-solved from scratch and says so."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pyarrow.dataset as ds
import pytest

from rrs3bench.campaign.execute import run_campaign, start_client
from rrs3bench.campaign.export import export_point
from rrs3bench.campaign.kernel import mode_of
from rrs3bench.campaign.points import chunk_points
from rrs3bench.campaign.spec import load_campaign
from rrs3bench.model.case import load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases
from rrs3bench.store.parquet import Store
from solvers.homotopy.generic import _generic_coefficients, _shipped, solve_generic
from solvers.homotopy.sweep import Geometries, Sweep

GRID = """
name = "grid6"
case = "default"
solvers = ["homotopy", "sf=sylvester"]
options = ["sf.method=float"]
seeds = [3]
chunk = 12
[grid]
q1_deg = [20, 80, 6]
q2_deg = [40, 100, 6]
[subset]
sf = {every = 1000}
"""

SAMPLED = """
name = "sampled"
case = "default"
solvers = ["homotopy", "sf=sylvester"]
options = ["sf.method=float"]
seeds = [1]
chunk = 8
[sample]
count = 8
seed = 11
upper_links = {relative = 0.1}
platform_sides = {relative = 0.1}
q1_deg = {uniform = [0, 90]}
"""


@pytest.fixture(scope="module")
def client():
    c, cluster = start_client(None, 2)
    c.rrs3bench_cluster = cluster
    yield c
    c.close()
    cluster.close()


def _run(client, tmp: Path, text: str):
    (tmp / "c.toml").write_text(textwrap.dedent(text))
    camp = load_campaign(tmp / "c.toml")
    st = Store(tmp / "store")
    st.open_for(camp, {})
    run_campaign(camp, st, client, progress=False, cluster=client.rrs3bench_cluster)
    return camp, tmp / "store"


def _by_point(store: Path, kind: str, label: str | None = None) -> dict[int, dict]:
    rows = ds.dataset(store / kind).to_table().to_pylist()
    return {r["point"]: r for r in rows if label is None or r["label"] == label}


@pytest.mark.slow
def test_continuation_on_a_grid_matches_the_single_case_path(client, tmp_path):
    camp, store = _run(client, tmp_path, GRID)
    assert mode_of("homotopy", {}, False) == "batch"
    pts = _by_point(store, "points")
    runs = _by_point(store, "runs", "homotopy")
    sols = [r for r in ds.dataset(store / "solutions").to_table().to_pylist()
            if r["label"] == "homotopy"]
    # the verdict rests on homotopy alone (sf ran on point 0 only): 16 certified roots each
    assert len(pts) == 36 and all(p["verdict"] == "verified" for p in pts.values())
    assert all(runs[p]["status"] == "ok" and runs[p]["n_solutions"] == 16 for p in pts)
    assert len(sols) == 36 * 16 and all(s["certified"] for s in sols)
    # paths columns: 16 tracked, 16 finite successes
    assert {(r["paths_tracked"], r["paths_success"], r["paths_failed"]) for r in runs.values()} \
        == {(16, 16, 0)}
    # the first point of each chunk is solved from scratch and names its generator's seed
    for p in (0, 12, 24):
        assert "solved from scratch (first point" in runs[p]["message"]
        assert f"default_rng([3, {p}])" in runs[p]["message"]
    # the single-case path: `solve`'s runner with sylvester's exact elimination, point by point
    cases = []
    for p in sorted(pts):
        out = tmp_path / f"p{p}.toml"
        export_point(str(store), p, str(out))
        cases.append(load_case(out))
    ref = solve_cases(cases, [SolverSpec("sylvester", "sylvester")], seed=1)
    counts = []
    for p, rf in zip(sorted(pts), ref, strict=True):
        run = rf.runs[0]
        assert run.status == "ok" and len(run.solutions) == 16
        assert runs[p]["n_real"] == len(run.real) == pts[p]["n_real"], p
        counts.append(len(run.real))
    assert len(set(counts)) > 1          # the grid crosses an assembly-mode boundary


def test_continuation_on_sampled_geometries(client, tmp_path):
    _, store = _run(client, tmp_path, SAMPLED)
    pts = _by_point(store, "points")
    hom, sf = _by_point(store, "runs", "homotopy"), _by_point(store, "runs", "sf")
    assert len(hom) == 8 and all(p["verdict"] == "verified" for p in pts.values())
    for p in pts:
        assert hom[p]["n_solutions"] == 16 and hom[p]["n_real"] == sf[p]["n_real"], p


def test_a_broken_neighbour_step_is_solved_from_scratch(tmp_path):
    (tmp_path / "c.toml").write_text(textwrap.dedent(GRID))
    camp = load_campaign(tmp_path / "c.toml")
    geo = Geometries.of([p.data for p in chunk_points(camp, 0)[:3]])
    sw = Sweep(geo, np.random.default_rng(5))
    first = sw.step(0)
    assert first.how in ("scratch", "complete") and len(first.w) == 16
    sw.x = sw.x.copy()
    sw.x[3] = sw.x[7]                    # two paths start on one root: they must meet
    r = sw.step(1)
    assert r.how == "scratch" and len(r.w) == 16
    assert "neighbour continuation from point 0" in r.message and "coincide" in r.message
    clean = Sweep(geo, np.random.default_rng(6))
    clean.step(0)
    ref = clean.step(1)
    assert ref.how == "neighbour" and ref.message is None
    d = np.abs(r.w[:, None] - ref.w[None]).max(-1)
    assert d.min(1).max() < 1e-9 * geo.scale[1]        # the same 16 roots
    sw.x = sw.x[:15]                     # fewer than 16 to carry: straight from scratch
    r2 = sw.step(2)
    assert r2.how == "scratch" and "left only 15 roots" in r2.message


def test_mode_and_shipped_generic_instance():
    assert mode_of("homotopy", {"campaign": "isolated"}, False) == "isolated"
    assert mode_of("homotopy", {"start": "total-degree"}, False) == "isolated"
    assert mode_of("homotopy", {"step_target": 1e-6}, False) == "isolated"
    assert mode_of("homotopy", {}, True) == "in_process"
    m, x = solve_generic()              # tracked now, 16 linear-product paths
    shipped = _shipped(_generic_coefficients(np.random.default_rng(20261212)))
    assert shipped is not None
    assert np.abs(shipped[:, None] - x[None]).max(-1).min(1).max() < 1e-12
    assert _shipped(m + 1e-3) is None    # solutions of another instance are refused


def test_points_at_infinity_go_to_the_complete_tracker():
    """qhalfpi: 6 of the 16 half-angle roots at t = ±i. The generic start is not clean there,
    so the complete tracker solves it; the next point has only 10 roots to carry, so it is
    solved from scratch as well; both find the case's 10 certified finite solutions."""
    case = load_case(str(Path(__file__).parent.parent / "cases/stress/qhalfpi.toml"))
    first, second = Sweep(Geometries.of([case.data, case.data]), np.random.default_rng(2)).run()
    for r in (first, second):
        assert r.how == "complete" and "complete tracker used" in r.message
        assert len(r.w) == case.expected["solutions"] == 10
        assert r.paths == {"tracked": 16, "success": 10, "at_infinity": 6, "singular": 0,
                           "failed": 0}
    assert "ended at infinity" in first.message
    assert "point 0 left only 10 roots to carry" in second.message
