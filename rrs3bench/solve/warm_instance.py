"""The instance a solver's warm_up may solve once per worker: the shipped default case, as the
worker hands cases to solvers (its local frame, its system). A first solve pays for lazy imports,
first calls into compiled code and caches; solved here, that cost is the worker's start-up
(`info.setup_s`), not the first case's `time_s`."""

from __future__ import annotations

from functools import lru_cache
from typing import Any


@lru_cache(maxsize=1)
def warm_instance() -> tuple[Any, Any]:
    """(system, case) of the default case in its local frame."""
    from ..model.case import load_case
    from ..model.conditioning import Frame
    from ..model.problem import build_system

    frame = Frame.of(load_case("default"))
    return build_system(frame.local_case), frame.local_case
