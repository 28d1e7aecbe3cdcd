"""Golden files: the solvers behind one are fixed by the command, never by how fast a run was."""

from __future__ import annotations

from rrs3bench.cli.golden import ONLY_WHEN_NAMED, golden_solver_names
from rrs3bench.cli.main import main
from rrs3bench.solve import registry


def test_default_golden_solvers_leave_out_the_slow_ones_unless_named():
    names = golden_solver_names([])
    assert "bertini" in ONLY_WHEN_NAMED and "bertini" not in names
    assert set(names) == set(registry.default_names()) - set(ONLY_WHEN_NAMED)
    assert golden_solver_names(["bertini", "phcpy"]) == ["bertini", "phcpy"]


def test_a_run_that_fails_refuses_the_golden_file(tmp_path, capsys):
    """sylvester and homotopy agree on default; before, the failed third run was silently left
    out (as a Bertini run that timed out on a slower machine was)."""
    code = main(["golden", "default", "--solver", "sylvester", "--solver", "homotopy",
                 "--solver", "test-raise", "-o", str(tmp_path)])
    err = capsys.readouterr().err
    assert code == 1
    assert "run 'test-raise' ended in error" in err and "fixed by the command" in err
    assert list(tmp_path.iterdir()) == []
