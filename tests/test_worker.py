"""Workers: the one-time warm-up is not a solve's time, a worker that cannot start becomes failed
runs, and Ctrl-C ends a command within 2 s leaving no worker and no half-written file (and the
reports of the cases already done)."""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from helpers import ROOT
from rrs3bench.model.case import load_case
from rrs3bench.solve.isolate import Job, run_batch
from rrs3bench.solve.runner import SolverSpec, solve_cases


def test_warm_up_goes_to_setup_not_to_the_first_solve():
    case = load_case("default")
    res = solve_cases([case, case, case], [SolverSpec("homotopy", "homotopy")], seed=1)
    runs = [r.runs[0] for r in res]
    assert all(r.status == "ok" and len(r.solutions) == 16 for r in runs)
    first, later = runs[0], runs[1:]
    assert first.info["warm_up_s"] > 0 and first.info["setup_s"] >= first.info["warm_up_s"]
    assert all("warm_up_s" not in r.info for r in later)
    # the same case three times: the first solve is no slower than the others, give or take
    assert first.time_s <= 3 * max(r.time_s for r in later) + 0.2, [r.time_s for r in runs]


def test_a_worker_that_cannot_start_gives_failed_runs(monkeypatch):
    monkeypatch.setattr(sys, "executable", shutil.which("false"))
    case = load_case("default")
    runs = run_batch("sylvester", [Job.of(case, "a"), Job.of(case, "b")])
    assert [r.status for r in runs] == ["error", "error"]
    assert all("worker failed to start" in r.message and "status 1" in r.message for r in runs)


def _children(pid: int) -> list[int]:
    """Processes whose parent is pid (from /proc)."""
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "rrs3bench", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def _interrupt(proc: subprocess.Popen, ready, limit: float = 120) -> tuple[float, list[int]]:
    """Wait until ready() and a worker is running, send SIGINT; (seconds to exit, workers)."""
    t_end = time.monotonic() + limit
    workers: list[int] = []
    while time.monotonic() < t_end:
        workers = _children(proc.pid)
        if workers and ready():
            break
        time.sleep(0.1)
    else:
        proc.kill()
        pytest.fail("the command never got to the point of the test")
    time.sleep(0.5)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    proc.wait(10)
    return time.monotonic() - t0, workers


def test_ctrl_c_exits_fast_and_leaves_nothing(tmp_path):
    proc = _start(["solve", "t3", "--solver", "test-hang", "--json", "out.json", "--csv",
                   "out.csv"], tmp_path)
    took, workers = _interrupt(proc, lambda: True)
    err = proc.stderr.read()
    assert proc.returncode == 130, err
    assert took < 2.0, took
    assert "interrupted" in err and "Traceback" not in err
    assert not any(_alive(w) for w in workers)
    assert list(tmp_path.iterdir()) == []


def test_report_writes_each_case_when_done_and_ctrl_c_keeps_them(tmp_path):
    proc = _start(["report", "default", "t2", "--solver", "sylvester", "--solver",
                   "test-hang", "--timeout", "2", "-o", "out"], tmp_path)
    out = tmp_path / "out"
    took, _ = _interrupt(proc, lambda: (out / "default.md").exists(), limit=300)
    err = proc.stderr.read()
    assert proc.returncode == 130, err
    assert took < 2.0, took
    assert "report: [1/4] default: sylvester: 16 solutions (6 real)" in err
    assert "default: test-hang: timeout" in err
    assert sorted(p.name for p in out.iterdir()) == [
        "default-poses.png", "default-w9.png", "default.json", "default.md"]
