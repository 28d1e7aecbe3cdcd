#!/usr/bin/env bash
# The README's promises, checked on a fresh clone: its two commands (`make report`; `make test`
# too with RUN_MAKE_TEST=1 — .ci/run has just run it on its own clean clone) and every example
# command of its ```sh blocks, read from the README itself so that an example that drifts from
# the code fails here. Slow examples run with smaller inputs (the table in `smaller` below).
#
#   tools/ci_readme_check.sh                 # what .ci/run does after `make test`
#   CI_README_VENV=/path/.venv tools/ci_readme_check.sh   # reuse a venv (no `make setup`)
#
# Exit 0 when every command exits 0 (the README's examples all should); otherwise the first
# failing command, its output tail, and exit 1.
set -euo pipefail

SRC="$(cd "$(dirname "$0")/.." && pwd)"
WORK="$(mktemp -d "${TMPDIR:-/tmp}/rrs3bench-readme.XXXXXX")"
trap 'rm -rf "$WORK"' EXIT
CLONE="$WORK/clone"
git clone --quiet "$SRC" "$CLONE"
cd "$CLONE"
echo "readme-check: fresh clone of $(git rev-parse --short HEAD) in $CLONE"

if [[ -n "${CI_README_VENV:-}" ]]; then
    PY="$CI_README_VENV/bin/python"
    export PYTHONPATH="$CLONE"
    make_report() { "$PY" -m rrs3bench report default -o reports/default.md; }
    make_test() { "$PY" -m pytest -q; }
else
    PY="$CLONE/.venv/bin/python"
    make_report() { make report; }
    make_test() { make test; }
fi
rrs3bench() { "$PY" -m rrs3bench "$@"; }

run() {    # run one command line, show it, stop with its output tail when it fails
    local line="$1" log="$WORK/last.log" t0=$SECONDS
    echo "readme-check: \$ $line"
    if ! eval "$line" >"$log" 2>&1; then
        echo "readme-check: FAILED (exit status above): $line" >&2
        tail -n 30 "$log" >&2
        exit 1
    fi
    echo "readme-check:   ok ($((SECONDS - t0)) s)"
}

smaller() {   # the slow examples with smaller inputs (same code paths)
    case "$1" in
        "rrs3bench bench --random 50")
            echo "rrs3bench bench --random 2 --limit bertini=1 --sweep 2" ;;
        "rrs3bench report cases/phcpack-demo "*)      # the whole corpus: minutes
            echo "rrs3bench report tests/data/phc --solver phcpy --solver homotopy -o $WORK/demo" ;;
        "rrs3bench report default t2 t3 -o reports")
            echo "rrs3bench report default t2 -o reports" ;;      # Bertini on T3: ~210 s
        *) echo "$1" ;;
    esac
}

# 1. The two commands.
run make_report
test -s reports/default.md -a -s reports/default.json -a -s reports/default-poses.png
if [[ "${RUN_MAKE_TEST:-0}" == 1 ]]; then run make_test; fi

# 2. Every command of the README's sh blocks (comments dropped, /tmp/ kept inside $WORK);
#    `compare` examples last, after the solves that make their files.
mapfile -t LINES < <(awk '/^```sh/{f=1;next} /^```/{f=0} f' README.md \
                     | awk '{ if (sub(/\\$/, "")) { acc = acc $0 } else { print acc $0; acc = "" } }' \
                     | sed -e 's/[[:space:]]\{2,\}#.*$//' -e 's/[[:space:]]*$//' \
                     | grep -E '^rrs3bench ' | sed -e "s#/tmp/#$WORK/#g")
[[ ${#LINES[@]} -ge 15 ]] || { echo "readme-check: only ${#LINES[@]} examples found" >&2; exit 1; }
LATER=()
for line in "${LINES[@]}"; do
    if [[ "$line" == "rrs3bench compare "* ]]; then LATER+=("$line"); continue; fi
    run "$(smaller "$line")"
done
for line in "${LATER[@]}"; do run "$line"; done

# 3. The examples written in the README's prose (tables of measured numbers), smaller inputs.
run "rrs3bench bench --random 0 --no-parameter --families --solver phcpy"
run "rrs3bench solve t2 --solver nh50=newton-homotopy --option nh50.starts=50"
run "rrs3bench solve default --all --csv $WORK/default.csv"
test -s "$WORK/default.csv"
echo "readme-check: all README commands ran (${#LINES[@]} examples + 3 from the prose)"
