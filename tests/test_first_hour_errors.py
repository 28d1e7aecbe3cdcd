"""A researcher's first hour (issue 23), errors that escaped and the command line's smaller
things, each retried as the issue wrote it through the real command line: output folders
checked before the solve, a closed pipe, a bare case name in the current folder, did-you-mean
for solvers, the kind's input keys, campaign keys, angles in the wrong unit, invalid campaign
points in the summary, report file names and index titles, and the help."""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from helpers import ROOT, cli

DEFAULT = (ROOT / "cases" / "default.toml").read_text(encoding="utf-8")
RPS = ('name = "x"\nkind = "3-RPS"\n[geometry]\nbase_side = 0.6\nplatform_side = 0.3\n'
       '[inputs]\n{inputs}\n')
PRS = ('name = "x"\nkind = "3-PRS"\n[geometry]\nbase_side = 0.6\nplatform_side = 0.3\n'
       'link = 0.4\n[inputs]\n{inputs}\n')
FAST = ("--solver", "sylvester")
IS_ROOT = hasattr(os, "geteuid") and os.geteuid() == 0


def _one_line_error(p: subprocess.CompletedProcess, *words: str) -> str:
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "Traceback" not in p.stderr
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    for w in words:
        assert w in lines[0], lines[0]
    return lines[0]


def _with_inputs(inputs: str) -> str:
    return DEFAULT.replace("q_deg = [60, 75, 50]", inputs)


# ----------------------------------------------------------------------------- output folders

def _write_commands(out: Path, campaign: Path) -> list[tuple[list[str], str]]:
    """Every command that writes a user's path, with the path in `out` (a folder that cannot
    be written, or a file standing where a folder should be)."""
    return [
        (["solve", "default", *FAST, "--json", str(out / "r.json")], "--json"),
        (["solve", "default", *FAST, "--csv", str(out / "r.csv")], "--csv"),
        (["report", "default", *FAST, "-o", str(out / "r.md")], "-o"),
        (["report", "default", *FAST, "-o", str(out / "reports")], "-o"),
        (["report", str(ROOT / "cases" / "phcpack-demo"), *FAST, "-o", str(out / "demo")],
         "-o"),
        (["golden", "default", *FAST, "-o", str(out / "golden")], "-o"),
        (["campaign", "run", str(campaign), "--store", str(out / "store"), "--workers", "1"],
         "--store"),
        (["import", str(ROOT / "tests" / "data" / "phc" / "mickey"), "-o",
          str(out / "c.toml")], "-o"),
    ]


def _campaign_file(tmp_path: Path) -> Path:
    f = tmp_path / "c.toml"
    f.write_text(textwrap.dedent(f"""\
        name = "c"
        case = "{ROOT / 'cases' / 'default.toml'}"
        solvers = ["sylvester"]
        seeds = [1]
        [grid]
        q1_deg = [50, 60, 2]
        """), encoding="utf-8")
    return f


def _check_refused_before_solving(out: Path, campaign: Path, why: str) -> None:
    for args, flag in _write_commands(out, campaign):
        if args[0] == "import" and not Path(args[1]).is_file():
            continue
        p = cli(*args)
        line = _one_line_error(p, f": {flag}:", why)
        assert str(out) in line, line
        assert "solve: [" not in p.stderr and "report: " not in p.stderr, args


def test_output_under_a_file_is_refused_before_solving(tmp_path):
    """A path whose folder is a regular file: one line naming it, exit 2, nothing solved."""
    afile = tmp_path / "afile"
    afile.write_text("not a folder\n")
    _check_refused_before_solving(afile, _campaign_file(tmp_path), "is a file, not a folder")
    assert afile.read_text() == "not a folder\n"


@pytest.mark.skipif(IS_ROOT, reason="running as root: chmod 0o555 does not stop root from "
                    "writing, so a read-only folder cannot be made here (the same check is "
                    "tested with a path under a regular file)")
