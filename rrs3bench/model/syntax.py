"""Why an equation does not parse, in the user's terms: `f = g` written for `f - (g)`, and the
column of a syntax error in the text as written (SymPy's parser reports positions in the Python
code it generates, which the user never sees).
"""

from __future__ import annotations

import ast
import re

_TOKEN = re.compile(r"""
    (?P<space>\s+)
  | (?P<number>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
  | (?P<name>[^\W\d]\w*)
  | (?P<op>\*\*|[-+*/^(),=<>!]=?|.)
""", re.X)


def relation_hint(text: str) -> str | None:
    """A hint when the text is written as an equation `f = g` (one '=', not ==, <=, >=, !=)."""
    if re.search(r"(?<![=<>!])=(?!=)", text) is None:
        return None
    lhs, _, rhs = text.partition("=")
    return (f"write f, meaning f = 0: e.g. '{lhs.strip()} - ({rhs.strip()})'"
            if lhs.strip() and rhs.strip() else "write f, meaning f = 0 (no '=')")


def error_column(text: str) -> tuple[int, str] | None:
    """1-based column in `text` of the first syntax error and Python's word for it, or None when
    it is not a syntax error of the arithmetic (names become `v…`, implicit products get a '*',
    '^' stays an operator)."""
    out: list[str] = []
    origin: list[int] = []         # for each character of `out`, its column in `text`
    prev = None
    for m in _TOKEN.finditer(text):
        kind, tok = m.lastgroup, m.group()
        if kind == "space":
            continue
        starts_operand = kind in ("number", "name") or tok == "("
        if starts_operand and prev in ("number", "name", ")"):
            out.append("*")
            origin.append(m.start())
        piece = "v" * len(tok) if kind == "name" else tok
        out.extend(piece)
        origin.extend(range(m.start(), m.start() + len(piece)))
        out.append(" ")
        origin.append(m.end())
        prev = tok if tok == ")" else kind if kind in ("number", "name") else "op"
    code = "".join(out)
    if prev == "op" and code.rstrip()[-1:] in "+-*/^":
        return len(text.rstrip()) + 1, "the text ends with an operator"
    try:
        ast.parse(code, mode="eval")
    except SyntaxError as exc:
        off = (exc.offset or 1) - 1
        msg = exc.msg if exc.msg and exc.msg != "invalid syntax" else ""
        if off >= len(origin):
            return len(text.rstrip()) + 1, msg or "the text ends too early"
        return origin[off] + 1, msg
    return None


def describe(text: str) -> str:
    """The explanation added to "cannot parse TEXT": a hint or a column, or ''."""
    hint = relation_hint(text)
    if hint:
        return hint
    found = error_column(text)
    if found is None:
        return ""
    col, msg = found
    where = (f"syntax error at column {col}" if col > len(text.rstrip())
             else f"syntax error at column {col} (at {text[col - 1:col + 9]!r})")
    return f"{where}: {msg}" if msg else where
