"""Generic `[system]` cases: clear input errors, any variable names end to end (also names
PHCpack's or Bertini's parser would misread), results in the case's variable order, the benchmark
families solved by every general solver with the expected counts, and mechanism-only solvers
reported not_applicable. One solve_cases batch per solver for all of it."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from helpers import same_solution_set
from rrs3bench.errors import InputError
from rrs3bench.model.case import Case, case_from_data, load_case
from rrs3bench.model.problem import build_system
from rrs3bench.solve.runner import SolverSpec, solve_cases
from rrs3bench.solve.solver import NotApplicable, Solver

BENCH = ["cyclic-5", "katsura-5", "noon-3", "eco-5"]   # and cyclic-6, phcpy only (Bertini: slow)
GENERAL = ["phcpy", "bertini"]


def renamed_case(case: Case, names: list[str], order: list[int] | None = None,
                 name: str | None = None) -> Case:
    """`case` with variable k renamed names[k]; the listed variable order is `order` (indices
    into the original variables) — the equations are written from SymPy."""
    system = build_system(case)
    ren = {s: sp.Symbol(n) for s, n in zip(system.symbols, names, strict=True)}
    order = order or list(range(system.n))
    data = {"name": name or f"{case.name}-renamed",
            "system": {"variables": [names[k] for k in order],
                       "equations": [str(e.xreplace(ren)) for e in system.equations]}}
    return case_from_data(data, "inline")


@pytest.fixture(scope="module")
def cases() -> dict[str, Case]:
    out = {n: load_case(n) for n in BENCH + ["cyclic-6"]}
    out["cyclic-5-abcde"] = renamed_case(out["cyclic-5"], list("abcde"), name="cyclic-5-abcde")
    # eco-5 in names both parsers misread, listed in reverse order (x5, ..., x1)
    out["eco-5-misread"] = renamed_case(out["eco-5"], ["e", "i", "E1", "x_i", "I"],
                                        [4, 3, 2, 1, 0], name="eco-5-misread")
    out["eco-5-keywords"] = renamed_case(out["eco-5"], ["lambda", "Integer", "pi", "Symbol", "E"],
                                         name="eco-5-keywords")
    return out


@pytest.fixture(scope="module")
def runs(cases) -> dict[str, dict[str, object]]:
    """{solver: {case name: Run}}: phcpy on everything, Bertini on everything but cyclic-6."""
    out: dict[str, dict[str, object]] = {}
    for solver in GENERAL:
        names = [n for n in cases if not (solver == "bertini" and n == "cyclic-6")]
        res = solve_cases([cases[n] for n in names], [SolverSpec(solver, solver)], seed=1)
        out[solver] = {n: r.runs[0] for n, r in zip(names, res, strict=True)}
    return out


def _points(run) -> list[np.ndarray]:
    return [s.w for s in run.solutions]


# cyclic-6 with Bertini (720 paths, not finished in 900 s) belongs to the benchmark only
COUNTED = [(s, n) for s in GENERAL for n in BENCH + ["cyclic-6"]
           if not (s == "bertini" and n == "cyclic-6")]


@pytest.mark.slow
@pytest.mark.parametrize("solver,name", COUNTED)
def test_benchmark_counts(runs, cases, solver, name):
    run = runs[solver][name]
    assert run.status == "ok", run.message
    assert len(run.solutions) == cases[name].expected["solutions"]
    assert max(s.residual for s in run.solutions) < 1e-8
    assert all(len(s.w) == len(cases[name].variables) for s in run.solutions)


@pytest.mark.slow
@pytest.mark.parametrize("name", BENCH)
def test_phcpy_and_bertini_agree(runs, name):
    ok, why = same_solution_set(_points(runs["phcpy"][name]), _points(runs["bertini"][name]),
                                1e-6)
    assert ok, why


@pytest.mark.slow
@pytest.mark.parametrize("solver", GENERAL)
def test_cyclic5_in_a_to_e(runs, solver):
    """A variable named e: PHCpack would read it as an exponent (35 solutions instead of 70)."""
    run = runs[solver]["cyclic-5-abcde"]
    assert run.status == "ok", run.message
    assert len(run.solutions) == 70
    ok, why = same_solution_set(_points(run), _points(runs[solver]["cyclic-5"]), 1e-6)
    assert ok, why


@pytest.mark.slow
@pytest.mark.parametrize("solver", GENERAL)
@pytest.mark.parametrize("variant,order", [("eco-5-misread", [4, 3, 2, 1, 0]),
                                           ("eco-5-keywords", [0, 1, 2, 3, 4])])
def test_misreadable_names_map_back_in_case_order(runs, solver, variant, order):
    """eco-5 is not symmetric: a mix-up of renamed variables or of their order would move the
    solutions. Each solution has one coordinate per variable, in the case's listed order."""
    run = runs[solver][variant]
    assert run.status == "ok", run.message
    ref = [w[order] for w in _points(runs["phcpy"]["eco-5"])]
    ok, why = same_solution_set(_points(run), ref, 1e-8)
    assert ok, why
    if solver == "phcpy":
        assert run.info["renamed"], "PHCpack export should rename e, i, E1, I or E"


