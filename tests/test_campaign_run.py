"""Campaign runs on real Dask clusters: a LocalCluster and a `dask scheduler` + `dask worker`
started here (same store either way), resume after SIGKILL, a solver that hangs and one that
takes its Dask worker down, real counts against `solve`, and `campaign diff`."""

from __future__ import annotations

import os
import re
import signal
import socket
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pyarrow.dataset as ds
import pytest

from helpers import ROOT, cli
from rrs3bench.campaign.execute import run_campaign, start_client
from rrs3bench.campaign.export import export_point
from rrs3bench.campaign.spec import load_campaign
from rrs3bench.model.case import load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases
from rrs3bench.store.parquet import Store

GRID = """
name = "small"
case = "default"
solvers = ["sf=sylvester", "s2=sylvester"]
options = ["sf.method=float", "s2.method=float", "s2.order=t2"]
seeds = [1, 2]
chunk = 4
[grid]
q1_deg = [20, 80, 3]
q2_deg = [40, 100, 3]
[subset]
s2 = {every = 4}
"""


@pytest.fixture(scope="module")
def client():
    c, cluster = start_client(None, 2)
    c.rrs3bench_cluster = cluster
    yield c
    c.close()
    cluster.close()


def _campaign(tmp_path: Path, text: str, name: str = "c.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return load_campaign(p)


def _run(client, camp, store: Path):
    st = Store(store)
    st.open_for(camp, {})
    run_campaign(camp, st, client, progress=False, cluster=client.rrs3bench_cluster)
    return st


def _table(store: Path, kind: str, cols: list[str]) -> list[tuple]:
    t = ds.dataset(store / kind).to_table(columns=cols)
    rows = [tuple(r[c] for c in cols) for r in t.to_pylist()]
    return sorted(rows, key=lambda r: tuple((x is None, x) for x in r))


RUN_COLS = ["point", "q1_deg", "q2_deg", "label", "seed", "status", "n_solutions", "n_real"]
SOL_COLS = ["point", "label", "seed", "index"] + [f"w{i}_{p}" for i in range(1, 10)
                                                  for p in ("re", "im")] + ["certified"]


@pytest.fixture(scope="module")
def local_store(client, tmp_path_factory):
    tmp = tmp_path_factory.mktemp("local")
    camp = _campaign(tmp, GRID)
    _run(client, camp, tmp / "store")
    return tmp / "store"


def test_real_counts_match_solve_point_by_point(local_store):
    pts = ds.dataset(local_store / "points").to_table().sort_by("point").to_pylist()
    assert len(pts) == 9 and all(p["verdict"] == "verified" for p in pts)
    cases = []
    for p in pts:
        out = local_store.parent / f"p{p['point']}.toml"
        if p["point"] == 0:
            r = cli("campaign", "export", str(local_store), "0", "-o", str(out))
            assert r.returncode == 0, r.stderr
        else:
            export_point(str(local_store), p["point"], str(out))
        cases.append(load_case(out))
    # the single-case path: exact elimination, one worker for the batch
    ref = solve_cases(cases, [SolverSpec("sylvester", "sylvester")], seed=1)
    runs = {(r[0], r[3], r[4]): r for r in _table(local_store, "runs", RUN_COLS)}
    for p, rf in zip(pts, ref, strict=True):
        run = rf.runs[0]
        assert run.status == "ok"
        assert p["n_real"] == len(run.real), p
        for seed in (1, 2):
            assert runs[(p["point"], "sf", seed)][7] == len(run.real)
    assert len({p["n_real"] for p in pts}) > 1      # the grid crosses an assembly-mode boundary
    s2 = [r for r in runs.values() if r[3] == "s2"]
    assert sorted({r[0] for r in s2}) == [0, 4, 8]   # [subset] every 4


@pytest.mark.slow
def test_remote_scheduler_gives_the_same_store(local_store, tmp_path):
    port = _free_port()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), os.environ.get(
        "PYTHONPATH", "")]))
    dask = [sys.executable, "-m", "distributed.cli.dask_scheduler"]
    sched = subprocess.Popen(dask + ["--host", "127.0.0.1", "--port", str(port),
                                     "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
    worker = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker",
                               f"tcp://127.0.0.1:{port}", "--nworkers", "2", "--nthreads", "1",
                               "--no-dashboard"], env=env, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        (tmp_path / "c.toml").write_text(textwrap.dedent(GRID))
        _wait_port(port)
        r = cli("campaign", "run", str(tmp_path / "c.toml"), "--store", str(tmp_path / "s"),
                "--scheduler", f"tcp://127.0.0.1:{port}", "--no-progress", timeout=300)
        assert r.returncode == 0, r.stderr
    finally:
        for proc in (worker, sched):
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(30)
    for kind, cols in (("runs", RUN_COLS), ("solutions", SOL_COLS),
                       ("points", ["point", "verdict", "n_real", "n_certified"])):
        assert _table(tmp_path / "s", kind, cols) == _table(local_store, kind, cols), kind


@pytest.mark.slow
def test_resume_after_sigkill_loses_nothing_and_repeats_nothing(tmp_path):
    text = GRID.replace("[subset]\ns2 = {every = 4}\n", "").replace(
        "chunk = 4", "chunk = 1").replace("[20, 80, 3]", "[20, 80, 4]")
    (tmp_path / "c.toml").write_text(textwrap.dedent(text))
    args = [sys.executable, "-m", "rrs3bench", "campaign", "run", str(tmp_path / "c.toml"),
            "--store", str(tmp_path / "s"), "--workers", "1", "--no-progress"]
    proc = subprocess.Popen(args, cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL, start_new_session=True)
    runs = tmp_path / "s" / "runs"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and len(list(runs.glob("*.parquet"))) < 4:
        time.sleep(0.02)
    os.killpg(proc.pid, signal.SIGKILL)        # the campaign and its LocalCluster, half-way
    proc.wait(30)
    before = _table(tmp_path / "s", "runs", ["point", "label", "seed"])
    assert 0 < len(before) < 12 * 2 * 2
    r = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    after = _table(tmp_path / "s", "runs", ["point", "label", "seed"])
    assert len(after) == len(set(after)) == 12 * 2 * 2
    assert set(before) <= set(after)
    sols = _table(tmp_path / "s", "solutions", ["point", "label", "seed", "index"])
    assert len(sols) == len(set(sols))
    pts = _table(tmp_path / "s", "points", ["point", "verdict"])
    assert [p[0] for p in pts] == list(range(12))
    assert all(v == "verified" for _, v in pts)


@pytest.mark.slow
def test_diff_flags_fewer_starts_as_lost(client, tmp_path):
    base = """
    name = "nh"
    case = "default"
    solvers = ["nh=newton-homotopy"]
    options = ["nh.starts=STARTS"]
    in_process = ["nh"]
    [grid]
    q1_deg = [60, 61, 2]
    """
    a = _campaign(tmp_path, base.replace("STARTS", "300"), "a.toml")
    b = _campaign(tmp_path, base.replace("STARTS", "4"), "b.toml")
    _run(client, a, tmp_path / "a")
    _run(client, b, tmp_path / "b")
    r = cli("campaign", "diff", str(tmp_path / "a"), str(tmp_path / "b"))
    assert r.returncode == 1, r.stdout + r.stderr
    lost = int(r.stdout.split(" solutions lost")[0].rsplit(" ", 1)[1])
    assert lost > 0
    assert cli("campaign", "diff", str(tmp_path / "a"), str(tmp_path / "a")).returncode == 0
    c = _campaign(tmp_path, base.replace("STARTS", "4").replace("[60, 61, 2]", "[10, 11, 2]"),
                  "c.toml")
    _run(client, c, tmp_path / "c")
    r = cli("campaign", "diff", str(tmp_path / "a"), str(tmp_path / "c"))
    assert r.returncode == 2 and "no point in common" in r.stderr


def test_hang_and_killed_worker_stay_inside_their_fkps(client, tmp_path):
    """A hanging solve becomes a timeout run of its FKP, and an FKP that takes its Dask worker
    down becomes an error run of that FKP alone; every other FKP is solved and verified. The
    two run as two campaigns: a task that shares a Dask worker with the one that aborts it
    dies with it, and on a loaded machine the hang's retry can share one again."""
    base = """
    name = "bad"
    case = "default"
    solvers = ["sf=sylvester", "BAD"]
    options = ["sf.method=float"]
    IN_PROCESS
    timeout = 5
    chunk = 3
    [grid]
    q1_deg = [0, 90, 6]
    [subset]
    SUBSET
    """
    # one hang (each costs the whole timeout), two aborts (split down to the culprit)
    subsets = {"test-hang": "test-hang = {first = 1}", "test-abort": "test-abort = {first = 2}"}
    for bad in ("test-hang", "test-abort"):
        text = base.replace("BAD", bad).replace("SUBSET", subsets[bad]).replace(
            "IN_PROCESS", 'in_process = ["test-abort"]' if bad == "test-abort" else "")
        camp = _campaign(tmp_path, text, f"{bad}.toml")
        _run(client, camp, tmp_path / bad)
        rows = _table(tmp_path / bad, "runs", ["point", "label", "status", "message"])
        by = {(r[0], r[1]): r for r in rows}
        assert all(by[(p, "sf")][2] == "ok" for p in range(6))
        if bad == "test-hang":
            assert by[(0, bad)][2] == "timeout", rows
            assert (1, bad) not in by
        else:
            for p in (0, 1):       # KilledWorker, split down to the culprit FKP
                assert by[(p, bad)][2] == "error"
                assert "Dask worker down" in by[(p, bad)][3]
            assert (2, bad) not in by
        pts = _table(tmp_path / bad, "points", ["point", "verdict"])
        assert len(pts) == 6 and all(v == "verified" for _, v in pts)


@pytest.mark.slow
def test_timeouts_inside_a_dask_worker(client, tmp_path):
    """in_process: a hanging solve becomes a timeout run and the next FKP runs; batched and
    continuation: a batch (a sweep) over timeout × FKPs is solved FKP by FKP, and an FKP over
    its timeout is a timeout run (1 µs: no solve fits). The 5 s limit is a margin, not a speed
    test: sylvester's float FKPs, which must be ok, take milliseconds each."""
    camp = _campaign(tmp_path, """
    name = "slow"
    case = "default"
    solvers = ["sf=sylvester", "test-hang", "test-raise"]
    options = ["sf.method=float"]
    in_process = ["test-hang", "test-raise"]
    timeout = 5
    chunk = 3
    [grid]
    q1_deg = [0, 90, 3]
    [subset]
    test-hang = {first = 2}
    test-raise = {first = 1}
    """)
    _run(client, camp, tmp_path / "s")
    by = {(r[0], r[1]): r for r in _table(tmp_path / "s", "runs",
                                          ["point", "label", "status", "message"])}
    assert [by[(p, "sf")][2] for p in range(3)] == ["ok"] * 3
    assert [by[(p, "test-hang")][2] for p in (0, 1)] == ["timeout", "timeout"]
    assert "timed out after 5 s" in by[(0, "test-hang")][3]
    assert by[(0, "test-raise")][2] == "error" and "asked to fail" in by[(0, "test-raise")][3]
    fast = _campaign(tmp_path, """
    name = "tight"
    case = "default"
    solvers = ["sf=sylvester", "homotopy"]
    options = ["sf.method=float"]
    timeout = 1e-6
    chunk = 4
    [grid]
    q1_deg = [0, 90, 4]
    """, "t.toml")
    _run(client, fast, tmp_path / "t")
    rows = _table(tmp_path / "t", "runs", ["point", "label", "status", "message"])
    assert [r[2] for r in rows] == ["timeout"] * 8
    assert all("the batch of 4 took more than" in r[3] for r in rows if r[1] == "sf")
    assert all("the chunk of 4 took more than" in r[3] for r in rows if r[1] == "homotopy")
    pts = _table(tmp_path / "t", "points", ["point", "verdict", "verdict_reason"])
    assert [p[1:] for p in pts] == [("unverified", "no certified solution")] * 4


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _wait_port(port: int, timeout: float = 60) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        with socket.socket() as s:
            if s.connect_ex(("127.0.0.1", port)) == 0:
                return
        time.sleep(0.1)
    raise TimeoutError(f"no scheduler on port {port}")




def test_without_a_terminal_a_campaign_says_each_chunk(tmp_path):
    """stderr a pipe (a log, CI): one line per finished chunk, then the summary."""
    (tmp_path / "c.toml").write_text(textwrap.dedent('''\
        name = "lines"
        case = "default"
        solvers = ["sylvester"]
        options = ["sylvester.method=float"]
        chunk = 2
        [grid]
        q1_deg = [10, 30, 2]
        q2_deg = [10, 30, 2]
        '''))
    r = subprocess.run([sys.executable, "-m", "rrs3bench", "campaign", "run",
                        str(tmp_path / "c.toml"), "--store", str(tmp_path / "s"),
                        "--workers", "1"], cwd=ROOT, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr
    lines = [ln for ln in r.stderr.splitlines() if ": chunk " in ln]
    pattern = re.compile(r"campaign lines: chunk ([12])/2 done \(2 points\); runs made: ok (\d)$")
    got = [pattern.match(ln) for ln in lines]
    assert len(lines) == 2 and all(got), r.stderr
    assert {m.group(1) for m in got} == {"1", "2"}
    assert [m.group(2) for m in got] == ["2", "4"]       # runs made so far, chunk by chunk
    assert "runs in the store: ok 4" in r.stderr
