"""What a new user reads: hints for equations written as f = g, the column of a syntax error,
unicode names, plurals and kinds in messages, --version, the solver list, golden's advice, and a
report's suggested command that works for a case outside cases/."""

from __future__ import annotations

import re
import shlex
import shutil

import pytest

from rrs3bench import __version__
from rrs3bench.cli.main import main
from rrs3bench.solve.registry import entries


@pytest.fixture
def run(capsys):
    def go(*args: str) -> tuple[int, str, str]:
        try:
            code = main(list(args))
        except SystemExit as exc:      # argparse's --version
            code = int(exc.code or 0)
        o = capsys.readouterr()
        return code, o.out, o.err
    return go


def _system(tmp_path, names, eqs) -> str:
    f = tmp_path / "s.toml"
    vs = ", ".join(f'"{n}"' for n in names)
    es = ", ".join(f'"{e}"' for e in eqs)
    f.write_text(f'name = "s"\n[system]\nvariables = [{vs}]\nequations = [{es}]\n',
                 encoding="utf-8")
    return str(f)


def test_equation_written_with_equals_gets_the_hint(run, tmp_path):
    code, _, err = run("system", _system(tmp_path, ["x", "y"], ["x^2 + y^2 = 1", "x - y"]))
    assert code == 2
    assert "system.equations[0]" in err and "write f, meaning f = 0" in err
    assert "'x^2 + y^2 - (1)'" in err


@pytest.mark.parametrize("text, column", [("x - y +", 8), ("x*(y + 1", 3), ("x + * y", 5),
                                          ("x + y)", 6)])
def test_syntax_error_gives_the_column_in_the_text(run, tmp_path, text, column):
    code, _, err = run("system", _system(tmp_path, ["x", "y"], [text, "x - 1"]))
    assert code == 2 and err.count("\n") == 1
    assert f"syntax error at column {column}" in err, err
    # the column points into the text as written
    assert text[column - 1:column] in "+*()" or column == len(text) + 1


def test_greek_names_are_accepted_and_renamed_for_phc(run, tmp_path):
    f = _system(tmp_path, ["α", "β"], ["α^2 + β - 2", "α*β - 1"])
    code, out, err = run("system", f, "--format", "phc")
    assert code == 0, err
    assert "α" not in out and "β" not in out and "renamed" in err
    code, out, _ = run("system", f, "--format", "sympy")
    assert code == 0 and "α, β = symbols('α β')" in out


def test_non_square_message_uses_singular_for_one(run, tmp_path):
    code, _, err = run("system", _system(tmp_path, ["x", "y"], ["x - y"]))
    assert code == 2 and "1 equation in 2 variables" in err


def test_option_kind_is_named_in_words(run):
    code, _, err = run("solve", "default", "--solver", "phcpy", "--option", "phcpy.tasks=x")
    assert code == 2 and "takes an integer, got 'x'" in err


def test_version(run):
    code, out, _ = run("--version")
    assert code == 0 and out.strip() == f"rrs3bench {__version__}"


def test_solvers_hides_test_only_ones_unless_all(run):
    test_only = [n for n, e in entries().items() if e.cls is not None and e.cls.test_only]
    assert set(test_only) >= {"test-hang", "test-raise", "test-abort"}
    _, out, _ = run("solvers")
    listed = {ln.split()[0] for ln in out.splitlines() if ln and not ln.startswith((" ", "("))}
    assert not listed & set(test_only) and "phcpy" in listed
    assert "rrs3bench-no-such" not in out and "solvers --all" in out
    _, out, _ = run("solvers", "--all")
    assert all(re.search(rf"^{n}\s", out, re.M) for n in test_only)


def test_golden_with_one_solver_advises_naming_another(run, tmp_path):
    code, _, err = run("golden", "default", "--solver", "phcpy", "-o", str(tmp_path))
    assert code == 1
    assert "Install or merge" not in err and "--solver" in err
    others = [n for n, e in entries().items()
              if e.default and e.availability() is None and n != "phcpy"]
    assert all(n in err for n in others)


def test_report_suggests_a_command_that_works_outside_cases(run, tmp_path):
    from helpers import ROOT

    rig = tmp_path / "my rig.toml"
    shutil.copy(ROOT / "cases" / "default.toml", rig)
    text = rig.read_text().replace('name = "default"', 'name = "my-rig"')
    rig.write_text(text)
    code, _, err = run("report", str(rig), "--solver", "sylvester", "-o",
                       str(tmp_path / "r.md"))
    assert code == 0, err
    md = (tmp_path / "r.md").read_text()
    cmd = re.search(r"`rrs3bench (system [^`]*--reduced)`", md).group(1)
    code, out, err = run(*shlex.split(cmd))
    assert code == 0, err
    assert out.startswith("\\begin{aligned}")