def test_misreadable_names_on_eco5_in_case_order(cases):
    """The fast tier's share of the benchmark runs: eco-5 and eco-5 in names both parsers
    misread, listed in reverse order, by phcpy and Bertini: 8 solutions each, the renamed ones
    the same points in the case's order."""
    names = ["eco-5", "eco-5-misread"]
    for solver in GENERAL:
        res = solve_cases([cases[n] for n in names], [SolverSpec(solver, solver)], seed=1)
        plain, misread = (r.runs[0] for r in res)
        for run in (plain, misread):
            assert run.status == "ok", run.message
            assert len(run.solutions) == cases["eco-5"].expected["solutions"]
        ref = [w[[4, 3, 2, 1, 0]] for w in _points(plain)]
        ok, why = same_solution_set(_points(misread), ref, 1e-8)
        assert ok, (solver, why)


@pytest.mark.slow
def test_result_json_has_one_pair_per_variable(runs, cases):
    run = runs["bertini"]["eco-5-misread"]
    for s in run.to_json()["solutions"]:
        assert len(s["w"]) == 5 and all(len(p) == 2 for p in s["w"])
    assert cases["eco-5-misread"].variables == ("I", "x_i", "E1", "i", "e")


# ----------------------------------------------------------------------------- input errors

GOOD = {"variables": ["x", "y"], "equations": ["x + y - 1", "x*y - 2"]}
BAD = [
    ("unknown", {"equations": ["x + z", "y - 1"]}, "system.equations[0]", "unknown symbol 'z'"),
    ("nonsquare", {"equations": ["x + y"]}, "system.equations", "only square systems"),
    ("division", {"equations": ["x/y", "y - 1"]}, "system.equations[0]", "not a polynomial"),
    ("fraction power", {"equations": ["x^0.5", "y - 1"]}, "system.equations[0]",
     "not a polynomial"),
    ("negative power", {"equations": ["x + y^-1", "y - 1"]}, "system.equations[0]",
     "not a polynomial"),
    ("function", {"equations": ["x + y", "sin(y) - 1"]}, "system.equations[1]",
     "unknown function or name 'sin'"),
    ("syntax", {"equations": ["x + * y", "y - 1"]}, "system.equations[0]",
     "syntax error at column 5"),
    ("assignment", {"equations": ["x = y", "y - 1"]}, "system.equations[0]", "cannot parse"),
    ("relation", {"equations": ["x > y", "y - 1"]}, "system.equations[0]",
     "not an expression"),
    ("empty", {"equations": ["x + y", " "]}, "system.equations[1]", "empty equation"),
    ("zero", {"equations": ["x - x", "y - 1"]}, "system.equations[0]", "identically zero"),
    ("constant", {"equations": ["x + y", "3"]}, "system.equations[1]", "non-zero constant"),
    ("unused variable", {"equations": ["x^2 - 1", "x + 2"]}, "system.variables[1]",
     "appears in no equation"),
    ("not a string", {"equations": ["x + y", 3]}, "system.equations[1]", "must be a string"),
    ("bad name", {"variables": ["x", "2y"], "equations": ["x", "x - 1"]},
     "system.variables[1]", "not a valid variable name"),
    ("name with space", {"variables": ["x", "y z"], "equations": ["x", "x - 1"]},
     "system.variables[1]", "not a valid variable name"),
    ("duplicate", {"variables": ["x", "x"]}, "system.variables", "listed twice"),
    ("no variables", {"variables": []}, "system.variables", "non-empty list"),
    ("unknown key", {"unknowns": ["x"]}, "system.unknowns", "unknown key"),
]


