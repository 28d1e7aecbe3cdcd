"""Solvers are found through the entry-point group `rrs3bench.solvers` (name = "module:Class"), so
a third party adds one from its own package without touching the core. Loading a solver class
imports its module only: backends import their heavy libraries inside `solve`.

The test-only solvers (solvers/testing.py: test-hang, test-raise, ...) are no entry points: they
join the registry when the environment variable RRS3BENCH_TEST_SOLVERS is set (tests/conftest.py
sets it; worker processes inherit it, so they find the same solvers). Its value is 1, or a
comma-separated list of modules whose Solver classes are registered by their `name`.
"""

from __future__ import annotations

import difflib
import importlib
import os
from dataclasses import dataclass
from importlib.metadata import entry_points

from .solver import Solver

GROUP = "rrs3bench.solvers"
TEST_VARIABLE = "RRS3BENCH_TEST_SOLVERS"
TEST_MODULES = ("solvers.testing",)


@dataclass(frozen=True)
class Entry:
    name: str
    cls: type[Solver] | None
    error: str | None          # why the class could not be loaded

    @property
    def default(self) -> bool:
        return self.cls is not None and self.cls.default

    def availability(self) -> str | None:
        """None when usable, else the reason."""
        if self.cls is None:
            return self.error
        try:
            return self.cls().availability()
        except Exception as exc:   # a broken backend must not take the toolkit down
            return f"availability check failed: {type(exc).__name__}: {exc}"


def entries() -> dict[str, Entry]:
    """Every registered solver by name, loaded or with the reason it could not be."""
    out: dict[str, Entry] = {}
    for ep in sorted(entry_points(group=GROUP), key=lambda e: e.name):
        if ep.name in out:
            continue
        try:
            cls = ep.load()
            if not (isinstance(cls, type) and issubclass(cls, Solver)):
                raise TypeError(f"{ep.value} is not a rrs3bench Solver class")
            out[ep.name] = Entry(ep.name, cls, None)
        except Exception as exc:
            out[ep.name] = Entry(ep.name, None, f"cannot load {ep.value}: "
                                               f"{type(exc).__name__}: {exc}")
    for name, entry in sorted(_test_entries().items()):
        out.setdefault(name, entry)
    return out


def _test_entries() -> dict[str, Entry]:
    """The solvers of the modules RRS3BENCH_TEST_SOLVERS names (1: TEST_MODULES); none when
    it is unset, empty or 0."""
    value = os.environ.get(TEST_VARIABLE, "").strip()
    if value in ("", "0"):
        return {}
    modules = TEST_MODULES if value == "1" else tuple(m.strip() for m in value.split(",")
                                                      if m.strip())
    out: dict[str, Entry] = {}
    for name in modules:
        try:
            mod = importlib.import_module(name)
        except Exception as exc:
            out[name] = Entry(name, None, f"cannot import {name} ({TEST_VARIABLE}): "
                                          f"{type(exc).__name__}: {exc}")
            continue
        for obj in vars(mod).values():
            if (isinstance(obj, type) and issubclass(obj, Solver) and obj is not Solver
                    and obj.__module__ == mod.__name__ and obj.name):
                out.setdefault(obj.name, Entry(obj.name, obj, None))
    return out


def get(name: str) -> Entry | None:
    return entries().get(name)


def default_names() -> list[str]:
    """The solvers `solve` runs when none is named: the default ones that are available."""
    return [e.name for e in entries().values() if e.default and e.availability() is None]


def unknown_solver_message(name: str, known: dict[str, Entry] | None = None) -> str:
    """What to say of a solver name that is not registered: the nearest production name
    ("did you mean phcpy?") and the list of them (the test-only solvers are accepted when
    named, never offered)."""
    known = entries() if known is None else known
    shown = [n for n, e in known.items() if not (e.cls is not None and e.cls.test_only)]
    near = difflib.get_close_matches(name, shown, n=1, cutoff=0.6)
    hint = f" (did you mean {near[0]}?)" if near else ""
    return (f"unknown solver {name!r}{hint}; solvers: {', '.join(shown) or 'none'} "
            "(`rrs3bench solvers` says which are available here)")
