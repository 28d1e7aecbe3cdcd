"""`make bench-campaign`: the cost of one FKP end to end in a campaign, per solver.

Cost = wall clock of the command `rrs3bench campaign run FILE --workers N --no-progress`
(the interpreter and cluster start, solving, certification, store writes, shutdown: the
command as a user runs it, in a fresh process) × workers / FKPs, printed as a multiple of one
degree-16 `numpy.roots` solve timed in the same run (the physical floor of this problem), with
FKP/s; phcpy's speed-up from 1 to 2 workers on a subset; and the peak RSS (VmHWM) of the main
process and of the largest worker process for 1,000 and 10,000 points (they should be about
equal: chunked writes, nothing held per point). Environment: BENCH_POINTS (default 10000),
BENCH_HOMOTOPY_POINTS (default 10000: the default grid, by neighbour continuation),
BENCH_ISOLATED_POINTS (default 200: homotopy with campaign=isolated, one FKP per
isolate-worker job), BENCH_PHCPY_POINTS (default 20), BENCH_WORKERS (default 2), BENCH_REPEAT
(default 3: runs of each fast solver's 10,000 FKPs, in rounds; the medians are printed);
BENCH_PARTS, a comma-separated selection of sylvester, homotopy, homotopy-isolated, phcpy
(default: sylvester,homotopy,phcpy);
BENCH_PHCPY_ONLY=1 is BENCH_PARTS=phcpy, BENCH_SYLVESTER_ONLY=1 is BENCH_PARTS=sylvester.
"""

from __future__ import annotations

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np


