"""RunStatus: every run status is a member, in code, in the result JSON's schema and in the
runs that real solvers (and the test-only hanging and raising ones) come back with."""

from __future__ import annotations

import json

import pytest

from rrs3bench.errors import InputError
from rrs3bench.model.case import load_case
from rrs3bench.solve.runner import SolverSpec, solve_case
from rrs3bench.store.result import ResultFile, Run, schema
from rrs3bench.store.status import RunStatus


def test_the_schema_lists_exactly_the_members():
    run_status = schema()["$defs"]["run"]["properties"]["status"]["enum"]
    assert sorted(run_status) == sorted(s.value for s in RunStatus)


def test_a_word_becomes_its_member_and_a_typo_is_refused():
    r = Run("sylvester", "sylvester", "timeout")
    assert r.status is RunStatus.TIMEOUT and r.status.failed
    assert json.loads(json.dumps(r.to_json()))["status"] == "timeout"
    with pytest.raises(ValueError, match="'okay' is not a valid RunStatus"):
        Run("sylvester", "sylvester", "okay")


def test_a_result_file_with_an_unknown_status_is_a_located_error(tmp_path):
    res = solve_case(load_case("default"), [SolverSpec("sylvester", "sylvester")], timeout=60)
    good = tmp_path / "r.json"
    res.write(good)
    back = ResultFile.read(good)
    assert back.runs[0].status is RunStatus.OK and len(back.runs[0].solutions) == 16
    data = json.loads(good.read_text())
    data["runs"][0]["status"] = "finished"
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(data))
    with pytest.raises(InputError, match="bad.json"):
        ResultFile.read(bad)


def test_runs_of_real_and_failing_solvers_carry_members():
    """A real solver, one that raises and one that hangs past its limit (tests/conftest.py
    enables the test-only solvers), and one that does not take generic systems."""
    specs = [SolverSpec(n, n) for n in ("sylvester", "test-raise")]
    res = solve_case(load_case("default"), specs, timeout=300)
    hang = solve_case(load_case("default"), [SolverSpec("test-hang", "test-hang")], timeout=2)
    got = {r.label: r.status for r in res.runs + hang.runs}
    assert got == {"sylvester": RunStatus.OK, "test-raise": RunStatus.ERROR,
                   "test-hang": RunStatus.TIMEOUT}
    assert all(isinstance(s, RunStatus) for s in got.values())
    generic = solve_case(load_case("cyclic5"), [SolverSpec("sylvester", "sylvester")], timeout=60)
    assert generic.runs[0].status is RunStatus.NOT_APPLICABLE
