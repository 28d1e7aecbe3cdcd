"""Capture what native code prints to file descriptors 1 and 2 (Bertini 2's C++ parser reports
errors on stdout and does not raise). contextlib.redirect_stdout only swaps Python's sys.stdout,
so the descriptors themselves are pointed at a temporary file for the duration.
"""

from __future__ import annotations

import ctypes
import os
import sys
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager


class Captured:
    """The text printed inside a `captured_fds()` block (filled in when the block ends)."""

    text: str = ""


def _flush_all() -> None:
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.flush()
        except (OSError, ValueError):
            pass
    try:
        ctypes.CDLL(None).fflush(None)     # C stdio buffers, which std::cout writes through
    except (OSError, AttributeError):
        pass


@contextmanager
def captured_fds(fds: tuple[int, ...] = (1, 2)) -> Iterator[Captured]:
    """Point `fds` at one temporary file while the block runs; its text ends up in the result."""
    result = Captured()
    _flush_all()
    saved = [os.dup(fd) for fd in fds]
    with tempfile.TemporaryFile() as tmp:
        try:
            for fd in fds:
                os.dup2(tmp.fileno(), fd)
            yield result
        finally:
            _flush_all()
            for fd, old in zip(fds, saved, strict=True):
                os.dup2(old, fd)
                os.close(old)
            tmp.seek(0)
            result.text = tmp.read().decode("utf-8", "replace")
