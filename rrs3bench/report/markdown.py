"""GitHub-flavoured Markdown pieces: tables (every row with the header's number of cells) and
number formatting."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any


def cell(x: Any) -> str:
    """One table cell: text with pipes escaped and line breaks removed."""
    s = "" if x is None else str(x)
    return s.replace("\\|", "|").replace("|", "\\|").replace("\n", " ").strip() or " "


def table(headers: Sequence[str], rows: Sequence[Sequence[Any]],
          align: Sequence[str] | None = None) -> str:
    """A pipe table; align per column: 'l', 'r' or 'c' (default: left for the first, right for
    the others). A row of the wrong length is an error, not a broken table."""
    n = len(headers)
    for r in rows:
        if len(r) != n:
            raise ValueError(f"table row has {len(r)} cells, the header {n}: {r!r}")
    align = align or ["l"] + ["r"] * (n - 1)
    rule = {"l": ":---", "r": "---:", "c": ":---:"}
    lines = ["| " + " | ".join(cell(h) for h in headers) + " |",
             "| " + " | ".join(rule[a] for a in align) + " |"]
    lines += ["| " + " | ".join(cell(x) for x in r) + " |" for r in rows]
    return "\n".join(lines) + "\n"


def num(x: float | None, sig: int = 10) -> str:
    """A real number with `sig` significant digits; '–' for None."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    x = float(x)
    if x == 0:
        return "0"
    return f"{x:.{sig}g}"


def cnum(z: complex, sig: int = 10, real_tol: float = 0.0) -> str:
    """A complex number as 'a + bi' (just 'a' when |b| ≤ real_tol)."""
    z = complex(z)
    if abs(z.imag) <= real_tol:
        return num(z.real, sig)
    sign = "−" if z.imag < 0 else "+"
    return f"{num(z.real, sig)} {sign} {num(abs(z.imag), sig)}i"


def sci(x: float | None, sig: int = 2) -> str:
    """Scientific notation for residuals, distances and times."""
    if x is None or not math.isfinite(float(x)):
        return "–"
    return f"{float(x):.{sig - 1}e}"


def dig(d: float | None) -> str:
    """Digits of agreement with one decimal; '–' when there is nothing to compare."""
    return "–" if d is None else f"{d:.1f}"


def yes(b: bool | None) -> str:
    return "–" if b is None else ("yes" if b else "**no**")


def count(x: int | None) -> str:
    return "–" if x is None else str(int(x))


def secs(x: float | None) -> str:
    """A duration in seconds with two decimals."""
    return "–" if x is None or not math.isfinite(float(x)) else f"{float(x):.2f}"
