"""rrs3bench.check.localdim against systems whose solution sets are known exactly: a line of
solutions, an isolated regular root, an isolated double root."""

from __future__ import annotations

import numpy as np

from rrs3bench.check.localdim import on_positive_dimensional
from rrs3bench.model.case import load_case
from rrs3bench.model.problem import build_system


def _system(tmp_path, equations: list[str]):
    f = tmp_path / "s.toml"
    eqs = ", ".join(f'"{e}"' for e in equations)
    f.write_text(f'name = "s"\ndescription = "test"\n\n[system]\nvariables = ["x", "y"]\n'
                 f'equations = [{eqs}]\n')
    return build_system(load_case(f))


def test_line_and_isolated_points(tmp_path):
    # x(x - y) = x(y - 1) = 0: the line x = 0, and the isolated regular point (1, 1)
    s = _system(tmp_path, ["x*(x - y)", "x*(y - 1)"])
    assert on_positive_dimensional(s, np.array([0.0, 0.3 + 0.2j]))
    assert not on_positive_dimensional(s, np.array([1.0, 1.0]))


def test_double_root_is_isolated(tmp_path):
    # x^2 = 0, y = x + 1: the single point (0, 1), of multiplicity 2 (singular Jacobian)
    s = _system(tmp_path, ["x**2", "y - x - 1"])
    assert not on_positive_dimensional(s, np.array([0.0, 1.0]))
