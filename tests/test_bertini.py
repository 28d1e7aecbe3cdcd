"""The Bertini 2 backend: the same 16 solutions as phcpy on T2 and the default case, checked
parsing (bad text raises, the CLI's Bertini files parse and evaluate like SymPy), failures as runs,
and repeatable results from fresh workers. Bertini runs are batched: one solve_cases call per
fixture (a fresh worker per solve, as Bertini 2 cannot be seeded)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

from helpers import same_solution_set
from rrs3bench.model.case import case_from_data, load_case
from rrs3bench.model.conditioning import Frame
from rrs3bench.model.formats import bertini_input_section, to_bertini
from rrs3bench.model.problem import PolynomialSystem, build_system
from rrs3bench.solve.runner import SolverSpec, solve_cases
from rrs3bench.store.result import validate
from solvers.bertini import BertiniSolver
from solvers.bertini.parsing import BertiniInputError, parse_checked

BERTINI = SolverSpec("bertini", "bertini")


@pytest.fixture(scope="module")
def bertini_shipped(shipped):
    """Bertini on default, T2 and T2 again (three fresh workers)."""
    cases = [shipped["default"], shipped["t2"], shipped["t2"]]
    return solve_cases(cases, [BERTINI], seed=1)


def _points(run) -> list[np.ndarray]:
    return [s.w for s in run.solutions]


@pytest.mark.slow
@pytest.mark.parametrize("k,name", [(0, "default"), (1, "t2")])
def test_same_16_solutions_as_phcpy(bertini_shipped, phcpy_shipped, shipped, k, name):
    run = bertini_shipped[k].runs[0]
    assert run.status == "ok", run.message
    ref = phcpy_shipped[name].run("phcpy")
    assert ref.status == "ok"
    assert len(run.solutions) == 16
    ok, why = same_solution_set(_points(run), _points(ref), 1e-8 * shipped[name].scale)
    assert ok, why
    assert sorted(s.real for s in run.solutions) == sorted(s.real for s in ref.solutions)


@pytest.mark.slow
def test_run_records_paths_seed_and_check(bertini_shipped):
    for res in bertini_shipped:
        validate(res.to_json(), res.case["name"])       # the shipped JSON Schema
        run = res.runs[0]
        p = run.paths
        assert p["tracked"] == 64                      # total degree 2^6
        assert p["success"] + p["at_infinity"] + p["failed"] == 64
        assert p["success"] >= 16 and p["at_infinity"] <= 48
        # finite endpoints beyond the 16 distinct ones are duplicates the core counted
        assert p["success"] - 16 == run.duplicates
        assert run.seed is None and "cannot be seeded" in run.seed_note
        assert run.version == "2.0.0"
        assert run.info["check_max_rel_diff"] < 1e-10
        assert max(s.residual for s in run.solutions) < 1e-9


@pytest.mark.slow
def test_fresh_workers_give_the_same_answer(bertini_shipped, shipped):
    """Why `seed: null` is honest: two fresh workers on T2 return the same solutions."""
    a, b = (bertini_shipped[k].runs[0] for k in (1, 2))
    ok, why = same_solution_set(_points(a), _points(b), 1e-12 * shipped["t2"].scale)
    assert ok, why
    assert a.paths == b.paths


# ----------------------------------------------------------------------------- failures as runs

@pytest.mark.slow
def test_variants_and_a_bertini_exception_become_runs():
    """The power-series endgame solves noon-3; adaptive precision with the Cauchy endgame raises
    inside Bertini 2.0.0 ("CauchyEG Run time and point must be of matching precision"), which
    must come back as a run with status error and Bertini's message."""
    case = load_case("noon-3")
    specs = [SolverSpec("ps", "bertini", {"endgame": "powerseries"}),
             SolverSpec("amp", "bertini", {"precision": "adaptive"})]
    res = solve_cases([case], specs, seed=1)[0]
    ps, amp = res.run("ps"), res.run("amp")
    assert ps.status == "ok", ps.message
    assert ps.info["algorithm"] == "ZeroDimPowerSeriesDoublePrecisionTotalDegree"
    assert len(ps.solutions) == 21
    assert amp.status == "error"
    assert amp.message and amp.message.startswith("RuntimeError")
    assert "traceback" in amp.info


def test_timeout_becomes_a_run():
    res = solve_cases([load_case("t2")], [BERTINI], seed=1, timeout=0.5)[0]
    run = res.runs[0]
    assert run.status == "timeout"
    assert "timed out" in run.message


def test_cli_timeout_exit_status(tmp_path):
    out = tmp_path / "r.json"
    p = subprocess.run([sys.executable, "-m", "rrs3bench", "solve", "t2", "--solver", "bertini",
                        "--timeout", "0.3", "--json", str(out)], capture_output=True, text=True)
    assert p.returncode == 1, p.stderr
    assert '"status": "timeout"' in out.read_text()


