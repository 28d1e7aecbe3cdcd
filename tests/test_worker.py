"""Workers: the one-time warm-up is not a solve's time, a worker that cannot start becomes failed
runs, and Ctrl-C ends a command without waiting for its solves, leaving no worker and no
half-written file (and the reports of the cases already done). No test here asserts a speed:
the time limits are margins that hold on a machine four times slower than this one."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from helpers import ROOT
from rrs3bench.model.case import load_case
from rrs3bench.solve import zygote as zygote_module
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


def test_warm_up_time_is_counted_in_setup_and_never_in_time_s(monkeypatch):
    """The worker's own loop (worker.main, in a thread here) on the real homotopy, with a clock
    that moves only when the solver says so: warm-up 1000 s, each solve 1 s. The warm-up runs
    once, before the first job, and lands in that job's setup_s; every time_s is the solve's."""
    import socket
    import threading
    import types
    from dataclasses import asdict
    from multiprocessing.connection import Connection

    from rrs3bench.solve import registry, worker
    from solvers.homotopy import HomotopySolver

    clock = [0.0]
    calls: list[str] = []

    class Clocked(HomotopySolver):
        def warm_up(self) -> None:
            super().warm_up()
            calls.append("warm_up")
            clock[0] += 1000.0

        def solve(self, system, case, options, seed):
            out = super().solve(system, case, options, seed)
            calls.append("solve")
            clock[0] += 1.0
            return out

    monkeypatch.setattr(worker, "time", types.SimpleNamespace(perf_counter=lambda: clock[0]))
    monkeypatch.setattr(registry, "get", lambda name: registry.Entry(name, Clocked, None))
    mine, theirs = socket.socketpair()
    thread = threading.Thread(target=worker.main, args=("clocked", theirs.detach()), daemon=True)
    thread.start()
    conn = Connection(mine.detach())
    try:
        assert conn.poll(120) and conn.recv()[0] == "ready"
        case = load_case("default")
        runs = []
        for label in ("a", "b", "c"):
            conn.send(asdict(Job.of(case, label, {}, 1)))
            assert conn.poll(300), "the worker's loop gave no answer"
            kind, payload = conn.recv()
            assert kind == "done"
            runs.append(payload)
        conn.send(None)
        thread.join(60)
    finally:
        conn.close()
    assert calls == ["warm_up", "solve", "solve", "solve"]
    assert all(r["status"] == "ok" and len(r["solutions"]) == 16 for r in runs), runs[0]
    assert [r["time_s"] for r in runs] == [1.0, 1.0, 1.0]
    assert runs[0]["info"]["warm_up_s"] == 1000.0 and runs[0]["info"]["setup_s"] == 1000.0
    assert all("warm_up_s" not in r["info"] and r["info"]["setup_s"] == 0.0 for r in runs[1:])


def test_a_worker_that_cannot_start_gives_failed_runs(monkeypatch):
    """Without the zygote, a worker is a subprocess: here one whose interpreter exits at once."""
    monkeypatch.setattr(zygote_module, "zygote", lambda: None)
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


def _workers(pid: int) -> list[int]:
    """The solve workers of command pid: its children, those of its zygote in their place."""
    out = []
    for c in _children(pid):
        try:
            cmd = Path(f"/proc/{c}/cmdline").read_bytes()
        except OSError:
            continue
        out += _children(c) if b"rrs3bench.solve.zygote" in cmd else [c]
    return out


def test_workers_fork_from_the_zygote_and_start_as_subprocesses_without_it():
    """A worker is a child of this process's zygote; with the zygote gone, workers are
    subprocesses again and still solve."""
    z = zygote_module.zygote()
    assert z is not None
    case = load_case("default")
    seen: list[list[int]] = []
    runs = run_batch("sylvester", [Job.of(case, "a")],
                     on_start=lambda k: seen.append(_children(z.proc.pid)))
    assert runs[0].status == "ok" and len(runs[0].solutions) == 16
    assert len(seen[0]) == 1
    z.close()
    try:
        assert zygote_module.zygote() is None
        mine: list[list[int]] = []
        runs = run_batch("sylvester", [Job.of(case, "b")],
                         on_start=lambda k: mine.append(_children(os.getpid())))
        assert runs[0].status == "ok" and len(runs[0].solutions) == 16
        assert mine[0]                 # the worker, a child of this process
    finally:
        zygote_module._ZYGOTE = None   # the next test starts a new one


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _default_sigint() -> None:
    # An ignored SIGINT is inherited through exec, and Python then installs no handler for
    # it: a command started from a test process that ignores it (an earlier test's library
    # may leave it so) would never see the Ctrl-C these tests send. A terminal's command has
    # the default disposition; so does this one.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(args: list[str], cwd: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "rrs3bench", *args], cwd=cwd, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            preexec_fn=_default_sigint)


#: how long an interrupted command may take to exit: far below the hanging solve's timeout
#: (300 s by default), so a command that waited for its solve would fail; Ctrl-C takes well
#: under a second here
EXIT_LIMIT = 60.0


def _interrupt(proc: subprocess.Popen, ready, limit: float = 120) -> list[int]:
    """Wait until a worker is running and ready(workers) holds for the workers seen, send SIGINT
    and wait for the command's exit (at most EXIT_LIMIT seconds); the workers it had."""
    t_end = time.monotonic() + limit
    workers: list[int] = []
    while time.monotonic() < t_end:
        workers = _workers(proc.pid)
        if workers and ready(workers):
            break
        time.sleep(0.1)
    else:
        proc.kill()
        pytest.fail("the command never got to the point of the test")
    time.sleep(0.5)
    proc.send_signal(signal.SIGINT)
    try:
        proc.wait(EXIT_LIMIT)
    except subprocess.TimeoutExpired:
        proc.kill()
        pytest.fail(f"Ctrl-C did not end the command within {EXIT_LIMIT:g} s")
    return workers


