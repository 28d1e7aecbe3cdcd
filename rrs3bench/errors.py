"""The one error type for bad input: it names the file and the field; the CLI prints one line.
Its companion, InputWarning, is for input that is valid but probably not what was meant (angles
in the wrong unit): the CLI prints it as one line on stderr and goes on."""

from __future__ import annotations

import warnings


class _Located:
    """A message about one file and one field: `FILE: FIELD: MESSAGE`."""

    def __init__(self, file: str, field: str | None, message: str) -> None:
        self.file = str(file)
        self.field = field
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        where = f"{self.file}: {self.field}" if self.field else self.file
        return f"{where}: {self.message}"


class InputError(_Located, Exception):
    """Bad user input (a case file, a results file, a command-line value). Exit status 2."""


class InputWarning(_Located, UserWarning):
    """Valid input that looks like a mistake; it names the file and the field, as InputError
    does. The command line prints `rrs3bench: warning: FILE: FIELD: MESSAGE` and carries on."""


def warn_input(file: str, field: str | None, message: str) -> None:
    """Issue an InputWarning (through the warnings module, so callers in Python can filter or
    record it; the command line prints it as one line)."""
    warnings.warn(InputWarning(file, field, message), stacklevel=3)
