"""A case's own start system (`[start]`, issue 23): the homotopy tracks γ(1 − t)G + tF from the
given solutions of G, as HomotopyContinuation.jl's solve(G, F, start_solutions). Checked on
real examples against phcpy's blackbox solver on the target (an independent answer): the
shipped eco-5-perturbed (eco-5's 8 solutions as `solve --phc` wrote them), noon-3 solved,
written with --phc and used to start a perturbed noon-3 made here, the output file of `phc -b`,
and an inline start. Bad
start data is one line naming the case file and the field, exit 2, nothing written."""

from __future__ import annotations

import shutil
import subprocess
import textwrap
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from helpers import ROOT, cli, same_solution_set
from rrs3bench.errors import InputError
from rrs3bench.model.case import case_from_data, case_of, load_case
from rrs3bench.solve.runner import SolverSpec, solve_case
from rrs3bench.store.result import ResultFile

SPECS = [SolverSpec("homotopy", "homotopy"), SolverSpec("phcpy", "phcpy")]


def _agree(res: ResultFile, paths: int, tol: float = 1e-8) -> None:
    """The homotopy started from the case's start system, tracked `paths` paths, and found
    what phcpy finds."""
    hom, phc = res.runs
    assert hom.status == "ok" and phc.status == "ok", (hom.message, phc.message)
    assert hom.message.startswith(f"start user: {paths} paths"), hom.message
    assert hom.info["start"] == "user" and hom.paths["tracked"] == paths
    ok, why = same_solution_set([s.w for s in hom.solutions], [s.w for s in phc.solutions], tol)
    assert ok, why


def test_shipped_start_system_case(tmp_path):
    case = load_case("eco-5-perturbed")
    assert case.start["source"] == "eco-5-start.phc" and len(case.start["solutions"]) == 8
    res = solve_case(case, SPECS)
    _agree(res, 8)
    assert len(res.runs[0].solutions) == 8
    # the result file carries the start inline: the case comes back without the files
    res.write(tmp_path / "r.json")
    again = case_of(ResultFile.read(tmp_path / "r.json"))
    assert again.start == case.start


def _perturbed_noon(rng: np.random.Generator) -> list[str]:
    """noon-3 with every coefficient moved by up to ±20 % (seeded), as case-syntax text."""
    xs = sp.symbols("x1 x2 x3")
    text = load_case("noon-3").system.equations
    out = []
    for eq in text:
        p = sp.Poly(sp.sympify(eq.replace("^", "**")), *xs)
        terms = [sp.Float(float(c) * (1 + 0.2 * (2 * rng.random() - 1)), 15)
                 * sp.prod(x**e for x, e in zip(xs, m, strict=True))
                 for m, c in p.terms()]
        out.append(str(sp.Add(*terms)))
    return out


@pytest.mark.slow
def test_solve_write_perturb_and_start_from_it(tmp_path):
    """noon-3 solved by phcpy and the homotopy, written with --phc; a noon-3 with other
    coefficients (the same supports: 21 solutions for generic coefficients, as noon-3 has)
    names that file as its start system, relative to its own folder."""
    start = tmp_path / "start" / "noon3.phc"
    start.parent.mkdir()
    p = cli("solve", "noon-3", "--solver", "phcpy", "--solver", "homotopy", "--phc",
            str(start))
    assert p.returncode == 0, p.stderr
    eqs = _perturbed_noon(np.random.default_rng(23))
    f = tmp_path / "target.toml"
    f.write_text(textwrap.dedent(f"""\
        name = "noon-3-perturbed"
        [system]
        variables = ["x1", "x2", "x3"]
        equations = {eqs!r}
        [start]
        system = "start/noon3.phc"
        """).replace("'", '"'), encoding="utf-8")
    case = load_case(f)
    assert len(case.start["solutions"]) == 21
    res = solve_case(case, SPECS)
    _agree(res, 21)
    assert len(res.runs[1].solutions) == 21
    # another start asked for explicitly wins over the case's own
    res = solve_case(case, [SolverSpec("td", "homotopy", {"start": "total-degree"})])
    assert res.runs[0].message.startswith("start total-degree: 27 paths")


def test_inline_start_and_a_separate_solutions_file(tmp_path):
    """G = (x² − 1, y² − 1) with its four roots inline, to a dense pair of quadratics; then the
    same roots from a solution list file."""
    target = '["x^2 + 3*x*y - y + 2", "2*y^2 - x*y + x - 5"]'
    f = tmp_path / "inline.toml"
    f.write_text(textwrap.dedent(f"""\
        name = "inline"
        [system]
        variables = ["x", "y"]
        equations = {target}
        [start]
        equations = ["x^2 - 1", "y^2 - 1"]
        solutions = [[[1, 0], [1, 0]], [[1, 0], [-1, 0]], [[-1, 0], [1, 0]],
                     [[-1, 0], [-1, 0]]]
        source = "the product of x^2 - 1 and y^2 - 1"
        """), encoding="utf-8")
    res = solve_case(load_case(f), SPECS)
    _agree(res, 4)
    assert res.runs[0].info["start_system"] == "the product of x^2 - 1 and y^2 - 1"
    sols = tmp_path / "roots.txt"
    sols.write_text("4 2\n" + "".join(
        f"===\nsolution {k} :\nt : 1.0 0.0\nm : 1\nthe solution for t :\n y : {b} 0.0\n"
        f" x : {a} 0.0\n== err : 0.0 = rco : 1.0 = res : 0.0 ==\n"
        for k, (a, b) in enumerate([(1, 1), (1, -1), (-1, 1), (-1, -1)], 1)))
    g = tmp_path / "file.toml"
    g.write_text(f.read_text().replace(
        'solutions = [[[1, 0], [1, 0]], [[1, 0], [-1, 0]], [[-1, 0], [1, 0]],\n'
        '             [[-1, 0], [-1, 0]]]', 'solutions = "roots.txt"'))
    case = load_case(g)
    assert case.start["solutions"] == load_case(f).start["solutions"]


