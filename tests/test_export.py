"""`rrs3bench system`: each format read back by its own tool (the `phc` program, Bertini 2's
parser, Python's exec), checked against independent answers (hand-written polynomials, the known
level pose of T3, the roots 2cos(2πk/7)); numbers shortest and free of round-off terms."""

from __future__ import annotations

import math
import re
import shutil
import subprocess

import numpy as np
import pytest
import sympy as sp

from rrs3bench.cli.main import main


class _Out:
    def __init__(self, code: int, out: str, err: str) -> None:
        self.returncode, self.stdout, self.stderr = code, out, err


@pytest.fixture
def cli(capsys):
    """`rrs3bench ARGS` in this process (no backend is imported by `system`)."""
    def run(*args: str, timeout: float = 0) -> _Out:
        code = main(list(args))
        o = capsys.readouterr()
        return _Out(code, o.out, o.err)
    return run

# x^3 + x^2 - 2x - 1 = 0 after eliminating: its roots are 2cos(2πk/7), k = 1, 2, 3.
CUBIC = ["{a}^2 + {b} - 2", "{b}*{c} - 1", "{a} - {c} + 1"]
ROOTS = sorted(2 * math.cos(2 * math.pi * k / 7) for k in (1, 2, 3))
# T3 is built so that the level pose with centre (0, 0, 80) is a solution (C1 at azimuth 90°).
R3 = 45.0 * math.sqrt(3) / 2
T3_LEVEL = np.array([0, 45, 80, -R3, -22.5, 80, R3, -22.5, 80], dtype=float)


def _case(tmp_path, names: list[str], name: str = "g") -> str:
    a, b, c = names
    eqs = ", ".join(f'"{e.format(a=a, b=b, c=c)}"' for e in CUBIC)
    vs = ", ".join(f'"{n}"' for n in names)
    f = tmp_path / f"{name}.toml"
    f.write_text(f'name = "{name}"\n[system]\nvariables = [{vs}]\nequations = [{eqs}]\n',
                 encoding="utf-8")
    return str(f)


def _hand(names: list[str]) -> list[sp.Expr]:
    a, b, c = (sp.Symbol(n) for n in names)
    return [a**2 + b - 2, b * c - 1, a - c + 1]


NAMES = [["x", "y", "z"], ["e", "λ", "lambda"], ["I", "Symbol", "pi"]]


@pytest.mark.parametrize("names", NAMES)
def test_sympy_format_is_python_that_rebuilds_the_system(cli, tmp_path, names):
    p = cli("system", _case(tmp_path, names), "--format", "sympy", timeout=60)
    assert p.returncode == 0, p.stderr
    ns: dict = {}
    exec(compile(p.stdout, "<system>", "exec"), ns)    # noqa: S102 - the point of the test
    got = ns["equations"]
    for g, want in zip(got, _hand(names), strict=True):
        assert sp.expand(g - want) == 0, (g, want)
    imported = re.match(r"from sympy import (.*)", p.stdout).group(1).split(", ")
    body = p.stdout.split("\n", 1)[1]
    for name in imported:
        assert re.search(rf"\b{name}\b", body), f"{name} imported but unused"


def test_sympy_format_keeps_exact_rationals(cli, tmp_path):
    f = tmp_path / "r.toml"
    f.write_text('name = "r"\n[system]\nvariables = ["x", "y"]\n'
                 'equations = ["x^2 - y/3", "x + 0.09*y - 1"]\n')
    p = cli("system", str(f), "--format", "sympy", timeout=60)
    assert p.returncode == 0, p.stderr
    assert "0.09*y" in p.stdout and "0.0899" not in p.stdout
    ns: dict = {}
    exec(p.stdout, ns)      # noqa: S102
    x, y = sp.symbols("x y")
    assert sp.expand(ns["equations"][0] - (x**2 - sp.Rational(1, 3) * y)) == 0


@pytest.mark.skipif(shutil.which("phc") is None, reason="the phc program is not installed")
@pytest.mark.parametrize("names", NAMES[:2])
def test_phc_format_solved_by_the_phc_program(cli, tmp_path, names):
    p = cli("system", _case(tmp_path, names), "--format", "phc", timeout=60)
    assert p.returncode == 0, p.stderr
    (tmp_path / "in.phc").write_text(p.stdout)
    subprocess.run(["phc", "-b", str(tmp_path / "in.phc"), str(tmp_path / "out.phc")],
                   capture_output=True, timeout=120, check=True, cwd=tmp_path)
    out = (tmp_path / "out.phc").read_text()
    final = out[out.rindex("THE SOLUTIONS"):]
    first = names[0] if names[0] not in ("e",) else "z1"      # the renamed `e` (stderr says)
    if names[0] == "e":
        assert "z1 = e" in p.stderr
    vals = sorted(float(m) for m in re.findall(rf"^ {first} :\s+(\S+)", final, re.M))
    assert len(vals) == 3
    assert np.allclose(vals, ROOTS, atol=1e-10)


