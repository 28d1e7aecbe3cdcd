"""A solver's own fast campaign path: `Solver.solve_batch`, found through the registry
(docs/solvers.md § A fast campaign path). The toy `test-batch` (solvers/testing.py, registered
for the tests only: RRS3BENCH_TEST_SOLVERS, tests/conftest.py) answers a chunk in one call;
its one candidate per FKP is the mechanism's base points, so the test can follow candidates
from solve_batch into the store. With `batch=false` the same solver runs case by case."""

from __future__ import annotations

import textwrap

import numpy as np
import pyarrow.dataset as ds

from rrs3bench.campaign.execute import run_campaign, start_client
from rrs3bench.campaign.kernel import mode_of, run_chunk
from rrs3bench.campaign.spec import load_campaign
from rrs3bench.model.batched import BatchProblem
from rrs3bench.model.case import load_case
from rrs3bench.solve.registry import entries
from rrs3bench.store.parquet import Store


def _points(n: int) -> list[dict]:
    data = load_case("default").data
    out = []
    for k in range(n):
        d = dict(data, inputs={"q_rad": [0.1 * k, 0.2, 0.3]})
        out.append(d)
    return out


def test_the_registry_finds_the_batch_path():
    cls = entries()["test-batch"].cls
    assert cls.test_only and not cls.default
    assert mode_of("test-batch", {"batch": True}, False) == "batch"
    assert mode_of("test-batch", {"batch": False}, False) == "isolated"
    assert mode_of("test-batch", {"batch": False}, True) == "in_process"
    assert mode_of("phcpy", {}, False) == "isolated"        # no solve_batch: case by case
    assert mode_of("sylvester", {"method": "float"}, False) == "batch"
    assert mode_of("sylvester", {"method": "exact"}, False) == "isolated"


def test_solve_batch_direct():
    pts = _points(3)
    problems = BatchProblem.of(pts, ids=[7, 8, 9])
    runs = entries()["test-batch"].cls().solve_batch(problems, {"batch": True}, 5, 10.0)
    assert [r.status for r in runs] == ["ok"] * 3
    assert runs[0].message == "a batch of 3, seed 5"
    a = np.asarray(pts[0]["geometry"]["base_points"], dtype=float).reshape(9)
    assert np.array_equal(runs[0].w.reshape(9).real, a)
    one = problems.take([1])
    assert one.ids == [8] and len(one) == 1
    assert one.case(0).mechanism.kind == "3-RRS" and one.case(0).name == pts[1]["name"]


def test_run_chunk_uses_solve_batch():
    pts = _points(2)
    task = {"chunk": 0, "label": "tb", "seed": 1, "solver": "test-batch",
            "options": {"batch": True}, "timeout": 30.0, "mode": "batch",
            "points": [(10, pts[0]), (11, pts[1])]}
    out = run_chunk(task)
    assert [r["status"] for r in out["runs"]] == ["ok", "ok"]
    assert all(r["message"] == "a batch of 2, seed 1" for r in out["runs"])
    assert [r["n_solutions"] for r in out["runs"]] == [1, 1]
    sol = out["solutions"]
    assert sol["point"].tolist() == [10, 11] and not sol["certified"].any()


def test_a_campaign_runs_the_solvers_batch(tmp_path):
    """tb through solve_batch (a chunk of 3 in one call), tc the same solver case by case."""
    p = tmp_path / "c.toml"
    p.write_text(textwrap.dedent("""
    name = "toy"
    case = "default"
    solvers = ["tb=test-batch", "tc=test-batch"]
    options = ["tc.batch=false"]
    timeout = 60
    chunk = 3
    [grid]
    q1_deg = [0, 50, 6]
    """))
    camp = load_campaign(p)
    client, cluster = start_client(None, 1)
    try:
        st = Store(tmp_path / "s")
        st.open_for(camp, {})
        run_campaign(camp, st, client, progress=False, cluster=cluster)
    finally:
        client.close()
        cluster.close()
    runs = ds.dataset(tmp_path / "s" / "runs").to_table().to_pylist()
    msg = {(r["point"], r["label"]): r["message"] for r in runs}
    assert all(r["status"] == "ok" for r in runs) and len(runs) == 12
    assert {msg[(k, "tb")] for k in range(6)} == {"a batch of 3, seed 1"}
    assert {msg[(k, "tc")] for k in range(6)} == {"case by case"}
    sols = ds.dataset(tmp_path / "s" / "solutions").to_table().to_pylist()
    assert sorted(s["point"] for s in sols if s["label"] == "tb") == list(range(6))
