"""The report of a generic system: tables numbered without gaps, the runs counted are the ok ones,
and the tabulated variable is the case's choice, said in the table (values checked against the
roots 2cos(2πk/7) of the eliminated cubic)."""

from __future__ import annotations

import math
import re

import pytest

from rrs3bench.cli.main import main
from rrs3bench.errors import InputError
from rrs3bench.model.case import load_case

CASE = """name = "cubic7"
[system]
variables = ["x", "y", "z"]
equations = ["x^2 + y - 2", "y*z - 1", "x - z + 1"]
{extra}
"""


def test_generic_report_numbering_counting_and_variable(tmp_path, capsys):
    f = tmp_path / "cubic7.toml"
    f.write_text(CASE.format(extra='report_variable = "x"'))
    out = tmp_path / "r.md"
    assert main(["report", str(f), "--solver", "phcpy", "--solver", "sylvester",
                 "-o", str(out)]) == 0
    capsys.readouterr()
    md = out.read_text()
    numbers = [int(n) for n in re.findall(r"\*\*Table (\d+)", md)]
    assert numbers == list(range(1, len(numbers) + 1)) and numbers[-1] == 3
    assert "from 1 successful run: `phcpy`." in md
    assert "Not counted: not applicable: `sylvester`." in md
    assert "**Table 3 — x of every real solution" in md and "the case's `report_variable`" in md
    assert (tmp_path / "r-x.png").is_file() and "![x in the complex plane](r-x.png)" in md
    table3 = md[md.index("**Table 3"):].split("\n\n")[1]
    xs = sorted(float(m) for m in re.findall(r"^\| S\d+ \| (-?[\d.]+)", table3, re.M))
    want = sorted(2 * math.cos(2 * math.pi * k / 7) for k in (1, 2, 3))
    assert xs == pytest.approx(want, abs=1e-9)


def test_report_variable_must_be_a_variable(tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(CASE.format(extra='report_variable = "w"'))
    with pytest.raises(InputError, match="system.report_variable: 'w' is not one of"):
        load_case(str(f))
