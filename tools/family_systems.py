"""Write benchmark systems from their families' formulas as case files: a held-out set of
systems the homotopy was not tuned on (sizes and variants that PHCpack's demo database does
not hold), for the corpus bench of docs/benchmarks.md.

    python tools/family_systems.py -o FOLDER            # the held-out dozen
    python tools/family_systems.py -o FOLDER noon6 eco9  # some of them
    rrs3bench bench --random 0 --no-parameter --solver phcpy --corpus --corpus-dir FOLDER

Every system is written from its formula (noon-n, katsura-n, cyclic-n, eco-n, chandra-n,
reimer-n, Broyden's tridiagonal system) or drawn from a seeded random generator (dense and
sparse systems with small integer coefficients, cyclic-n with random coefficients and
scaled variables). No file states a solution count: the truth is what the solvers find
(phcpy's regular points, the verdict's bounds).
"""

from __future__ import annotations

import argparse
import random
import sys
from collections.abc import Callable
from fractions import Fraction
from pathlib import Path

Family = Callable[[], tuple[list[str], list[str], str]]


def _prod(xs: list[str]) -> str:
    return "*".join(xs)


def noon(n: int) -> tuple[list[str], list[str], str]:
    x = [f"x{i}" for i in range(1, n + 1)]
    eqs = [f"{x[i]}*({' + '.join(f'{x[j]}**2' for j in range(n) if j != i)}) - 11/10*{x[i]} + 1"
           for i in range(n)]
    return x, eqs, f"Noonburg's neural network, n = {n}"


def katsura(n: int) -> tuple[list[str], list[str], str]:
    u = [f"u{i}" for i in range(n + 1)]

    def uu(k: int) -> str | None:
        return u[abs(k)] if abs(k) <= n else None

    eqs = [f"{u[0]} + 2*({' + '.join(u[1:])}) - 1"]
    for k in range(n):
        terms = [f"{uu(m)}*{uu(k - m)}" for m in range(-n, n + 1)
                 if uu(m) is not None and uu(k - m) is not None]
        eqs.append(f"{' + '.join(terms)} - {u[k]}")
    return u, eqs, f"Katsura's magnetism model, n = {n}"


def cyclic(n: int) -> tuple[list[str], list[str], str]:
    x = [f"x{i}" for i in range(1, n + 1)]
    eqs = [" + ".join(_prod([x[(i + j) % n] for j in range(k)]) for i in range(n))
           for k in range(1, n)]
    return x, eqs + [f"{_prod(x)} - 1"], f"cyclic {n}-roots"


def eco(n: int) -> tuple[list[str], list[str], str]:
    x = [f"x{i}" for i in range(1, n + 1)]
    eqs = []
    for k in range(1, n):
        inner = [x[k - 1]] + [f"{x[i]}*{x[i + k]}" for i in range(n - k - 1)]
        eqs.append(f"({' + '.join(inner)})*{x[n - 1]} - {k}")
    eqs.append(f"{' + '.join(x[:n - 1])} + 1")
    return x, eqs, f"Morgan's economics model eco-{n}"


def chandra(n: int, c: Fraction = Fraction(51234, 100000)) -> tuple[list[str], list[str], str]:
    h = [f"H{i}" for i in range(1, n + 1)]
    eqs = []
    for i in range(1, n + 1):
        inner = ["1"] + [f"{Fraction(i, i + j)}*{h[j - 1]}" for j in range(1, n)]
        eqs.append(f"{2 * n}*{h[i - 1]} - {c}*{h[i - 1]}*({' + '.join(inner)}) - {2 * n}")
    return h, eqs, f"Chandrasekhar's H-equation, n = {n}, c = {float(c)}"


def reimer(n: int) -> tuple[list[str], list[str], str]:
    x = [f"x{i}" for i in range(1, n + 1)]
    eqs = [" + ".join(f"{'-' if i % 2 else ''}2*{x[i]}**{k}" for i in range(n)).replace("+ -", "- ")
           + " - 1" for k in range(2, n + 2)]
    return x, eqs, f"Reimer's system, n = {n}"


def broyden(n: int) -> tuple[list[str], list[str], str]:
    x = [f"x{i}" for i in range(1, n + 1)]
    eqs = []
    for i in range(n):
        left = f" - {x[i - 1]}" if i > 0 else ""
        right = f" - 2*{x[i + 1]}" if i < n - 1 else ""
        eqs.append(f"(3 - 2*{x[i]})*{x[i]}{left}{right} + 1")
    return x, eqs, f"Broyden's tridiagonal system, n = {n}"


def _coef(rng: random.Random) -> str:
    return str(rng.choice([c for c in range(-9, 10) if c]))


