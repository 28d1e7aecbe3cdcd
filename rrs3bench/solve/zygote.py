"""The process solve workers fork from: it imports once what every worker needs (numpy, SymPy,
the model, the worker loop) and forks a worker for each request, so that a worker starts with
that ~0.9 s of imports done instead of paying it again (docs/benchmarks.md § First hour).

One per toolkit process, started on the first worker and ended with the process. A forked
worker is what `python -m rrs3bench.solve.worker` would be: its own session (killpg reaches
what it starts), fds 1 and 2 on the parent's files, the parent's environment and folder at the
request, the socket the parent passed. The zygote reaps its children and reports each exit
status, so a worker killed by a signal is named as before; when the command ends, even killed,
the zygote kills the workers left and exits. If the zygote cannot start, workers
are plain subprocesses again (isolate.Worker).

Protocol (a SOCK_SEQPACKET pair, JSON records): the parent sends {"id", "solver", "out",
"err", "env", "cwd"} with the worker's socket as an ancillary fd; the zygote answers
{"id", "pid"} (or {"id", "error"}) and, when a child ends, {"pid", "status"} (a wait status).
"""

from __future__ import annotations

import atexit
import json
import os
import select
import signal
import socket
import subprocess
import sys
import threading
from importlib import import_module
from pathlib import Path
from typing import Any

PRELOAD = ("numpy", "sympy", "rrs3bench.store.result", "rrs3bench.model.case",
           "rrs3bench.model.conditioning", "rrs3bench.model.problem", "rrs3bench.solve.finalize",
           "rrs3bench.solve.registry", "rrs3bench.solve.solver", "rrs3bench.solve.worker")
RECORD = 1 << 20


# ----------------------------------------------------------------------------- the zygote side

def serve(fd: int) -> None:
    """The zygote's loop: fork a worker per request, report every child's exit."""
    for name in PRELOAD:
        import_module(name)
    ctl = socket.socket(fileno=fd)
    ctl.send(json.dumps({"ready": True}).encode())
    children: set[int] = set()
    while True:
        readable, _, _ = select.select([ctl], [], [], 0.02)
        while children:
            try:
                pid, status = os.waitpid(-1, os.WNOHANG)
            except ChildProcessError:
                break
            if pid == 0:
                break
            children.discard(pid)
            ctl.send(json.dumps({"pid": pid, "status": status}).encode())
        if not readable:
            continue
        try:
            data, fds, _, _ = socket.recv_fds(ctl, RECORD, 1)
        except OSError:
            data, fds = b"", []
        if not data:                    # the command is gone (ended, or killed): so are
            for pid in children:        # its workers, even one in the middle of a solve
                try:
                    os.killpg(pid, signal.SIGKILL)
                except OSError:
                    pass
            return
        req = json.loads(data)
        try:
            pid = _fork_worker(req, fds[0], ctl)
        except Exception as exc:        # noqa: BLE001 - the parent falls back to a subprocess
            ctl.send(json.dumps({"id": req["id"], "error": f"{type(exc).__name__}: {exc}"})
                     .encode())
        else:
            children.add(pid)
            ctl.send(json.dumps({"id": req["id"], "pid": pid}).encode())
        finally:
            for f in fds:
                os.close(f)


def _fork_worker(req: dict[str, Any], fd: int, ctl: socket.socket) -> int:
    sys.stdout.flush()
    sys.stderr.flush()
    pid = os.fork()
    if pid:
        return pid
    code = 1
    try:
        ctl.close()
        os.setsid()
        for target, path in ((1, req["out"]), (2, req["err"])):
            f = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
            os.dup2(f, target)
            os.close(f)
        os.environ.clear()
        os.environ.update(req["env"])
        os.chdir(req["cwd"])
        from .worker import main

        main(req["solver"], fd)
        code = 0
    except BaseException:               # noqa: BLE001 - a worker's end is its exit status
        import traceback

        traceback.print_exc()
    finally:
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)


# ----------------------------------------------------------------------------- the parent side

def worker_environ() -> dict[str, str]:
    """This process's environment, with PYTHONPATH first naming the rrs3bench it runs, so that
    a worker imports the same one, wherever that comes from."""
    env = dict(os.environ)
    root = str(Path(__file__).resolve().parents[2])
    env["PYTHONPATH"] = os.pathsep.join(
        [root] + [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p])
    return env


