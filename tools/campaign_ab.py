"""The campaign bench's command on two trees in turns: is a change of cost the code's or the
machine's? Each round runs `rrs3bench campaign run` of the bench's default-grid campaign (10,000
FKPs, two workers) from each tree (PYTHONPATH and the working folder set to it), the numpy.roots
floor timed around every run, and prints the medians of wall clock and of its multiple of the
floor, as `make bench-campaign` counts them.

    .venv/bin/python tools/campaign_ab.py OLD_TREE NEW_TREE [ROUNDS]      (default 5)

A tree is a checkout, e.g. `git worktree add /tmp/old COMMIT`; the first run from a new tree
compiles its numba kernels (run it once beforehand).
"""

from __future__ import annotations

import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rrs3bench.campaign.bench import campaign_command, campaign_text, roots_floor

SOLVERS = (("sylvester", "sf=sylvester", ["sf.method=float"]), ("homotopy", "homotopy", []))
N = 10000


def run(tree: Path, solver: str, options: list[str]) -> tuple[float, float]:
    """(wall s, multiple of the floor) of one campaign run from `tree`."""
    tmp = Path(tempfile.mkdtemp(prefix="rrs3bench-ab-"))
    try:
        (tmp / "c.toml").write_text(campaign_text(solver, options, N))
        env = dict(os.environ, PYTHONPATH=str(tree))
        cmd = campaign_command() + ["campaign", "run", str(tmp / "c.toml"), "--store",
                                    str(tmp / "s"), "--workers", "2", "--no-progress"]
        before = roots_floor(1500)
        t0 = time.perf_counter()
        subprocess.run(cmd, env=env, cwd=tree, check=True, capture_output=True)
        wall = time.perf_counter() - t0
        floor = float(np.median(before + roots_floor(1500)))
        return wall, wall * 2 / N / floor
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def main() -> int:
    old, new = (Path(a).resolve() for a in sys.argv[1:3])
    rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 5
    got: dict[tuple[str, str], list[tuple[float, float]]] = {}
    for _ in range(rounds):
        for tree in (old, new):
            for name, solver, options in SOLVERS:
                got.setdefault((str(tree), name), []).append(run(tree, solver, options))
    print(f"{'tree':<40} {'solver':<10} {'wall s':>7} {'x floor':>8}  runs")
    for (tree, name), ms in got.items():
        print(f"{tree:<40} {name:<10} {statistics.median(w for w, _ in ms):>7.2f} "
              f"{statistics.median(r for _, r in ms):>8.1f}  "
              + ", ".join(f"{r:.1f}" for _, r in ms))
    return 0


if __name__ == "__main__":
    sys.exit(main())