# ----------------------------------------------------------------------------- parsing

def _xy() -> PolynomialSystem:
    x, y = sp.symbols("x y")
    return PolynomialSystem("t", (x, y), (x + y, x * y - 1))


@pytest.mark.parametrize("text,why", [
    ("variable_group x, y;\nfunction f1, f2;\nf1 = x^^2 + y;\nf2 = x*y - 1;\n", "parser"),
    # exponent with a plus sign, and a mantissa without a point: Bertini 2 refuses both
    ("variable_group x, y;\nfunction f1, f2;\nf1 = x + y;\nf2 = x*y + 2.0e+10*x;\n", "parser"),
    ("variable_group x, y;\nfunction f1, f2;\nf1 = x + y;\nf2 = 1e-05*x*y - 1;\n", "parser"),
    ("CONFIG\nEND;\nINPUT\nvariable_group x, y;\nfunction f1, f2;\nf1 = x + y;\n"
     "f2 = x*y - 1;\nEND;\n", "parser"),
    ("variable_group x, y;\nfunction f1, f2;\nf1 = x + y;\n", "incomplete"),
    ("variable_group x, y;\nfunction f1, f2;\nf1 = x + y;\nf2 = x*y - 1.0001;\n", "differently"),
    ("variable_group x, y, z;\nfunction f1, f2;\nf1 = x + y;\nf2 = x*y - 1;\n", "variables"),
])
def test_bad_text_raises(text, why):
    with pytest.raises(BertiniInputError, match=why):
        parse_checked(text, _xy(), seed=1)


def test_good_text_passes():
    parsed, facts = parse_checked("variable_group x, y;\nfunction f1, f2;\nf1 = x + y;\n"
                                  "f2 = x*y - 1;\n", _xy(), seed=1)
    assert parsed.num_variables() == 2 and facts["check_max_rel_diff"] < 1e-14


def test_extreme_coefficients_are_written_readably():
    """formats.to_bertini writes numbers Bertini 2 reads (no 1e-05, no e+10)."""
    x, y = sp.symbols("x y")
    eqs = (sp.Float(1e-5) * x ** 2 + sp.Float(2e10) * y - sp.Float(1e20),
           sp.Float(-2.4555447727483863e-07) * x * y + sp.Rational(1, 3) + sp.Float(1e-300) * x)
    system = PolynomialSystem("t", (x, y), eqs)
    text = to_bertini(system, with_config=False)
    assert "e+" not in text and "1e-" not in text
    parse_checked(text, system, seed=3)


MISREAD = """name = "misread"
[system]
variables = ["e", "i", "E1", "x_i", "I", "pi"]
equations = ["e + i - 1", "i*E1 - 2", "E1^2 - x_i", "x_i*I + e", "I - pi*e", "pi^2 - 3*e"]
"""


@pytest.mark.parametrize("name", ["default", "t2", "t3", "cyclic-5", "katsura-5", "noon-3",
                                  "eco-5", "misread"])