def test_bertini_format_read_by_bertini_2(cli, tmp_path):
    bertini = pytest.importorskip("bertini")
    from rrs3bench.model.formats import bertini_input_section

    names = NAMES[1]
    p = cli("system", _case(tmp_path, names), "--format", "bertini", timeout=60)
    assert p.returncode == 0, p.stderr
    parsed = bertini.parse.system(bertini_input_section(p.stdout))
    x = np.array([0.3 + 0.2j, -1.1 + 0.5j, 0.7 - 0.4j])
    want = [complex(e.subs(dict(zip((sp.Symbol(n) for n in names), x, strict=True))))
            for e in _hand(names)]
    assert np.allclose(np.asarray(parsed.eval(x), dtype=complex), want, atol=1e-12)


@pytest.mark.parametrize("fmt", ["phc", "bertini", "sympy"])
def test_t3_exports_vanish_at_the_level_pose(cli, fmt):
    p = cli("system", "t3", "--format", fmt, timeout=60)
    assert p.returncode == 0, p.stderr
    w = sp.symbols("w1:10")
    at = dict(zip(w, T3_LEVEL, strict=True))
    if fmt == "sympy":
        ns: dict = {}
        exec(p.stdout, ns)      # noqa: S102
        eqs = ns["equations"]
    else:
        text = p.stdout
        if fmt == "bertini":
            text = "\n".join(ln.split("=", 1)[1] for ln in text.splitlines()
                             if re.match(r"f\d+ =", ln))
        else:
            text = "\n".join(text.splitlines()[1:])
        eqs = [sp.sympify(t.strip().rstrip(";").replace("^", "**"), locals=dict(
            (s.name, s) for s in w)) for t in text.splitlines() if t.strip()]
    assert len(eqs) == 9
    for e in eqs:
        assert abs(float(e.subs(at))) < 1e-9 * 85.0**2, e


def _expr(line: str) -> str:
    """The polynomial of one output line (phc `...;`, sympy `...,`, latex `f_{k} &= ... = 0`)."""
    s = re.sub(r"^f_\{\d+\} &= ", "", line.strip())
    return re.sub(r"(;|,|= 0 \\\\|= 0)$", "", s).strip()


@pytest.mark.parametrize("args", [("--format", "phc"), ("--format", "latex"),
                                  ("--format", "sympy"), ("--format", "latex", "--reduced")])
def test_numbers_are_shortest_and_free_of_round_off_terms(cli, args):
    p = cli("system", "default", *args, timeout=60)
    assert p.returncode == 0, p.stderr
    nums = re.findall(r"\d+\.\d+(?:e-?\d+)?", p.stdout)
    assert nums
    for t in nums:
        assert repr(float(t)) == t, t                          # shortest round trip
        assert float(t) > 1e-12, t                             # no 1.1e-17 terms
    assert "10^{" not in p.stdout and "1.0*" not in p.stdout and "1.0 w" not in p.stdout
    if "--reduced" not in args:
        # the limb planes through A_i: A_i·u_i = 0 exactly for the symmetric form, so the
        # three linear equations have no constant term; u_1 = (-1, 0, 0): f1 = -w1
        lines = [ln for ln in p.stdout.splitlines() if "w" in ln and "symbols" not in ln][:3]
        exprs = [_expr(ln) for ln in lines]
        assert exprs[0] in ("-w1", "- w_{1}"), lines[0]
        for e in exprs[1:]:
            assert not re.search(r"[+-] [0-9.e-]+$", e), e        # no constant term


def test_reduced_says_what_it_eliminated(cli):
    p = cli("system", "default", "--format", "phc", "--reduced", timeout=60)
    assert p.returncode == 0, p.stderr
    # u_i = (-sin φ_i, cos φ_i, 0) at φ = 90°, 210°, 330°: the largest components are x, y, y
    assert "eliminated w1, w5, w8" in p.stderr
    assert not re.search(r"\bw[158]\b", p.stdout)
