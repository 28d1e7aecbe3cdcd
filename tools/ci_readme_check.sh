#!/usr/bin/env bash
# The documentation's promises, checked on a fresh clone: the README's two commands (`make
# report`; `make test` too with RUN_MAKE_TEST=1 — .ci/run has just run it on its own clean
# clone) and every example command of the ```sh blocks of README.md and docs/*.md, read from
# the files themselves so that an example that drifts from the code fails here. Slow examples
# run with smaller inputs (the table SMALLER below; an entry that no example matches any more
# is an error, so the table cannot drift either).
#
#   tools/ci_readme_check.sh                 # what .ci/run does after `make test`
#   CI_README_VENV=/path/.venv tools/ci_readme_check.sh   # reuse a venv (no `make setup`)
#
# Exit 0 when every command exits 0 (the examples all should); otherwise the first failing
# command, its output tail, and exit 1.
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

# The slow examples with smaller inputs (same code paths). Keys are glob patterns matched
# against the whole example line (after the /tmp/ mapping); values replace the line.
mkdir -p "$WORK/stores"
sed -e 's/^\(d[12] = \[1.5, 2.1, \)20\]/\14]/' -e 's/^solvers = .*/solvers = ["sf=sylvester", "homotopy"]/' \
    -e '/^\[subset\]/,$d' campaigns/3rps-d-grid.toml >"$WORK/3rps-d-grid-4x4.toml"
grep -q '^d2 = \[1.5, 2.1, 4\]' "$WORK/3rps-d-grid-4x4.toml" \
    || { echo "readme-check: campaigns/3rps-d-grid.toml changed: fix the 4 x 4 copy" >&2; exit 1; }
declare -A SMALLER=(
    ["rrs3bench bench --random 50"]="rrs3bench bench --random 2 --sweep 2"
    ["rrs3bench report cases/phcpack-demo *"]="rrs3bench report tests/data/phc --solver phcpy --solver homotopy -o $WORK/demo"   # the whole corpus: minutes
    ["rrs3bench bench --random 0 --no-parameter --families *"]="rrs3bench bench --random 0 --no-parameter --families --solver phcpy"   # homotopy's cyclic-6: ~40 s
    ["rrs3bench bench --random 0 --no-parameter --solver phcpy --corpus --corpus-dir */heldout"]="$PY tools/family_systems.py -o $WORK/heldout katsura4 dense5q && rrs3bench bench --random 0 --no-parameter --solver phcpy --corpus --corpus-dir $WORK/heldout"   # two of the twelve
    ["rrs3bench campaign run campaigns/3rps-d-grid.toml *"]="rrs3bench campaign run $WORK/3rps-d-grid-4x4.toml --store $WORK/stores/3rps-d-grid --workers 2 --no-progress"   # 820 runs, phcpy's 20 of them ~1 min
)
declare -A USED=()
smaller() {   # REPLY = the line to run for example $1
    local key
    REPLY="$1"
    for key in "${!SMALLER[@]}"; do
        # shellcheck disable=SC2053   # the key is a glob pattern
        if [[ "$1" == $key ]]; then REPLY="${SMALLER[$key]}"; USED[$key]=1; return; fi
    done
}

# 1. The two commands.
run make_report
test -s reports/default.md -a -s reports/default.json -a -s reports/default-poses.png
if [[ "${RUN_MAKE_TEST:-0}" == 1 ]]; then run make_test; fi

# 2. Every command of the sh blocks of README.md and docs/*.md (comments dropped, /tmp/ kept
#    inside $WORK, each distinct line once); `compare` examples last, after the solves that make their files.
DOCS=(README.md docs/*.md)
examples() {
    awk '/^```sh/{f=1;next} /^```/{f=0} f' "$@" \
        | awk '{ if (sub(/\\$/, "")) { acc = acc $0 } else { print acc $0; acc = "" } }' \
        | sed -e 's/[[:space:]]\{2,\}#.*$//' -e 's/[[:space:]]*$//' \
        | grep -E '^rrs3bench ' | sed -e "s#/tmp/#$WORK/#g"
}
mapfile -t LINES < <(examples "${DOCS[@]}" | awk '!seen[$0]++')   # a repeated example runs once
N_README=$(examples README.md | wc -l)
echo "readme-check: ${#LINES[@]} examples (${N_README} in README.md) from ${DOCS[*]}"
[[ ${#LINES[@]} -ge 30 && $N_README -ge 5 ]] \
    || { echo "readme-check: only ${#LINES[@]} examples (${N_README} in README.md) found" >&2; exit 1; }
LATER=()
for line in "${LINES[@]}"; do
    if [[ "$line" == "rrs3bench compare "* ]]; then LATER+=("$line"); continue; fi
    smaller "$line"
    run "$REPLY"
done
for line in "${LATER[@]}"; do run "$line"; done
for key in "${!SMALLER[@]}"; do
    [[ -n "${USED[$key]:-}" ]] \
        || { echo "readme-check: no example matches the SMALLER entry '$key'" >&2; exit 1; }
done

# 3. Files the examples promise to write.
test -s "$WORK/out.json" -a -s "$WORK/solutions.csv" -a -s "$WORK/t2.md" -a -s "$WORK/p5.toml"
echo "readme-check: all documented commands ran (${#LINES[@]} examples)"