def _toml(system: dict) -> str:
    def val(v):
        return "[" + ", ".join(f'"{x}"' if isinstance(x, str) else str(x) for x in v) + "]"
    return 'name = "bad"\n[system]\n' + "".join(f"{k} = {val(v)}\n" for k, v in system.items())


@pytest.mark.parametrize("label,change,field,message", BAD, ids=[b[0] for b in BAD])
def test_input_error_names_file_and_field(tmp_path, label, change, field, message):
    path = tmp_path / "bad.toml"
    path.write_text(_toml({**GOOD, **change}))
    with pytest.raises(InputError) as err:
        load_case(str(path))
    assert err.value.field == field
    assert message in err.value.message
    assert str(path) in str(err.value)


@pytest.mark.parametrize("label", ["unknown", "nonsquare", "function", "bad name"])
def test_cli_solve_exits_2_with_one_line(tmp_path, label):
    change = next(b[1] for b in BAD if b[0] == label)
    field = next(b[2] for b in BAD if b[0] == label)
    path = tmp_path / "bad.toml"
    path.write_text(_toml({**GOOD, **change}))
    p = subprocess.run([sys.executable, "-m", "rrs3bench", "solve", str(path), "--solver",
                        "phcpy"], capture_output=True, text=True)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and field in lines[0], p.stderr
    assert p.stdout == ""


def test_any_variable_name_parses_as_written():
    """Python keywords and the names in parse_expr's own generated code are variables too."""
    names = ["lambda", "Integer", "Symbol", "e", "I", "pi", "E1", "x_i", "None"]
    pairs = list(zip(names, names[1:] + names[:1], strict=True))
    eqs = [f"{a}*{b} - {k + 2}" for k, (a, b) in enumerate(pairs)]
    case = case_from_data({"name": "names", "system": {"variables": names, "equations": eqs}},
                          "inline")
    system = build_system(case)
    s = {n: sp.Symbol(n) for n in names}
    for k, (a, b) in enumerate(pairs):
        assert sp.expand(system.equations[k] - (s[a] * s[b] - (k + 2))) == 0
    assert system.variables == tuple(names)


# ----------------------------------------------------------------------------- applicability

class _MechanismOnly(Solver):
    name = "mechanism-only-test"
    kinds = ("3-RRS",)


def test_a_solver_applies_only_to_its_kinds(cases, shipped):
    with pytest.raises(NotApplicable, match="generic polynomial system"):
        _MechanismOnly().check_applicable(cases["cyclic-5"])
    with pytest.raises(NotApplicable, match="a 3-PRS mechanism"):
        _MechanismOnly().check_applicable(load_case("3prs-16-real"))
    _MechanismOnly().check_applicable(shipped["default"])      # a 3-RRS: no exception
    for name in GENERAL:                                        # the general ones apply
        from rrs3bench.solve.registry import get
        get(name).cls().check_applicable(cases["cyclic-5"])


def test_rational_coefficients_reach_phcpy_and_bertini(tmp_path):
    """Coefficients written as fractions (y/3) are exported as floats: PHCpack misreads a
    division. x^2 = y/3, x + y/2 = 1 has x = (-1 ± sqrt(7))/3, y = 2 - 2x."""
    path = tmp_path / "ratio.toml"
    path.write_text('name = "ratio"\n[system]\nvariables = ["x", "y"]\n'
                    'equations = ["x^2 - y/3", "x + y/2 - 1"]\n')
    case = load_case(path)
    want = [np.array([x, 2 - 2 * x]) for x in ((-1 + 7 ** 0.5) / 3, (-1 - 7 ** 0.5) / 3)]
    (rf,) = solve_cases([case], [SolverSpec("phcpy", "phcpy"), SolverSpec("bertini", "bertini")])
    for run in rf.runs:
        assert run.status == "ok", run.message
        ok, why = same_solution_set([s.w for s in run.solutions], want, 1e-10)
        assert ok, f"{run.label}: {why}"
