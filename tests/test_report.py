"""The Markdown report (rrs3bench.report) on real phcpy runs: published values with digits of
agreement and a flagged wrong one, a run that missed a solution, well-formed tables, valid PNG
figures, the command line (solve-and-report, --from regeneration, bad input)."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import matplotlib.image
import pytest
from xval_runs import combined, independent_runs, relabelled

from rrs3bench.cli.main import main
from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.report.builder import write_report
from rrs3bench.store.result import ResultFile, case_block

PNG = b"\x89PNG\r\n\x1a\n"
SIGS = (4, 5, 6, 4, 5, 6)


def tables(text: str) -> list[list[list[str]]]:
    """Every pipe table: a list of rows (header first, the rule line dropped), cells stripped."""
    out, cur = [], []
    for line in text.splitlines() + [""]:
        if line.startswith("|"):
            cells = [c.strip() for c in re.split(r"(?<!\\)\|", line.strip())[1:-1]]
            if not all(re.fullmatch(r":?-{3,}:?", c) for c in cells):
                cur.append(cells)
            else:
                cur.append(None)      # the rule line
        elif cur:
            out.append(cur)
            cur = []
    return out


def table_after(text: str, marker: str) -> list[list[str]]:
    tail = text[text.index(marker):]
    t = tables(tail)[0]
    assert t[1] is None
    return [t[0]] + t[2:]


def check_wellformed(text: str) -> int:
    ts = tables(text)
    for t in ts:
        assert t[1] is None, t[:2]           # header, then the rule line
        n = len(t[0])
        rows = [t[0]] + t[2:]
        assert all(r is not None and len(r) == n for r in rows), t
        assert len(t) >= 2
    return len(ts)


def check_png(path: Path) -> None:
    assert path.is_file()
    assert path.read_bytes()[:8] == PNG
    img = matplotlib.image.imread(path)
    assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100


@pytest.fixture(scope="module")
def published_case(phcpy_shipped, tmp_path_factory):
    """default with a hand-made [published] block: phcpy's real w9 rounded to 4–6 digits (in
    reverse order, to test matching by value), plus one deliberately wrong value."""
    run = phcpy_shipped["default"].runs[0]
    w9 = [float(s.w[8].real) for s in run.solutions if s.real]
    assert len(w9) == 6
    rounded = [float(f"{v:.{sig}g}") for v, sig in zip(w9, SIGS, strict=True)]
    wrong = max(w9) + 0.1
    text = (CASES_DIR / "default.toml").read_text().replace('name = "default"',
                                                               'name = "published"')
    col = ", ".join(repr(v) for v in reversed(rounded + [wrong]))
    text += ("\n[published]\nsource = \"hand-made for a test: a phcpy run rounded, "
             f"plus one wrong value\"\nw9 = {{ rounded = [{col}] }}\n")
    path = tmp_path_factory.mktemp("pub") / "published.toml"
    path.write_text(text)
    case = load_case(path)
    # The geometry and inputs are the default case's, so phcpy's run of it is a run of this case.
    assert case.data["geometry"] == phcpy_shipped["default"].case["data"]["geometry"]
    res = ResultFile(case_block(case), copy.deepcopy(phcpy_shipped["default"].runs),
                     dict(phcpy_shipped["default"].meta))
    return res, w9, rounded, wrong


def test_published_digits_and_flagged_wrong_value(published_case, tmp_path):
    res, w9, rounded, wrong = published_case
    written, warnings = write_report(res, tmp_path / "published.md")
    text = written.markdown.read_text()
    t4 = table_after(text, "**Table 4")
    head = t4[0]
    assert head[:2] == ["solution", "w9: phcpy"]
    assert "published rounded" in head and head[head.index("published rounded") + 1] == "digits"
    pc = head.index("published rounded")
    rows = t4[1:]
    assert len(rows) == 6
    for row in rows:
        value = float(row[1])
        k = min(range(6), key=lambda i: abs(w9[i] - value))
        assert float(row[pc]) == pytest.approx(rounded[k], abs=0)
        assert float(row[pc + 1]) >= SIGS[k] - 1          # digits of agreement to the rounding
    flagged = [w for w in warnings if "matches no computed real solution" in w]
    assert len(flagged) == 1 and f"{wrong:.12g}" in flagged[0]
    assert "**matches no computed solution**" in text
    assert "lists 7 values of w9; 6 real solutions were computed" in text
    check_wellformed(text)


@pytest.mark.slow
def test_missed_solution_shown(phcpy_shipped, tmp_path):
    res = combined(phcpy_shipped["default"], independent_runs()["default"])
    short = relabelled(res.runs[0], "phcpy-short")
    gone = short.solutions.pop(2)           # a real solution (real ones come first)
    assert gone.real
    res.runs.append(short)
    written, _ = write_report(res, tmp_path / "default.md")
    text = written.markdown.read_text()
    t4 = table_after(text, "**Table 4")
    col = t4[0].index("w9: phcpy-short")
    missed_rows = [r for r in t4[1:] if r[col] == "*missed*"]
    assert len(missed_rows) == 1
    assert float(missed_rows[0][1]) == pytest.approx(gone.w[8].real, abs=1e-12)
    solvers = table_after(text, "**Per solver.**")
    h = solvers[0]
    row = next(r for r in solvers[1:] if r[0] == "phcpy-short")
    assert row[h.index("missed")] == "1" and row[h.index("solutions")] == "15"
    assert row[h.index("real")] == "5"
    for lab in ("phcpy", "phcpy-s7", "phcpy-dd"):
        r = next(r for r in solvers[1:] if r[0] == lab)
        assert r[h.index("missed")] == "0" and r[h.index("spurious")] == "0"
    assert "`phcpy-short` missed S" in text


@pytest.mark.slow
def test_report_renders(phcpy_shipped, tmp_path):
    res = combined(phcpy_shipped["default"], independent_runs()["default"])
    written, warnings = write_report(res, tmp_path / "out" / "default.md")
    assert warnings == []
    text = written.markdown.read_text()
    assert check_wellformed(text) >= 8
    for marker in ("**Table 1", "**Table 2", "**Table 3", "**Table 4", "```math",
                   "**All distinct solutions** (16, of which 6 real; 16 certified)",
                   "## Provenance", "PHCv2.4.86", "\"precision\": \"dd\""):
        assert marker in text, marker
    assert res.case["sha256"] in text
    t3 = table_after(text, "**Table 3")
    assert len(t3) == 1 + 6 and all(r[-1] == "yes" for r in t3[1:])
    t2 = table_after(text, "**Table 2")
    assert [r[0] for r in t2[1:]] == [f"w{i}" for i in range(1, 10)]
    assert written.figures == [tmp_path / "out" / "default-poses.png",
                               tmp_path / "out" / "default-w9.png"]
    for f in written.figures:
        check_png(f)
        assert f"]({f.name})" in text
    assert written.json == tmp_path / "out" / "default.json"
    assert ResultFile.read(written.json).to_json()["runs"] == res.to_json()["runs"]
    assert not [p for p in (tmp_path / "out").iterdir() if p.name.startswith(".report-")]


@pytest.mark.slow
def test_generic_case_report(tmp_path):
    res = independent_runs()["noon-3"]
    written, _ = write_report(res, tmp_path / "noon-3.md")
    text = written.markdown.read_text()
    check_wellformed(text)
    assert "every real pose" not in text and "Total degree 27" in text   # no poses table
    assert "**Table 3 — x3 of every real solution" in text and "**Table 4" not in text
    assert [f.name for f in written.figures] == ["noon-3-x3.png"]
    check_png(written.figures[0])
    assert "(21, of which" in text


@pytest.mark.slow
def test_command_line_report_and_regenerate(tmp_path, capsys):
    a = tmp_path / "a" / "t2.md"
    (tmp_path / "a").mkdir()
    (tmp_path / "b").mkdir()
    assert main(["report", "t2", "--solver", "phcpy", "-o", str(a)]) == 0
    text = a.read_text()
    check_wellformed(text)
    assert "(16, of which 16 real; 16 certified)" in text       # T2: 16 real (design notes)
    b = tmp_path / "b" / "t2.md"
    assert main(["report", "--from", str(a.with_suffix(".json")), "-o", str(b)]) == 0
    assert b.read_text() == text                                  # same tables from the JSON
    assert main(["report", "t2", "--from", str(a.with_suffix(".json")), "-o", str(b)]) == 0
    for f in ("t2-poses.png", "t2-w9.png", "t2.json"):
        assert (b.parent / f).is_file()
    capsys.readouterr()


def test_several_cases_into_a_folder(phcpy_shipped, tmp_path):
    srcs = []
    for n in ("default", "t3"):
        p = tmp_path / f"in-{n}.json"
        phcpy_shipped[n].write(p)
        srcs += ["--from", str(p)]
    out = tmp_path / "reports"
    assert main(["report", *srcs, "-o", str(out)]) == 0
    for n in ("default", "t3"):
        check_wellformed((out / f"{n}.md").read_text())
        check_png(out / f"{n}-poses.png")
    t3 = (out / "t3.md").read_text()
    d = (out / "default.md").read_text()
    # each report is its own case's: T3 in mm (A_1 = (0, 45, 0), l2 = 85, 16 real, the
    # level pose among them); default in m with 6 real of 16 (cases/*.toml, design notes)
    assert t3.startswith("# t3") and d.startswith("# default")
    assert "| base joint A_i | A_i | (0, 45, 0) |" in t3 and "| 85 | 85 | 85 | mm |" in t3
    assert "(16, of which 16 real; 16 certified)" in t3
    assert "(16, of which 6 real; 16 certified)" in d
    assert "| 0.25 | 0.25 | 0.25 | m |" in d and "| mm |" not in d


def test_bad_input_exit_2(phcpy_shipped, tmp_path, capsys):
    src = tmp_path / "d.json"
    phcpy_shipped["default"].write(src)
    assert main(["report", "--from", str(tmp_path / "absent.json")]) == 2
    (tmp_path / "bad.json").write_text("[1, 2]")
    assert main(["report", "--from", str(tmp_path / "bad.json")]) == 2
    assert main(["report", "t2", "--from", str(src), "-o", str(tmp_path / "x.md")]) == 2
    assert main(["report", "--from", str(src), "--from", str(src), "-o",
                 str(tmp_path / "x.md")]) == 2
    assert main(["report"]) == 2
    assert main(["report", "no-such-case"]) == 2
    assert main(["report", "--from", str(src), "--tol", "-1"]) == 2
    assert not (tmp_path / "x.md").exists()
    capsys.readouterr()


def test_last_digit_unit():
    from rrs3bench.report.published import last_digit_unit

    assert last_digit_unit(0.2346) == pytest.approx(1e-4)
    assert last_digit_unit(-12.5) == pytest.approx(0.1)
    assert last_digit_unit(1200.0) == pytest.approx(100.0)
    assert last_digit_unit(1.5e-05) == pytest.approx(1e-6)


def test_published_other_coordinate_poses_and_solutions(phcpy_shipped):
    """Published w3 column, poses (matched by centre) and full solutions, all built from the
    real phcpy run, plus a pose that matches nothing."""
    from rrs3bench.model.case import case_from_data
    from rrs3bench.report.builder import render

    base = phcpy_shipped["default"]
    real = [s for s in base.runs[0].solutions if s.real]
    data = copy.deepcopy(base.case["data"])
    data["published"] = {
        "w3": {"tool": [float(f"{float(s.w[2].real):.5g}") for s in real[:3]]},
        "poses": [[float(f"{x:.5g}") for x in real[0].pose["centre"]] + [1.0, 2.0],
                  [5.0, 5.0, 5.0, 0.0, 0.0]],
        "solutions": [[float(f"{float(x.real):.6g}") for x in real[1].w]]}
    case = case_from_data(data, "<published>")
    text, warnings = render(ResultFile(case_block(case), base.runs, base.meta))
    check_wellformed(text)
    w3 = table_after(text, "**Published w3 (tool)**")
    assert [r[-1] for r in w3[1:]] == ["matched"] * 3
    assert all(float(r[3]) >= 4 for r in w3[1:])
    poses = table_after(text, "**Published poses**")
    assert poses[1][3] == "S1" and poses[2][3] == "**no match**"
    sols = table_after(text, "**Published solutions**")
    assert sols[1][1] == "S2" and float(sols[1][2]) >= 5
    assert warnings == ["published pose 2 (centre [5.0, 5.0, 5.0]) matches no computed real pose"]


def test_written_whole_or_not_at_all(phcpy_shipped, tmp_path, monkeypatch):
    """A failure while drawing leaves no report, no figure and no temporary file behind."""
    from rrs3bench.report import figures

    def broken(*args, **kwargs):
        raise RuntimeError("drawing failed")

    monkeypatch.setattr(figures, "draw_complex_plane", broken)
    with pytest.raises(RuntimeError, match="drawing failed"):
        write_report(phcpy_shipped["t2"], tmp_path / "t2.md")
    assert list(tmp_path.iterdir()) == []
