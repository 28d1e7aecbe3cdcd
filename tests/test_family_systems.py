"""tools/family_systems.py: the formulas give the shipped files of their families, its files
are valid cases, and (slow) the homotopy finds every regular root phcpy finds on held-out
systems it was not tuned on."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
import sympy as sp

from rrs3bench.check.regular_missed import regular_missed
from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.model.problem import build_system
from rrs3bench.solve.runner import SolverSpec, solve_cases

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))
import family_systems as fam  # noqa: E402


def _polys(variables: list[str], equations: list[str]) -> list[sp.Poly]:
    """The equations as polynomials in x0, x1, ... (variables renamed by position)."""
    names = {v: sp.Symbol(f"x{k}") for k, v in enumerate(variables)}
    gens = list(names.values())
    return [sp.Poly(sp.sympify(e.replace("^", "**"), locals=dict(names), rational=True), *gens)
            for e in equations]


@pytest.mark.parametrize("family, n, shipped", [
    (fam.noon, 3, "benchmarks/noon-3.toml"), (fam.eco, 5, "benchmarks/eco-5.toml"),
    (fam.katsura, 5, "benchmarks/katsura-5.toml"), (fam.cyclic, 5, "phcpack-demo/cyclic5.toml"),
    (fam.eco, 7, "phcpack-demo/eco7.toml")])
def test_formula_gives_the_shipped_system(family, n, shipped):
    variables, equations, _ = family(n)
    system = load_case(CASES_DIR / shipped).system
    assert _polys(variables, equations) == _polys(list(system.variables), list(system.equations))


def test_held_out_files_are_valid_cases(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "family_systems.py"), "-o",
                           str(tmp_path)], capture_output=True, text=True, check=True)
    paths = sorted(tmp_path.glob("*.toml"))
    assert [p.stem for p in paths] == sorted(fam.HELD_OUT)
    assert len(done.stdout.splitlines()) == len(paths)
    for p in paths:
        system = build_system(load_case(p))
        assert 4 <= system.n <= 10 and len(system.equations) == system.n, p.stem


def test_unknown_name_is_refused(tmp_path):
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "family_systems.py"), "-o",
                           str(tmp_path), "noon99"], capture_output=True, text=True)
    assert done.returncode == 2
    assert "noon99" in done.stderr and not list(tmp_path.iterdir())


@pytest.mark.slow
def test_homotopy_finds_what_phcpy_finds_on_held_out_systems(tmp_path):
    names = ["eco9", "chandra7", "sparse7", "broyden8", "dense4c", "reimer4", "cyclic7s",
             "eco10"]
    cases = [load_case(fam.write_case(tmp_path, n, fam.HELD_OUT[n])) for n in names]
    res = solve_cases(cases, [SolverSpec("homotopy", "homotopy"), SolverSpec("phcpy", "phcpy")],
                      seed=1, timeout=300, jobs=1)
    for case, rf in zip(cases, res, strict=True):
        h, p = rf.run("homotopy"), rf.run("phcpy")
        assert h.status == "ok" and p.status == "ok", (case.name, h.message, p.message)
        assert p.solutions, case.name
        assert regular_missed(h, p) == [], (case.name, h.message)
