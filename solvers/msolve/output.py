"""msolve's output files, read (msolve 0.10.1; the format of its tutorial and of its source's
display_output / mpz_param_out_str / display_real_points).

- `[-1]:` — no solution over C (the ideal is the whole ring).
- `[1, nvars, -1, []]:` — positive-dimensional; msolve does not print the dimension.
- `[0, [0, nvars, deg, vars, form, [1, [w, w', [[[d, v_1], c_1], ...]]]], [1, [boxes]]]:` with
  `-P 1`: the rational parametrisation, then the real solutions. `deg` is the degree of the
  ideal (solutions counted with multiplicity); `vars` is msolve's variable order (variables
  may be permuted, and a new variable appended, for genericity); the last variable is the
  parameter t; the solutions are x_i = -(v_i(θ)/c_i) / w'(θ) over the roots θ of w (w is the
  square-free eliminant). Each box is one [lo, hi] pair per variable of `vars`, the new variable
  left out, in `vars` order (msolve puts the points back in the input order only without -P).
- `-g 1` (leading monomials of the grevlex Gröbner basis): `#` comment lines, then
  `[m1, m2, ...]:` with monomials such as `x1^2*x3` (or `[1]:`).

Numbers are integers, `a/b`, or `a / 2^k`; polynomials are `[degree, [c0, c1, ...]]`.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

_TOKEN = re.compile(r"\s*(?:(\[)|(\])|(,)|'([^']*)'|([-+]?\d+(?:\s*/\s*\d+(?:\s*\^\s*\d+)?)?))")


class MsolveOutputError(ValueError):
    """msolve's output does not have the expected shape."""


def _number(text: str) -> int | Fraction:
    if "/" not in text:
        return int(text)
    num, den = (s.strip() for s in text.split("/"))
    if "^" in den:
        base, exp = (int(s) for s in den.split("^"))
        return Fraction(int(num), base ** exp)
    return Fraction(int(num), int(den))


def parse_nested(text: str) -> Any:
    """A Maple-style nested list (numbers, 'names') to Python lists; a trailing ':' ends it."""
    text = text.strip()
    if text.endswith(":"):
        text = text[:-1]
    pos = 0
    stack: list[list] = []
    result: Any = None
    while pos < len(text):
        if text[pos:].strip() == "":
            break
        m = _TOKEN.match(text, pos)
        if not m or m.end() == pos:
            raise MsolveOutputError(f"unexpected text at {pos}: {text[pos:pos + 40]!r}")
        pos = m.end()
        opening, closing, comma, name, number = m.groups()
        if opening:
            stack.append([])
        elif closing:
            if not stack:
                raise MsolveOutputError("unbalanced ']'")
            done = stack.pop()
            if stack:
                stack[-1].append(done)
            else:
                result = done
        elif comma:
            pass
        else:
            if not stack:
                raise MsolveOutputError("a value outside a list")
            stack[-1].append(name if name is not None else _number(number))
    if stack or result is None:
        raise MsolveOutputError("unbalanced '['")
    return result


@dataclass
class Parametrisation:
    degree: int                          # of the ideal, with multiplicity
    variables: list[str]                 # msolve's order; the last is the parameter t
    form: list                           # the linear form's coefficients as msolve prints them
    eliminant: list[int]                 # w, coefficients by increasing degree
    denominator: list[int]               # w'
    coordinates: list[tuple[list[int], int]]   # (v_i, c_i) for variables[:-1]


@dataclass
class Output:
    dimension: int | None                # -1 (no solution), 0, or None: positive (unknown k)
    parametrisation: Parametrisation | None = None
    boxes: list[list[tuple[Fraction, Fraction]]] | None = None   # per real point, per variable


def _poly(entry: list) -> list[int]:
    deg, coeffs = entry
    coeffs = [int(c) for c in coeffs]
    if deg >= 0 and len(coeffs) != deg + 1:
        raise MsolveOutputError(f"polynomial of degree {deg} with {len(coeffs)} coefficients")
    return coeffs


def _boxes(block: list) -> list[list[tuple[Fraction, Fraction]]]:
    count, points = block[0], block[1]
    if count != 1:
        raise MsolveOutputError(f"{count} lists of real points (msolve 0.10.1 prints one)")
    return [[(Fraction(lo), Fraction(hi)) for lo, hi in pt] for pt in points]


def parse_solutions(text: str) -> Output:
    """The output of `msolve -P 1` (or of the default, real roots only)."""
    data = parse_nested(text)
    if not data:
        raise MsolveOutputError("empty output")
    head = data[0]
    if head == -1:
        return Output(-1)
    if head == 1:
        return Output(None)
    if head != 0 or len(data) < 2:
        raise MsolveOutputError(f"unknown output head {data[:2]!r}")
    first = data[1]
    if len(first) >= 6 and isinstance(first[3], list):        # a parametrisation
        char, _nvars, degree, names, form, params = first[:6]
        if char != 0:
            raise MsolveOutputError(f"characteristic {char}, expected 0")
        if params[0] != 1:
            raise MsolveOutputError(f"{params[0]} parametrisations (msolve 0.10.1 prints one)")
        w, dw, coords = params[1]
        par = Parametrisation(int(degree), [str(n) for n in names], form, _poly(w), _poly(dw),
                              [(_poly(v), int(c)) for v, c in coords])
        if len(par.coordinates) != len(par.variables) - 1:
            raise MsolveOutputError(f"{len(par.coordinates)} coordinate polynomials for "
                                    f"{len(par.variables)} variables")
        boxes = _boxes(data[2]) if len(data) > 2 else None
        return Output(0, par, boxes)
    return Output(0, None, _boxes(first))


def parse_leading_monomials(text: str, names: tuple[str, ...]) -> list[tuple[int, ...]]:
    """`-g 1` output: the leading monomials as exponent tuples over `names`."""
    body = "\n".join(line for line in text.splitlines() if not line.lstrip().startswith("#"))
    body = body.strip()
    if body.endswith(":"):
        body = body[:-1]
    body = body.strip()
    if not (body.startswith("[") and body.endswith("]")):
        raise MsolveOutputError(f"leading monomials: unexpected text {body[:60]!r}")
    index = {n: k for k, n in enumerate(names)}
    out = []
    for mono in body[1:-1].split(","):
        mono = mono.strip()
        if not mono:
            continue
        exps = [0] * len(names)
        if mono != "1":
            for factor in mono.split("*"):
                name, _, power = factor.strip().partition("^")
                if name not in index:
                    raise MsolveOutputError(f"leading monomial {mono!r}: unknown {name!r}")
                exps[index[name]] += int(power) if power else 1
        out.append(tuple(exps))
    return out


def dimension_of(leading: list[tuple[int, ...]], n: int) -> int:
    """Krull dimension of an ideal from the leading monomials of a Gröbner basis: the largest
    set of variables in which no leading monomial lies (an independent set of the monomial
    ideal); -1 for the whole ring."""
    if any(not any(m) for m in leading):
        return -1
    supports = [frozenset(k for k, e in enumerate(m) if e) for m in leading]

    def free(subset: frozenset) -> bool:
        return not any(s <= subset for s in supports)

    from itertools import combinations

    for size in range(n, -1, -1):
        if any(free(frozenset(c)) for c in combinations(range(n), size)):
            return size
    return 0
