"""Campaigns on the other mechanism kinds: a 3-RPS d grid and a 3-PRS h grid through a real
Dask LocalCluster (batched sylvester, homotopy's neighbour continuation, phcpy isolated),
their real counts against the single-case path (sylvester's exact elimination on each exported
point), the kinds' field rules (a wrong-kind field is a one-line error, exit 2), points and
circles against the case loader, and the export round trip."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pyarrow.dataset as ds
import pytest

from helpers import cli
from rrs3bench.campaign.execute import run_campaign, start_client
from rrs3bench.campaign.export import export_point
from rrs3bench.campaign.fields import explicit_columns
from rrs3bench.campaign.points import build_point, chunk_points, n_chunks
from rrs3bench.campaign.spec import load_campaign
from rrs3bench.check.store_diff import diff_stores
from rrs3bench.errors import InputError
from rrs3bench.model.batched import point_arrays
from rrs3bench.model.case import case_from_data, load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases
from rrs3bench.store.parquet import Store

RPS = """
name = "rps-grid"
case = "3rps-16-real"
solvers = ["sf=sylvester", "homotopy", "phcpy"]
options = ["sf.method=float"]
chunk = 3
[grid]
d1 = [1.5, 2.0, 3]
d2 = [1.5, 2.0, 3]
[subset]
phcpy = {first = 1}
"""

PRS = """
name = "prs-grid"
case = "3prs-16-real"
solvers = ["sf=sylvester", "homotopy"]
options = ["sf.method=float"]
chunk = 3
[grid]
h1 = [0.6, 1.3, 3]
h2 = [0.6, 1.3, 3]
"""


def _campaign(tmp_path: Path, text: str, name: str = "c.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return load_campaign(p)


@pytest.fixture(scope="module")
def stores(tmp_path_factory):
    """Both grids run through one LocalCluster (one worker: the machine is shared)."""
    tmp = tmp_path_factory.mktemp("kinds")
    client, cluster = start_client(None, 1)
    out = {}
    try:
        for kind, text in (("3-RPS", RPS), ("3-PRS", PRS)):
            camp = _campaign(tmp, text, f"{kind}.toml")
            st = Store(tmp / kind)
            st.open_for(camp, {})
            run_campaign(camp, st, client, progress=False, cluster=cluster)
            out[kind] = (camp, tmp / kind)
    finally:
        client.close()
        cluster.close()
    return out


@pytest.mark.parametrize("kind", ["3-RPS", "3-PRS"])
def test_real_counts_match_the_single_case_path(stores, kind):
    camp, store = stores[kind]
    pts = ds.dataset(store / "points").to_table().sort_by("point").to_pylist()
    assert len(pts) == 9 and all(p["verdict"] == "verified" for p in pts)
    cases = []
    for p in pts:
        out = store.parent / f"{kind}-p{p['point']}.toml"
        export_point(str(store), p["point"], str(out))
        cases.append(load_case(out))
    assert all(c.kind == kind for c in cases)
    ref = solve_cases(cases, [SolverSpec("sylvester", "sylvester")], seed=1)
    runs = ds.dataset(store / "runs").to_table().to_pylist()
    by = {(r["point"], r["label"]): r for r in runs}
    assert all(r["status"] == "ok" for r in runs)
    for p, rf in zip(pts, ref, strict=True):
        run = rf.runs[0]
        assert run.status == "ok" and len(run.solutions) == 16
        assert p["n_real"] == len(run.real), p
        for label in ("sf", "homotopy"):
            assert by[(p["point"], label)]["n_real"] == len(run.real), (p["point"], label)
            assert by[(p["point"], label)]["n_solutions"] == 16
    assert len({p["n_real"] for p in pts}) > 1      # the grid crosses an assembly-mode boundary
    if kind == "3-RPS":                              # phcpy, isolated, on point 0 only
        phc = [r for r in runs if r["label"] == "phcpy"]
        assert [r["point"] for r in phc] == [0]
        assert phc[0]["n_real"] == len(ref[0].runs[0].real)


def test_points_table_carries_the_kinds_explicit_columns(stores):
    for kind, (camp, store) in stores.items():
        t = ds.dataset(store / "points").to_table()
        assert set(explicit_columns(kind)) <= set(t.column_names)
        assert not {"lower_links_1", "upper_links_1", "q1_rad"} & set(t.column_names)
        base = load_case(camp.case_file).mechanism
        x = "d" if kind == "3-RPS" else "h"
        for r in t.to_pylist():
            assert r[f"{x}3"] == base.inputs[2]       # not in the grid: the base case's value
            a = [[r[f"base_points_{i}_{c}"] for c in "xyz"] for i in (1, 2, 3)]
            assert a == base.base_points.tolist()
            if kind == "3-PRS":
                assert [r[f"links_{i}"] for i in (1, 2, 3)] == base.links["links"].tolist()
                rails = [[r[f"rail_directions_{i}_{c}"] for c in "xyz"] for i in (1, 2, 3)]
                assert rails == base.links["rail_directions"].tolist()


def test_export_round_trip_of_a_prs_point(stores):
    camp, store = stores["3-PRS"]
    out = store.parent / "prs-p5.toml"
    r = cli("campaign", "export", str(store), "5", "-o", str(out))
    assert r.returncode == 0, r.stderr
    case = load_case(out)
    point = build_point(camp, 5)
    assert case.kind == "3-PRS"
    assert case.data["inputs"] == point.data["inputs"]
    assert case.data["geometry"] == point.data["geometry"]
    rep = cli("report", str(out), "--solver", "sylvester", "-o", str(store.parent / "p5.md"))
    assert rep.returncode == 0, rep.stderr


def test_diff_refuses_stores_of_two_kinds(stores):
    with pytest.raises(InputError) as exc:
        diff_stores(str(stores["3-RPS"][1]), str(stores["3-PRS"][1]), 1e-6)
    assert exc.value.field == "kind"


@pytest.mark.parametrize("case, grid, field, hint", [
    ("3rps-16-real", "q1_deg = [0, 90, 3]", "grid.q1_deg", "d1..d3"),
    ("3prs-16-real", "upper_link = [0.4, 0.5, 3]", "grid.upper_link", "h1..h3"),
    ("3rps-16-real", "h1 = [0.4, 0.5, 3]", "grid.h1", "d1..d3"),
    ("default", "d2 = [1, 2, 3]", "grid.d2", "q1_deg..q3_deg"),
])
def test_a_field_of_another_kind_is_a_one_line_error(tmp_path, case, grid, field, hint):
    p = tmp_path / "bad.toml"
    p.write_text(f'name = "bad"\ncase = "{case}"\nsolvers = ["sylvester"]\n[grid]\n{grid}\n')
    r = cli("campaign", "run", str(p), "--store", str(tmp_path / "s"), "--no-progress")
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0
    assert f"{p}: {field}:" in r.stderr and hint in r.stderr
    assert not (tmp_path / "s").exists()


@pytest.mark.parametrize("text", [
    # 3-PRS: links entry, rail component, link scalar, h input, sampled links and rail
    'case = "3prs-16-real"\n[sample]\ncount = 3\nseed = 4\nlinks = {relative = 0.05}\n'
    "rail_direction = {relative = 0.1}\n[grid]\nrail_directions_1_y = {values = [0, 0.1]}\n"
    "h3 = [0.9, 1.1, 2]\n",
    'case = "3prs-tilted"\n[grid]\nlinks_2 = {values = [1.2, 1.3]}\nh1 = [-0.2, 0.8, 3]\n',
    'case = "3prs-16-real"\n[grid]\nlink = {values = [1.3, 1.5]}\nh2 = [0.8, 1.2, 2]\n',
    # 3-RPS: platform scalar, axis component, d input with non-positive values (invalid)
    'case = "3rps-16-real"\n[grid]\nplatform_side = {values = [0.5, 0.56]}\n'
    "joint_axes_2_z = {values = [0, 0.05]}\nd1 = {values = [-0.1, 0, 1.7]}\n",
])
def test_kind_points_match_build_point_and_the_case_loaders_circles(tmp_path, text):
    """chunk_points (one validation per geometry) makes what build_point (the whole case per
    point) makes; the vectorised circles of PointArrays are the Mechanism's own."""
    camp = _campaign(tmp_path, 'name = "k"\nsolvers = ["sylvester"]\nchunk = 4\n' + text)
    n_invalid = 0
    for c in range(n_chunks(camp)):
        pts = chunk_points(camp, c)
        for fast in pts:
            slow = build_point(camp, fast.index)
            assert (fast.values, fast.data, fast.status, fast.reason) == (
                slow.values, slow.data, slow.status, slow.reason)
            assert fast.explicit == slow.explicit
            n_invalid += fast.status == "invalid"
        valid = [p.data for p in pts if p.status == "valid"]
        if not valid:
            continue
        b, r = point_arrays(valid).circles()
        for k, d in enumerate(valid):
            # the loader normalises the (already unit) axes and rails once more: last bits
            circ = case_from_data(d, "x").mechanism.circles()
            np.testing.assert_allclose(b[k], circ.centres, rtol=0, atol=1e-15)
            np.testing.assert_allclose(r[k], circ.radii, rtol=0, atol=1e-15)
    if "d1" in text:
        assert n_invalid == 8          # d1 = -0.1 and 0 at each of the 4 geometries
    else:
        assert n_invalid == 0
