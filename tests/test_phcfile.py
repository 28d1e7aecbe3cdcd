"""PHCpack files: the reader on each feature of the format, bad files (one line, exit 2, nothing
written), TOML complex literals, honest certification with complex coefficients, `import`, and
the round trip file -> case -> `system --format phc` -> `phc -b`."""

from __future__ import annotations

import shutil
import subprocess
import tomllib

import numpy as np
import pytest
import sympy as sp

from helpers import ROOT, cli
from rrs3bench.check.certify import IntervalSystem, certify_start
from rrs3bench.errors import InputError
from rrs3bench.model.case import case_from_data, load_case
from rrs3bench.model.phcfile import looks_like_phc, parse_phc, read_phc
from rrs3bench.model.problem import build_system

DATA = ROOT / "tests" / "data" / "phc"


def test_features_multiline_powers_rationals_complex_names():
    text = """ 3 2
  27/4*e**2 + 1.5E-01*t^2
  - 2.5e+1*(e - t)*(e + t) + (1.0 + 2.0*i)*t - 3*i
  ;
 e*t - 1/3;
 e
 *t*I - 1
 ;
TITLE : free text; with semicolons ; and x**2 + y;
"""
    # 3 equations but the first line says 2 variables: refused as non-square
    with pytest.raises(InputError, match="line 1"):
        parse_phc(text, "f")
    pf = parse_phc(text.replace(" 3 2", " 2").replace(" e*t - 1/3;\n", ""), "f")
    e, t = sp.symbols("e t")
    assert pf.variables == ("e", "t")                     # e and t are variables, in order
    want = [sp.Rational(27, 4) * e**2 + sp.Rational(15, 100) * t**2 - 25 * (e**2 - t**2)
            + (1 + 2 * sp.I) * t - 3 * sp.I, sp.I * e * t - 1]
    assert [sp.expand(a - b) for a, b in zip(pf.equations, want, strict=True)] == [0, 0]
    assert not pf.real_coefficients
    assert pf.text.startswith("TITLE") and not pf.has_solutions


def test_exponent_only_after_a_numeral():
    pf = parse_phc("2\n 2e-1*e + E;\n e*E - 2e2;\n", "f")
    e, E = sp.symbols("e E")
    assert pf.variables == ("e", "E")
    assert sp.expand(pf.equations[0] - (sp.Rational(1, 5) * e + E)) == 0
    assert sp.expand(pf.equations[1] - (e * E - 200)) == 0


def test_solutions_new_format_with_variable_t_and_generating_header():
    text = """2
 t**2 - x;
 x - 4;
THE SOLUTIONS : (generating)
2 2
===========================================================
solution 1 :
t :  1.00000000000000E+00   0.00000000000000E+00
m : 2
the solution for t :
 t :  2.00000000000000E+00   0.00000000000000E+00
 x :  4.00000000000000E+00   0.00000000000000E+00
== err :  1.0E-16 = rco :  2.0E-01 = res :  0.0E+00 = real regular ==
solution 2 :
t :  1.00000000000000E+00   0.00000000000000E+00
m : 1
the solution for t :
 x :  4.00000000000000E+00   1.00000000000000E-30
 t : -2.00000000000000E+00   0.00000000000000E+00
== err :  1.0E-16 = rco :  2.0E-01 = res :  0.0E+00 ==
"""
    pf = parse_phc(text, "f")
    assert pf.variables == ("t", "x") and pf.generating
    assert [s.values for s in pf.solutions] == [(2, 4), (-2, complex(4, 1e-30))]
    assert pf.solutions[0].m == 2 and pf.solutions[1].rco == 0.2


def test_old_format_without_err_lines(tmp_path):
    text = """ 1
x**2 - 2;
THE SOLUTIONS :
2 1
===========================================================
solution 1 :
t :  1.00000000000000E+00   0.00000000000000E+00
m : 1
the solution for t :
 x :  1.41421356237310E+00   0.00000000000000E+00
===========================================================
solution 2 :
t :  1.00000000000000E+00   0.00000000000000E+00
m : 1
the solution for t :
 x : -1.41421356237310E+00   0.00000000000000E+00
===========================================================
"""
    pf = parse_phc(text, "f")
    assert [s.values[0] for s in pf.solutions] == [1.4142135623731, -1.4142135623731]
    assert pf.solutions[0].rco is None


def test_demo_files_listed_points_satisfy_their_systems():
    for name in ("mickey", "lumped"):
        pf = read_phc(DATA / name)
        f = sp.lambdify(pf.symbols, list(pf.equations))
        assert len(pf.solutions) == 4
        for s in pf.solutions:
            assert max(abs(complex(v)) for v in f(*s.values)) < 1e-12
    assert read_phc(DATA / "mickey").counts == {"D": 4, "bz": 4, "bs": 4, "mv": 4}
    assert read_phc(DATA / "lumped").variables == ("x1", "x3", "x4", "x2")


