"""A PHCpack file as a case: the TOML-equivalent data of a `PhcFile`, and its TOML text.

The equations are written in the case syntax with exact coefficients: integers, decimals with
every digit the file printed (a decimal coefficient is the rational it denotes; SymPy reads it
back at that precision and certification takes it exactly), other rationals as p/q, complex
constants as Python imaginary literals `(a + bj)` (`i`/`I` stay variable names in a case).
The listed solutions go to `[published]` (with PHCpack's rco where the file has it), the file's
root counts to `[published.counts]`, and the number of listed solutions to `[expected]` unless
they are only generating solutions.
"""

from __future__ import annotations

import json
import math
from decimal import Decimal, localcontext
from typing import Any

import sympy as sp

from .phcfile import PhcFile


def _decimal(r: sp.Rational) -> str | None:
    """The exact decimal text of a rational whose denominator has only the factors 2 and 5."""
    q = int(r.q)
    for f in (2, 5):
        while q % f == 0:
            q //= f
    if q != 1:
        return None
    with localcontext() as ctx:
        ctx.prec = 400
        d = Decimal(int(r.p)) / Decimal(int(r.q))
    text = format(d, "f")
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return text


def _real(r: sp.Rational) -> str:
    if r.q == 1:
        return str(int(r.p))
    return _decimal(r) or f"{int(r.p)}/{int(r.q)}"


def _imag(r: sp.Rational) -> str:
    """b as the imaginary part b·i in case syntax: '3j', '0.25j', '1/3*1j'."""
    if r.q == 1 or _decimal(r) is not None:
        return f"{_real(r)}j"
    return f"{int(r.p)}/{int(r.q)}*1j"


def coefficient_text(c: sp.Expr) -> tuple[str, str]:
    """(sign, magnitude text) of an exact coefficient, complex ones in parentheses."""
    c = sp.sympify(c)
    re_, im_ = sp.Rational(sp.re(c)), sp.Rational(sp.im(c))
    if im_ == 0:
        return ("-" if re_ < 0 else "+"), _real(abs(re_))
    if re_ == 0:
        if im_.q == 1 or _decimal(im_) is not None:
            return ("-" if im_ < 0 else "+"), _imag(abs(im_))
        return "+", f"({_imag(im_)})"
    op = "-" if im_ < 0 else "+"
    return "+", f"({_real(re_)} {op} {_imag(abs(im_))})"


def polynomial_text(expr: sp.Expr, symbols: tuple[sp.Symbol, ...]) -> str:
    """An exact polynomial in the case syntax, terms in SymPy's order."""
    poly = sp.Poly(expr, *symbols)
    out: list[str] = []
    for mono, c in poly.terms():
        factors = [s.name if e == 1 else f"{s.name}**{e}"
                   for s, e in zip(symbols, mono, strict=True) if e]
        sign, mag = coefficient_text(c)
        if factors and mag == "1":
            body = "*".join(factors)
        else:
            body = "*".join([mag] + factors)
        if not out:
            out.append(body if sign == "+" else f"-{body}")
        else:
            out.append(f"{sign} {body}")
    return " ".join(out) if out else "0"


def case_data(pf: PhcFile, name: str, source: str, description: str = "",
              counts: dict[str, Any] | None = None, note: str | None = None) -> dict[str, Any]:
    """The TOML-equivalent case data of a parsed PHCpack file.

    counts: the published counts to record (default: those the file states, with n and the
    number of listed solutions); note: where the source disagrees with itself."""
    syms = pf.symbols
    data: dict[str, Any] = {"name": name, "description": description or _title(pf),
                            "source": source,
                            "system": {"variables": list(pf.variables),
                                       "equations": [polynomial_text(e, syms)
                                                     for e in pf.equations]}}
    if pf.has_solutions:
        pub: dict[str, Any] = {"source": source}
        if pf.generating:
            pub["generating"] = True
        if note:
            pub["note"] = note
        pub["solutions"] = [[[_f(z.real), _f(z.imag)] for z in s.values] for s in pf.solutions]
        if pf.solutions and all(s.rco is not None for s in pf.solutions):
            pub["rco"] = [float(s.rco) for s in pf.solutions]
        c = {"n": len(pf.variables), **pf.counts}
        if not pf.generating:
            c["sols"] = len(pf.solutions)
        if counts:
            c.update(counts)
        pub["counts"] = c
        data["published"] = pub
        if not pf.generating and "sols" in c:
            data["expected"] = {"solutions": int(c["sols"]),
                                "source": "the number of isolated solutions the source "
                                          "publishes"}
    return data


def _f(x: float) -> float:
    return 0.0 if x == 0 else float(x)


def _title(pf: PhcFile) -> str:
    for line in pf.text.splitlines():
        s = line.strip()
        if s.upper().startswith("TITLE"):
            return s.split(":", 1)[1].strip() if ":" in s else ""
    return ""


# ----------------------------------------------------------------------------- TOML text

def _toml_value(x: Any) -> str:
    if isinstance(x, bool):
        return "true" if x else "false"
    if isinstance(x, int):
        return str(x)
    if isinstance(x, float):
        if not math.isfinite(x):
            raise ValueError(f"not a finite number: {x}")
        return repr(x)
    if isinstance(x, str):
        return json.dumps(x, ensure_ascii=False)
    if isinstance(x, list):
        return "[" + ", ".join(_toml_value(v) for v in x) + "]"
    raise TypeError(type(x).__name__)


def to_toml(data: dict[str, Any]) -> str:
    """TOML text of case data (top-level keys, then tables; nested tables as [a.b])."""
    lines: list[str] = []

    def emit(table: dict[str, Any], prefix: str) -> None:
        scalars = {k: v for k, v in table.items() if not isinstance(v, dict)}
        subs = {k: v for k, v in table.items() if isinstance(v, dict)}
        if prefix:
            lines.append(f"\n[{prefix}]")
        for k, v in scalars.items():
            if k in ("equations", "solutions") and isinstance(v, list) and v:
                lines.append(f"{k} = [")
                lines.extend(f"  {_toml_value(e)}," for e in v)
                lines.append("]")
            else:
                lines.append(f"{k} = {_toml_value(v)}")
        for k, v in subs.items():
            emit(v, f"{prefix}.{k}" if prefix else k)

    emit(data, "")
    return "\n".join(lines) + "\n"


# ----------------------------------------------------------------------------- READ_ME table

_README_KEYS = ("n", "D", "bz", "bs", "mv", "sols")


def readme_counts(text: str, name: str) -> dict[str, int] | None:
    """The row `name : n : D : bz : bs : mv : #sols` of PHCpack's Demo READ_ME table."""
    for line in text.splitlines():
        parts = [p.strip() for p in line.split(":")]
        if len(parts) == 7 and parts[0] == name and all(p.isdigit() for p in parts[1:]):
            return dict(zip(_README_KEYS, (int(p) for p in parts[1:]), strict=True))
    return None


def disagreements(file_counts: dict[str, int], table: dict[str, int]) -> list[str]:
    """Where the table's counts differ from what the file states (or lists)."""
    out = []
    for key in _README_KEYS:
        if key in file_counts and key in table and file_counts[key] != table[key]:
            what = "lists" if key == "sols" else "states"
            out.append(f"READ_ME gives {key} = {table[key]}, the file {what} {file_counts[key]}")
    return out
