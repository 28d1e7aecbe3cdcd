"""Progress on stderr while solvers run: a line as each run starts and one as it finishes when
stderr is not a terminal (logs, CI), a single updated status line on a terminal. Stdout is left
to the command's output.
"""

from __future__ import annotations

import sys
from typing import TextIO

from ..store.result import Run
from ..store.status import RunStatus


def describe(run: Run) -> str:
    """A run in a few words: its count and time, or its status and the start of its message."""
    if run.status == RunStatus.OK:
        t = f", {run.time_s:.2f} s" if run.time_s is not None else ""
        return f"{len(run.solutions)} solutions ({len(run.real)} real){t}"
    msg = " ".join((run.message or "").split())
    return f"{run.status}" + (f": {msg[:100]}" + ("…" if len(msg) > 100 else "") if msg else "")


class Progress:
    """Counts finished runs out of `total` and says which case and solver each was."""

    def __init__(self, command: str, total: int, stream: TextIO | None = None) -> None:
        self.command = command
        self.total = total
        self.count = 0
        self.stream = stream or sys.stderr
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._width = 0

    def started(self, case_name: str, label: str) -> None:
        """A run was handed to its worker (the solvers of a case run side by side)."""
        text = f"{self.command}: {case_name}: {label}: started"
        if self.tty:
            line = text
            pad = max(0, self._width - len(line))
            self.stream.write("\r" + line + " " * pad)
            self._width = len(line)
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def done(self, case_name: str, run: Run) -> None:
        self.count += 1
        text = f"{self.command}: [{self.count}/{self.total}] {case_name}: {run.label}: " \
               f"{describe(run)}"
        if self.tty:
            filled = int(20 * self.count / max(self.total, 1))
            line = f"[{'#' * filled}{'.' * (20 - filled)}] " + text
            pad = max(0, self._width - len(line))
            self.stream.write("\r" + line + " " * pad)
            self._width = len(line)
            if run.status not in (RunStatus.OK, RunStatus.NOT_APPLICABLE, RunStatus.UNAVAILABLE):
                self.stream.write("\n")      # keep failures on screen
                self._width = 0
        else:
            self.stream.write(text + "\n")
        self.stream.flush()

    def close(self) -> None:
        if self.tty and self._width:
            self.stream.write("\n")
            self.stream.flush()
        self._width = 0
