"""The Python API (rrs3bench.api): docs/python.md's examples run as written, in order, in one
namespace (each checks its own result against the case's known counts: the default case has 16
solutions, 6 real; two unit circles 1 apart meet in 2 points); the result's JSON validates
against the shipped schema; `import rrs3bench` loads no heavy module."""

from __future__ import annotations

import re
import subprocess
import sys

from helpers import ROOT

DOC = ROOT / "docs" / "python.md"


def _blocks() -> list[str]:
    return re.findall(r"```python\n(.*?)```", DOC.read_text(), flags=re.S)


def test_the_page_has_the_five_line_example():
    first = [ln for ln in _blocks()[0].splitlines() if ln.strip() and not ln.startswith("#")]
    assert len(first) <= 5


def test_docs_examples_run_and_check_themselves():
    ns: dict = {}
    for k, code in enumerate(_blocks()):
        exec(compile(code, f"{DOC}#block{k + 1}", "exec"), ns)    # noqa: S102 - our own page
    res = ns["res"]
    assert res.verdict.verified and (res.verdict.solutions, res.verdict.real) == (16, 6)
    df = ns["real"]
    assert len(df) == 6 and df["certified"].all() and set(df["found_by"]) == {
        "homotopy,sylvester"}
    text = repr(res)
    assert text.startswith("Result: default (3-RRS), 2 run(s)") and "verified" in text


def test_to_json_validates_against_the_schema():
    import jsonschema

    import rrs3bench
    from rrs3bench.store.result import schema

    res = rrs3bench.solve("t2", solvers=["sylvester"])
    jsonschema.validate(res.to_json(), schema())
    assert res.to_json()["verdict"]["status"] == "verified"


def test_import_is_light():
    code = ("import sys, rrs3bench; heavy = [m for m in ('sympy', 'scipy', 'numba', 'flint', "
            "'pandas', 'phcpy') if m in sys.modules]; print(heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "[]"