@pytest.mark.skipif(shutil.which("phc") is None, reason="the phc program is not installed")
def test_phc_b_output_file_as_the_start_system(tmp_path):
    """The file `phc -b` writes (the system, root counts, start system, then `THE SOLUTIONS :`
    with phc's `== k =` block headers) starts a circle-and-parabola with other coefficients."""
    (tmp_path / "mickey").write_text("2\nx^2 + 4*y^2 - 4;\n2*y^2 - x;\n")
    subprocess.run(["phc", "-b", "mickey", "mickey.out"], cwd=tmp_path, capture_output=True,
                   timeout=60, check=True)
    f = tmp_path / "target.toml"
    f.write_text('name = "t"\n[system]\nvariables = ["x", "y"]\n'
                 'equations = ["1.3*x^2 + 3.5*y^2 - 0.4*x*y - 5", "2.2*y^2 - x + 0.3"]\n'
                 '[start]\nsystem = "mickey.out"\n', encoding="utf-8")
    case = load_case(f)
    assert case.start["source"] == "mickey.out" and len(case.start["solutions"]) == 4
    _agree(solve_case(case, SPECS), 4)


# ----------------------------------------------------------------------------- bad start data

SHIPPED = ROOT / "cases" / "start-systems"
CASE = (SHIPPED / "eco-5-perturbed.toml").read_text(encoding="utf-8")
START = (SHIPPED / "eco-5-start.phc").read_text(encoding="utf-8")


def _bad_second_x3(text: str) -> str:
    head, _, tail = text.partition("solution 2 :")
    i = tail.index(" x3 :")
    j = tail.index("\n", i)
    return head + "solution 2 :" + tail[:i] + " x3 :  5.0  0.0" + tail[j:]


BAD = {
    "missing file": (lambda c: c.replace("eco-5-start.phc", "nope.phc"), None, "start.system",
                     "no such file"),
    "two variables": (lambda c: c.replace("eco-5-start.phc", "g.phc"),
                      "2\nx^2 - 1;\ny^2 - 1;\n", "start.system",
                      "g.phc: its variables x, y are not the case's x1, x2, x3, x4, x5 (2 "
                      "variables, the case has 5)"),
    "not a solution": (lambda c: c.replace("eco-5-start.phc", "g.phc"), _bad_second_x3(START),
                       "start.solutions", "g.phc: start solution 2 is not a solution of the "
                       "start system (relative residual"),
    "truncated": (lambda c: c.replace("eco-5-start.phc", "g.phc"), "2\nx1 - 1;\nx2 - 1\n",
                  "start.system", "g.phc: line 3: truncated"),
    "no solutions": (lambda c: c.replace("eco-5-start.phc", "g.phc"),
                     START.split("TITLE")[0], "start.solutions",
                     "missing: g.phc lists no solutions"),
    "both forms": (lambda c: c.replace('[start]\n', '[start]\nequations = ["x1"]\n'), None,
                   "start", "give exactly one of system"),
    "wrong width": (lambda c: c.replace('[start]\n', '[start]\nsolutions = [[[1, 0]]]\n'),
                    None, "start.solutions[0]", "must be a list of 5 [re, im] pairs"),
    "unknown key": (lambda c: c.replace('[start]\n', '[start]\npoints = 1\n'), None,
                    "start.points", "unknown key"),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_bad_start_is_one_line_naming_the_case_file_and_field(tmp_path, kind):
    edit, start, field, words = BAD[kind]
    f = tmp_path / "case.toml"
    f.write_text(edit(CASE), encoding="utf-8")
    (tmp_path / "eco-5-start.phc").write_text(START, encoding="utf-8")
    if start is not None:
        (tmp_path / "g.phc").write_text(start, encoding="utf-8")
    out = tmp_path / "r.json"
    p = cli("solve", str(f), "--solver", "homotopy", "--json", str(out))
    assert p.returncode == 2 and "Traceback" not in p.stderr, p.stderr
    line = p.stderr.strip()
    assert "\n" not in line and line.startswith(f"rrs3bench: error: {f}: {field}: "), line
    assert words in line, line
    assert not out.exists() and "solve: [" not in p.stderr


def test_start_system_in_a_mechanism_case_is_refused():
    data = dict(load_case("default").data, start={"equations": ["w1"]})
    with pytest.raises(InputError, match=r"x\.toml: start: a start system is for \[system\] "
                                         r"cases"):
        case_from_data(data, "x.toml")


def test_start_user_without_a_start_system_is_a_failed_run_that_says_why():
    res = solve_case(load_case("katsura-5"), [SolverSpec("u", "homotopy", {"start": "user"})])
    assert res.runs[0].status == "error"
    assert "start user: the case names no start system" in res.runs[0].message


def test_a_case_built_in_code_reads_start_files_from_the_current_folder(tmp_path, monkeypatch):
    (tmp_path / "g.phc").write_text(START, encoding="utf-8")
    monkeypatch.chdir(tmp_path)
    data = {"name": "p", "system": load_case("eco-5-perturbed").data["system"],
            "start": {"system": "g.phc"}}
    case = case_from_data(data, "<p>")
    assert len(case.start["solutions"]) == 8 and case.start["source"] == "g.phc"
    assert Path("g.phc").is_file()