BAD = {
    "truncated": ("2\n x**2 + y**2 - 1;\n x - y\n", "line 3", "no ending ';'"),
    "truncated-solutions": ("1\n x - 1;\nTHE SOLUTIONS :\n2 1\n====\nsolution 1 :\n"
                            "t : 1.0 0.0\nm : 1\nthe solution for t :\n x : 1.0 0.0\n",
                            "line 10", "truncated: solution 2 of 2"),
    "wrong-count": ("3\n x**2 - 1;\n y - x;\n\nTITLE : two equations; really\n", "line 5",
                    "expected"),
    "too-few-declared": ("1\n x*y - 1;\n x - y;\n", "line 1", "declares 1 equations, but the 1 "
                         "polynomials use 2 variables"),
    "unknown-symbol": ("2\n x**2 + $y - 1;\n x - y;\n", "line 2", "the symbol '$'"),
    "function": ("2\n sin(x) - y;\n x - y;\n", "line 2", "unknown function 'sin'"),
    "garbage-solution": ("1\n x - 1;\nTHE SOLUTIONS :\n1 1\n====\nsolution 1 :\n"
                         "t : 1.0 0.0\nm : 1\nthe solution for t :\n x : one 0.0\n",
                         "line 10", "expected 'name : re im'"),
    "first-line": ("two\n x - 1;\n", "line 1", "the number of equations"),
}


@pytest.mark.parametrize("kind", sorted(BAD))
def test_bad_files_name_the_line(kind):
    text, line, what = BAD[kind]
    with pytest.raises(InputError) as exc:
        parse_phc(text, "bad")
    msg = str(exc.value)
    assert msg.startswith(f"bad: {line}: ") and what in msg and "\n" not in msg


@pytest.mark.slow
def test_bad_files_on_the_command_line_exit_2_and_write_nothing(tmp_path):
    for kind in ("truncated", "wrong-count", "unknown-symbol", "garbage-solution"):
        f = tmp_path / kind
        f.write_text(BAD[kind][0])
        out = tmp_path / f"{kind}.toml"
        for args in (["import", str(f), "-o", str(out)], ["system", str(f), "--format", "phc"]):
            r = cli(*args, timeout=120)
            assert r.returncode == 2, (kind, r.stderr)
            lines = r.stderr.strip().splitlines()
            assert len(lines) == 1 and str(f) in lines[0] and BAD[kind][1] in lines[0]
            assert r.stdout == ""
        assert not out.exists() and [p.name for p in tmp_path.iterdir()
                                     if p.suffix == ".toml"] == []


def test_recognition(tmp_path):
    assert looks_like_phc(DATA / "mickey")
    (tmp_path / "x.toml").write_text("2\n")
    (tmp_path / "notes").write_text("\n\n  hello\n")
    assert not looks_like_phc(tmp_path / "x.toml") and not looks_like_phc(tmp_path / "notes")
    case = load_case(DATA / "lumped")
    assert case.name == "lumped" and case.variables == ("x1", "x3", "x4", "x2")
    assert case.expected["solutions"] == 4 and case.published["counts"]["mv"] == 7


def test_toml_complex_literals_and_i_as_variable():
    data = {"name": "c", "system": {"variables": ["i", "x"],
                                    "equations": ["(1 - 0.5j)*x + i", "2.5j*i - x**2 + 1/4j"]}}
    sysm = build_system(case_from_data(data, "c.toml"))
    i, x = sysm.symbols
    assert sp.expand(sysm.equations[0] - ((1 - sp.Rational(1, 2) * sp.I) * x + i)) == 0
    assert sp.expand(sysm.equations[1] - (sp.Rational(5, 2) * sp.I * i - x**2
                                          - sp.Rational(1, 4) * sp.I)) == 0


def test_no_certified_real_claim_for_complex_coefficients():
    # (x - 1)(x - 2i) = 0 has the real root x = 1, but its coefficients are not real: the
    # conjugation argument does not apply, so the root is certified, not "certified real".
    data = {"name": "c", "system": {"variables": ["x"], "equations": ["x**2 - (1 + 2j)*x + 2j"]}}
    isys = IntervalSystem(build_system(case_from_data(data, "c.toml")))
    assert not isys.real_coefficients
    root = certify_start(isys, np.array([1.0 + 0j]))
    assert root is not None and not root.real and abs(root.x[0] - 1) < 1e-12
    real = {"name": "r", "system": {"variables": ["x"], "equations": ["x**2 - 3*x + 2"]}}
    root = certify_start(IntervalSystem(build_system(case_from_data(real, "r.toml"))),
                         np.array([1.0 + 0j]))
    assert root is not None and root.real