def roots_floor(reps: int = 3000) -> list[float]:
    """Seconds of one numpy.roots call on a degree-16 polynomial, in 5 batches (averages)."""
    c = np.random.default_rng(16).standard_normal(17)
    times = []
    for _ in range(5):
        t0 = time.perf_counter()
        for _ in range(reps // 5):
            np.roots(c)
        times.append((time.perf_counter() - t0) / (reps // 5))
    return times


def campaign_text(solver: str, options: list[str], n_points: int, chunk: int | None = None
                  ) -> str:
    """The default grid's campaign for one solver; chunk None: the campaign default."""
    side = max(1, int(round(math.sqrt(n_points))))
    other = max(1, n_points // side)
    return (f'name = "bench"\ncase = "default"\nsolvers = ["{solver}"]\n'
            f"options = {json.dumps(options)}\nseeds = [1]\ntimeout = 60\n"
            + (f"chunk = {chunk}\n" if chunk else "")
            + f"\n[grid]\nq1_deg = [0, 90, {side}]\nq2_deg = [0, 90, {other}]\n")


def _chunk(solver: str, count: int) -> int | None:
    """phcpy (≈1 s an FKP) in small chunks, so that a subset spreads over the workers; the
    others with the campaign default."""
    return max(1, count // 10) if solver == "phcpy" else None


def campaign_command() -> list[str]:
    """The command users type: this environment's `rrs3bench` script (its Dask workers import
    the script's module, as theirs will), else `python -m rrs3bench`."""
    script = Path(sys.executable).with_name("rrs3bench")
    return [str(script)] if script.exists() else [sys.executable, "-m", "rrs3bench"]


def _peak_kib(pid: int) -> int:
    """A process's peak resident set (VmHWM, KiB) so far; 0 when it is gone or not Linux."""
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmHWM:"):
                    return int(line.split()[1])
    except (OSError, ValueError):
        pass
    return 0


def _watch(proc: subprocess.Popen, every: float = 0.1) -> tuple[int, int]:
    """Until proc exits: the peak RSS (KiB) of proc and of its largest descendant (the Dask
    workers, their forkserver, solver processes), read from VmHWM every `every` seconds —
    a high-water mark, so only the last interval before a process exits can be missed."""
    import psutil

    main = child = 0
    me = psutil.Process(proc.pid)
    while proc.poll() is None:
        main = max(main, _peak_kib(proc.pid))
        try:
            kids = me.children(recursive=True)
        except psutil.Error:
            kids = []
        for k in kids:
            child = max(child, _peak_kib(k.pid))
        time.sleep(every)
    return main, child


def measure(text: str, workers: int) -> dict:
    """`rrs3bench campaign run` of one campaign in a fresh process, as a user runs it: its wall
    clock, FKPs and peak RSS (main process, largest worker)."""
    from ..solve.zygote import worker_environ
    from .spec import load_campaign

    tmp = Path(tempfile.mkdtemp(prefix="rrs3bench-bench-"))
    try:
        (tmp / "c.toml").write_text(text)
        n = load_campaign(tmp / "c.toml").n_points
        env = worker_environ()
        cmd = campaign_command() + ["campaign", "run", str(tmp / "c.toml"), "--store",
                                    str(tmp / "store"), "--workers", str(workers),
                                    "--no-progress"]
        with open(tmp / "out.txt", "w") as out:
            t0 = time.perf_counter()
            proc = subprocess.Popen(cmd, stdout=out, stderr=subprocess.STDOUT, env=env)
            main_kib, worker_kib = _watch(proc)
            wall = time.perf_counter() - t0
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(cmd)} exited {proc.returncode}: "
                               f"{(tmp / 'out.txt').read_text()[-800:]}")
        return {"fkp": n, "wall_s": wall, "main_rss_mb": main_kib / 1024,
                "worker_rss_mb": worker_kib / 1024}
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def _timed(text: str, workers: int) -> dict:
    """measure() between two timings of the floor: this run's cost in floors uses the median of
    both (the machine's speed drifts with its host, by 2x within minutes here)."""
    before = roots_floor(1500)
    m = measure(text, workers)
    after = roots_floor(1500)
    m["floor_s"] = float(np.median(before + after))
    m["cost_s"] = m["wall_s"] * workers / m["fkp"]
    m["ratio"] = m["cost_s"] / m["floor_s"]
    return m


def main() -> int:
    n = int(os.environ.get("BENCH_POINTS", "10000"))
    n_h = int(os.environ.get("BENCH_HOMOTOPY_POINTS", "10000"))
    n_i = int(os.environ.get("BENCH_ISOLATED_POINTS", "200"))
    repeat = max(1, int(os.environ.get("BENCH_REPEAT", "3")))
    parts = set(os.environ.get("BENCH_PARTS", "sylvester,homotopy,phcpy").split(","))
    if os.environ.get("BENCH_PHCPY_ONLY"):
        parts = {"phcpy"}
    if os.environ.get("BENCH_SYLVESTER_ONLY"):
        parts = {"sylvester"}
    n_p = int(os.environ.get("BENCH_PHCPY_POINTS", "20")) if "phcpy" in parts else 0
    workers = int(os.environ.get("BENCH_WORKERS", "2"))
    print(f"floor at the start: {np.median(roots_floor()) * 1e3:.3f} ms (load "
          f"{os.getloadavg()[0]:.1f}); measuring, the fast solvers {repeat} times in turn ...",
          flush=True)
    # (name, solver, options, FKPs, workers, times): the fast solvers' rows are repeated in
    # rounds, so that a drift of the machine's speed touches each of them alike
    rows = []
    if "sylvester" in parts:
        rows += [("sylvester (float, batched)", "sf=sylvester", ["sf.method=float"], n, workers,
                  repeat),
                 ("sylvester (float, batched)", "sf=sylvester", ["sf.method=float"],
                  min(n, 1000), workers, 1)]
    if "homotopy" in parts:
        rows += [("homotopy (continuation)", "homotopy", [], n_h, workers, repeat)]
    if "homotopy-isolated" in parts:
        rows += [("homotopy (isolated worker)", "homotopy", ["homotopy.campaign=isolated"],
                  n_i, workers, 1)]
    if n_p:
        rows += [("phcpy (1 worker)", "phcpy", [], n_p, 1, 1),
                 (f"phcpy ({workers} workers)", "phcpy", [], n_p, workers, 1)]
    results: dict[tuple[str, int], list[dict]] = {(r[0], r[3]): [] for r in rows}
    for rnd in range(repeat):
        for name, solver, opts, count, w, times in rows:
            if rnd < times:
                results[(name, count)].append(_timed(
                    campaign_text(solver, opts, count, _chunk(solver, count)), w))
    print(f"floor: numpy.roots on a degree-16 polynomial, timed before and after each run: "
          f"{np.median([m['floor_s'] for ms in results.values() for m in ms]) * 1e3:.3f} ms "
          f"median (load {os.getloadavg()[0]:.1f} at the end)")
    print(f"{'solver':<34} {'FKPs':>6} {'workers':>7} {'wall s':>8} {'FKP/s':>8} "
          f"{'cost/FKP':>10} {'x floor':>8} {'runs':>9} {'main RSS':>9} {'worker RSS':>10}")
    med: dict[tuple[str, int], dict] = {}
    for name, _, _, count, w, _ in rows:
        ms = results[(name, count)]
        m = {k: float(np.median([x[k] for x in ms])) for k in ms[0]}
        med[(name, count)] = m
        spread = (f"{min(x['ratio'] for x in ms):.1f}-{max(x['ratio'] for x in ms):.1f}"
                  if len(ms) > 1 else "1")
        print(f"{name:<34} {int(m['fkp']):>6} {w:>7} {m['wall_s']:>8.1f} "
              f"{m['fkp'] / m['wall_s']:>8.1f} {m['cost_s'] * 1e3:>8.2f}ms {m['ratio']:>8.1f} "
              f"{spread:>9} {m['main_rss_mb']:>7.0f}MB {m['worker_rss_mb']:>8.0f}MB")
    print(f"(medians over the runs; x floor: each run's cost over the floor timed around it; "
          f"runs: the range of x floor over the {repeat} runs)")
    if n_p:
        m1, m2 = med[("phcpy (1 worker)", n_p)], med[(f"phcpy ({workers} workers)", n_p)]
        print(f"phcpy speed-up from 1 to {workers} workers: {m1['wall_s'] / m2['wall_s']:.2f}x")
    big, small = med.get(("sylvester (float, batched)", n)), med.get(
        ("sylvester (float, batched)", min(n, 1000)))
    if big and small and n != min(n, 1000):
        print(f"peak RSS, {min(n, 1000)} vs {n} points: main {small['main_rss_mb']:.0f} vs "
              f"{big['main_rss_mb']:.0f} MB, largest worker {small['worker_rss_mb']:.0f} vs "
              f"{big['worker_rss_mb']:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
