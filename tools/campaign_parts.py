"""Where one FKP's time goes inside a campaign worker: the process CPU of kernel.run_chunk on
chunks of the default grid (500 FKPs each), in this process, split into the solve (sylvester's
batched float path; homotopy's neighbour continuation), the per-solution measures (residual,
real flags, κ₂), the certificates and the distinctness test, per FKP.

    OMP_NUM_THREADS=1 .venv/bin/python tools/campaign_parts.py [REPEATS]     (default 3)

Compare numbers taken minutes apart with care: this machine's speed drifts with its host (time
numpy.roots alongside, as make bench-campaign does).
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from rrs3bench.campaign import execute, kernel
from rrs3bench.campaign.bench import campaign_text, roots_floor
from rrs3bench.campaign.points import chunk_table
from rrs3bench.campaign.spec import load_campaign

CHUNKS = (1, 6, 9, 13, 18)
SOLVERS = (("sf", "sf=sylvester", ["sf.method=float"]), ("homotopy", "homotopy", []))


def _timed(module, name: str, key: str, acc: dict[str, float]):
    """Wrap module.name so that its thread CPU time adds up in acc[key]; returns the original."""
    original = getattr(module, name)

    def timed(*args, **kwargs):
        t0 = time.thread_time()
        try:
            return original(*args, **kwargs)
        finally:
            acc[key] = acc.get(key, 0.0) + time.thread_time() - t0

    setattr(module, name, timed)
    return original


def parts(label: str, solver: str, options: list[str], repeats: int) -> dict[str, float]:
    """ms an FKP of each part, and of the whole task (process CPU: the solve runs in the
    watchdog's thread)."""
    from solvers.homotopy import sweep
    from solvers.sylvester import batched

    path = Path(tempfile.mkdtemp()) / "c.toml"
    path.write_text(campaign_text(solver, options, 10000))
    camp = load_campaign(path)
    head = execute._task_heads(camp)[label]
    tasks = [execute._task(head, c, 1, chunk_table(camp, c), np.arange(camp.chunk))
             for c in CHUNKS]
    kernel.run_chunk(tasks[0])          # numba's kernels loaded outside the timing
    acc: dict[str, float] = {}
    wrapped = [(kernel, "measure", "measure"), (kernel, "certify", "certificates"),
               (kernel, "_distinct_all", "distinctness"), (batched, "solve_fast_batch", "solve"),
               (sweep, "sweep", "solve")]
    originals = [(m, n, _timed(m, n, k, acc)) for m, n, k in wrapped]
    try:
        t0 = time.process_time()
        for _ in range(repeats):
            for t in tasks:
                kernel.run_chunk(t)
        total = time.process_time() - t0
    finally:
        for m, n, f in originals:
            setattr(m, n, f)
    n_fkp = repeats * sum(len(t["points"]) for t in tasks)
    out = {k: v / n_fkp * 1e3 for k, v in acc.items()}
    out["whole task"] = total / n_fkp * 1e3
    return out


def main() -> int:
    repeats = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    floor = np.median(roots_floor())
    for label, solver, options in SOLVERS:
        got = parts(label, solver, options, repeats)
        print(f"{solver:<14} " + ", ".join(f"{k} {v:.3f} ms" for k, v in got.items()))
    print(f"floor (numpy.roots, degree 16): {floor * 1e3:.3f} ms before, "
          f"{np.median(roots_floor()) * 1e3:.3f} ms after")
    return 0


if __name__ == "__main__":
    sys.exit(main())