class ForkedProcess:
    """A worker forked by the zygote, with the part of subprocess.Popen that isolate uses."""

    def __init__(self, pid: int, zygote: Zygote) -> None:
        self.pid = pid
        self._zygote = zygote
        self.returncode: int | None = None

    def poll(self) -> int | None:
        if self.returncode is None:
            status = self._zygote.status(self.pid)
            if status is not None:
                self.returncode = os.waitstatus_to_exitcode(status)
        return self.returncode

    def wait(self, timeout: float | None = None) -> int:
        status = self._zygote.status(self.pid, timeout)
        if status is None:
            raise subprocess.TimeoutExpired(f"worker {self.pid}", timeout or 0.0)
        return self.poll()      # type: ignore[return-value]


class Zygote:
    """The parent's end: start the zygote, ask it for workers, collect their exit statuses."""

    def __init__(self) -> None:
        mine, theirs = socket.socketpair(socket.AF_UNIX, socket.SOCK_SEQPACKET)
        self.proc = subprocess.Popen(
            [sys.executable, "-c",
             f"from rrs3bench.solve.zygote import serve; serve({theirs.fileno()})"],
            stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
            pass_fds=(theirs.fileno(),), env=worker_environ(), start_new_session=True)
        theirs.close()
        self.ctl = mine
        self.owner = os.getpid()
        self._lock = threading.Lock()         # one request at a time
        self._cond = threading.Condition()
        self._answers: dict[int, dict[str, Any]] = {}
        self._exits: dict[int, int] = {}
        self._next = 0
        self.alive = True
        self._ready = threading.Event()
        threading.Thread(target=self._read, name="rrs3bench-zygote", daemon=True).start()

    def _read(self) -> None:
        while True:
            try:
                data = self.ctl.recv(RECORD)
            except OSError:
                data = b""
            with self._cond:
                if not data:
                    self.alive = False
                    self._ready.set()
                    self._cond.notify_all()
                    return
                msg = json.loads(data)
                if msg.get("ready"):
                    self._ready.set()
                elif "status" in msg:
                    self._exits[msg["pid"]] = msg["status"]
                else:
                    self._answers[msg["id"]] = msg
                self._cond.notify_all()

    def fork(self, solver_name: str, fd: int, out: str, err: str,
             timeout: float) -> ForkedProcess | None:
        """A worker for `solver_name` on socket fd; None if the zygote cannot give one."""
        if not (self._ready.wait(timeout) and self.alive):
            return None
        with self._lock:
            self._next += 1
            rid = self._next
            req = dict(id=rid, solver=solver_name, out=out, err=err, env=worker_environ(),
                       cwd=os.getcwd())
            try:
                socket.send_fds(self.ctl, [json.dumps(req).encode()], [fd])
            except OSError:
                return None
        with self._cond:
            if not self._cond.wait_for(lambda: rid in self._answers or not self.alive, timeout):
                return None
            answer = self._answers.pop(rid, None)
        if answer is None or "pid" not in answer:
            return None
        return ForkedProcess(answer["pid"], self)

    def status(self, pid: int, timeout: float | None = 0) -> int | None:
        """The wait status of worker pid once it has ended (waiting up to `timeout`)."""
        with self._cond:
            self._cond.wait_for(lambda: pid in self._exits or not self.alive, timeout)
            if pid in self._exits:
                return self._exits[pid]
            return None if self.alive else 0

    def close(self) -> None:
        """End the zygote: it sees the socket close, kills any worker left, and exits."""
        with self._cond:
            self.alive = False
            self._cond.notify_all()
        try:
            self.ctl.shutdown(socket.SHUT_RDWR)
        except OSError:
            pass
        try:
            self.proc.wait(2)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait(5)


_ZYGOTE: Zygote | None = None
_START = threading.Lock()


def zygote() -> Zygote | None:
    """This process's zygote, started on first use (None if it cannot give workers: they are
    then plain subprocesses)."""
    global _ZYGOTE
    with _START:
        if _ZYGOTE is None or _ZYGOTE.owner != os.getpid():     # a forked child starts its own
            _ZYGOTE = Zygote()
            atexit.register(_ZYGOTE.close)
        return _ZYGOTE if _ZYGOTE.alive else None
