"""The command line as users script it: exit statuses, clean stdout, the JSON format and schema."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import jsonschema
import pytest

from helpers import ROOT, cli
from rrs3bench.store.result import ResultFile, schema


@pytest.fixture(scope="module")
def default_json(tmp_path_factory):
    out = tmp_path_factory.mktemp("solve") / "out.json"
    p = cli("solve", "default", "--solver", "phcpy", "--json", str(out))
    return p, out


def test_solve_default_writes_16_solutions_6_real(default_json):
    p, out = default_json
    assert p.returncode == 0, p.stderr
    data = json.loads(out.read_text())
    jsonschema.validate(data, schema())
    assert data["schema"] == 1
    assert data["case"]["variables"] == [f"w{i}" for i in range(1, 10)]
    assert data["case"]["data"]["geometry"]["lower_links"] == [0.25, 0.25, 0.25]
    (run,) = data["runs"]
    assert run["status"] == "ok" and run["seed"] == 1
    assert len(run["solutions"]) == 16
    assert sum(s["real"] for s in run["solutions"]) == 6
    for s in run["solutions"]:
        assert len(s["w"]) == 9 and all(len(z) == 2 for z in s["w"])
        assert s["residual"] < 1e-9
        assert (s["pose"] is not None) == s["real"]
    assert run["time_s"] > 0 and run["wall_s"] >= run["time_s"]
    # the table on stdout, without PHCpack's banner or root counts
    assert "phcpy" in p.stdout and "16" in p.stdout
    assert "PHCv" not in p.stdout and "mixed volume" not in p.stdout


def test_result_file_round_trip_and_schema_rejects_damage(default_json, tmp_path):
    _, out = default_json
    rf = ResultFile.read(out)
    again = tmp_path / "again.json"
    rf.write(again)
    assert json.loads(again.read_text())["runs"] == json.loads(out.read_text())["runs"]
    data = json.loads(out.read_text())
    data["runs"][0]["status"] = "fine"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    from rrs3bench.errors import InputError
    with pytest.raises(InputError, match="runs.0.status"):
        ResultFile.read(bad)


def test_json_to_stdout_is_pure_json():
    p = cli("solve", "eco-5", "--solver", "phcpy", "--json", "-")
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)           # nothing else on stdout
    assert len(data["runs"][0]["solutions"]) == 8
    assert "eco-5" in p.stderr            # the table went to stderr


def test_python_dash_m_and_solvers_listing():
    p = subprocess.run([sys.executable, "-m", "rrs3bench", "solvers", "--all"],
                       capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0
    assert "phcpy" in p.stdout and "available" in p.stdout
    line = next(ln for ln in p.stdout.splitlines() if ln.startswith("test-missing"))
    assert "unavailable" in line
    assert "pip install rrs3bench-no-such" in p.stdout
    assert "PHCv" not in p.stdout


def test_the_command_line_loads_no_heavy_library_before_a_command_asks():
    """`rrs3bench campaign run` (and every other command) starts from this import; a Dask
    worker started by the `rrs3bench` script imports it too. SciPy, SymPy, Dask and numba
    cost seconds together: only the command that needs one loads it."""
    code = ("import sys, rrs3bench.cli.main; print(' '.join(m for m in ('scipy', 'sympy', "
            "'distributed', 'numba', 'pyarrow', 'matplotlib') if m in sys.modules))")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == ""


def test_unavailable_and_not_applicable_runs(tmp_path):
    out = tmp_path / "r.json"
    p = cli("solve", "noon-3", "--solver", "test-missing", "--solver", "red=phcpy",
            "--option", "red.system=reduced", "--json", str(out))
    assert p.returncode == 0, p.stderr      # unavailable and not_applicable are fine
    runs = {r["label"]: r for r in json.loads(out.read_text())["runs"]}
    assert runs["test-missing"]["status"] == "unavailable"
    assert "pip install" in runs["test-missing"]["message"]
    assert runs["red"]["status"] == "not_applicable"
    assert "mechanism" in runs["red"]["message"]


@pytest.mark.parametrize("fmt", ["phc", "bertini", "latex", "sympy"])
def test_system_stdout_is_only_the_equations(fmt):
    p = cli("system", "default", "--format", fmt)
    assert p.returncode == 0, p.stderr
    assert "PHCv" not in p.stdout
    assert "w9" in p.stdout or "w_{9}" in p.stdout
    if fmt == "phc":
        lines = p.stdout.strip().splitlines()
        assert lines[0] == "9" and len(lines) == 10 and all(x.endswith(";") for x in lines[1:])


def test_system_sympy_text_rebuilds_the_system():
    from rrs3bench.model.case import load_case
    from rrs3bench.model.problem import build_system

    p = cli("system", "t2", "--format", "sympy", "--reduced")
    ns: dict = {}
    exec(p.stdout, ns)
    system = build_system(load_case("t2"), reduced=True)
    import numpy as np
    import sympy as sp
    assert len(ns["equations"]) == 6
    x = np.random.default_rng(3).normal(size=6)
    subs = dict(zip(system.symbols, x, strict=True))
    for got, want in zip(ns["equations"], system.equations, strict=True):
        got = got.xreplace({sp.Symbol(k.name): k for k in system.symbols})
        assert abs(float(got.subs(subs)) - float(want.subs(subs))) < 1e-12


def test_system_renames_misreadable_variables(tmp_path):
    case = tmp_path / "e.toml"
    case.write_text('name = "e"\n[system]\nvariables = ["e", "i"]\n'
                    'equations = ["e^2 - 2*i", "e + i - 1"]\n')
    p = cli("system", str(case), "--format", "phc")
    assert p.returncode == 0, p.stderr
    assert "renamed" in p.stderr
    body = "\n".join(p.stdout.splitlines()[1:])
    assert "e" not in body.replace("E", "") and "i" not in body


def test_ik_command():
    p = cli("ik", "t3", "--pose", "0,0,80,0,0,0")
    assert p.returncode == 0, p.stderr
    assert "165.5224878" in p.stdout and "14.4775121" in p.stdout   # pi - asin(1/4), asin(1/4)
    p = cli("ik", "t3", "--pose", "0,0,500,0,0,0")
    assert p.returncode == 2 and "out of limb 1's reach" in p.stderr
    p = cli("ik", "t3", "--w", "1,2,3")
    assert p.returncode == 2 and "--w" in p.stderr


def test_make_report_takes_a_path_as_well_as_a_name():
    """make report CASE=/abs/path.toml writes reports/<stem>.md (it tried reports//abs/...)."""
    import shutil

    if shutil.which("make") is None:
        pytest.skip("no make here")
    for case, target in (("/tmp/x/my-case.toml", "reports/my-case.md"),
                         ("cases/phcpack-demo/cyclic5.toml", "reports/cyclic5.md"),
                         ("default", "reports/default.md")):
        env = {k: v for k, v in os.environ.items() if k not in ("MAKEFLAGS", "MAKELEVEL",
                                                                   "MFLAGS")}
        r = subprocess.run(["make", "-n", "report", f"CASE={case}"], cwd=ROOT, env=env,
                           capture_output=True, text=True, timeout=60)
        assert r.returncode == 0, r.stderr
        assert any(ln.endswith(f"-m rrs3bench report {case} -o {target}")
                   for ln in r.stdout.splitlines()), r.stdout
