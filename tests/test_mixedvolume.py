"""The toolkit's own mixed volume and stable mixed volume (rrs3bench.model.mixedvolume): hand-known
root counts, the cells as data, repeatability, and equality with phcpy's (PHCpack's MixedVol),
whose numbers are computed here, in a subprocess (importing phcpy prints to fd 1)."""

from __future__ import annotations

import importlib.util
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.model.formats import phc_polynomials
from rrs3bench.model.mixedvolume import (
    CellSearchBudget,
    mixed_subdivision,
    mixed_volume,
    root_counts,
    stable_subdivision,
    supports_of,
)
from rrs3bench.model.problem import PolynomialSystem, build_system

HAVE_PHCPY = importlib.util.find_spec("phcpy") is not None
needs_phcpy = pytest.mark.skipif(not HAVE_PHCPY, reason="phcpy is not importable")

# phcpy's mixed volumes for a list of systems (PHCpack strings), one JSON line on the real fd 1.
# The symbol table and both system containers are cleared before each call: without that a
# plain (Laurent) mixed volume after a stable one reads the previous system. A stable run whose
# mixed volume differs from the plain one (rbpl: about one lifting in three gives a negative
# mixed volume and a stable one of 6) is repeated with the next seed, up to five times.
_PHCPY_SCRIPT = r"""
import json, os, sys
out_fd = os.dup(1)
os.dup2(2, 1)
from phcpy.solver import mixed_volume
from phcpy.phcpy2c3 import (py2c_set_seed, py2c_syscon_clear_symbol_table,
                            py2c_syscon_clear_standard_system,
                            py2c_syscon_clear_standard_Laurent_system)
def clear():
    py2c_syscon_clear_symbol_table()
    py2c_syscon_clear_standard_system()
    py2c_syscon_clear_standard_Laurent_system()
res = []
for pols in json.load(sys.stdin):
    clear()
    py2c_set_seed(1)
    mv = mixed_volume(pols, stable=False)
    tries = []
    for seed in range(1, 6):
        clear()
        py2c_set_seed(seed)
        smv = mixed_volume(pols, stable=True)
        tries.append(list(smv))
        if smv[0] == mv and smv[1] >= mv:
            break
    res.append({"mv": mv, "stable": tries[-1], "tries": tries})
os.write(out_fd, (json.dumps(res) + "\n").encode())
"""


