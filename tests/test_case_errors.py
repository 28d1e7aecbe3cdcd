"""Every bad input of the case format: exit status 2, one line naming the file and the field, and
no result file written."""

from __future__ import annotations

import pytest

from helpers import cli

GOOD_GEOMETRY = """
[geometry]
base_side = 0.6
platform_side = 0.3
lower_link = 0.25
upper_link = 0.45
"""
GOOD_INPUTS = """
[inputs]
q_deg = [60, 75, 50]
"""
EXPLICIT = """
name = "x"
[geometry]
base_points = [[0, 0.34, 0], [-0.3, -0.17, 0], [0.3, -0.17, 0]]
joint_axes = {axes}
lower_links = [0.25, 0.25, 0.25]
upper_links = [0.45, 0.45, 0.45]
platform_sides = {sides}
[inputs]
q_deg = [60, 75, 50]
"""
AXES = "[[-1, 0, 0], [0.5, -0.866, 0], [0.5, 0.866, 0]]"
RPS = 'name = "x"\nkind = "3-RPS"\n[geometry]\nbase_side = 0.6\nplatform_side = 0.3\n'
PRS = ('name = "x"\nkind = "3-PRS"\n[geometry]\nbase_points = [[0, 0.34, 0], [-0.3, -0.17, 0], '
       '[0.3, -0.17, 0]]\njoint_axes = {axes}\nlinks = [0.4, 0.4, 0.4]\n'
       'platform_sides = [0.3, 0.3, 0.3]\n{rails}[inputs]\nh = [0.1, -0.2, 0.3]\n')

CASES = {
    "not_toml": ("name = [unclosed", None, "not valid TOML"),
    "missing_key": ('name = "x"\n' + GOOD_INPUTS, "geometry", "missing key"),
    "missing_link": ('name = "x"\n[geometry]\nbase_side = 0.6\nplatform_side = 0.3\n'
                     'upper_link = 0.45\n' + GOOD_INPUTS, "geometry.lower_link", "missing key"),
    "unknown_key": ('name = "x"\n' + GOOD_GEOMETRY.replace("lower_link", "lower_lnk")
                    + GOOD_INPUTS, "geometry.lower_lnk", "did you mean 'lower_link'"),
    "unknown_top": ('name = "x"\ndescriptoin = "y"\n' + GOOD_GEOMETRY + GOOD_INPUTS,
                    "descriptoin", "did you mean 'description'"),
    "wrong_shape": ('name = "x"\n' + GOOD_GEOMETRY + '[inputs]\nq_deg = [60, 75]\n',
                    "inputs.q_deg", "list of 3 numbers"),
    "wrong_type": ('name = "x"\n' + GOOD_GEOMETRY.replace("0.25", '"long"') + GOOD_INPUTS,
                   "geometry.lower_link", "must be a number"),
    "non_finite": ('name = "x"\n' + GOOD_GEOMETRY.replace("0.25", "inf") + GOOD_INPUTS,
                   "geometry.lower_link", "finite"),
    "nan_input": ('name = "x"\n' + GOOD_GEOMETRY + '[inputs]\nq_deg = [60, nan, 50]\n',
                  "inputs.q_deg[1]", "finite"),
    "non_positive": ('name = "x"\n' + GOOD_GEOMETRY.replace("0.25", "-0.25") + GOOD_INPUTS,
                     "geometry.lower_link", "positive"),
    "zero_axis": (EXPLICIT.format(axes="[[0, 0, 0], [0.5, -0.866, 0], [0.5, 0.866, 0]]",
                                  sides="[0.3, 0.3, 0.3]"), "geometry.joint_axes[0]",
                  "zero length"),
    "vertical_axis": (EXPLICIT.format(axes="[[-1, 0, 0], [0, 0, 2], [0.5, 0.866, 0]]",
                                      sides="[0.3, 0.3, 0.3]"), "geometry.joint_axes[1]",
                      "parallel to k"),
    "triangle": (EXPLICIT.format(axes=AXES, sides="[0.3, 0.1, 0.1]"),
                 "geometry.platform_sides", "triangle inequality"),
    "both_q": ('name = "x"\n' + GOOD_GEOMETRY + '[inputs]\nq_deg = [1, 2, 3]\n'
               'q_rad = [1, 2, 3]\n', "inputs", "both given"),
    "neither_q": ('name = "x"\n' + GOOD_GEOMETRY + '[inputs]\n', "inputs", "neither given"),
    "mixed_forms": ('name = "x"\n' + GOOD_GEOMETRY + "lower_links = [1, 1, 1]\n" + GOOD_INPUTS,
                    "geometry.base_side", "mixed with the explicit form"),
    "both_alternatives": ('name = "x"\n' + GOOD_GEOMETRY + "base_circumradius = 0.3\n"
                          + GOOD_INPUTS, "geometry.base_side", "only one of"),
    "unknown_kind": ('name = "x"\nkind = "3-RPR"\n' + GOOD_GEOMETRY + GOOD_INPUTS, "kind",
                     "unknown mechanism kind '3-RPR'"),
    "kind_with_system": ('name = "g"\nkind = "3-RPS"\n[system]\nvariables = ["x"]\n'
                         'equations = ["x - 1"]\n', "kind", "takes no mechanism keys"),
    "q_in_rps": (RPS + GOOD_INPUTS, "inputs.q_deg", "unknown key"),
    "rrs_link_in_rps": (RPS + "lower_link = 0.25\n[inputs]\nd = [1, 1, 1]\n",
                        "geometry.lower_link", "unknown key"),
    "non_positive_leg": (RPS + "[inputs]\nd = [1, 0, 1]\n", "inputs.d[1]", "positive"),
    "axis_not_perpendicular_to_rail": (PRS.format(axes="[[-1, 0, 0.1], [0.5, -0.866, 0], "
                                                       "[0.5, 0.866, 0]]", rails=""),
                                       "geometry.joint_axes[0]", "perpendicular to its rail"),
    "both_rail_forms": (PRS.format(axes=AXES, rails="rail_direction = [0, 0, 1]\n"
                                   "rail_directions = [[0, 0, 1], [0, 0, 1], [0, 0, 1]]\n"),
                        "geometry.rail_direction", "only one of"),
    "generic_unknown_symbol": ('name = "g"\n[system]\nvariables = ["x", "y"]\n'
                               'equations = ["x^2 - z", "x + y"]\n',
                               "system.equations[0]", "unknown symbol 'z'"),
    "generic_non_square": ('name = "g"\n[system]\nvariables = ["x", "y"]\n'
                           'equations = ["x^2 - 1"]\n', "system.equations", "square"),
    "generic_non_polynomial": ('name = "g"\n[system]\nvariables = ["x"]\n'
                               'equations = ["1/x - 2"]\n', "system.equations[0]",
                               "not a polynomial"),
}


