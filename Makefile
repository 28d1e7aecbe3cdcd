# rrs3bench: `make report` (the main job) and `make test` each do their own set-up first.
VENV   ?= .venv
PY     := $(VENV)/bin/python
CASE   ?= default

.PHONY: setup test test-slow test-full report golden bench bench-corpus bench-campaign lint clean

setup:
	@VENV=$(VENV) bash tools/setup.sh

# Two workers (the machines have 2 cores); each module's tests stay in one (tests/conftest.py).
# test: every module's fast tests (at most 5 minutes); test-slow: only the long sweeps (tests
# marked slow: the 200 phcpy random geometries, stress seeds, the demo corpus); test-full: both
# in one run. CI runs test, then test-slow.
PYTEST := $(PY) -m pytest -q -n 2 --dist loadgroup

test: setup
	$(PYTEST) -m "not slow"

test-slow: setup
	$(PYTEST) -m slow

test-full: setup
	$(PYTEST)

# CASE: a shipped name or a path (TOML or PHCpack); the report is reports/<its stem>.md
report: setup
	$(PY) -m rrs3bench report $(CASE) -o reports/$(basename $(notdir $(CASE))).md

# Golden results for the regression test: refused unless the verdict is verified and two distinct
# solvers agree. The regression test compares these four; noon-3, cyclic-5 and eco-5 are
# verified too (by their stable mixed volumes 21, 70, 8) but have no golden file.
GOLDEN_CASES ?= default t2 t3 katsura-5
golden: setup
	$(PY) -m rrs3bench golden $(GOLDEN_CASES) -o tests/golden

bench: setup
	$(PY) -m rrs3bench bench --corpus

# PHCpack's demo systems, homotopy then phcpy one at a time (times comparable): per-system
# counts and times, totals, medians, the homotopy/phcpy ratio of the same run.
# CORPUS=DIR for another folder (tools/import_phcpack_demo.py GIT_DIR --all -o DIR);
# START=auto for the homotopy's start of the fewest paths (polyhedral where fewer).
CORPUS ?=
bench-corpus: setup
	$(PY) -m rrs3bench bench --random 0 --no-parameter --solver phcpy --corpus \
		$(if $(CORPUS),--corpus-dir $(CORPUS)) $(if $(START),--start $(START))

# Campaign throughput per solver against a numpy.roots floor, phcpy's 1 -> 2 worker speed-up,
# peak RSS at 1,000 and 10,000 points (BENCH_POINTS, BENCH_HOMOTOPY_POINTS, ... to scale).
bench-campaign: setup
	$(PY) -m rrs3bench.campaign.bench

lint: setup
	$(PY) -m ruff check rrs3bench solvers tests

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache build *.egg-info
