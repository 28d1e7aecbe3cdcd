"""A homotopy run's message names its failed paths and why (path_result.failure_note)."""

from solvers.homotopy.path_result import failure_note


def test_failed_paths_named_with_their_reasons():
    info = {"paths": [{"code": "success"}, {"code": "failed", "reason": "too many steps"},
                      {"code": "at_infinity"}, {"code": "failed", "reason": "too many steps"},
                      {"code": "failed"}]}
    note = failure_note(info)
    assert note.startswith("3 of 5 paths failed")
    assert "2 too many steps (paths 1, 3)" in note
    assert "1 no reason recorded (paths 4)" in note


def test_no_note_without_failures():
    assert failure_note({"paths": [{"code": "success"}, {"code": "at_infinity"}]}) is None
    assert failure_note({}) is None