def phcpy_counts(systems: list[PolynomialSystem]) -> list[dict]:
    pols = [phc_polynomials(s)[0] for s in systems]
    done = subprocess.run([sys.executable, "-c", _PHCPY_SCRIPT], input=json.dumps(pols),
                          capture_output=True, text=True, timeout=900, check=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def poly_system(exprs, gens) -> list[sp.Poly]:
    return [sp.Poly(e, *gens) for e in exprs]


def katsura(n: int) -> list[sp.Poly]:
    """Katsura-n in u0..un (the form of cases/benchmarks/katsura-5.toml)."""
    u = sp.symbols(f"u0:{n + 1}")

    def uu(k: int) -> sp.Symbol | int:
        k = abs(k)
        return u[k] if k <= n else 0

    eqs = [u[0] + 2 * sum(u[1:]) - 1]
    eqs += [sp.expand(sum(uu(m) * uu(k - m) for m in range(-n, n + 1)) - u[k]) for k in range(n)]
    return poly_system(eqs, u)


def cyclic(n: int) -> list[sp.Poly]:
    x = sp.symbols(f"x1:{n + 1}")
    eqs = [sum(sp.Mul(*[x[(i + j) % n] for j in range(k)]) for i in range(n))
           for k in range(1, n)]
    return poly_system(eqs + [sp.Mul(*x) - 1], x)


def as_system(name: str, polys: list[sp.Poly]) -> PolynomialSystem:
    gens = polys[0].gens
    return PolynomialSystem(name, tuple(gens), tuple(p.as_expr() for p in polys))


# ----------------------------------------------------------------------------- hand-known counts

x, y, z = sp.symbols("x y z")

HAND = [
    # (system, mixed volume, stable mixed volume, why)
    (poly_system([3 * x**2 + 2 * y**2 - 5 + x * y, x**2 - 7 * y**2 + 2 * x - y + 1], (x, y)),
     4, 4, "two generic quadrics in the plane: Bezout 2*2, every root in the torus"),
    (poly_system([x**2 - x, y**2 - y], (x, y)), 1, 4,
     "x(x-1) = y(y-1) = 0: the four roots (0|1, 0|1), one of them in the torus"),
    (poly_system([x**3 - x], (x,)), 2, 3, "x^3 - x: roots 0, 1, -1"),
    (poly_system([x * y, x + y - 1], (x, y)), 0, 2, "xy = 0, x + y = 1: (0, 1) and (1, 0)"),
    (poly_system([x - 2 * y + z - 1, 3 * x + y - z, x + y + 4 * z - 2], (x, y, z)), 1, 1,
     "a generic linear system: one root"),
    (poly_system([x**2 + y**2 - 1, x - y], (x, y)), 2, 2, "circle and line: two roots"),
    (poly_system([x * y - 1, x**2 * y + y**2 - 3], (x, y)), 3, 3,
     "xy = 1, x^2 y + y^2 = 3: x^3 - 3x^2 + 1 = 0, three roots in the torus"),
]


@pytest.mark.parametrize("polys, mv, smv, why", HAND, ids=[h[3][:30] for h in HAND])
def test_hand_known_counts(polys, mv, smv, why) -> None:
    assert mixed_volume(polys) == mv, why
    rc = root_counts(polys)
    assert (rc.mixed_volume, rc.stable_mixed_volume) == (mv, smv), why


def test_cyclic5_is_70_and_katsura_is_2_to_the_n() -> None:
    """Literature: cyclic-5 has 70 isolated roots, all in the torus (Bjorck & Froberg 1991);
    katsura-n has 2^n roots (its Bezout number is reached), some with a zero coordinate: the
    stable mixed volume is 2^n, the plain one less."""
    rc = root_counts(build_system(load_case("cyclic-5")))
    assert (rc.mixed_volume, rc.stable_mixed_volume) == (70, 70)
    for n in (3, 4):
        rc = root_counts(katsura(n))
        assert rc.stable_mixed_volume == 2**n and rc.mixed_volume < 2**n


def test_supports_from_system_polys_and_lists() -> None:
    s = build_system(load_case("noon-3"))
    a = supports_of(s)
    b = supports_of(s.polys)
    c = supports_of([[tuple(int(v) for v in row) for row in sup] for sup in a])
    for u, v, w in zip(a, b, c, strict=True):
        assert (u == v).all() and (u == w).all()
    with pytest.raises(ValueError, match="square"):
        supports_of(poly_system([x + y - 1], (x, y)))


def test_zero_and_monomial_equations() -> None:
    assert root_counts(poly_system([sp.Integer(0), x + y - 1], (x, y))).stable_mixed_volume == 0
    rc = root_counts([[(1, 0)], [(1, 0), (0, 1), (0, 0)]])     # x = 0, x + y + 1 = 0
    assert (rc.mixed_volume, rc.stable_mixed_volume) == (0, 1)


# ----------------------------------------------------------------------------- cells as data

def _check_cells(sub) -> None:
    for cell in sub.cells:
        e = cell.edge_matrix(sub.supports)
        assert cell.volume == abs(round(np.linalg.det(e)))
        assert cell.volume > 0
        for i, (a, b) in enumerate(cell.edges):
            vals = sub.supports[i] @ cell.normal + sub.lifting[i]
            assert abs(vals[a] - vals[b]) < 1e-8 * (1 + abs(vals).max())
            others = np.delete(vals, [a, b])
            assert (others > vals[a]).all()


def test_cells_are_lower_facets_with_their_volumes() -> None:
    sub = mixed_subdivision(supports_of(build_system(load_case("cyclic-5"))), seed=3)
    assert sub.mixed_volume == 70 and sub.seed == 3 and sub.origin_lift is None
    _check_cells(sub)


def test_stable_cells_zero_coordinates() -> None:
    """x(x-1) = y(y-1) = 0: one original cell (the root (1, 1)) and three stable cells with an
    artificial origin, whose zero coordinates are those of (0, 0), (0, 1), (1, 0)."""
    sub = stable_subdivision(supports_of(poly_system([x**2 - x, y**2 - y], (x, y))))
    _check_cells(sub)
    assert sub.artificial == (True, True) and sub.origin_lift > 10
    zeros = sorted(c.zeros for c in sub.cells if c.stable)
    assert zeros == [(), (0,), (0, 1), (1,)]
    for c in sub.cells:
        gamma = np.array(c.gamma_num) / c.gamma_den
        e = c.edge_matrix(sub.supports)
        z = [[int(sub.artificial[i] and p == len(sub.supports[i]) - 1) for p in (a, b)]
             for i, (a, b) in enumerate(c.edges)]
        assert np.allclose(e @ gamma, [za - zb for za, zb in z])
        assert c.stable == (not c.artificial or (gamma >= 0).all())


def test_seeded_and_repeatable() -> None:
    sups = supports_of(build_system(load_case("eco-5")))
    one, two = stable_subdivision(sups, seed=11), stable_subdivision(sups, seed=11)
    assert [c.edges for c in one.cells] == [c.edges for c in two.cells]
    assert all((u == v).all() for u, v in zip(one.lifting, two.lifting, strict=True))
    other = stable_subdivision(sups, seed=12)
    assert other.seed == 12
    assert (other.mixed_volume, other.stable_mixed_volume) == (one.mixed_volume,
                                                                one.stable_mixed_volume)
    rc = root_counts(build_system(load_case("eco-5")), seed=11, check=True)
    assert rc.as_dict()["seed"] == 11 and rc.checked


# ----------------------------------------------------------------------------- against phcpy

FAST = ["cyclic-5", "eco-5", "noon-3", "rediff3", "lumped"]


@needs_phcpy
def test_equal_to_phcpy_on_a_few_systems() -> None:
    systems = [build_system(load_case(n)) for n in FAST]
    systems.append(as_system("xy-zeros", poly_system([x**2 - x, x * y - y**2], (x, y))))
    ref = phcpy_counts(systems)
    for s, r in zip(systems, ref, strict=True):
        rc = root_counts(s)
        assert mixed_volume(s) == r["mv"], s.name
        assert [rc.mixed_volume, rc.stable_mixed_volume] == r["stable"], s.name


def _square_shipped() -> list[PolynomialSystem]:
    out = []
    for folder in ("phcpack-demo", "benchmarks"):
        for path in sorted((CASES_DIR / folder).glob("*.toml")):
            s = build_system(load_case(path))
            if len(s.equations) == s.n:
                out.append(s)
    return out


@pytest.mark.slow
@needs_phcpy
def test_equal_to_phcpy_on_the_demo_database() -> None:
    """Every square system of cases/phcpack-demo and cases/benchmarks, the 3-RRS default case's
    nine closure equations, katsura-6 and cyclic-7: mixed volume and stable mixed volume equal
    phcpy's. Also the literature: katsura-6 has 64 = 2^6 roots, cyclic-7 has 924."""
    systems = _square_shipped()
    systems.append(build_system(load_case("default")))
    systems.append(as_system("katsura-6", katsura(6)))
    systems.append(as_system("cyclic-7", cyclic(7)))
    ref = phcpy_counts(systems)
    wrong = []
    mine = {}
    for s, r in zip(systems, ref, strict=True):
        mv = mixed_volume(s)
        rc = root_counts(s)
        mine[s.name] = (mv, rc.stable_mixed_volume)
        if mv != r["mv"] or [rc.mixed_volume, rc.stable_mixed_volume] != r["stable"]:
            wrong.append((s.name, mv, rc.mixed_volume, rc.stable_mixed_volume, r))
    assert not wrong
    assert len(systems) >= 27
    assert mine["katsura-6"][1] == 64 and mine["cyclic-7"] == (924, 924)


def test_core_does_not_import_solvers() -> None:
    src = Path(__file__).resolve().parents[1] / "rrs3bench" / "model" / "mixedvolume.py"
    text = src.read_text()
    assert "solvers" not in "".join(line for line in text.splitlines()
                                    if line.startswith(("import", "from")))


# ----------------------------------------------------------------------------- binomial starts

def test_hermite_form_and_binomial_solutions() -> None:
    from solvers.homotopy.polyhedral import binomial_residuals, hermite_lower, solve_binomial

    rng = np.random.default_rng(7)
    checked = 0
    while checked < 60:
        n = int(rng.integers(1, 6))
        v = rng.integers(-4, 5, size=(n, n))
        det = round(np.linalg.det(v))
        if det == 0:
            continue
        checked += 1
        h, w = hermite_lower(v)
        assert (np.array(v, dtype=object).dot(w) == h).all()
        assert all(h[i][j] == 0 for i in range(n) for j in range(i + 1, n))
        assert abs(round(np.linalg.det(w.astype(float)))) == 1
        beta = rng.normal(size=n) + 1j * rng.normal(size=n)
        y = solve_binomial(v, beta)
        assert len(y) == abs(det)
        assert binomial_residuals(v, beta, y).max() < 1e-10
        gaps = np.abs(y[:, None, :] - y[None, :, :]).max(axis=2) + 9 * np.eye(len(y))
        assert gaps.min() > 1e-8                      # |det| distinct roots


def test_cell_start_solutions_solve_the_binomial_systems() -> None:
    """cyclic-5's cells: each cell's start points satisfy c_a y^a + c_b y^b = 0 for its two
    points of every support, and there are MV of them in all."""
    from solvers.homotopy.polyhedral import cell_start_solutions

    sub = mixed_subdivision(supports_of(build_system(load_case("cyclic-5"))), seed=1)
    rng = np.random.default_rng(5)
    coef = [rng.normal(size=len(s)) + 1j * rng.normal(size=len(s)) for s in sub.supports]
    total = 0
    for cell in sub.cells:
        y = cell_start_solutions(cell, sub.supports, coef)
        assert len(y) == cell.volume
        total += len(y)
        for i, (a, b) in enumerate(cell.edges):
            ta = coef[i][a] * np.prod(y ** sub.supports[i][a], axis=1)
            tb = coef[i][b] * np.prod(y ** sub.supports[i][b], axis=1)
            assert (np.abs(ta + tb) <= 1e-10 * np.abs(ta)).all()
    assert total == 70


# ----------------------------------------------------------------------------- work budget

def test_lp_budget_stops_the_search_deterministically() -> None:
    """cyclic-5 (mixed volume 70, Bjorck & Froberg) needs hundreds of LPs: a small budget
    stops the search with CellSearchBudget; no budget, or one of exactly the LPs it needs,
    gives 70; one LP less stops it (the count is kept by the compiled search, no clock)."""
    sups = supports_of(build_system(load_case("cyclic-5")))
    with pytest.raises(CellSearchBudget, match="unfinished") as info:
        mixed_subdivision(sups, max_lps=50)
    assert info.value.lps > 50 and isinstance(info.value, RuntimeError)
    full = mixed_subdivision(sups)
    assert full.mixed_volume == 70 and full.lps > 50
    assert mixed_subdivision(sups, max_lps=full.lps).mixed_volume == 70
    with pytest.raises(CellSearchBudget):
        mixed_subdivision(sups, max_lps=full.lps - 1)
    stable = stable_subdivision(sups)
    assert stable.stable_mixed_volume == 70
    with pytest.raises(CellSearchBudget, match=r"\d+ LPs"):
        stable_subdivision(sups, max_lps=stable.lps - 1)
    with pytest.raises(CellSearchBudget):
        root_counts(build_system(load_case("cyclic-5")), max_lps=10)
    assert mixed_volume(sups, max_lps=full.lps) == 70