def test_cli_bertini_text_parses_in_bertini(tmp_path, name):
    """`rrs3bench system CASE --format bertini` writes a Bertini input file (CONFIG and INPUT
    sections) whose system part Bertini 2 parses and evaluates like SymPy (issue 2's check)."""
    arg = name
    if name == "misread":
        arg = str(tmp_path / "misread.toml")
        (tmp_path / "misread.toml").write_text(MISREAD)
    p = subprocess.run([sys.executable, "-m", "rrs3bench", "system", arg, "--format", "bertini"],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("CONFIG\nEND;\nINPUT\n") and p.stdout.endswith("END;\n")
    section = bertini_input_section(p.stdout)
    assert section.startswith("variable_group")
    system = build_system(load_case(arg))
    parsed, facts = parse_checked(section, system, seed=7)
    assert parsed.num_functions() == len(system.equations)
    if name == "misread":
        assert "renamed" in p.stderr     # e, i, E1?, I, pi are reserved or misread: renamed


def test_availability_and_version():
    s = BertiniSolver()
    assert s.availability() is None
    assert s.version() == "2.0.0"
    assert BertiniSolver.fresh_worker_per_solve


def test_generic_case_through_bertini_keeps_case_order():
    """Variables listed in an order unlike their appearance come back in the listed order."""
    data = {"name": "order", "system": {"variables": ["y", "x"],
                                        "equations": ["x - 2", "y^2 - x*y - 3"]}}
    case = case_from_data(data, "inline")
    run = solve_cases([case], [BERTINI], seed=1)[0].runs[0]
    assert run.status == "ok", run.message
    # x = 2, y^2 - 2y - 3 = 0: y in {3, -1}; w = (y, x)
    got = sorted((round(s.w[0].real, 9), round(s.w[1].real, 9)) for s in run.solutions)
    assert got == [(-1.0, 2.0), (3.0, 2.0)]


def test_leading_minus_before_a_variable():
    """Bertini 2.0.0 reads "-x + y" as -(x + y): the check catches the raw text, and
    formats.to_bertini writes it so that it is read as meant."""
    x, y = sp.symbols("x y")
    system = PolynomialSystem("t", (x, y), (-x + y, -x * y + 1))
    raw = "variable_group x, y;\nfunction f1, f2;\nf1 = -x + y;\nf2 = -x*y + 1;\n"
    with pytest.raises(BertiniInputError, match="differently"):
        parse_checked(raw, system, seed=1)
    parse_checked(to_bertini(system, with_config=False), system, seed=1)


def test_multiprecision_endpoints_are_read_at_full_precision():
    """Adaptive precision returns bertini.multiprec.Complex entries, which numpy cannot cast."""
    import bertini

    from solvers.bertini.endpoints import as_complex
    v = bertini.multiprec.Vector(2)
    v[0] = bertini.multiprec.Complex("0.1234567890123456789", "-2.5")
    v[1] = bertini.multiprec.Complex("3", "1e-30")
    got = as_complex(v)
    assert got.dtype == complex
    assert abs(got[0] - complex(0.1234567890123456789, -2.5)) < 1e-16
    assert got[1] == complex(3, 1e-30)


@pytest.mark.slow
def test_large_length_scale_is_solved_after_rescaling():
    """T3's geometry (lengths 45-85) at generic inputs: unscaled, Bertini 2.0.0 stops with
    'number of input variables (0)'. The core now hands every solver the case in its
    normalised frame (lengths divided by 64 here), so even the backend's own rescaling switched
    off solves it; with it on, the backend divides by the local scale."""
    t3 = load_case("t3")
    data = dict(t3.data, name="t3-generic", inputs={"q_rad": [2.8889123984477143, 2.8, 2.9]})
    case = case_from_data(data, "<t3 generic>")
    specs = [BERTINI, SolverSpec("raw", "bertini", {"rescale": False, "rotations": 0,
                                                    "final_tol": 1e-11}),
             SolverSpec("phcpy", "phcpy")]
    (rf,) = solve_cases([case], specs, seed=1)
    scaled, raw, ref = rf.runs
    assert ref.status == "ok" and len(ref.solutions) == 16
    assert scaled.status == "ok", scaled.message
    assert scaled.info["rescaled_by"] == Frame.of(case).local_case.scale
    ok, why = same_solution_set(_points(scaled), _points(ref), 1e-8 * case.scale)
    assert ok, why
    # the backend's rescaling off: the core's frame alone avoids the upstream failure
    assert raw.status == "ok", raw.message
    ok, why = same_solution_set(_points(raw), _points(ref), 1e-8 * case.scale)
    assert ok, why


def test_endgame_stop_is_worked_around_by_rotating_the_equations():
    """["x^2 + y - 2", "y*z - 1", "x - z + 1"] stopped Bertini 2.0.0's Cauchy endgame ("number
    of input variables (0)"); eliminating, x^3 + x^2 - 2x - 1 = 0, roots 2cos(2πk/7)."""
    case = case_from_data({"name": "cubic7", "system": {
        "variables": ["x", "y", "z"], "equations": ["x^2 + y - 2", "y*z - 1", "x - z + 1"]}},
        "cubic7.toml")
    (res,) = solve_cases([case], [BERTINI], seed=1)
    run = res.runs[0]
    assert run.status == "ok", run.message
    xs = sorted(float(s.w[0].real) for s in run.solutions)
    want = sorted(2 * np.cos(2 * np.pi * k / 7) for k in (1, 2, 3))
    assert np.allclose(xs, want, atol=1e-9)
    assert run.info["equations_rotated_by"] >= 1 and "rotated" in run.message


@pytest.mark.slow
def test_final_tolerance_gives_13_digits_against_phcpy(bertini_shipped, phcpy_shipped):
    """With the endgame's final tolerance at 1e-14 (Bertini 2.0.0's default 1e-11 gave 10.4
    digits on default), every coordinate of every solution agrees with phcpy to 12 digits."""
    from rrs3bench.check.compare import assign, digits

    run, ref = bertini_shipped[0].runs[0], phcpy_shipped["default"].runs[0]
    assert run.info["final_tolerance"] == pytest.approx(1e-14)
    scale = bertini_shipped[0].case["scale"]
    pairs = assign([s.w for s in run.solutions], [s.w for s in ref.solutions], scale, 1e-6)
    assert len(pairs) == 16
    worst = min(digits(run.solutions[i].w[k], ref.solutions[j].w[k], 1e-3 * scale)
                for i, j, _ in pairs for k in range(9))
    assert worst >= 12.0, worst
