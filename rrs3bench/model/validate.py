"""Validation of parsed case data: a context that knows the file, so every error names the file
and the dotted field (rrs3bench.errors.InputError, one line, exit 2)."""

from __future__ import annotations

import difflib
import math
from typing import Any

import numpy as np

from ..errors import InputError, warn_input


class Validator:
    """Validation context: the file label, so every error names it."""

    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, fld: str | None, msg: str) -> InputError:
        return InputError(self.file, fld, msg)

    def table(self, d: Any, fld: str) -> dict[str, Any]:
        if not isinstance(d, dict):
            raise self.fail(fld, f"must be a table, got {typename(d)}")
        return d

    def warn(self, fld: str | None, msg: str) -> None:
        """Valid but probably not meant: a warning naming the file and the field (one line
        on stderr from the command line, rrs3bench.errors.InputWarning)."""
        warn_input(self.file, fld, msg)

    def known_keys(self, d: dict[str, Any], allowed: tuple[str, ...], prefix: str,
                   hint: str | None = None) -> None:
        """Every key of `d` in `allowed`; else "unknown key", with a did-you-mean when one is
        close, else `hint` (or the list of the valid keys when it is short)."""
        for key in d:
            if key not in allowed:
                raise self.fail(join(prefix, key), unknown_key(key, allowed, hint))

    def require(self, d: dict[str, Any], key: str, prefix: str) -> Any:
        if key not in d:
            raise self.fail(join(prefix, key), "missing key")
        return d[key]

    def string(self, v: Any, fld: str) -> str:
        if not isinstance(v, str):
            raise self.fail(fld, f"must be a string, got {typename(v)}")
        return v

    def number(self, v: Any, fld: str, positive: bool = False) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float):
            raise self.fail(fld, f"must be a number, got {typename(v)}")
        x = float(v)
        if not math.isfinite(x):
            raise self.fail(fld, f"must be finite, got {v}")
        if positive and x <= 0:
            raise self.fail(fld, f"must be positive, got {v}")
        return x

    def integer(self, v: Any, fld: str) -> int:
        if isinstance(v, bool) or not isinstance(v, int) or v < 0:
            raise self.fail(fld, f"must be a non-negative integer, got {v!r}")
        return int(v)

    def vector(self, v: Any, fld: str, n: int, positive: bool = False) -> np.ndarray:
        if not isinstance(v, list) or len(v) != n:
            got = f"{len(v)} entries" if isinstance(v, list) else typename(v)
            raise self.fail(fld, f"must be a list of {n} numbers, got {got}")
        return np.array([self.number(x, f"{fld}[{i}]", positive) for i, x in enumerate(v)])

    def complex_point(self, v: Any, fld: str, n: int) -> list[complex]:
        """A solution written as n [re, im] pairs (one per variable)."""
        if not isinstance(v, list) or len(v) != n:
            got = f"{len(v)} entries" if isinstance(v, list) else typename(v)
            raise self.fail(fld, f"must be a list of {n} [re, im] pairs (one per variable), "
                                 f"got {got}")
        pairs = [self.vector(c, f"{fld}[{j}]", 2) for j, c in enumerate(v)]
        return [complex(p[0], p[1]) for p in pairs]

    def matrix3(self, v: Any, fld: str) -> np.ndarray:
        if not isinstance(v, list) or len(v) != 3:
            got = f"{len(v)} entries" if isinstance(v, list) else typename(v)
            raise self.fail(fld, f"must be a list of 3 points [x, y, z], got {got}")
        return np.array([self.vector(row, f"{fld}[{i}]", 3) for i, row in enumerate(v)])


def unknown_key(key: str, allowed: tuple[str, ...] | list[str], hint: str | None = None,
                max_listed: int = 12) -> str:
    """The message of an unknown key: did you mean (when one is close), else `hint`, else the
    valid keys (when there are at most `max_listed`)."""
    near = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.5)
    if near:
        return f"unknown key (did you mean '{near[0]}'?)"
    if hint:
        return f"unknown key; {hint}"
    if allowed and len(allowed) <= max_listed:
        return f"unknown key (valid here: {', '.join(allowed)})"
    return "unknown key"


def join(prefix: str, key: str) -> str:
    return f"{prefix}.{key}" if prefix else key


def typename(v: Any) -> str:
    return {dict: "a table", list: "a list", str: "a string", bool: "a boolean"}.get(
        type(v), type(v).__name__)