#: the fast tier's bad cases (one command line each); the slow tier runs every one of CASES
FAST = ("missing_key", "non_finite", "generic_non_square")


@pytest.mark.parametrize("key", [k if k in FAST else pytest.param(k, marks=pytest.mark.slow)
                                 for k in sorted(CASES)])
def test_bad_case_exits_2_with_one_line(tmp_path, key):
    text, field, words = CASES[key]
    path = tmp_path / f"{key}.toml"
    path.write_text(text)
    out = tmp_path / "out.json"
    p = cli("solve", str(path), "--solver", "phcpy", "--json", str(out))
    assert p.returncode == 2, p.stderr
    assert p.stdout == ""
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1, p.stderr
    assert str(path) in lines[0]
    if field:
        assert f": {field}:" in lines[0], lines[0]
    assert words in lines[0], lines[0]
    assert "Traceback" not in p.stderr
    assert not out.exists()


def test_unreadable_file(tmp_path):
    bad = tmp_path / "binary.toml"
    bad.write_bytes(b"\xff\xfe\x00garbage")
    p = cli("solve", str(bad))
    assert p.returncode == 2 and "not a UTF-8 text file" in p.stderr
    d = tmp_path / "folder.toml"
    d.mkdir()
    p = cli("solve", str(d))
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "folder" in p.stderr


def test_unknown_case_name_suggests():
    p = cli("solve", "defualt")
    assert p.returncode == 2 and "did you mean 'default'" in p.stderr


@pytest.mark.parametrize("args, words", [
    (["--solver", "nosuch"], "unknown solver 'nosuch'"),
    (["--solver", "phcpy", "--option", "phcpy.precision=oct"], "must be one of"),
    (["--solver", "phcpy", "--option", "phcpy.nosuch=1"], "unknown option 'nosuch'"),
    (["--solver", "phcpy", "--option", "phcpy.tasks=two"], "takes an integer"),
    (["--solver", "phcpy", "--option", "other.tasks=1"], "no solver labelled 'other'"),
    (["--solver", "phcpy", "--timeout", "0"], "must be positive"),
])
def test_bad_command_line_exits_2(tmp_path, args, words):
    out = tmp_path / "o.json"
    p = cli("solve", "default", *args, "--json", str(out))
    assert p.returncode == 2, p.stderr
    assert words in p.stderr and len(p.stderr.strip().splitlines()) == 1
    assert not out.exists()


@pytest.mark.parametrize("command", [["solve", "default"], ["report", "default"],
                                     ["golden", "default"], ["bench", "--random", "0"]])
def test_every_solving_command_checks_its_solver_options_alike(tmp_path, command):
    """--solver/--option/--seed/--timeout are one definition (rrs3bench.cli.options): a
    non-positive timeout or an unknown solver is the same one-line error in every command,
    before anything runs or is written."""
    for args, words in ((["--timeout", "0"], "--timeout: must be positive"),
                        (["--solver", "nosuch"], "unknown solver 'nosuch'")):
        p = cli(*command, *args, "-o" if command[0] in ("report", "golden") else "--seed",
                str(tmp_path / "out") if command[0] in ("report", "golden") else "1",
                cwd=tmp_path)
        assert p.returncode == 2, (command, args, p.stderr)
        assert words in p.stderr and len(p.stderr.strip().splitlines()) == 1, p.stderr
    assert list(tmp_path.iterdir()) == []
