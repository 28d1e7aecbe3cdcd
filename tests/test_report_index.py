"""`rrs3bench report DIR`'s index with msolve among the runs: its degree column, and the bound
each verdict used. Independent answers: the case files' `[expected]` counts and PHCpack's
published table (rediff3: 7 solutions in (C*)^3 and the origin, total degree 8)."""

from __future__ import annotations

import shutil

from helpers import ROOT, cli


def _row(index: str, name: str) -> list[str]:
    line = next(ln for ln in index.splitlines() if ln.startswith(f"| [{name}]"))
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _header(index: str) -> list[str]:
    line = next(ln for ln in index.splitlines() if ln.startswith("| case |"))
    return [c.strip() for c in line.strip().strip("|").split("|")]


def test_index_of_own_cases_has_msolve_degree_and_bound(tmp_path):
    """qhalfpi: msolve's rational system has degree 16, 6 of its solutions beyond far; the
    verdict: 10 solutions (8 real), the bound 16 less the 6 proven beyond far."""
    cases = tmp_path / "mine"
    cases.mkdir()
    shutil.copy(ROOT / "cases" / "stress" / "qhalfpi.toml", cases / "qhalfpi.toml")
    out = tmp_path / "out"
    r = cli("report", str(cases), "--solver", "sylvester", "--solver", "msolve", "-o", str(out),
            timeout=300)
    assert r.returncode == 0, r.stderr
    index = (out / "index.md").read_text()
    head, row = _header(index), _row(index, "qhalfpi")
    cell = dict(zip(head, row, strict=True))
    assert cell["expected (real)"] == "10 (8)"
    assert cell["msolve degree"] == "16 (6 beyond far)"
    assert cell["msolve found (real)"] == cell["sylvester found (real)"] == "10 (8)"
    assert cell["verdict"] == ("verified (10 certified, 8 real; bound 10, half-angle Bézout "
                               "less those beyond far)")


def test_index_of_published_cases_has_msolve_degree_and_bound(tmp_path):
    cases = tmp_path / "demo"
    cases.mkdir()
    shutil.copy(ROOT / "cases" / "phcpack-demo" / "rediff3.toml", cases / "rediff3.toml")
    out = tmp_path / "out"
    r = cli("report", str(cases), "--solver", "homotopy", "--solver", "msolve", "-o", str(out),
            timeout=300)
    assert r.returncode == 0, r.stderr
    index = (out / "index.md").read_text()
    cell = dict(zip(_header(index), _row(index, "rediff3"), strict=True))
    assert cell["D"] == "8" and cell["#sols (published)"] == "7"
    assert cell["msolve degree"] == "8" and cell["msolve found"] == cell["homotopy found"] == "8"
    assert cell["verdict"].startswith("verified (8 certified; bound 8, ")
    assert "msolve degree:" in index and "names the bound" in index
