"""The homotopy's default start on a generic system: the start of the fewest paths, and the
multi-homogeneous one when the mixed-cell search spends its budget. The answer checked is the
published count of PHCpack's demo file (cyclic5: 70 isolated solutions of 120 total degree,
its mixed volume 70), not the toolkit's own."""

from __future__ import annotations

import solvers.homotopy as homotopy
from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.model.problem import build_system
from solvers.homotopy import HomotopySolver

CYCLIC5 = CASES_DIR / "phcpack-demo" / "cyclic5.toml"


def _solve(options: dict) -> tuple:
    case = load_case(CYCLIC5)
    out = HomotopySolver().solve(build_system(case), case, options, 1)
    return case, out


def test_default_start_is_polyhedral_when_it_tracks_fewer_paths():
    case, out = _solve({})
    assert out.info["start"] == "polyhedral" and out.paths.tracked == 70
    assert len(out.solutions) == case.published["counts"]["sols"] == 70
    assert "chosen by default: multi-homogeneous 120" in out.message
    choice = out.info["start_choice"]
    assert choice["multihomogeneous_paths"] == 120 and choice["polyhedral_paths"] == 70
    assert 0 < choice["cell_lps"] <= choice["cell_budget_lps"]


def test_a_spent_cell_budget_keeps_the_multihomogeneous_start(monkeypatch):
    monkeypatch.setattr(homotopy, "CELL_BUDGET_BASE", 10)
    monkeypatch.setattr(homotopy, "CELL_BUDGET_PER_PATH", 0)
    case, out = _solve({})
    assert out.info["start"] == "multihomogeneous" and out.paths.tracked == 120
    assert len(out.solutions) == 70
    assert "the mixed-cell search stopped unfinished after" in out.message
    assert out.info["start_choice"]["polyhedral_paths"] is None
    # auto has no budget: the same constants do not stop it
    _, out = _solve({"start": "auto"})
    assert out.info["start"] == "polyhedral" and out.info["start_choice"]["cell_budget_lps"] \
        is None
