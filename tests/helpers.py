"""Small helpers for tests that run the real command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

from rrs3bench.check.compare import assign

ROOT = Path(__file__).resolve().parent.parent


def cli(*args: str, cwd: Path | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    """Run `python -m rrs3bench ARGS` and capture its output."""
    return subprocess.run([sys.executable, "-m", "rrs3bench", *args], capture_output=True,
                          text=True, cwd=cwd or ROOT, timeout=timeout)


def same_solution_set(a: list[np.ndarray], b: list[np.ndarray], tol: float) -> tuple[bool, str]:
    """Whether two lists of complex points match one to one within tol (max-norm), by the
    optimal assignment the toolkit uses (rrs3bench.check.compare.assign): a greedy nearest match can
    pair a point with its neighbour's partner and call two equal sets different."""
    if len(a) != len(b):
        return False, f"{len(a)} vs {len(b)} solutions"
    pairs = assign(list(a), list(b), 1.0, tol)
    if len(pairs) == len(a):
        return True, ""
    matched = {i for i, _, _ in pairs}
    i = next(k for k in range(len(a)) if k not in matched)
    nearest = min(float(np.max(np.abs(a[i] - y))) for y in b) if len(b) else None
    return False, f"no match for {a[i]} (nearest {nearest}); {len(pairs)} of {len(a)} matched"
