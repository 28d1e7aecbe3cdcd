"""PHCpack's format both ways (issue 23): `solve --phc FILE` writes the merged solutions as a
PHCpack file that PHCpack's own reader (phcpy's read_standard_system_and_solutions, then
strsol2dict) and the toolkit's reader take back; and a PHCpack file whose listed point is not
a solution is reported as such, not blamed on the solvers."""

from __future__ import annotations

import json
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np

from helpers import ROOT, cli, same_solution_set
from rrs3bench.model.case import load_case
from rrs3bench.model.phcfile import read_phc, read_solutions
from rrs3bench.model.phcwrite import PhcPoint, solution_section
from rrs3bench.report.published_solutions import flags, match_run
from rrs3bench.solve.runner import SolverSpec, solve_case
from rrs3bench.store.result import ResultFile

PHC = ROOT / "tests" / "data" / "phc"

#: Run in a fresh interpreter (importing phcpy prints a banner on fd 1; bad input can abort
#: the interpreter): PHCpack's own parser reads the file, phcpy's strsol2dict parses each
#: solution it returns and each block of the file as written.
PHCPY_READ = textwrap.dedent("""\
    import json, re, sys
    from phcpy.interface import read_standard_system_and_solutions
    from phcpy.solutions import strsol2dict
    path, out = sys.argv[1], sys.argv[2]
    got = read_standard_system_and_solutions(path)
    pols, sols = got
    text = open(path).read().split("THE SOLUTIONS :", 1)[1]
    blocks = re.split(r"^solution \\d+ :$", text, flags=re.M)[1:]
    def clean(d):
        return {k: [v.real, v.imag] if isinstance(v, complex) else v for k, v in d.items()}
    json.dump({"pols": pols, "ada": [clean(strsol2dict(s)) for s in sols],
               "blocks": [clean(strsol2dict(b.strip())) for b in blocks]}, open(out, "w"))
    """)


