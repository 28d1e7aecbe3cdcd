"""Regenerate cases/phcpack-demo/ from PHCpack's demo database (src/Demo/ of the public
repository github.com/janverschelde/PHCpack): one `rrs3bench import` per system, with the
counts of the READ_ME table and the notes below.

    python tools/import_phcpack_demo.py GIT_DIR [COMMIT]
    python tools/import_phcpack_demo.py GIT_DIR --all -o FOLDER

GIT_DIR is a clone (bare is fine) of the repository; the files are read with `git show`.
`--all` imports every system of src/Demo/ (READ_ME aside) into FOLDER, e.g. a scratch folder for
the whole-database run of docs/benchmarks.md; a file the reader or the READ_ME table cannot take
is imported without the table's counts, or skipped with its reason on stderr.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

from rrs3bench.cli.import_case import cmd_import
from rrs3bench.errors import InputError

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
    ap.add_argument("--all", action="store_true", help="every system of src/Demo/, not only "
                    "the curated ones")
    a = ap.parse_args(argv)
    commit = subprocess.run(["git", "--git-dir", a.git_dir, "rev-parse", a.commit], check=True,
                            capture_output=True, text=True).stdout.strip()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        readme = Path(tmp) / "READ_ME"
        readme.write_bytes(_show(a.git_dir, commit, "src/Demo/READ_ME"))
        names = _demo_files(a.git_dir, commit) if a.all else SYSTEMS
        skipped = 0
        for name in names:
            f = Path(tmp) / name
            try:
                f.write_bytes(_show(a.git_dir, commit, f"src/Demo/{name}"))
            except subprocess.CalledProcessError as exc:
                if not a.all:
                    raise
                skipped += 1     # e.g. a large file a shallow or partial clone lacks
                print(f"{name}: skipped: git show failed: {exc.stderr.decode().strip()}",
                      file=sys.stderr)
                continue
            ns = argparse.Namespace(
                file=str(f), output=str(out / f"{name}.toml"), name=name,
                source=f"github.com/janverschelde/PHCpack, src/Demo/{name}, commit {commit}",
                readme=str(readme), note=[NOTES[name]] if name in NOTES else [])
            if not a.all:
                cmd_import(ns)
                continue
            try:
                cmd_import(ns)
            except InputError as exc:
                try:    # no READ_ME row, or no solution section for its counts
                    cmd_import(argparse.Namespace(**{**vars(ns), "readme": None,
                                                     "note": []}))
                    print(f"{name}: imported without the READ_ME counts ({exc})",
                          file=sys.stderr)
                except InputError as exc2:
                    skipped += 1
                    print(f"{name}: skipped: {exc2}", file=sys.stderr)
        if a.all:
            print(f"{len(names) - skipped} of {len(names)} systems in {out}", file=sys.stderr)
    return 0


def _demo_files(git_dir: str, commit: str) -> list[str]:
    """The files of src/Demo/ at the commit, READ_ME aside."""
    out = subprocess.run(["git", "--git-dir", git_dir, "ls-tree", "--name-only",
                          f"{commit}:src/Demo/"], check=True, capture_output=True,
                         text=True).stdout.split()
    return [n for n in out if n != "READ_ME"]


def _show(git_dir: str, commit: str, path: str) -> bytes:
    return subprocess.run(["git", "--git-dir", git_dir, "show", f"{commit}:{path}"],
                          check=True, capture_output=True).stdout


if __name__ == "__main__":
    sys.exit(main())
