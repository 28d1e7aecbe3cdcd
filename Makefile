# rrs3bench: `make report` (the main job) and `make test` each do their own set-up first.
VENV   ?= .venv
PY     := $(VENV)/bin/python
CASE   ?= default

.PHONY: setup test report golden bench lint clean

setup:
	@VENV=$(VENV) bash tools/setup.sh

# Two workers (the machines have 2 cores); tests sharing the 200 phcpy solves stay in one.
test: setup
	$(PY) -m pytest -q -n 2 --dist loadgroup

report: setup
	$(PY) -m rrs3bench report $(CASE) -o reports/$(CASE).md

# Golden results for the regression test: refused unless two distinct solvers agree, all certified.
GOLDEN_CASES ?= default t2 t3 noon-3 katsura-5 cyclic-5 eco-5
golden: setup
	$(PY) -m rrs3bench golden $(GOLDEN_CASES) -o tests/golden

bench: setup
	$(PY) -m rrs3bench bench --corpus

lint: setup
	$(PY) -m ruff check rrs3bench solvers tests

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache build *.egg-info
