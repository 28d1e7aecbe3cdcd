"""The paper's Newton-homotopy: it runs, what it returns is right (closure equations, among
phcpy's solutions), and its per-start record is consistent. It may miss solutions."""

from __future__ import annotations

import numpy as np
import pytest

from rrs3bench.solve.runner import SolverSpec, solve_cases

SPECS = [SolverSpec("nh", "newton-homotopy", {"starts": 200}),
         SolverSpec("nh-f0", "newton-homotopy", {"starts": 100, "g": "f-f0"}),
         SolverSpec("nh-c", "newton-homotopy", {"starts": 100, "complex": True})]


@pytest.fixture(scope="module")
def runs(shipped):
    names = ["default", "t2"]
    return dict(zip(names, solve_cases([shipped[n] for n in names], SPECS, seed=5),
                    strict=True))


@pytest.mark.parametrize("name", ["default", "t2"])
@pytest.mark.parametrize("label", ["nh", "nh-f0", "nh-c"])
def test_solutions_are_phcpy_solutions(shipped, runs, phcpy_shipped, name, label):
    run = runs[name].run(label)
    assert run.status == "ok", run.message
    assert run.solutions, "no start guess converged"
    ref = [s.w for s in phcpy_shipped[name].run("phcpy").solutions]
    scale = shipped[name].scale
    for s in run.solutions:
        assert s.residual < 1e-9
        assert min(np.max(np.abs(s.w - r)) for r in ref) < 1e-6 * scale
    if label != "nh-c":                 # real arithmetic reaches real solutions only
        assert all(s.real for s in run.solutions)
    info = run.info
    reached = np.array(info["reached"])
    assert len(reached) == info["starts"] == run.paths["tracked"]
    assert np.bincount(reached[reached >= 0]).tolist() == info["starts_per_solution"]
    assert len(info["starts_per_solution"]) == len(run.solutions) + run.duplicates
    assert run.paths["success"] == int(np.sum(reached >= 0))


@pytest.mark.slow
def test_seeded(shipped):
    a, b = (solve_cases([shipped["default"]], SPECS[:1], seed=5)[0].run("nh")
            for _ in range(2))
    assert a.info["reached"] == b.info["reached"]
    assert [s.w.tolist() for s in a.solutions] == [s.w.tolist() for s in b.solutions]