def test_ctrl_c_exits_fast_and_leaves_nothing(tmp_path):
    proc = _start(["solve", "t3", "--solver", "test-hang", "--json", "out.json", "--csv",
                   "out.csv"], tmp_path)
    workers = _interrupt(proc, lambda w: True)     # test-hang: a solve that never ends
    err = proc.stderr.read()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert not any(_alive(w) for w in workers)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.slow
def test_report_writes_each_case_when_done_and_ctrl_c_keeps_them(tmp_path):
    """Ctrl-C while t2's hanging solve runs (its 8 s limit: room for a loaded machine to see
    default.md and send the signal) keeps default's report whole and writes nothing of t2."""
    proc = _start(["report", "default", "t2", "--solver", "sylvester", "--solver",
                   "test-hang", "--timeout", "8", "-o", "out"], tmp_path)
    out = tmp_path / "out"
    _interrupt(proc, lambda w: (out / "default.md").exists(), limit=300)
    err = proc.stderr.read()
    assert proc.returncode == 130, err      # interrupted during t2, not finished
    assert "report: [1/4] default: sylvester: 16 solutions (6 real)" in err
    assert "default: test-hang: timeout" in err
    assert sorted(p.name for p in out.iterdir()) == [
        "default-poses.png", "default-w9.png", "default.json", "default.md"]


def test_ctrl_c_stops_every_solver_running_side_by_side(tmp_path):
    """Two hanging solves at once (one worker each): Ctrl-C kills both and exits 130."""
    proc = _start(["solve", "t3", "--solver", "a=test-hang", "--solver", "b=test-hang",
                   "--json", "out.json"], tmp_path)
    workers = _interrupt(proc, lambda w: len(w) >= 2)
    err = proc.stderr.read()
    assert proc.returncode == 130, err
    assert "interrupted" in err and "Traceback" not in err
    assert len(workers) >= 2 and not any(_alive(w) for w in workers)
    assert list(tmp_path.iterdir()) == []


def test_a_killed_command_leaves_no_worker(tmp_path):
    """SIGKILL (no Ctrl-C handler, no atexit) in the middle of a hanging solve: the zygote sees
    the command's end and kills the worker (within seconds; the solve would last 300 s)."""
    proc = _start(["solve", "t3", "--solver", "test-hang"], tmp_path)
    t_end = time.monotonic() + 120
    workers: list[int] = []
    while time.monotonic() < t_end and not workers:
        workers = _workers(proc.pid)
        time.sleep(0.1)
    assert workers, "the command never started its worker"
    time.sleep(0.5)
    proc.kill()
    proc.wait(EXIT_LIMIT)
    t_end = time.monotonic() + EXIT_LIMIT
    while time.monotonic() < t_end and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers)


def test_solvers_side_by_side_give_the_runs_of_one_after_the_other():
    """The same seeded runs whether the solvers of a case run at once or in turn."""
    case = load_case("default")
    specs = [SolverSpec("sylvester", "sylvester"), SolverSpec("homotopy", "homotopy")]
    both = solve_cases([case], specs, jobs=2)[0]
    turn = solve_cases([case], specs, jobs=1)[0]
    assert [r.label for r in both.runs] == ["sylvester", "homotopy"]
    for a, b in zip(both.runs, turn.runs, strict=True):
        assert a.status == b.status == "ok" and len(a.solutions) == len(b.solutions) == 16
        wa = sorted((tuple(np.round(s.w, 9)) for s in a.solutions), key=str)
        wb = sorted((tuple(np.round(s.w, 9)) for s in b.solutions), key=str)
        assert wa == wb


def test_without_a_terminal_each_run_says_when_it_starts_and_ends(tmp_path):
    r = subprocess.run([sys.executable, "-m", "rrs3bench", "report", "default", "--solver",
                        "sylvester", "--solver", "homotopy", "-o", "out"], cwd=tmp_path,
                       env=dict(os.environ, PYTHONPATH=str(ROOT)), capture_output=True,
                       text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    lines = r.stderr.splitlines()
    for label in ("sylvester", "homotopy"):
        start = lines.index(f"report: default: {label}: started")
        end = next(k for k, ln in enumerate(lines)
                   if re.match(rf"report: \[\d/2\] default: {label}: 16 solutions \(6 real\)", ln))
        assert start < end
