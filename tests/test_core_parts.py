"""Parts of the core checked on their own against answers known without the toolkit: finalize on
T3's level pose, option coercion, a registry entry that cannot load, and the bench command."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from rrs3bench.cli.main import main
from rrs3bench.model.case import load_case
from rrs3bench.model.conditioning import Frame
from rrs3bench.model.problem import build_system
from rrs3bench.solve import registry
from rrs3bench.solve.finalize import finalize
from rrs3bench.solve.solver import RawSolution, coerce_option
from solvers.bertini import BertiniSolver
from solvers.newton_homotopy import NewtonHomotopySolver

# T3 is built so that the level pose with centre (0, 0, 80) solves it (C1 at azimuth 90°).
R3 = 45.0 * math.sqrt(3) / 2
LEVEL = np.array([0, 45, 80, -R3, -22.5, 80, R3, -22.5, 80], dtype=complex)


def test_finalize_measures_dedupes_and_drops_on_t3():
    case = load_case("t3")
    frame = Frame.of(case)                          # backends answer in the normalised frame
    system = build_system(frame.local_case)
    near = LEVEL + 1e-9 * case.scale               # the same solution, within 1e-6·scale
    off = LEVEL + np.array([0, 0, 5, 0, 0, 0, 0, 0, 0])   # not a solution at all
    bad = np.full(9, np.nan, dtype=complex)
    raw = [RawSolution(frame.to_local(w)) for w in (LEVEL, near, off)] + [RawSolution(bad)]
    sols, dups, removed = finalize(system, frame, raw)
    assert dups == 1
    assert any("finite" in r["reason"] or "nan" in r["reason"].lower() for r in removed)
    level = min(sols, key=lambda s: float(np.max(np.abs(s.w - LEVEL))))
    assert float(np.max(np.abs(level.w - LEVEL))) < 1e-8
    assert level.real and level.residual < 1e-14
    assert np.allclose(level.pose["centre"], [0, 0, 80], atol=1e-9)
    assert all(abs(level.pose[a]) < 1e-9 for a in ("roll", "pitch", "yaw"))
    # C3 moved 5 mm up: |C3 - B3| changes, so the residual is of the order (5 mm)·(85 mm)/85²
    other = [s for s in sols if s is not level]
    assert all(s.residual > 1e-3 for s in other)


@pytest.mark.parametrize("text, value", [("true", True), ("True", True), ("1", True),
                                         ("yes", True), ("false", False), ("0", False),
                                         ("No", False), (" false ", False)])
def test_boolean_options(text, value):
    assert coerce_option(BertiniSolver, "rescale", text) is value
    assert coerce_option(NewtonHomotopySolver, "complex", text) is value


@pytest.mark.parametrize("text", ["maybe", "2", "", "on"])
def test_boolean_options_refuse_other_words(text):
    with pytest.raises(ValueError, match="takes true or false"):
        coerce_option(BertiniSolver, "rescale", text)


def test_a_registry_entry_that_cannot_load(tmp_path, monkeypatch, capsys):
    """A third-party package whose entry point names a missing module: listed as unavailable with
    the reason, and a run of it is `unavailable` (a real dist-info on sys.path, no mock)."""
    dist = tmp_path / "broken_solver-0.1.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: broken-solver\nVersion: 0.1\n")
    (dist / "entry_points.txt").write_text(
        "[rrs3bench.solvers]\nbroken = no_such_module_rrs3:Solver\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    e = registry.entries()["broken"]
    assert e.cls is None and not e.default
    assert "cannot load no_such_module_rrs3:Solver: ModuleNotFoundError" in e.availability()
    assert main(["solvers"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^broken\s+unavailable", out, re.M) and "ModuleNotFoundError" in out
    assert "broken" not in registry.default_names()
    assert main(["solve", "default", "--solver", "broken", "--solver", "sylvester"]) == 0
    out = capsys.readouterr().out
    assert re.search(r"^broken\s+unavailable", out, re.M)


def test_bench_counts_the_solutions_of_the_shipped_cases(capsys):
    """default and T2 have 16 solutions each (cases/*.toml [expected]); one random geometry."""
    assert main(["bench", "--random", "1", "--no-parameter", "--solver", "sylvester"]) == 0
    out = capsys.readouterr().out
    row = next(ln for ln in out.splitlines() if ln.startswith("sylvester "))
    cols = row.split()
    assert cols[1] == "3" and cols[2] == "3"          # cases, ok
    assert cols[5] == "48" and cols[6] == "3"         # 3 x 16 solutions, all 16 on 3 cases
    assert float(cols[3]) > 0                          # a median time in ms


def test_bench_sweep_reaches_the_homotopy_through_its_own_hook(capsys):
    """The sweep is bench's hook (SweepBench), not the Solver interface: the homotopy offers
    it, the base class does not, and its moves keep the 16 solutions."""
    from rrs3bench.cli.bench import SweepBench
    from rrs3bench.solve.solver import Solver
    from solvers.homotopy import HomotopySolver

    assert not hasattr(Solver, "sweep_report")
    assert isinstance(HomotopySolver(), SweepBench)
    assert main(["bench", "--random", "1", "--solver", "homotopy", "--sweep", "2"]) == 0
    out = capsys.readouterr().out
    assert "parameter homotopy (in process): 3 cases x 2 steps" in out
    assert re.search(r"16 distinct solutions in 6 of 6 moves", out)


@pytest.mark.slow
def test_bench_corpus_lists_what_the_homotopy_missed_of_phcpy(capsys, tmp_path):
    """The corpus bench on two demo systems: both solvers, their counts, and the missed column
    (phcpy's regular solutions the homotopy did not find: none on these two)."""
    import shutil

    from rrs3bench.model.case import CASES_DIR

    for name in ("mickey", "lorentz"):
        shutil.copy(CASES_DIR / "phcpack-demo" / f"{name}.toml", tmp_path)
    assert main(["bench", "--random", "0", "--no-parameter", "--solver", "phcpy", "--corpus",
                 "--corpus-dir", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    rows = {ln.split()[0]: ln.split() for ln in out.splitlines()
            if ln.split() and ln.split()[0] in ("mickey", "lorentz")}
    assert rows["mickey"][3] == rows["mickey"][5] == "4"      # mickey: 4 solutions
    assert rows["lorentz"][8] == rows["mickey"][8] == "0"     # missed
    assert "none on any system where both ran" in out
