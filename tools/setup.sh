#!/usr/bin/env bash
# One-command set-up, idempotent: Debian's phcpy and phc, Debian's chromium (the headless browser
# that tests/test_campaign_page.py loads campaign pages in), a virtual environment with the
# Python dependencies (Bertini 2 included), and phcpy made importable inside it.
set -euo pipefail

VENV="${VENV:-.venv}"
PYTHON="${PYTHON:-python3}"
DEB_PACKAGES="python3-phcpy phcpack chromium"
PHCPY_DIR=/usr/lib/python3/dist-packages/phcpy

as_root() { if [ "$(id -u)" = 0 ]; then "$@"; else sudo "$@"; fi; }

missing=""
for p in $DEB_PACKAGES; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
if [ -n "$missing" ]; then
    echo "setup: installing Debian packages:$missing"
    as_root apt-get update -qq
    DEBIAN_FRONTEND=noninteractive as_root apt-get install -y -qq $missing
fi

if ! "$PYTHON" -c 'import sys; sys.exit(sys.version_info[:2] != (3, 11))'; then
    echo "setup: $PYTHON is not Python 3.11; Debian's phcpy is built for 3.11" >&2
    exit 1
fi
if [ ! -x "$VENV/bin/python" ]; then
    echo "setup: creating $VENV"
    "$PYTHON" -m venv "$VENV"
fi

STAMP="$VENV/.rrs3bench-installed"
if [ ! -f "$STAMP" ] || [ pyproject.toml -nt "$STAMP" ] || [ "$0" -nt "$STAMP" ]; then
    "$VENV/bin/python" -m pip install -q --upgrade pip
    "$VENV/bin/python" -m pip install -q -e ".[dev,bertini]"
    touch "$STAMP"
fi

# phcpy alone (not all of Debian's dist-packages) on the venv's path, through a link and a .pth.
SITE="$("$VENV/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')"
LINKDIR="$(cd "$VENV" && pwd)/debian-phcpy"
mkdir -p "$LINKDIR"
ln -sfn "$PHCPY_DIR" "$LINKDIR/phcpy"
echo "$LINKDIR" > "$SITE/debian_phcpy.pth"

"$VENV/bin/python" - <<'PY'
import importlib.util, sys
for mod in ("numpy", "sympy", "flint", "phcpy", "bertini", "plotly", "rrs3bench", "solvers"):
    if importlib.util.find_spec(mod) is None:
        sys.exit(f"setup: {mod} is not importable in the virtual environment")
print("setup: ok")
PY

# numba's kernels (campaign certificates, mixed cells, the homotopy's tracking): compiled once
# here, cached in __pycache__
"$VENV/bin/python" -m rrs3bench.solve.compile_kernels
