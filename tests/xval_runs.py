"""Independent runs for the cross-validation, certification and report tests: phcpy with another
seed and phcpy in double-double precision, on default, T2, noon-3 and katsura-5, made once per
test session
(one worker per label for all three cases)."""

from __future__ import annotations

import copy
import functools

from rrs3bench.model.case import load_case
from rrs3bench.solve.runner import parse_specs, solve_cases
from rrs3bench.store.result import ResultFile, Run

CASES = ("default", "t2", "noon-3", "katsura-5")


@functools.lru_cache(maxsize=1)
def independent_runs() -> dict[str, ResultFile]:
    specs = parse_specs(["phcpy-s7=phcpy", "phcpy-dd=phcpy"], ["phcpy-dd.precision=dd"])
    res = solve_cases([load_case(n) for n in CASES], specs, seed=7)
    return dict(zip(CASES, res, strict=True))


def combined(base: ResultFile, extra: ResultFile) -> ResultFile:
    """One result file with the runs of both (same case), deep-copied so tests may edit them."""
    assert base.case["data"] == extra.case["data"]
    return ResultFile(copy.deepcopy(base.case), copy.deepcopy(base.runs + extra.runs),
                      dict(base.meta))


def relabelled(run: Run, label: str) -> Run:
    r = copy.deepcopy(run)
    r.label = label
    return r
