"""Campaign files: validation errors (file and dotted field, exit 2) and point expansion."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from helpers import cli
from rrs3bench.campaign.points import build_point, chunk_points
from rrs3bench.campaign.spec import load_campaign
from rrs3bench.errors import InputError

GOOD = """
name = "c"
case = "default"
solvers = ["sf=sylvester"]
options = ["sf.method=float"]
"""


def _write(tmp_path, text: str, name: str = "c.toml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


@pytest.mark.parametrize("extra, field", [
    ("seeds = [1, 1]\n", "seeds"),
    ("timeout = -1\n", "timeout"),
    ("chunk = 0\n", "chunk"),
    ("colour = 1\n", "colour"),
    ("[grid]\nq1_deg = [0, 90]\n", "grid.q1_deg"),
    ("[grid]\nq1_deg = [0, 90, 0]\n", "grid.q1_deg[2]"),
    ("[grid]\nq9_deg = [0, 90, 3]\n", "grid.q9_deg"),
    ("[grid]\nupper_links = [0.4, 0.5, 3]\n", "grid.upper_links"),
    ("[grid]\nq1_deg = [0, 1, 2]\nq1_rad = [0, 1, 2]\n", "grid"),
    ("[sample]\ncount = 3\nupper_link = {relative = 0.1}\n", "sample.seed"),
    ("[sample]\ncount = 3\nseed = 1\nupper_link = {gauss = 0.1}\n", "sample.upper_link.gauss"),
    ("[sample]\ncount = 3\nseed = 1\nq1_deg = {uniform = [5, 1]}\n", "sample.q1_deg.uniform"),
    ("[subset]\nphcpy = {every = 10}\n", "subset.phcpy"),
    ("[subset]\nsf = {every = 0}\n", "subset.sf.every"),
    ("in_process = ['nope']\n", "in_process[0]"),
])
def test_errors_name_file_and_field(tmp_path, extra, field):
    p = _write(tmp_path, GOOD + extra)
    with pytest.raises(InputError) as exc:
        load_campaign(p)
    assert exc.value.field == field
    assert exc.value.file == str(p)


def test_bad_solver_and_option_and_case(tmp_path):
    for text, field in (('name = "c"\ncase = "default"\nsolvers = ["nosuch"]\n', "solvers[0]"),
                        (GOOD + 'options = ["sf.nokey=1"]\n', "options"),
                        ('name = "c"\ncase = "nosuchcase"\nsolvers = ["sylvester"]\n', "case"),
                        ('name = "c"\ncase = "cases/benchmarks/noon-3.toml"\n'
                         'solvers = ["sylvester"]\n', "case")):
        if "options" in text and text.count("options") > 1:
            text = text.replace('options = ["sf.method=float"]\n', "")
        with pytest.raises(InputError) as exc:
            load_campaign(_write(tmp_path, text))
        assert exc.value.field == field, text


def test_unknown_solver_gets_a_did_you_mean_and_the_valid_names(tmp_path):
    """As `solve --solver phcpi` does (issue 23): the nearest name, the production solvers
    (the test-only ones are never offered), the entry named by its index."""
    p = _write(tmp_path, 'name = "c"\ncase = "default"\nsolvers = ["sylvester", "h=phcpi"]\n')
    r = cli("campaign", "run", str(p), "--store", str(tmp_path / "s"), "--no-progress")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    line = r.stderr.strip()
    assert "\n" not in line and line.startswith(f"rrs3bench: error: {p}: solvers[1]: "
                                                 "unknown solver 'phcpi' (did you mean phcpy?); "
                                                 "solvers: "), line
    assert "homotopy" in line and "sylvester" in line and "test-hang" not in line
    assert not (tmp_path / "s").exists()
    with pytest.raises(InputError, match="unknown solver 'zzz'; solvers: ") as exc:
        load_campaign(_write(tmp_path, 'name = "c"\ncase = "default"\nsolvers = ["zzz"]\n'))
    assert exc.value.field == "solvers[0]" and "did you mean" not in exc.value.message


def test_cli_bad_file_one_line_exit_2(tmp_path):
    p = _write(tmp_path, GOOD + "[grid]\nq1_deg = 'x'\n")
    r = cli("campaign", "run", str(p), "--store", str(tmp_path / "s"), "--no-progress")
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0
    assert f"{p}: grid.q1_deg:" in r.stderr
    r = cli("campaign", "run", str(p), "--scheduler", "tcp://127.0.0.1:1", "--workers", "2")
    assert r.returncode == 2 and "--workers" in r.stderr


def test_grid_is_row_major_and_degrees_work_on_a_radian_base(tmp_path):
    # t2 is written with q_rad: a q1_deg grid still sets q1 in degrees
    p = _write(tmp_path, 'name = "g"\ncase = "t2"\nsolvers = ["sylvester"]\n'
                         "[grid]\nq1_deg = [0, 90, 3]\nq3_rad = [0.5, 1.5, 2]\n")
    camp = load_campaign(p)
    assert camp.n_points == 6
    pts = chunk_points(camp, 0)
    assert [(pt.values["q1_deg"], pt.values["q3_rad"]) for pt in pts] == [
        (0.0, 0.5), (0.0, 1.5), (45.0, 0.5), (45.0, 1.5), (90.0, 0.5), (90.0, 1.5)]
    q = pts[3].data["inputs"]["q_rad"]
    assert q[0] == pytest.approx(math.radians(45.0)) and q[2] == 1.5
    assert q[1] == pytest.approx(2.336950457868912)     # t2's own value, untouched


def test_entry_and_component_fields_and_scalars(tmp_path):
    p = _write(tmp_path, GOOD + "[grid]\nupper_links_2 = [0.40, 0.50, 2]\n"
                                "base_points_1_x = [0.0, 0.01, 2]\n")
    camp = load_campaign(p)
    d = build_point(camp, 3).data["geometry"]
    assert d["upper_links"] == [0.45, 0.5, 0.45]
    assert d["base_points"][0][0] == 0.01
    p = _write(tmp_path, GOOD + "[grid]\nupper_link = [0.40, 0.50, 2]\nbase_circumradius = "
                                "[0.3, 0.3, 1]\n")
    d = build_point(load_campaign(p), 1).data["geometry"]
    assert d["upper_links"] == [0.5, 0.5, 0.5]
    assert np.linalg.norm(d["base_points"][0]) == pytest.approx(0.3)


def test_sample_is_seeded_and_invalid_geometries_are_kept(tmp_path):
    text = GOOD + ("[sample]\ncount = 40\nseed = 3\nlower_link = {uniform = [-0.05, 0.3]}\n"
                   "upper_links = {relative = 0.1}\n[grid]\nq1_deg = [0, 10, 2]\n")
    camp = load_campaign(_write(tmp_path, text))
    assert camp.n_points == 80
    pts = [build_point(camp, k) for k in range(80)]
    again = [build_point(load_campaign(_write(tmp_path, text, "d.toml")), k) for k in range(80)]
    assert [p.values for p in pts] == [p.values for p in again]
    # every sampled point with every grid point: points 2k and 2k+1 share the sample
    assert all(pts[2 * k].values["lower_link"] == pts[2 * k + 1].values["lower_link"]
               for k in range(40))
    bad = [p for p in pts if p.values["lower_link"] <= 0]
    assert bad and all(p.status == "invalid" and "lower_link" in p.reason for p in bad)
    good = [p for p in pts if p.values["lower_link"] > 0]
    assert all(p.status == "valid" for p in good)
    ul = np.array([[p.values[f"upper_links_{i}"] for i in (1, 2, 3)] for p in good])
    # each entry drawn on its own, each sample shared by its two grid points
    assert np.all(np.abs(ul / 0.45 - 1) <= 0.1) and len(np.unique(ul)) == 3 * len(good) // 2


@pytest.mark.parametrize("grid", [
    "[grid]\nq1_deg = [0, 90, 7]\nq3_rad = [-1, 1, 3]\n",                 # one geometry
    "[sample]\ncount = 9\nseed = 5\nlower_link = {uniform = [-0.05, 0.3]}\n"
    "q2_deg = {uniform = [-90, 90]}\n[grid]\nq1_deg = [0, 10, 2]\n",      # some invalid
    "[grid]\nupper_links_2 = [0.3, 0.6, 4]\nq2_deg = [10, 20, 3]\n",      # explicit form
])
def test_chunk_points_match_build_point(tmp_path, grid):
    """chunk_points validates each geometry once; every point must be what build_point (the
    whole case validated per point) makes, bit for bit."""
    camp = load_campaign(_write(tmp_path, GOOD + "chunk = 5\n" + grid))
    for c in range(-(-camp.n_points // camp.chunk)):
        for fast in chunk_points(camp, c):
            slow = build_point(camp, fast.index)
            assert (fast.values, fast.data, fast.status, fast.reason) == (
                slow.values, slow.data, slow.status, slow.reason)
            assert [float(x).hex() for x in fast.explicit or []] == [
                float(x).hex() for x in slow.explicit or []]
