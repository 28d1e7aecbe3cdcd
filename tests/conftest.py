"""Shared fixtures. Expensive solver runs are session-scoped and batched through one worker per
solver, so that every test file that needs them pays once.

Two tiers: `make test` runs the tests not marked `slow` (every module's fast tests, at most
5 minutes on 2 cores); `make test-slow` runs the long sweeps (`-m slow`: the 200 phcpy random
geometries, the stress seeds, the demo corpus, ...) and `make test-full` runs both. A test that
asks for the 200 phcpy solves (`phcpy_random`, or sylvester's `random_runs` on the same
geometries) is marked slow here, whether or not its module says so."""

from __future__ import annotations

import os

import pytest

from rrs3bench.model.case import Case, load_case
from rrs3bench.model.randomcase import random_cases
from rrs3bench.solve.runner import SolverSpec, solve_cases
from rrs3bench.store.result import ResultFile

# The test-only solvers (solvers/testing.py: test-hang, test-raise, test-abort, test-missing,
# test-batch) join the registry only with this set (rrs3bench.solve.registry); the worker
# processes and Dask workers the tests start inherit it.
os.environ.setdefault("RRS3BENCH_TEST_SOLVERS", "1")

RANDOM_SEED = 2026
N_RANDOM = 200


@pytest.fixture(scope="session")
def shipped() -> dict[str, Case]:
    return {n: load_case(n) for n in ("default", "t2", "t3")}


@pytest.fixture(scope="session")
def phcpy_shipped(shipped) -> dict[str, ResultFile]:
    """phcpy on default, T2 and T3, in one worker."""
    names = list(shipped)
    res = solve_cases([shipped[n] for n in names], [SolverSpec("phcpy", "phcpy")], seed=1)
    return dict(zip(names, res, strict=True))


@pytest.fixture(scope="session")
def random_cases_200() -> list[Case]:
    """200 seeded random geometries (100 symmetric, 100 explicit with tilted axes)."""
    return random_cases(N_RANDOM, seed=RANDOM_SEED)


@pytest.fixture(scope="session")
def phcpy_random(random_cases_200) -> list[ResultFile]:
    """phcpy's answers on the 200 random geometries (one worker, about 200 s)."""
    return solve_cases(random_cases_200, [SolverSpec("phcpy", "phcpy")], seed=1)


#: fixtures computed only in the slow tier: a test that uses one is marked slow
SLOW_FIXTURES = ("phcpy_random", "random_runs")


@pytest.hookimpl(tryfirst=True)       # before -m deselects by marker
def pytest_collection_modifyitems(config, items) -> None:
    """Under pytest-xdist (`--dist loadgroup`) a module-scoped fixture is computed once in each
    worker that runs one of its module's tests, so the tests of a module run in one worker
    (most modules solve their cases once, in a module fixture: split over both workers, the
    stress, verdict, generic, demo and random-geometry fixtures were each computed twice,
    ~350 s of the suite's ~2,100 worker-seconds). The tests that need the 200 phcpy solves
    (or sylvester's runs on the same geometries) share one group across modules, so that
    those session fixtures are computed once, not once per worker; they are collected first."""
    first = []
    for item in items:
        names = getattr(item, "fixturenames", ())
        if any(f in names for f in SLOW_FIXTURES):
            item.add_marker(pytest.mark.slow)
            group = "phcpy_random"
        else:
            group = item.nodeid.split("::", 1)[0]
        item.add_marker(pytest.mark.xdist_group(group))
        first.append(group != "phcpy_random")
    # the longest group (~6 min of phcpy) first, so that the other worker runs the rest beside
    # it instead of one worker finishing it alone at the end
    order = sorted(range(len(items)), key=lambda k: first[k])
    items[:] = [items[k] for k in order]
