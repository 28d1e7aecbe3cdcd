"""The one error type for bad input: it names the file and the field; the CLI prints one line."""

from __future__ import annotations


class InputError(Exception):
    """Bad user input (a case file, a results file, a command-line value). Exit status 2."""

    def __init__(self, file: str, field: str | None, message: str) -> None:
        self.file = str(file)
        self.field = field
        self.message = message
        super().__init__(str(self))

    def __str__(self) -> str:
        where = f"{self.file}: {self.field}" if self.field else self.file
        return f"{where}: {self.message}"