def _phcpy_read(path: Path, tmp_path: Path) -> dict:
    out = tmp_path / "phcpy.json"
    p = subprocess.run([sys.executable, "-c", PHCPY_READ, str(path), str(out)],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    return json.loads(out.read_text())


def _points(d: list[dict], names: list[str]) -> list[np.ndarray]:
    return [np.array([complex(*s[n]) for n in names]) for s in d]


def _solve_with_phc(tmp_path: Path, case: str, *solvers: str) -> tuple[Path, ResultFile, str]:
    out, js = tmp_path / "sols.phc", tmp_path / "r.json"
    args = [x for s in solvers for x in ("--solver", s)]
    p = cli("solve", case, *args, "--phc", str(out), "--json", str(js))
    assert p.returncode == 0, p.stderr
    return out, ResultFile.read(js), p.stderr


def test_phc_output_read_back_by_phcpack_phcpy_and_the_toolkit(tmp_path):
    """lumped (complex coefficients, variables x1 x3 x4 x2): the written file holds the
    system and all 4 solutions; PHCpack's parser reads 4 polynomials and 4 solutions,
    strsol2dict parses every block, and the toolkit reads the file as a case whose published
    solutions are the written points; every reading agrees with each solver's own answer."""
    out, res, err = _solve_with_phc(tmp_path, str(PHC / "lumped"), "phcpy", "homotopy")
    assert f"wrote {out}" in err
    text = out.read_text()
    assert "THE SOLUTIONS :\n4 4\n" in text and text.count("== err :") == 4
    case = load_case(out)                      # the toolkit's reader, as a case
    names = list(case.variables)
    assert sorted(names) == ["x1", "x2", "x3", "x4"]
    mine = [np.array([complex(*z) for z in s]) for s in case.published["solutions"]]
    assert case.expected["solutions"] == 4 and len(case.published["rco"]) == 4
    for run in res.runs:
        order = [res.case["variables"].index(n) for n in names]
        theirs = [s.w[order] for s in run.solutions]
        ok, why = same_solution_set(mine, theirs, 1e-9)
        assert ok, (run.label, why)
    got = _phcpy_read(out, tmp_path)
    assert len(got["pols"]) == 4 and all(p.endswith(";") for p in got["pols"])
    # phcpy prints its solutions with 15 digits; the blocks as written carry 17
    ok, why = same_solution_set(_points(got["ada"], names), mine, 1e-13)
    assert ok, why
    blocks = _points(got["blocks"], names)
    assert all(np.array_equal(a, b) for a, b in zip(blocks, mine, strict=True))
    # rco = 1/κ₁ computed here: within a factor 2 of PHCpack's own estimate in the source
    source = read_phc(PHC / "lumped")
    for d, x in zip(got["blocks"], blocks, strict=True):
        assert d["m"] == 1 and d["t"] == [1.0, 0.0] and d["res"] < 1e-12 and 0 < d["err"] < 1e-12
        pub = min(source.solutions, key=lambda s: np.max(np.abs(
            np.array([s.values[source.variables.index(n)] for n in names]) - x)))
        assert 0.5 < d["rco"] / pub.rco < 2, (d["rco"], pub.rco)


def test_phc_output_of_a_mechanism_and_renamed_variables(tmp_path):
    """default: all 16 solutions (the 10 complex ones too, which the table lists only with
    --all) in w1..w9; a variable PHCpack would misread (`e`) is renamed in the file, said on
    stderr and in the file's text, and PHCpack's parser reads the file."""
    out, res, _ = _solve_with_phc(tmp_path, "default", "sylvester")
    names = tuple(f"w{i}" for i in range(1, 10))
    pf = read_phc(out)              # variables in the order they first appear in the text
    assert sorted(pf.variables) == sorted(names) and len(pf.solutions) == 16
    order = [pf.variables.index(n) for n in names]
    ok, why = same_solution_set([np.array(s.values)[order] for s in pf.solutions],
                                [s.w for s in res.runs[0].solutions], 1e-9 * 0.6)
    assert ok, why
    f = tmp_path / "e.toml"
    f.write_text('name = "e"\n[system]\nvariables = ["e", "y"]\n'
                 'equations = ["e^2 - 2", "y - e - 1"]\n', encoding="utf-8")
    out, res, err = _solve_with_phc(tmp_path, str(f), "phcpy")
    assert "rrs3bench: --phc: renamed variables for PHCpack: z1 = e" in err
    assert "variables renamed for PHCpack: z1 = e" in out.read_text()
    got = _phcpy_read(out, tmp_path)
    ok, why = same_solution_set(_points(got["ada"], ["z1", "y"]),
                                [s.w for s in res.runs[0].solutions], 1e-13)
    assert ok, why


def test_phc_output_path_is_checked_before_solving(tmp_path):
    out = tmp_path / "missing" / "s.phc"
    p = cli("solve", "default", "--solver", "sylvester", "--phc", str(out))
    assert p.returncode == 2 and "Traceback" not in p.stderr
    line = p.stderr.strip()
    assert "\n" not in line and "--phc" in line and "does not exist" in line, line
    assert "solve: [" not in p.stderr and not out.parent.exists()
    p = cli("solve", "default", "--solver", "sylvester", "--phc", "-", "--csv", "-")
    assert p.returncode == 2 and "--csv and --phc cannot both go to stdout" in p.stderr
    p = cli("solve", str(PHC / "mickey"), "--solver", "phcpy", "--phc", "-")
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("2\n") and "THE SOLUTIONS :\n4 2\n" in p.stdout
    assert "case mickey" in p.stderr          # the tables went to stderr


def test_solution_lists_alone_and_in_a_file_read_back(tmp_path):
    """read_solutions takes a bare list (`N n`, the blocks), the same after `THE SOLUTIONS :`,
    or a whole file, keyed by name in any order."""
    pts = [PhcPoint((1 + 2j, -0.5), 2, 1e-17, 0.25, 1e-16), PhcPoint((3.0, 1e-300j))]
    sec = solution_section(["y", "x"], pts)
    bare = tmp_path / "bare"
    bare.write_text(sec.split("\n", 1)[1])
    headed = tmp_path / "headed"
    headed.write_text(sec)
    whole = tmp_path / "whole"
    whole.write_text("2\nx^2 - y;\ny - 1;\n\n" + sec)
    for f in (bare, headed, whole):
        got = read_solutions(f, ("x", "y"))
        assert [s.values for s in got] == [(-0.5, 1 + 2j), (1e-300j, 3.0)], f.name
        assert (got[0].m, got[0].rco, got[0].err) == (2, 0.25, 1e-17)


# ----------------------------------------------------------------------------- published points

def _doctored(tmp_path: Path) -> Path:
    """A copy of the shipped mickey with solution 3's x changed: no longer a solution."""
    text = (PHC / "mickey").read_text()
    head, _, tail = text.partition("solution 3 :")
    tail = tail.replace(" x :  1.23606797749979E+00", " x :  2.23606797749979E+00", 1)
    f = tmp_path / "mickey"
    f.write_text(head + "solution 3 :" + tail)
    assert f.read_text() != text
    return f


def test_a_published_point_that_is_not_a_solution_is_named_not_blamed(tmp_path):
    f = _doctored(tmp_path)
    case = load_case(f)
    res = solve_case(case, [SolverSpec("phcpy", "phcpy")])
    run = res.runs[0]
    assert run.status == "ok" and len(run.solutions) == 4
    m = match_run(case, run)
    assert (m.required, m.matched, m.missed, m.not_solutions) == (3, 3, [], [2])
    fl = flags(case, res.runs)
    assert len(fl) == 1 and re.fullmatch(r"published point 3 is not a solution \(residual "
                                         r"2\.\de-01\): left out of the comparison", fl[0]), fl
    # the shipped file itself: nothing to say
    clean = load_case(PHC / "mickey")
    assert flags(clean, solve_case(clean, [SolverSpec("phcpy", "phcpy")]).runs) == []


def test_report_says_which_published_point_is_not_a_solution(tmp_path):
    f = _doctored(tmp_path)
    p = cli("report", str(f), "--solver", "phcpy", "-o", str(tmp_path / "out.md"))
    assert p.returncode == 0, p.stderr
    assert "published point 3 is not a solution (residual 2." in p.stderr
    assert "path failure" not in p.stderr and "missed" not in p.stderr
    md = (tmp_path / "out.md").read_text()
    assert "4 listed, 3 regular (rco > 1e-08), 1 not a solution of the system (point 3: " \
           "left out)" in md
