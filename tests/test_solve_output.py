"""What `solve` shows and writes: the merged solutions (checked by inverse kinematics and by the
pose's own definition, not by the solver), CSV, and output paths refused before any work."""

from __future__ import annotations

import csv
import io
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from helpers import ROOT, cli
from rrs3bench.mechanisms.kinematics import inverse_kinematics
from rrs3bench.model.case import load_case

SOLVERS = ("--solver", "sylvester", "--solver", "sf=sylvester", "--option", "sf.method=float")


def _cli_umask(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "rrs3bench", *args], capture_output=True,
                          text=True, cwd=cwd, timeout=300, env=env,
                          preexec_fn=lambda: os.umask(0o022))


@pytest.fixture(scope="module")
def solved(tmp_path_factory):
    d = tmp_path_factory.mktemp("solve")
    p = _cli_umask("solve", str(ROOT / "cases" / "default.toml"), *SOLVERS, "--all",
                   "--csv", str(d / "all.csv"), "--json", str(d / "out.json"), cwd=d)
    assert p.returncode == 0, p.stderr
    q = _cli_umask("solve", str(ROOT / "cases" / "default.toml"), *SOLVERS, cwd=d)
    assert q.returncode == 0, q.stderr
    return d, p, q


def _rz_ry_rx(roll: float, pitch: float, yaw: float) -> np.ndarray:
    r, p, y = np.radians([roll, pitch, yaw])
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def test_csv_lists_every_solution_and_each_real_one_is_a_pose_of_the_inputs(solved):
    d, _, _ = solved
    rows = list(csv.DictReader(io.StringIO((d / "all.csv").read_text())))
    assert len(rows) == 16
    real = [r for r in rows if r["real"] == "yes"]
    assert len(real) == 6                      # cases/default.toml [expected] real = 6
    mech = load_case("default").mechanism
    for r in rows:
        assert r["found_by"] == "sylvester;sf" and r["runs"] == "2"
    for r in real:
        w = np.array([float(r[f"w{i}"]) for i in range(1, 10)])
        assert all(abs(float(r[f"w{i}_im"])) < 1e-12 for i in range(1, 10))
        q = inverse_kinematics(mech, w)       # both elbow branches per limb
        for i in range(3):
            assert np.min(np.abs(q[i] - mech.q_rad[i])) < 1e-9, (i, q[i], mech.q_rad[i])
        c = w.reshape(3, 3)
        centre = np.array([float(r[k]) for k in ("centre_x", "centre_y", "centre_z")])
        assert np.allclose(centre, c.mean(axis=0), atol=1e-14)
        rot = _rz_ry_rx(float(r["roll_deg"]), float(r["pitch_deg"]), float(r["yaw_deg"]))
        y = (c[0] - centre) / np.linalg.norm(c[0] - centre)
        z = np.cross(c[1] - c[0], c[2] - c[0])
        assert np.allclose(rot[:, 1], y, atol=1e-10)
        assert np.allclose(rot[:, 2], z / np.linalg.norm(z), atol=1e-10)
    for r in rows:
        if r["real"] == "no":
            assert max(abs(float(r[f"w{i}_im"])) for i in range(1, 10)) > 1e-6
            assert r["roll_deg"] == ""


def test_table_shows_the_real_solutions_to_at_least_8_digits(solved):
    d, _, q = solved
    rows = [r for r in csv.DictReader(io.StringIO((d / "all.csv").read_text()))
            if r["real"] == "yes"]
    out = q.stdout
    assert "6 real solutions" in out and "merged over 2 ok runs" in out
    blocks = re.split(r"^#\d+ ", out, flags=re.M)[1:]
    assert len(blocks) == 6                   # real only without --all
    for block, row in zip(blocks, rows, strict=True):
        assert block.startswith("(real, certified) found by 2 of 2: sylvester, sf")
        for i in range(1, 10):
            shown = float(re.search(rf"\bw{i} = (\S+)", block).group(1))
            want = float(row[f"w{i}"])
            assert abs(shown - want) <= 1e-8 * max(abs(want), 1e-3), (i, shown, want)
        m = re.search(r"roll = (\S+)°  pitch = (\S+)°  yaw = (\S+)°", block)
        for got, key in zip(m.groups(), ("roll_deg", "pitch_deg", "yaw_deg"), strict=True):
            assert abs(float(got) - float(row[key])) <= 1e-8 * max(1.0, abs(float(row[key])))


def test_output_files_follow_the_umask(solved):
    d, _, _ = solved
    for name in ("all.csv", "out.json"):
        assert (d / name).stat().st_mode & 0o777 == 0o644, name


@pytest.mark.parametrize("args, needle", [
    (("solve", "default", "--json", "{tmp}"), "--json: '{tmp}' is a folder"),
    (("solve", "default", "--csv", "{tmp}"), "--csv: '{tmp}' is a folder"),
    (("solve", "{tmp}"), "{tmp}: is a folder, not a case file"),
    (("solve", "default", "--json", "{tmp}/no/x.json"), "does not exist"),
    (("report", "default", "-o", "{tmp}/no/r.md"), "does not exist"),
    (("report", "default", "t2", "-o", "{tmp}/no/r"), "does not exist"),
    (("golden", "default", "-o", "{tmp}/no/g"), "does not exist"),
])
def test_bad_output_paths_are_one_line_and_create_nothing(tmp_path, args, needle):
    p = cli(*(a.format(tmp=tmp_path) for a in args), timeout=60)
    assert p.returncode == 2, p.stderr
    assert p.stderr.count("\n") == 1 and "Traceback" not in p.stderr
    assert needle.format(tmp=tmp_path) in p.stderr
    assert not (tmp_path / "no").exists()
    assert p.stdout == ""


def test_empty_case_file_says_so(tmp_path):
    f = tmp_path / "empty.toml"
    f.write_text("# nothing yet\n")
    p = cli("solve", str(f), timeout=60)
    assert p.returncode == 2
    assert "the file is empty" in p.stderr and "missing key" not in p.stderr
