"""Write solutions in PHCpack's format: the `THE SOLUTIONS :` section that `phc` writes after a
system, which phc, phcpy and rrs3bench.model.phcfile read back.

Each block is `solution k :`, `t : re im`, `m : multiplicity`, `the solution for t :`, one
` name : re im` line per variable and `== err : e = rco : r = res : s ==`. Coordinates carry 17
significant digits (a double read back is the same double); PHCpack itself prints 15.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

SEPARATOR = "=" * 59


@dataclass(frozen=True)
class PhcPoint:
    """One solution to write: coordinates in the order of the names given with it, the
    multiplicity, and PHCpack's diagnostics (err: error estimate, rco: inverse condition
    number of the Jacobian, res: max-norm of the residual)."""

    values: Sequence[complex]
    m: int = 1
    err: float = 0.0
    rco: float = 1.0
    res: float = 0.0


def _num(x: float) -> str:
    return f"{float(x): .16E}"


def _pair(z: complex) -> str:
    z = complex(z)
    return f"{_num(z.real)}  {_num(z.imag)}"


def _diag(x: float) -> str:
    return f"{float(x): .3E}"


def solution_section(names: Sequence[str], points: Sequence[PhcPoint]) -> str:
    """`THE SOLUTIONS :`, `N n`, then one block per point (names: as the file's system writes
    the variables)."""
    lines = ["THE SOLUTIONS :", f"{len(points)} {len(names)}", SEPARATOR]
    width = max((len(n) for n in names), default=1)
    for k, p in enumerate(points, 1):
        if len(p.values) != len(names):
            raise ValueError(f"solution {k} has {len(p.values)} coordinates, not {len(names)}")
        lines += [f"solution {k} :", f"t : {_pair(1.0)}", f"m : {int(p.m)}",
                  "the solution for t :"]
        lines += [f" {n:<{width}} : {_pair(z)}" for n, z in zip(names, p.values, strict=True)]
        lines.append(f"== err : {_diag(p.err)} = rco : {_diag(p.rco)} = res : "
                     f"{_diag(p.res)} ==")
    return "\n".join(lines) + "\n"


def phc_file(polynomials: Sequence[str], names: Sequence[str], points: Sequence[PhcPoint],
             text: str = "") -> str:
    """A whole PHCpack file: the number of equations, the polynomials (each ending in ';',
    in PHCpack's syntax), free text, then the solutions."""
    head = f"{len(polynomials)}\n" + "\n".join(polynomials) + "\n"
    body = "\n".join(line for line in text.splitlines()
                     if not line.strip().upper().startswith("THE SOLUTIONS"))
    return head + ("\n" + body.rstrip() + "\n" if body.strip() else "") + "\n" + \
        solution_section(names, points)
