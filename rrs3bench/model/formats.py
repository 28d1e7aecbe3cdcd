"""Writers derived from the SymPy expressions: PHCpack and Bertini input, LaTeX, SymPy text.

PHCpack's parser reads `e`/`E` as an exponent marker and `i`/`I` as the imaginary unit, and
Bertini 2 refuses names that start with e, E, i, I, pi or Pi: variables whose names could be
misread are renamed on export (`export_names`), and the mapping goes with the text so solutions
can be mapped back.
"""

from __future__ import annotations

import keyword
import re

import sympy as sp
from sympy.printing.latex import LatexPrinter
from sympy.printing.str import StrPrinter

from .problem import PolynomialSystem

_PHC_SAFE = re.compile(r"^[a-df-hj-zA-DF-HJ-Z][a-df-hj-zA-DF-HJ-Z0-9_]*$")
_BERTINI_RESERVED = {"i", "I", "e", "E", "pi", "Pi"}
# Bertini 2's parser refuses a variable whose name starts with e, E, i, I, pi or Pi (checked:
# E1, ex, i1, Pi1, e_1 all stop the parser); PI1, pI1, x_i, xe are fine.
_BERTINI_SAFE = re.compile(r"^(?![eEiI]|[pP]i)[A-Za-z][A-Za-z0-9_]*$")


class _NumPrinter(StrPrinter):
    """Floats with all 17 significant digits, in plain exponent form; rationals as floats
    (neither PHCpack nor Bertini needs to divide)."""

    number = staticmethod(lambda x: repr(float(x)))    # how a non-integer number is written

    def _print_Float(self, expr: sp.Float) -> str:
        return self.number(float(expr))

    def _print_Rational(self, expr: sp.Rational) -> str:
        if expr.q == 1:
            return str(expr.p)
        return self.number(float(expr))

    def _print_Pow(self, expr: sp.Pow, rational: bool = False) -> str:
        base, exp = expr.as_base_exp()
        if exp.is_Integer and int(exp) > 0:
            return f"{self.parenthesize(base, 1000)}^{int(exp)}"
        return super()._print_Pow(expr, rational)


def bertini_number(x: float) -> str:
    """A float as Bertini 2's parser reads it: the mantissa needs a decimal point ("1e-05" is
    refused as an invalid integer) and the exponent no plus sign ("2.0e+10" stops the parser)."""
    r = repr(float(x))
    if "e" not in r:
        return r
    mant, exp = r.split("e")
    if "." not in mant:
        mant += ".0"
    return f"{mant}e{int(exp)}"


class _BertiniPrinter(_NumPrinter):
    """Numbers in the form Bertini 2's parser accepts (see `bertini_number`)."""

    number = staticmethod(bertini_number)


def _text(expr: sp.Expr, names: dict[sp.Symbol, sp.Symbol],
          printer: type[StrPrinter] = _NumPrinter) -> str:
    expr = sp.expand(expr).xreplace(names)
    # A rational coefficient would print as a division (y/3), which PHCpack misreads: floats.
    fractions = {r: sp.Float(r, 17) for r in expr.atoms(sp.Rational) if r.q != 1}
    return printer().doprint(expr.xreplace(fractions))


def export_names(names: tuple[str, ...], safe: re.Pattern, reserved: set[str] = frozenset(),
                 prefix: str = "v") -> dict[str, str]:
    """Map each variable to a name the target parser reads as intended (identity when safe)."""
    taken = {n for n in names if safe.match(n) and n not in reserved}
    out: dict[str, str] = {}
    k = 0
    for n in names:
        if n in taken:
            out[n] = n
            continue
        while True:
            k += 1
            cand = f"{prefix}{k}"
            if cand not in taken and cand not in names:
                break
        taken.add(cand)
        out[n] = cand
    return out


def _renaming(system: PolynomialSystem, mapping: dict[str, str]) -> dict[sp.Symbol, sp.Symbol]:
    return {s: sp.Symbol(mapping[s.name]) for s in system.symbols}


def phc_polynomials(system: PolynomialSystem) -> tuple[list[str], dict[str, str]]:
    """Each equation as a PHCpack polynomial string ending in ';', and the variable mapping."""
    mapping = export_names(system.variables, _PHC_SAFE, prefix="z")
    ren = _renaming(system, mapping)
    return [_text(e, ren) + ";" for e in system.equations], mapping


def to_phc(system: PolynomialSystem) -> str:
    """PHCpack input file: the number of equations, then one polynomial per line."""
    pols, _ = phc_polynomials(system)
    return f"{len(pols)}\n" + "\n".join(pols) + "\n"