def test_published_generic_validated():
    base = {"name": "p", "system": {"variables": ["x"], "equations": ["x - 1"]}}
    good = dict(base, published={"solutions": [[[1.0, 0.0]]], "rco": [0.5],
                                 "counts": {"n": 1, "D": 1, "sols": 1, "note": "n"}})
    assert case_from_data(good, "p.toml").published["counts"]["sols"] == 1
    for pub, fld in (({"solutions": [[1.0, 0.0]]}, "published.solutions[0]"),
                     ({"solutions": [[[1.0, 0.0]]], "rco": []}, "published.rco"),
                     ({"counts": {"mv": -1}}, "published.counts.mv"),
                     ({"counts": {"n": 2}}, "published.counts.n"),
                     ({"sols": 1}, "published.sols")):
        with pytest.raises(InputError, match=fld.replace("[", r"\[").replace("]", r"\]")):
            case_from_data(dict(base, published=pub), "p.toml")


def test_import_exact_and_round_trip_through_phc(tmp_path):
    """lumped (complex coefficients): import -> TOML case -> `system --format phc` -> phc -b;
    phc's solutions are the published ones."""
    out = tmp_path / "lumped.toml"
    r = cli("import", str(DATA / "lumped"), "-o", str(out), "--source", "test data",
            timeout=120)
    assert r.returncode == 0, r.stderr
    data = tomllib.loads(out.read_text())
    assert data["source"] == "test data" and data["expected"]["solutions"] == 4
    assert data["published"]["counts"] == {"n": 4, "D": 16, "bz": 8, "bs": 11, "mv": 7,
                                           "sols": 4}
    pf = read_phc(DATA / "lumped")
    case = load_case(out)
    sysm = build_system(case)
    assert case.variables == pf.variables
    for a, b in zip(sysm.equations, pf.equations, strict=True):   # decimals kept digit for digit
        diff = sp.expand(a - b)
        assert all(abs(complex(c)) < 1e-30 for c in sp.Poly(diff, *sysm.symbols).coeffs())
    if shutil.which("phc") is None:
        pytest.skip("the phc program is not installed (Debian package phcpack)")
    r = cli("system", str(out), "--format", "phc", timeout=120)
    assert r.returncode == 0
    inp = tmp_path / "in.phc"
    inp.write_text(r.stdout)
    subprocess.run(["phc", "-b", str(inp), str(tmp_path / "out.phc")], capture_output=True,
                   timeout=120, check=True)
    got = [np.array(s.values) for s in read_phc(inp).solutions]   # phc appends its solutions
    for s in pf.solutions:
        p = np.array(s.values)
        near = min(float(np.max(np.abs(g - p))) for g in got)
        assert near <= 1e-6 * max(1.0, float(np.max(np.abs(p))))


def test_import_refuses_bad_output(tmp_path):
    r = cli("import", str(DATA / "mickey"), "-o", str(tmp_path / "nodir" / "m.toml"),
            timeout=120)
    assert r.returncode == 2 and "-o" in r.stderr
    r = cli("import", str(DATA / "mickey"), "-o", str(tmp_path / "m.txt"), timeout=120)
    assert r.returncode == 2 and not (tmp_path / "m.txt").exists()


def test_report_dir_bad_file_exits_2_before_solving(tmp_path):
    cases = tmp_path / "cases"
    cases.mkdir()
    shutil.copy(DATA / "mickey", cases / "mickey")
    (cases / "broken").write_text(BAD["unknown-symbol"][0])
    (cases / "README.md").write_text("not a case\n")
    out = tmp_path / "out"
    r = cli("report", str(cases), "--solver", "phcpy", "-o", str(out), timeout=120)
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1
    assert "broken" in r.stderr and "line 2" in r.stderr and not out.exists()
    r = cli("report", str(cases), "-o", str(tmp_path / "no" / "out"), timeout=120)
    assert r.returncode == 2 and not (tmp_path / "no").exists()


@pytest.mark.slow
def test_report_dir_writes_reports_and_index(tmp_path):
    cases = tmp_path / "demo"
    cases.mkdir()
    shutil.copy(DATA / "mickey", cases / "mickey")
    shutil.copy(ROOT / "cases" / "phcpack-demo" / "rediff3.toml", cases / "rediff3.toml")
    out = tmp_path / "out"
    r = cli("report", str(cases), "--solver", "phcpy", "-o", str(out), timeout=300)
    assert r.returncode == 0, r.stderr
    assert sorted(p.name for p in out.iterdir() if p.suffix in (".md", ".json")) == [
        "index.md", "mickey.json", "mickey.md", "rediff3.json", "rediff3.md"]
    index = (out / "index.md").read_text()
    row = next(ln for ln in index.splitlines() if ln.startswith("| [rediff3]"))
    # n, D, bz (published), bz (ours), mv (published), mv (phcpy), #sols, found; matched
    # (published: PHCpack's READ_ME; found: the 7 in (C*)^3 and (0, 0, 0))
    cells = [c.strip() for c in row.strip("|").split("|")]
    assert cells[1:9] == ["3", "8", "8", "8", "7", "7", "7", "8"] and cells[10] == "7/7"
    assert "1 affine solutions with zero coordinates" in index
