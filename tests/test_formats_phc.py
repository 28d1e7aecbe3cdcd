"""The PHCpack text of `rrs3bench system --format phc` is read by the `phc` program itself and
gives the same 16 solutions as phcpy; the reduced six-equation system has the same solutions as
the nine-equation one."""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest

from helpers import cli, same_solution_set
from rrs3bench.solve.runner import SolverSpec, solve_cases
from solvers.phcpack import parse_solution


def _phc_program_solutions(text: str, workdir) -> list[np.ndarray]:
    """Run `phc -b` on the text and read the regular solutions at t = 1 from its output."""
    (workdir / "in.phc").write_text(text)
    subprocess.run(["phc", "-b", "in.phc", "out.phc"], cwd=workdir, capture_output=True,
                   timeout=300, check=True)
    out = (workdir / "out.phc").read_text()
    final = out.split("THE SOLUTIONS :", 1)[1]
    blocks = re.split(r"^solution \d+ :", final, flags=re.M)[1:]
    names = tuple(f"w{i}" for i in range(1, 10))
    sols = []
    for b in blocks:
        if "regular ==" not in b or "success" not in b.splitlines()[0]:
            continue
        sols.append(parse_solution(b, {n: n for n in names}, names).w)
    return sols


@pytest.mark.parametrize("name", ["default", "t2"])
def test_phc_program_reads_our_text(tmp_path, shipped, phcpy_shipped, name):
    assert shutil.which("phc"), "the phc program is missing: make setup installs Debian's phcpack"
    p = cli("system", name, "--format", "phc")
    assert p.returncode == 0, p.stderr
    got = _phc_program_solutions(p.stdout, tmp_path)
    want = [s.w for s in phcpy_shipped[name].runs[0].solutions]
    ok, why = same_solution_set(got, want, 1e-8 * shipped[name].scale)
    assert ok, why


def test_reduced_system_has_the_same_solutions(shipped, phcpy_shipped):
    cases = [shipped[n] for n in ("default", "t2", "t3")]
    reduced = solve_cases(cases, [SolverSpec("red", "phcpy", {"system": "reduced"})])
    for case, rf in zip(cases, reduced, strict=True):
        run = rf.runs[0]
        assert run.status == "ok", run.message
        want = [s.w for s in phcpy_shipped[case.name].runs[0].solutions]
        ok, why = same_solution_set([s.w for s in run.solutions], want, 1e-8 * case.scale)
        assert ok, f"{case.name}: {why}"
