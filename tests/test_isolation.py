"""A solver that hangs, raises or aborts its process becomes a run with a status and a message;
the other runs of the same invocation still complete. The timeouts are margins, not speed tests:
a run that must end by itself (phcpy's solve, test-abort's first job with its imports: 1-3 s on
a loaded 2-core machine, the worker's start not counted) fits within them on a machine four
times slower; each hang costs the test the whole timeout."""

from __future__ import annotations

import json

import pytest

from helpers import cli
from rrs3bench.model.case import load_case
from rrs3bench.solve.runner import SolverSpec, solve_cases


def test_hang_raise_abort_and_phcpy_in_one_invocation(tmp_path):
    out = tmp_path / "r.json"
    p = cli("solve", "default", "--solver", "test-hang", "--solver", "test-raise",
            "--solver", "test-abort", "--solver", "phcpy", "--timeout", "8", "--json", str(out))
    assert p.returncode == 1, p.stderr      # error and timeout runs: exit 1
    runs = {r["label"]: r for r in json.loads(out.read_text())["runs"]}
    assert runs["test-hang"]["status"] == "timeout"
    assert "timed out after 8 s" in runs["test-hang"]["message"]
    assert runs["test-raise"]["status"] == "error"
    assert "RuntimeError: test-raise was asked to fail" in runs["test-raise"]["message"]
    assert runs["test-abort"]["status"] == "error"
    assert "SIGABRT" in runs["test-abort"]["message"]
    assert runs["phcpy"]["status"] == "ok" and len(runs["phcpy"]["solutions"]) == 16


@pytest.mark.slow
def test_batch_goes_on_after_crashes_and_timeouts():
    cases = [load_case("default"), load_case("t2")]
    res = solve_cases(cases, [SolverSpec("test-abort", "test-abort"),
                              SolverSpec("test-hang", "test-hang")], timeout=10)
    for rf in res:
        abort, hang = rf.runs
        assert abort.status == "error" and "SIGABRT" in abort.message
        assert hang.status == "timeout" and "timed out after 10 s" in hang.message
    assert [rf.case["name"] for rf in res] == ["default", "t2"]


def test_test_solvers_stay_out_of_the_default_set():
    from rrs3bench.solve.registry import default_names, entries

    names = default_names()
    assert "phcpy" in names
    assert not any(n.startswith("test-") for n in names)
    assert {"test-hang", "test-raise", "test-abort"} <= set(entries())
