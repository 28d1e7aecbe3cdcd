"""Regenerate cases/phcpack-demo/ from PHCpack's demo database (src/Demo/ of the public
repository github.com/janverschelde/PHCpack): one `rrs3bench import` per system, with the
counts of the READ_ME table and the notes below.

    python tools/import_phcpack_demo.py GIT_DIR [COMMIT]

GIT_DIR is a clone (bare is fine) of the repository; the files are read with `git show`.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from rrs3bench.cli.import_case import cmd_import

SYSTEMS = ("mickey", "sendra", "rose", "conform1", "rediff3", "solotarev", "lorentz", "lumped",
           "fourbar", "proddeco", "chemequ", "quadgrid", "cyclic5", "katsura5", "eco7", "geneig",
           "redeco7", "rbpl", "ipp")

#: Facts about the files that the counts alone do not say (from the files' own text and from
#: runs of phc -b / phcpy here, see the README).
NOTES = {
    "rbpl": "the literature (and the file) give 40 isolated solutions; READ_ME's 150 is a "
            "misprint",
    "cyclic5": "only the 7 generating solutions are listed: they are a subset of the 70, the "
               "others follow by the symmetry (cyclic shifts, reversal, and the torus action "
               "x -> w*x with w^5 = 1)",
    "ipp": "positive-dimensional: the file's note says 16 paths go to a connected component of "
           "solutions and 16 diverge to infinity; 48 isolated solutions",
    "fourbar": "36 isolated solutions (the file's note: only 36 isolated, instead of the mixed "
               "volume 80). The system also vanishes on two 2-dimensional sets, X1 = i*X2, "
               "Y1 = i*Y2 and X1 = -i*X2, Y1 = -i*Y2 (the isotropic degenerate linkages; "
               "checked by substitution), which contain the origin: paths that end there give "
               "non-isolated points, so a solver counts more finite points than 36 (phcpy 57 = "
               "36 + the origin + 20 on those sets)",
}


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("git_dir")
    ap.add_argument("commit", nargs="?", default="HEAD")
    ap.add_argument("-o", "--out", default="cases/phcpack-demo")
    a = ap.parse_args(argv)
    commit = subprocess.run(["git", "--git-dir", a.git_dir, "rev-parse", a.commit], check=True,
                            capture_output=True, text=True).stdout.strip()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        readme = Path(tmp) / "READ_ME"
        readme.write_bytes(_show(a.git_dir, commit, "src/Demo/READ_ME"))
        for name in SYSTEMS:
            f = Path(tmp) / name
            f.write_bytes(_show(a.git_dir, commit, f"src/Demo/{name}"))
            ns = argparse.Namespace(
                file=str(f), output=str(out / f"{name}.toml"), name=name,
                source=f"github.com/janverschelde/PHCpack, src/Demo/{name}, commit {commit}",
                readme=str(readme), note=[NOTES[name]] if name in NOTES else [])
            cmd_import(ns)
    return 0


def _show(git_dir: str, commit: str, path: str) -> bytes:
    return subprocess.run(["git", "--git-dir", git_dir, "show", f"{commit}:{path}"],
                          check=True, capture_output=True).stdout


if __name__ == "__main__":
    sys.exit(main())