def to_bertini(system: PolynomialSystem, with_config: bool = True) -> str:
    """Bertini input: optional CONFIG block, variable_group, function, one line per equation.

    with_config=True gives a Bertini input file (CONFIG ... END; INPUT ... END;);
    with_config=False only the system, the form `bertini.parse.system` reads."""
    mapping = bertini_names(system)
    ren = _renaming(system, mapping)
    fnames = [f"f{k + 1}" for k in range(len(system.equations))]
    body = [f"variable_group {', '.join(mapping[n] for n in system.variables)};",
            f"function {', '.join(fnames)};"]
    body += [f"{fn} = {bertini_expression(_text(e, ren, _BertiniPrinter))};"
             for fn, e in zip(fnames, system.equations, strict=True)]
    text = "\n".join(body) + "\n"
    if with_config:
        text = "CONFIG\nEND;\nINPUT\n" + text + "END;\n"
    return text


def bertini_expression(text: str) -> str:
    """Work around Bertini 2.0.0's parser, which reads a leading unary minus before a variable as
    negating the whole expression ("-a*b + c" as -(a*b + c), "-a + c" as -(a + c)); a minus before
    a number is read correctly ("-2.5*a*b + c"), so a leading "-x" is written "-1*x"."""
    if text.startswith("-") and not re.match(r"-\s*[0-9.]", text):
        return "-1*" + text[1:].lstrip()
    return text


def bertini_input_section(text: str) -> str:
    """The system part of a Bertini input file (between INPUT and its END;), which is what
    `bertini.parse.system` reads: it does not take the CONFIG block. Text without an INPUT
    section is returned as it is."""
    m = re.search(r"^\s*INPUT\s*$(.*?)^\s*END\s*;\s*$", text, re.M | re.S)
    return m.group(1).lstrip("\n") if m else text


def bertini_names(system: PolynomialSystem) -> dict[str, str]:
    return export_names(system.variables, _BERTINI_SAFE, _BERTINI_RESERVED, prefix="v")


def renamed(mapping: dict[str, str]) -> str | None:
    """A note on renamed variables ("z1 = e, ..."), or None when none was renamed."""
    pairs = [f"{new} = {old}" for old, new in mapping.items() if old != new]
    return ", ".join(pairs) if pairs else None


class _LatexNumbers(LatexPrinter):
    """Floats shortest (`repr`, or `sig` significant digits), exponents as ·10^k."""

    def __init__(self, sig: int | None = None) -> None:
        super().__init__()
        self.sig = sig

    def _print_Float(self, expr: sp.Float) -> str:
        x = float(expr)
        r = repr(x) if self.sig is None else f"{x:.{self.sig}g}"
        if "e" not in r:
            return r
        mant, exp = r.split("e")
        return f"{mant} \\cdot 10^{{{int(exp)}}}"


def to_latex(system: PolynomialSystem, sig: int | None = None) -> str:
    """The equations as a LaTeX `aligned` block (for GitHub's math rendering); floats shortest
    round-trip, or rounded to `sig` significant digits."""
    pr = _LatexNumbers(sig)
    rows = [f"f_{{{k + 1}}} &= {pr.doprint(e)} = 0" for k, e in enumerate(system.equations)]
    return "\\begin{aligned}\n" + " \\\\\n".join(rows) + "\n\\end{aligned}\n"


_PY_TAKEN = {"symbols", "Rational", "equations"}


def python_names(names: tuple[str, ...]) -> dict[str, str]:
    """A Python name for each variable: keywords and the script's own names get a trailing _."""
    out: dict[str, str] = {}
    for n in names:
        cand = n
        while keyword.iskeyword(cand) or cand in _PY_TAKEN or cand in out.values() or \
                (cand != n and cand in names):
            cand += "_"
        out[n] = cand
    return out


class _SympyPrinter(StrPrinter):
    """Python source: floats shortest (`repr`), rationals as Rational(p, q)."""

    def _print_Float(self, expr: sp.Float) -> str:
        return repr(float(expr))

    def _print_Rational(self, expr: sp.Rational) -> str:
        return str(expr.p) if expr.q == 1 else f"Rational({expr.p}, {expr.q})"


def to_sympy(system: PolynomialSystem) -> str:
    """Python text that rebuilds the system in SymPy (symbols keep their names; Python keywords
    such as `lambda` get a Python name with a trailing _)."""
    py = python_names(system.variables)
    ren = {s: sp.Symbol(py[s.name]) for s in system.symbols}
    pr = _SympyPrinter()
    body = [f"    {pr.doprint(e.xreplace(ren))}," for e in system.equations]
    uses_rational = any("Rational(" in b for b in body)    # y/3 needs none: Symbol/int is exact
    lines = ["from sympy import " + ("Rational, symbols" if uses_rational else "symbols"),
             f"{', '.join(py[n] for n in system.variables)}{',' if system.n == 1 else ''} = "
             f"symbols({' '.join(system.variables)!r})",
             "equations = ["] + body + ["]"]
    return "\n".join(lines) + "\n"