def test_read_only_output_folder_is_refused_before_solving(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        _check_refused_before_solving(ro, _campaign_file(tmp_path), "is not writable")
        assert list(ro.iterdir()) == []
    finally:
        ro.chmod(0o755)


def test_the_writability_test_itself(tmp_path):
    """store.outpath's test leaves nothing behind in a writable folder, and names the folder
    of a path that cannot be written (an os.access refusal is simulated by a file)."""
    from rrs3bench.errors import InputError
    from rrs3bench.store.outpath import output_dir, output_file, writable_dir

    assert writable_dir(tmp_path) is None
    assert list(tmp_path.iterdir()) == []
    assert output_file(str(tmp_path / "x.json"), "--json") == tmp_path / "x.json"
    assert output_dir(str(tmp_path / "new"), "-o") == tmp_path / "new"
    assert not (tmp_path / "new").exists()
    (tmp_path / "f").write_text("")
    with pytest.raises(InputError, match="is a file, not a folder"):
        output_file(str(tmp_path / "f" / "x.json"), "--json")


# ----------------------------------------------------------------------------- a closed pipe

@pytest.mark.parametrize("extra", [[], ["--csv", "-"]])
def test_closed_pipe_exits_quietly_and_still_writes_the_files(tmp_path, extra):
    """`solve ... | head -3`: the reader is gone before the table is written (here: the pipe
    is closed before the command writes anything), no BrokenPipeError, and --json is written
    all the same."""
    out = tmp_path / "r.json"
    proc = subprocess.Popen([sys.executable, "-m", "rrs3bench", "solve", "default", *FAST,
                             "--all", "--json", str(out), *extra], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()
    err = proc.stderr.read().decode()
    code = proc.wait(300)
    assert "Traceback" not in err and "BrokenPipe" not in err, err
    assert code in (0, 141), (code, err)
    assert out.is_file() and f"wrote {out}" in err


def test_head_of_a_pipe_gets_the_first_lines(tmp_path):
    p = subprocess.run(f"{sys.executable} -m rrs3bench solve default --solver sylvester --all "
                       "| head -3", shell=True, cwd=ROOT, capture_output=True, text=True,
                       timeout=300)
    assert p.stdout.splitlines()[0].startswith("case default")
    assert len(p.stdout.splitlines()) == 3
    assert "Traceback" not in p.stderr and "BrokenPipe" not in p.stderr, p.stderr


# ----------------------------------------------------------------------------- case names

def test_bare_name_finds_the_case_in_the_current_folder(tmp_path):
    (tmp_path / "mine.toml").write_text(DEFAULT.replace('name = "default"', 'name = "mine"'),
                                        encoding="utf-8")
    p = cli("system", "mine", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert "did you mean" not in p.stderr
    p = cli("solve", "mine", *FAST, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert p.stdout.startswith("case mine"), p.stdout[:200]
    # ./NAME.toml comes before the shipped case of the same name
    (tmp_path / "default.toml").write_text(DEFAULT.replace('name = "default"', 'name = "own"'),
                                           encoding="utf-8")
    p = cli("solve", "default", *FAST, cwd=tmp_path)
    assert p.returncode == 0 and p.stdout.startswith("case own"), p.stdout[:200]
    # and a shipped name still works from a folder without it
    p = cli("system", "t2", cwd=tmp_path)
    assert p.returncode == 0, p.stderr


def test_unknown_solver_suggests_and_hides_test_only_ones():
    p = cli("solve", "default", "--solver", "phcpi")
    line = _one_line_error(p, "unknown solver 'phcpi'", "did you mean phcpy?", "--solver")
    assert "test-" not in line, line
    p = cli("solve", "default", "--solver", "x=nothing-like-it")
    line = _one_line_error(p, "unknown solver 'nothing-like-it'")
    assert "did you mean" not in line and "test-" not in line and "sylvester" in line


# ----------------------------------------------------------------------------- case inputs

@pytest.mark.parametrize("text, field, words", [
    (RPS.format(inputs="q_deg = [60, 75, 50]"), "inputs.q_deg",
     ["a 3-RPS case takes d", "q_deg is an input of 3-RRS"]),
    (RPS.format(inputs="h = [1, 1, 1]"), "inputs.h", ["a 3-RPS case takes d",
                                                      "h is an input of 3-PRS"]),
    (PRS.format(inputs="d = [1, 1, 1]"), "inputs.d", ["a 3-PRS case takes h"]),
    (_with_inputs("d = [1, 1, 1]"), "inputs.d", ["a 3-RRS case takes q_deg or q_rad",
                                                 "d is an input of 3-RPS"]),
    (_with_inputs("q_degs = [60, 75, 50]"), "inputs.q_degs", ["did you mean 'q_deg'"]),
])
def test_wrong_input_key_names_the_kinds_keys(tmp_path, text, field, words):
    f = tmp_path / "case.toml"
    f.write_text(text, encoding="utf-8")
    out = tmp_path / "r.json"
    p = cli("solve", str(f), *FAST, "--json", str(out))
    _one_line_error(p, f"{f}: {field}: unknown key", *words)
    assert not out.exists()


@pytest.mark.parametrize("inputs, warned", [
    ("q_rad = [45, 60, 70]", "inputs.q_rad: [45, 60, 70] has values above 2π"),
    ("q_rad = [1.0, 7.0, 0.5]", "inputs.q_rad"),
    ("q_deg = [1.047, 1.309, 0.873]", "inputs.q_deg: [1.047, 1.309, 0.873] all lie within ±2π"),
    ("q_deg = [60, 75, 50]", None),
    ("q_deg = [0, 0, 0]", None),             # a legitimate pose
    ("q_deg = [1, 2, 3]", None),             # whole small degrees are plausible
    ("q_deg = [0.5, 10, 3]", None),          # one beyond 2π: degrees
    ("q_rad = [-2.4, 2.3, 6.28]", None),     # within a turn
])
def test_angles_in_the_wrong_unit_warn_and_go_on(tmp_path, inputs, warned):
    f = tmp_path / "case.toml"
    f.write_text(_with_inputs(inputs), encoding="utf-8")
    p = cli("system", str(f))
    assert p.returncode == 0, p.stderr
    assert "Traceback" not in p.stderr
    warnings = [ln for ln in p.stderr.splitlines() if "warning" in ln]
    if warned is None:
        assert warnings == [], p.stderr
    else:
        assert len(warnings) == 1, p.stderr
        assert warnings[0].startswith(f"rrs3bench: warning: {f}: {warned}"), warnings[0]
        assert "look like" in warnings[0]


def test_angle_warning_is_shown_once_per_solve(tmp_path):
    f = tmp_path / "case.toml"
    f.write_text(_with_inputs("q_rad = [45, 60, 70]"), encoding="utf-8")
    p = cli("solve", str(f), *FAST)
    assert p.returncode == 0, p.stderr
    assert p.stderr.count("rrs3bench: warning:") == 1, p.stderr


# ----------------------------------------------------------------------------- campaigns

def test_unknown_campaign_key_lists_the_valid_ones(tmp_path):
    f = _campaign_file(tmp_path)
    f.write_text(f.read_text().replace('name = "c"', 'name = "c"\nworkerz = 4'))
    p = cli("campaign", "run", str(f), "--store", str(tmp_path / "s"))
    line = _one_line_error(p, f"{f}: workerz: unknown key", "valid keys: name, description",
                           "campaign run --workers")
    assert not (tmp_path / "s").exists(), line
    f.write_text(f.read_text().replace("workerz = 4", "chunks = 4"))
    p = cli("campaign", "run", str(f), "--store", str(tmp_path / "s"))
    _one_line_error(p, "chunks: unknown key (did you mean 'chunk'?)", "valid keys:")


def test_campaign_summary_names_the_invalid_points(tmp_path):
    f = tmp_path / "inv.toml"
    f.write_text(textwrap.dedent(f"""\
        name = "inv"
        case = "{ROOT / 'cases' / '3rps-16-real.toml'}"
        solvers = ["sf=sylvester"]
        options = ["sf.method=float"]
        seeds = [1]
        [grid]
        d1 = [-0.5, 2.0, 6]
        """), encoding="utf-8")
    p = cli("campaign", "run", str(f), "--store", str(tmp_path / "s"), "--workers", "1",
            "--no-progress")
    assert p.returncode == 0, p.stderr
    last = p.stderr.strip().splitlines()[-1]
    assert last.startswith("runs in the store: ok 4; 2 invalid points skipped"), last
    assert "first: point 0: inputs.d[0]: must be positive" in last, last


# ----------------------------------------------------------------------------- reports

CIRC = "2\nx^2 + y^2 - 1;\nx - y;\n"


@pytest.mark.slow
def test_report_of_a_phc_file_and_a_folder_named_dot(tmp_path):
    work = tmp_path / "mycases"
    work.mkdir()
    (work / "circ.phc").write_text(CIRC)
    p = cli("report", ".", "-o", "out/", "--solver", "homotopy", cwd=work)
    assert p.returncode == 0, p.stderr
    out = work / "out"
    names = sorted(q.name for q in out.iterdir())
    assert names == ["circ-y.png", "circ.json", "circ.md", "index.md"], names
    index = (out / "index.md").read_text(encoding="utf-8")
    assert index.startswith("# mycases: "), index[:80]
    assert "(circ.md)" in index
    # the single-case form names its files alike
    p = cli("report", "circ.phc", "-o", "one", "--solver", "homotopy", cwd=work)
    assert p.returncode == 0, p.stderr
    assert sorted(q.name for q in (work / "one").iterdir()) == ["circ-y.png", "circ.json",
                                                               "circ.md"]
    # and --from reads them back under the same names
    p = cli("report", ".", "--from", "out", "-o", "again", cwd=work)
    assert p.returncode == 0, p.stderr
    assert (work / "again" / "circ.md").is_file()


# ----------------------------------------------------------------------------- help, version

def _parsers():
    from rrs3bench.cli.main import build_parser

    stack = [("rrs3bench", build_parser())]
    while stack:
        name, p = stack.pop()
        yield name, p
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                stack += [(f"{name} {n}", sp) for n, sp in a.choices.items()]


def test_every_argument_has_help():
    missing = [f"{name}: {a.dest}" for name, p in _parsers() for a in p._actions
               if not isinstance(a, argparse._SubParsersAction) and not a.help]
    assert missing == []


def test_system_help_shows_its_default_format():
    p = cli("system", "--help")
    assert p.returncode == 0
    assert "default: sympy" in " ".join(p.stdout.split())


def test_version_and_help_answer():
    from rrs3bench import __version__

    p = cli("--version")
    assert p.returncode == 0 and p.stdout.strip() == f"rrs3bench {__version__}"
    p = cli("--help")
    assert p.returncode == 0 and "solve" in p.stdout
