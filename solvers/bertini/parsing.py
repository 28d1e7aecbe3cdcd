"""SymPy system -> Bertini 2 System, checked.

`bertini.parse.system` does not raise on bad input: it prints "System parser could not complete
parsing" and returns a half-built System (whose use may raise or crash). So the parser's output
is captured at the descriptor level, and the parsed system is evaluated at a seeded random
complex point against SymPy; any message or mismatch raises `BertiniInputError`.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rrs3bench.model.formats import bertini_names, to_bertini
from rrs3bench.model.problem import PolynomialSystem

from .capture import captured_fds

#: Relative agreement required between Bertini's and SymPy's values at the check point,
#: relative to the sum of the absolute values of each polynomial's terms there.
CHECK_TOL = 1e-10
_PARSER_COMPLAINTS = ("could not complete parsing", "parser error", "error", "could not be")


class BertiniInputError(RuntimeError):
    """Bertini 2 did not read the system as written."""


def abs_values(system: PolynomialSystem, x: np.ndarray) -> np.ndarray:
    """For each equation, the sum of |coefficient| · |monomial| at x: the size a rounding error
    of its evaluation is relative to."""
    ax = np.abs(np.asarray(x, dtype=complex))
    out = []
    for p in system.polys:
        s = 0.0
        for exps, c in p.terms():
            s += abs(complex(c)) * float(np.prod(ax ** np.array(exps, dtype=float)))
        out.append(s)
    return np.array(out)


def check_point(system: PolynomialSystem, seed: int) -> np.ndarray:
    """A seeded random complex point of modulus about the case's length scale."""
    rng = np.random.default_rng([int(seed), 20261212])
    z = rng.normal(size=system.n) + 1j * rng.normal(size=system.n)
    return system.scale * z / np.sqrt(2.0)


def parse_checked(text: str, system: PolynomialSystem, seed: int) -> tuple[Any, dict[str, Any]]:
    """Parse Bertini text (variables in `system.variables` order, possibly renamed) and check it
    against `system`; returns (bertini System, facts about the check)."""
    import bertini

    with captured_fds() as out:
        try:
            parsed = bertini.parse.system(text)
        except RuntimeError as exc:        # e.g. a number such as 1e-05 ("not a valid integer")
            parsed, raised = None, str(exc)
        else:
            raised = ""
    printed = " ".join((out.text + " " + raised).split())
    if parsed is None or any(c in printed.lower() for c in _PARSER_COMPLAINTS):
        raise BertiniInputError(f"Bertini 2's parser did not read the system: {printed[:300]}")
    try:
        str(parsed)     # raises on a declared but undefined function, where eval would crash
    except RuntimeError as exc:
        raise BertiniInputError(f"Bertini 2 parsed an incomplete system: {exc}") from None
    nv, nf = parsed.num_variables(), parsed.num_functions()
    if (nv, nf) != (system.n, len(system.equations)):
        raise BertiniInputError(f"Bertini 2 read {nf} functions in {nv} variables; the system "
                                f"has {len(system.equations)} in {system.n}")
    x = check_point(system, seed)
    try:
        with captured_fds():
            got = np.asarray(parsed.eval(x), dtype=complex)
    except RuntimeError as exc:
        raise BertiniInputError(f"Bertini 2 cannot evaluate the parsed system: {exc}") from None
    want = np.asarray(system.residual(x), dtype=complex)
    size = np.maximum(abs_values(system, x), 1e-300)
    err = np.abs(got - want) / size
    worst = int(np.argmax(err))
    if not np.all(np.isfinite(err)) or err[worst] > CHECK_TOL:
        raise BertiniInputError(
            f"Bertini 2 read equation {worst + 1} differently from SymPy: at the check point "
            f"it gives {got[worst]:.6g}, SymPy {want[worst]:.6g} (relative difference "
            f"{err[worst]:.2g} > {CHECK_TOL:g})")
    return parsed, {"check_max_rel_diff": float(np.max(err))}


def system_text(system: PolynomialSystem) -> tuple[str, dict[str, str]]:
    """The text handed to `bertini.parse.system` (no CONFIG block) and the variable renaming."""
    return to_bertini(system, with_config=False), bertini_names(system)
