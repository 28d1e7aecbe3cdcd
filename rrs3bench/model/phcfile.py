"""Read a polynomial system in PHCpack's input format (design.md § PHCpack files).

Layout: the number of equations n (optionally the number of variables) on the first line, then
exactly n polynomials each ended by ';' (over any number of lines), then free text (title, root
counts, references; it may itself contain ';'), and optionally a solution section ("THE
SOLUTIONS :" or "THE GENERATING SOLUTIONS :", "N n", then N blocks).

Numbers are read exactly: a decimal or E-notation literal becomes the rational it denotes, so the
coefficients are those printed in the file. `i` and `I` are the imaginary unit (PHCpack's
convention); every other name is a variable, case-sensitive (`e` and `t` included: an `e`/`E` is
an exponent only right after a numeral). Variables are in the order of first appearance, which
is also the order of PHCpack's own solution listings.

Every problem is an `InputError` naming the file and the line and what was expected.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from fractions import Fraction
from pathlib import Path

import sympy as sp

from ..errors import InputError

_INT_LINE = re.compile(r"^\s*(\d+)(?:\s+(\d+))?\s*$")
_TOKEN = re.compile(r"""
    (?P<ws>\s+)
  | (?P<num>(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?)
  | (?P<name>[A-Za-z_][A-Za-z0-9_]*)
  | (?P<op>\*\*|[-+*/^()])
""", re.X)
_SOL_HEAD = re.compile(r"^\s*THE\s+(GENERATING\s+)?SOLUTIONS\s*:\s*(\(generating\))?\s*$", re.I)
_FLOAT = r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?"
_VALUE_LINE = re.compile(rf"^\s*(\S+)\s*:\s*({_FLOAT})\s+({_FLOAT})\s*$")
_DIAG = re.compile(rf"^\s*==\s*err\s*:\s*({_FLOAT})\s*=\s*rco\s*:\s*({_FLOAT})\s*=\s*res\s*:"
                   rf"\s*({_FLOAT})\s*(?:=[^=]*)?==\s*$")
# "solution 3 :", "solution : 3 :   start residual : ...", "== 3 =  #step : ... =="
_BLOCK_HEAD = re.compile(r"^\s*(?:solution\s*:?\s*(\d+)\s*:|==\s*(\d+)\s*=)")
IMAGINARY = ("i", "I")


@dataclass(frozen=True)
class PhcSolution:
    """One listed solution: coordinates in the file's variable order and PHCpack's diagnostics
    (err, rco, res: None in older files without the `== err` line)."""

    values: tuple[complex, ...]
    t: complex
    m: int
    err: float | None = None
    rco: float | None = None
    res: float | None = None
    line: int = 0


@dataclass(frozen=True)
class PhcFile:
    """A parsed PHCpack file: the system (exact SymPy expressions), its free text, the root
    counts stated in that text, and the listed solutions."""

    file: str
    variables: tuple[str, ...]
    equations: tuple[sp.Expr, ...]
    text: str
    counts: dict[str, int] = field(default_factory=dict)
    solutions: tuple[PhcSolution, ...] = ()
    generating: bool = False          # the listed solutions generate the rest by symmetry
    has_solutions: bool = False

    @property
    def symbols(self) -> tuple[sp.Symbol, ...]:
        return tuple(sp.Symbol(v) for v in self.variables)

    @property
    def real_coefficients(self) -> bool:
        return all(not e.has(sp.I) for e in self.equations)


# ----------------------------------------------------------------------------- recognition

def looks_like_phc(path: str | Path) -> bool:
    """A file (not .toml) whose first non-blank line is one or two integers."""
    p = Path(path)
    if p.suffix.lower() == ".toml" or not p.is_file():
        return False
    try:
        with p.open("rb") as fh:
            head = fh.read(4096)
    except OSError:
        return False
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        return False
    for line in text.splitlines():
        if line.strip():
            return bool(_INT_LINE.match(line))
    return False


# ----------------------------------------------------------------------------- reading

def read_phc(path: str | Path, label: str | None = None) -> PhcFile:
    """Read and parse a PHCpack file (label: how errors name it, default the path)."""
    label = str(path) if label is None else label
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise InputError(label, None, f"cannot read file: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        raise InputError(label, None, "not a UTF-8 text file") from None
    return parse_phc(text, label)


def parse_phc(text: str, file: str) -> PhcFile:
    """Parse the text of a PHCpack file."""
    lines = text.splitlines()
    first = next((k for k, ln in enumerate(lines) if ln.strip()), None)
    if first is None:
        raise InputError(file, None, "empty file (expected the number of equations on the "
                                     "first line)")
    m = _INT_LINE.match(lines[first])
    if not m:
        raise InputError(file, f"line {first + 1}", f"expected the number of equations (one or "
                                                    f"two integers), got {lines[first].strip()!r}")
    n = int(m.group(1))
    nvars = int(m.group(2)) if m.group(2) else n
    if n == 0:
        raise InputError(file, f"line {first + 1}", "the number of equations is 0")
    # Offsets of the lines so that a character position maps to its line number.
    body_start = sum(len(ln) + 1 for ln in lines[:first + 1])
    body = "\n".join(lines)[body_start:] if body_start <= len(text) else ""
    parser = _PolyParser(file, body, first + 2)
    eqs: list[sp.Expr] = []
    for k in range(n):
        eqs.append(parser.polynomial(k + 1, n))
    order = parser.names
    if len(order) != nvars:
        what = (f"{len(order)} variables ({', '.join(order)})" if len(order) <= 12
                else f"{len(order)} variables")
        declared = (f"the first line declares {nvars} variables" if m.group(2)
                    else f"the first line declares {n} equations")
        raise InputError(file, f"line {first + 1}", f"{declared}, but the {n} polynomials "
                                                    f"use {what}")
    if nvars != n:
        raise InputError(file, f"line {first + 1}", f"{n} equations in {nvars} variables: only "
                                                    f"square systems")
    for k, e in enumerate(eqs):
        if e == 0:
            raise InputError(file, f"polynomial {k + 1}", "is identically zero")
    rest_line = parser.line
    rest = "\n".join(lines[rest_line - 1:]) if rest_line - 1 < len(lines) else ""
    sols, generating, has = _solutions(file, lines, rest_line, order)
    return PhcFile(file, tuple(order), tuple(eqs), rest, _counts(rest), tuple(sols),
                   generating, has)


class _PolyParser:
    """Recursive descent over the polynomial part, exact arithmetic, line numbers kept."""

    def __init__(self, file: str, body: str, line: int) -> None:
        self.file = file
        self.body = body
        self.pos = 0
        self.line = line
        self.names: list[str] = []
        self.symbols: dict[str, sp.Symbol] = {}
        self.tok: tuple[str, str, int] | None = None
        self._next()

    # -- tokens
    def _next(self) -> None:
        while self.pos < len(self.body):
            ch = self.body[self.pos]
            if ch == ";":
                self.tok = ("end", ";", self.line)
                self.pos += 1
                return
            m = _TOKEN.match(self.body, self.pos)
            if not m:
                self.tok = ("bad", ch, self.line)
                return
            self.pos = m.end()
            if m.lastgroup == "ws":
                self.line += m.group().count("\n")
                continue
            self.tok = (m.lastgroup, m.group(), self.line)
            return
        self.tok = ("eof", "", self.line)

    def _fail(self, expected: str) -> InputError:
        kind, val, line = self.tok
        got = {"eof": "the end of the file", "end": "';'"}.get(kind, repr(val))
        if kind == "bad":
            got = f"the symbol {val!r}"
        return InputError(self.file, f"line {line}", f"{self.where}: expected {expected}, "
                                                     f"got {got}")

    # -- grammar
    def polynomial(self, k: int, n: int) -> sp.Expr:
        self.where = f"polynomial {k} of {n}"
        if self.tok[0] == "eof":
            raise InputError(self.file, f"line {self.tok[2]}",
                             f"truncated: expected {n} polynomials ended by ';', found {k - 1}")
        if self.tok[0] == "end":
            raise self._fail("a polynomial")
        e = self._sum()
        if self.tok[0] != "end":
            if self.tok[0] == "eof":
                raise InputError(self.file, f"line {self.tok[2]}",
                                 f"truncated: polynomial {k} of {n} has no ending ';'")
            raise self._fail("an operator (+ - * / ^ **) or ';'")
        self._next()
        return sp.expand(e)

    def _sum(self) -> sp.Expr:
        terms = [self._term()]
        while self.tok[0] == "op" and self.tok[1] in "+-":
            sign = self.tok[1]
            self._next()
            t = self._term()
            terms.append(-t if sign == "-" else t)
        return sp.Add(*terms)

    def _term(self) -> sp.Expr:
        val = self._signed()
        while self.tok[0] == "op" and self.tok[1] in ("*", "/"):
            op = self.tok[1]
            self._next()
            f = self._signed()
            if op == "*":
                val = val * f
            else:
                if f.free_symbols:
                    raise InputError(self.file, f"line {self.tok[2]}",
                                     f"{self.where}: division by a non-constant")
                if f == 0:
                    raise InputError(self.file, f"line {self.tok[2]}",
                                     f"{self.where}: division by zero")
                val = val / f
        return val

    def _signed(self) -> sp.Expr:
        if self.tok[0] == "op" and self.tok[1] in "+-":
            sign = self.tok[1]
            self._next()
            f = self._signed()
            return -f if sign == "-" else f
        return self._power()

    def _power(self) -> sp.Expr:
        base = self._primary()
        if self.tok[0] == "op" and self.tok[1] in ("**", "^"):
            self._next()
            paren = self.tok[0] == "op" and self.tok[1] == "("
            if paren:
                self._next()
            if self.tok[0] != "num" or not self.tok[1].isdigit():
                raise self._fail("a non-negative integer exponent")
            exp = int(self.tok[1])
            self._next()
            if paren:
                if not (self.tok[0] == "op" and self.tok[1] == ")"):
                    raise self._fail("')'")
                self._next()
            return base ** exp
        return base

    def _primary(self) -> sp.Expr:
        kind, val, line = self.tok
        if kind == "num":
            self._next()
            return exact_number(val)
        if kind == "name":
            self._next()
            if self.tok[0] == "op" and self.tok[1] == "(":
                raise InputError(self.file, f"line {line}", f"{self.where}: unknown function "
                                                            f"{val!r} (a polynomial has none)")
            if val in IMAGINARY:
                return sp.I
            if val not in self.symbols:
                self.symbols[val] = sp.Symbol(val)
                self.names.append(val)
            return self.symbols[val]
        if kind == "op" and val == "(":
            self._next()
            e = self._sum()
            if not (self.tok[0] == "op" and self.tok[1] == ")"):
                raise self._fail("')'")
            self._next()
            return e
        raise self._fail("a number, a variable or '('")


def exact_number(text: str) -> sp.Rational:
    """A decimal or E-notation literal as the exact rational it denotes."""
    f = Fraction(text)
    return sp.Rational(f.numerator, f.denominator)


# ----------------------------------------------------------------------------- free text

_COUNT_PATTERNS = (
    ("D", re.compile(r"^\s*total\s+degree\s*:(.*)$", re.I | re.M)),
    ("bz", re.compile(r"^\s*(?:\d+|m)-homogeneous\s+Bezout\s+(?:number|bound)\s*:(.*)$",
                      re.I | re.M)),
    ("bs", re.compile(r"^\s*(?:generali[sz]ed|general\s+linear-product)\s+Bezout\s+"
                      r"(?:number|bound)\s*:(.*)$", re.I | re.M)),
    ("mv", re.compile(r"^\s*mixed\s+volume\s*:(.*)$", re.I | re.M)),
)


def _counts(text: str) -> dict[str, int]:
    """Root counts the free text states (first occurrence of each kind; in "6! = 720" the value
    the plain integer side: 720; in "156 = 13*12": 156)."""
    out: dict[str, int] = {}
    for key, pat in _COUNT_PATTERNS:
        m = pat.search(text)
        if m:
            sides = [x.strip() for x in m.group(1).split("=")]
            plain = [x for x in sides if x.isdigit()]
            if plain:
                out[key] = int(plain[-1])
    return out


# ----------------------------------------------------------------------------- solutions

def _solutions(file: str, lines: list[str], start: int, names: list[str]
               ) -> tuple[list[PhcSolution], bool, bool]:
    """The solution section after line `start` (1-based), if any."""
    head = None
    for k in range(start - 1, len(lines)):
        m = _SOL_HEAD.match(lines[k])
        if m:
            head = k
            generating = bool(m.group(1) or m.group(2))
            break
    if head is None:
        return [], False, False
    k = head + 1
    while k < len(lines) and not lines[k].strip():
        k += 1
    return _solution_list(file, lines, k, names, f"after {lines[head].strip()!r}"), \
        generating, True


def _solution_list(file: str, lines: list[str], k: int, names: list[str] | tuple[str, ...],
                   after: str) -> list[PhcSolution]:
    """The list that starts with its 'N n' line at index k (0-based)."""
    m = _INT_LINE.match(lines[k]) if k < len(lines) else None
    if not m or not m.group(2):
        got = repr(lines[k].strip()) if k < len(lines) else "the end of the file"
        raise InputError(file, f"line {min(k, len(lines) - 1) + 1}",
                         f"expected 'N n' (the number of solutions and of variables) "
                         f"{after}, got {got}")
    count, dim = int(m.group(1)), int(m.group(2))
    if dim != len(names):
        raise InputError(file, f"line {k + 1}", f"the solutions have {dim} coordinates, the "
                                                f"system {len(names)} variables")
    r = _SolReader(file, lines, k + 1, list(names))
    return [r.block(j + 1, count) for j in range(count)]


def read_solutions(path: str | Path, names: tuple[str, ...] | list[str],
                   label: str | None = None) -> list[PhcSolution]:
    """The solutions listed in a PHCpack file, coordinates in the order of `names`: a whole
    file (a system, then `THE SOLUTIONS :`, as phc and `solve --phc` write it) or a bare
    solution list (`N n`, then the blocks, optionally after `THE SOLUTIONS :`), its lines
    keyed by variable name."""
    label = str(path) if label is None else label
    try:
        text = Path(path).read_bytes().decode("utf-8")
    except OSError as exc:
        raise InputError(label, None, f"cannot read file: {exc.strerror or exc}") from None
    except UnicodeDecodeError:
        raise InputError(label, None, "not a UTF-8 text file") from None
    lines = text.splitlines()
    filled = [k for k, ln in enumerate(lines) if ln.strip()]
    if not filled:
        raise InputError(label, None, "empty file (expected a solution list)")
    first = filled[0]
    if _SOL_HEAD.match(lines[first]):
        if len(filled) < 2:
            raise InputError(label, f"line {first + 1}", "no 'N n' line after "
                                                         f"{lines[first].strip()!r}")
        return _solution_list(label, lines, filled[1], names,
                              f"after {lines[first].strip()!r}")
    m = _INT_LINE.match(lines[first])
    nxt = lines[filled[1]] if len(filled) > 1 else ""
    if m and m.group(2) and (set(nxt.strip()) == {"="} or _BLOCK_HEAD.match(nxt)):
        return _solution_list(label, lines, first, names, "on the first line")
    pf = parse_phc(text, label)
    if not pf.has_solutions:
        raise InputError(label, None, "lists no solutions (no 'THE SOLUTIONS :' section)")
    if sorted(pf.variables) != sorted(names):
        raise InputError(label, None, f"its variables {', '.join(pf.variables)} are not "
                                      f"{', '.join(names)}")
    order = [pf.variables.index(n) for n in names]
    return [replace(s, values=tuple(s.values[j] for j in order)) for s in pf.solutions]


class _SolReader:
    def __init__(self, file: str, lines: list[str], k: int, names: list[str]) -> None:
        self.file, self.lines, self.k, self.names = file, lines, k, names
        self.index = {n: j for j, n in enumerate(names)}

    def _skip(self) -> None:
        while self.k < len(self.lines) and (not self.lines[self.k].strip()
                                            or set(self.lines[self.k].strip()) == {"="}):
            self.k += 1

    def _line(self, expected: str, j: int, count: int) -> str:
        if self.k >= len(self.lines):
            raise InputError(self.file, f"line {len(self.lines)}",
                             f"truncated: solution {j} of {count}: expected {expected}, got "
                             f"the end of the file")
        ln = self.lines[self.k]
        self.k += 1
        return ln

    def _fail(self, j: int, count: int, expected: str) -> InputError:
        return InputError(self.file, f"line {self.k}", f"solution {j} of {count}: expected "
                                                       f"{expected}, got "
                                                       f"{self.lines[self.k - 1].strip()!r}")

    def block(self, j: int, count: int) -> PhcSolution:
        self._skip()
        start = self.k + 1
        ln = self._line(f"'solution {j} :'", j, count)
        if not _BLOCK_HEAD.match(ln):
            raise self._fail(j, count, f"'solution {j} :'")
        ln = self._line("'t : re im'", j, count)
        mt = _VALUE_LINE.match(ln)
        if mt and mt.group(1) == "t":
            t = complex(float(mt.group(2)), float(mt.group(3)))
            ln = self._line("'m : k'", j, count)
        elif re.match(r"^\s*m\s*:", ln):        # some files omit the t line
            t = complex(1.0, 0.0)
        else:
            raise self._fail(j, count, "'t : re im'")
        mm = re.match(r"^\s*m\s*:\s*(-?\d+)(?:\s|$)", ln)
        if not mm:
            raise self._fail(j, count, "'m : k' (the multiplicity)")
        mult = int(mm.group(1))
        ln = self._line("'the solution for t :'", j, count)
        if not re.match(r"^\s*the\s+solution\s+for\s+t\s*:\s*$", ln):
            raise self._fail(j, count, "'the solution for t :'")
        vals: list[complex | None] = [None] * len(self.names)
        for _ in self.names:
            ln = self._line("'name : re im'", j, count)
            mv = _VALUE_LINE.match(ln)
            if not mv:
                raise self._fail(j, count, "'name : re im' (one line per variable)")
            name = mv.group(1)
            if name not in self.index:
                raise self._fail(j, count, f"a variable of the system, not {name!r}")
            if vals[self.index[name]] is not None:
                raise self._fail(j, count, f"each variable once ({name!r} repeated)")
            vals[self.index[name]] = complex(float(mv.group(2)), float(mv.group(3)))
        err = rco = res = None
        if self.k < len(self.lines) and self.lines[self.k].lstrip().startswith("== err"):
            ln = self._line("'== err : ... ==' ", j, count)
            md = _DIAG.match(ln)
            if not md:
                raise self._fail(j, count, "'== err : e = rco : r = res : s =='")
            err, rco, res = (float(md.group(g)) for g in (1, 2, 3))
        return PhcSolution(tuple(vals), t, mult, err, rco, res, start)
