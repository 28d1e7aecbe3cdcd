"""A run's status: what became of one solver on one case (design.md § Results).

A StrEnum, so that JSON, Parquet and Markdown carry the plain word ("ok", "timeout", ...) and
a status read back compares equal to its member; an unknown word is a ValueError where a run is
made or read, not a silent typo. The JSON schema's enum (schema/result.schema.json) lists the
same words (tests/test_run_status.py checks it).
"""

from __future__ import annotations

from enum import StrEnum


class RunStatus(StrEnum):
    OK = "ok"                          # the solver answered; its solutions are the run's
    ERROR = "error"                    # it raised or crashed (message: what, info: traceback)
    TIMEOUT = "timeout"                # it passed its time limit and was stopped
    UNAVAILABLE = "unavailable"        # its backend is not installed or would not load
    NOT_APPLICABLE = "not_applicable"  # it does not take this case (e.g. sylvester, generic)

    @property
    def failed(self) -> bool:
        """A run that should have answered and did not (error, timeout)."""
        return self in (RunStatus.ERROR, RunStatus.TIMEOUT)