def random_dense(n: int, degree: int, seed: int) -> tuple[list[str], list[str], str]:
    """n equations, each with every monomial of degree <= `degree`, integer coefficients."""
    rng = random.Random(seed)
    x = [f"x{i}" for i in range(1, n + 1)]
    monos = _monomials(n, degree)
    eqs = [" + ".join(f"({_coef(rng)})*{_mono(x, m)}" for m in monos) for _ in range(n)]
    return x, eqs, f"dense random system, n = {n}, degree {degree}, seed {seed}"


def random_sparse(n: int, degree: int, terms: int, seed: int) -> tuple[list[str], list[str], str]:
    """n equations with `terms` random monomials of degree <= `degree` each, plus a constant:
    a mixed volume far below the Bezout number."""
    rng = random.Random(seed)
    x = [f"x{i}" for i in range(1, n + 1)]
    monos = [m for m in _monomials(n, degree) if sum(m)]
    eqs = []
    for _ in range(n):
        pick = rng.sample(monos, terms)
        eqs.append(" + ".join(f"({_coef(rng)})*{_mono(x, m)}" for m in pick) + f" + {_coef(rng)}")
    return x, eqs, f"sparse random system, n = {n}, degree {degree}, {terms} terms, seed {seed}"


def cyclic_scaled(n: int, seed: int) -> tuple[list[str], list[str], str]:
    """cyclic-n with random coefficients, its variables scaled by 10^k (k in -2..2): generic
    coefficients (all mixed-volume-many roots regular) on a badly scaled system."""
    rng = random.Random(seed)
    x = [f"x{i}" for i in range(1, n + 1)]
    scale = [Fraction(10) ** rng.randint(-2, 2) for _ in range(n)]
    eqs = []
    for k in range(1, n + 1):
        terms = []
        for i in range(n if k < n else 1):
            idx = [(i + j) % n for j in range(k)]
            c = Fraction(rng.choice([c for c in range(-9, 10) if c]))
            for j in idx:
                c *= scale[j]
            terms.append(f"({c})*{_prod([x[j] for j in idx])}")
        eqs.append(" + ".join(terms) + f" + ({_coef(rng)})")
    return x, eqs, (f"cyclic-{n} with random coefficients and variables scaled by "
                    f"10^-2..10^2, seed {seed}")


def _monomials(n: int, degree: int) -> list[tuple[int, ...]]:
    if n == 0:
        return [()]
    return [(d,) + rest for d in range(degree + 1) for rest in _monomials(n - 1, degree - d)]


def _mono(x: list[str], m: tuple[int, ...]) -> str:
    parts = [v if e == 1 else f"{v}**{e}" for v, e in zip(x, m, strict=True) if e]
    return "*".join(parts) or "1"


#: the held-out set: 4 to 10 variables, up to 924 roots, none of them a demo-database file
HELD_OUT: dict[str, Family] = {
    "noon6": lambda: noon(6),
    "katsura4": lambda: katsura(4),
    "eco9": lambda: eco(9),
    "eco10": lambda: eco(10),
    "chandra7": lambda: chandra(7),
    "chandra8": lambda: chandra(8),
    "reimer4": lambda: reimer(4),
    "broyden8": lambda: broyden(8),
    "dense5q": lambda: random_dense(5, 2, seed=1),
    "dense4c": lambda: random_dense(4, 3, seed=2),
    "sparse7": lambda: random_sparse(7, 3, 4, seed=3),
    "cyclic7s": lambda: cyclic_scaled(7, seed=4),
}


def write_case(folder: Path, name: str, family: Family) -> Path:
    variables, equations, description = family()
    lines = [f'name = "{name}"', f'description = "{description}"',
             'source = "rrs3bench tools/family_systems.py (written from the formula)"', "",
             "[system]", f"variables = [{', '.join(f'{chr(34)}{v}{chr(34)}' for v in variables)}]",
             "equations = ["]
    lines += [f'    "{e}",' for e in equations]
    lines += ["]", ""]
    path = folder / f"{name}.toml"
    path.write_text("\n".join(lines))
    return path


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("names", nargs="*",
                    help=f"systems to write (default: all of {', '.join(HELD_OUT)})")
    ap.add_argument("-o", "--out", required=True, help="folder to write NAME.toml into")
    a = ap.parse_args(argv)
    unknown = [n for n in a.names if n not in HELD_OUT]
    if unknown:
        print(f"family_systems: unknown system {unknown[0]!r} (known: {', '.join(HELD_OUT)})",
              file=sys.stderr)
        return 2
    folder = Path(a.out)
    folder.mkdir(parents=True, exist_ok=True)
    for name in a.names or HELD_OUT:
        print(write_case(folder, name, HELD_OUT[name]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
