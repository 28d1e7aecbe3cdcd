"""Parse the equations of a generic system (SymPy syntax, ^ as power, Python imaginary
literals) into SymPy expressions, with one-line errors naming the equation. A leaf: it knows
nothing of cases, only names, texts and the file to blame."""

from __future__ import annotations

import re
from collections.abc import Sequence

import sympy as sp
from sympy.parsing.sympy_parser import (
    NAME,
    NUMBER,
    OP,
    convert_xor,
    implicit_multiplication,
    parse_expr,
    standard_transformations,
)

from ..errors import InputError

_BASE_TRANSFORMS = standard_transformations + (convert_xor, implicit_multiplication)
_UNDEFINED = re.compile(r"name '([^']+)' is not defined")
_CALL = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)\s*\(")


def _placeholders(names: Sequence[str]) -> dict[str, str]:
    """Internal names the parser cannot confuse with anything: a variable may be called
    `lambda`, `Integer` or `Symbol` (names in the code parse_expr generates)."""
    prefix = "_rrs3v"
    while any(n.startswith(prefix) for n in names):
        prefix += "_"
    return {n: f"{prefix}{k}" for k, n in enumerate(names)}


def _renamer(table: dict[str, str]):
    """A parse_expr transformation, run first, that turns each variable's name token into its
    placeholder (before keywords or SymPy's own names can take it)."""
    def rename(tokens, local_dict, global_dict):
        return [(NAME, table[v]) if t == NAME and v in table else (t, v) for t, v in tokens]
    return rename


_IMAG = "_rrs3imaginary_unit"


def _imaginary(tokens, local_dict, global_dict):
    """Python-style imaginary literals (`2.5j`, `1e-3J`) as (2.5*I): `i` and `I` stay variable
    names, so complex coefficients are written the way Python writes them."""
    out = []
    for t, v in tokens:
        if t == NUMBER and v[-1] in "jJ":
            out += [(OP, "("), (NUMBER, v[:-1]), (OP, "*"), (NAME, _IMAG), (OP, ")")]
        else:
            out.append((t, v))
    return out


def parse_equations(names: Sequence[str], equations: Sequence[str], file: str,
                    table_name: str = "system") -> tuple[tuple[sp.Symbol, ...], list[sp.Expr]]:
    """Parse equations (SymPy syntax, ^ as power) in the named variables; any name is allowed.
    Complex constants are Python imaginary literals: `(1 - 0.5j)*x`.

    Errors name the equation: a syntax error, an unknown symbol or function, a non-polynomial
    expression, an equation that is identically zero or a non-zero constant; or the variable
    that appears in no equation. `table_name`: the case table the fields are in (`system`;
    `start` for a start system's equations).
    """
    syms = tuple(sp.Symbol(n) for n in names)
    table = _placeholders(names)
    local = {table[n]: s for n, s in zip(names, syms, strict=True)}
    transforms = (_renamer(table), _imaginary) + _BASE_TRANSFORMS
    out: list[sp.Expr] = []
    for k, text in enumerate(equations):
        fld = f"{table_name}.equations[{k}]"
        if not text.strip():
            raise InputError(file, fld, "empty equation")
        try:
            expr = parse_expr(text, local_dict=dict(local), global_dict=_globals(),
                              transformations=transforms, evaluate=True)
        except NameError as exc:
            m = _UNDEFINED.search(str(exc))
            what = repr(m.group(1)) if m else "a name"
            if m and m.group(1) == "Function":     # auto_symbol's stand-in for a call
                calls = [c for c in _CALL.findall(text) if c not in table]
                what = repr(calls[0]) if calls else "a function"
            raise InputError(file, fld, f"cannot parse {text!r}: unknown function or name {what} "
                                        f"(equations are polynomials: numbers, variables, "
                                        f"+ - * / ^ and parentheses)") from None
        except Exception as exc:     # SymPy raises many kinds for bad syntax
            from .syntax import describe
            why = describe(text) or type(exc).__name__
            raise InputError(file, fld, f"cannot parse {text!r}: {why}") from None
        if not isinstance(expr, sp.Expr):
            raise InputError(file, fld, f"{text!r} is not an expression")
        unknown = sorted(str(s) for s in expr.free_symbols if s not in syms)
        if unknown:
            raise InputError(file, fld, f"unknown symbol {unknown[0]!r} (not in system.variables)")
        expr = sp.expand(expr)
        if not expr.is_polynomial(*syms):
            raise InputError(file, fld, f"{text!r} is not a polynomial in the variables")
        if expr == 0:
            raise InputError(file, fld, "the equation is identically zero")
        if not expr.free_symbols:
            raise InputError(file, fld, f"the equation is the non-zero constant {expr}: "
                                        f"the system has no solutions")
        out.append(expr)
    used = set().union(*(e.free_symbols for e in out)) if out else set()
    for k, s in enumerate(syms):
        if s not in used:
            where = (f"system.variables[{k}]" if table_name == "system"
                     else f"{table_name}.equations")
            raise InputError(file, where,
                             f"variable {s.name!r} appears in no equation (its solutions would "
                             f"not be isolated)")
    return syms, out


def _globals() -> dict:
    """The names an equation may use besides its variables: numbers and SymPy's number classes
    only (no functions like exp or sin: they would not make a polynomial)."""
    g: dict = {}
    exec("from sympy import Integer, Float, Rational, Symbol", g)   # what parse_expr emits
    g[_IMAG] = sp.I
    return g
