"""Small helpers for tests that run the real command line."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def cli(*args: str, cwd: Path | None = None, timeout: float = 600) -> subprocess.CompletedProcess:
    """Run `python -m rrs3bench ARGS` and capture its output."""
    return subprocess.run([sys.executable, "-m", "rrs3bench", *args], capture_output=True,
                          text=True, cwd=cwd or ROOT, timeout=timeout)
