"""The mechanism kinds of the 2R1T family, registered by name (the way solvers are): each turns
its geometry and inputs into three circles (rrs3bench.mechanisms.base). Adding a kind: a module
with a `Kind` subclass, registered in KINDS below (README § Adding a mechanism kind)."""

from __future__ import annotations

from .base import Circles, Kind, Mechanism, UnreachableError, limb_frames
from .prs import PRS, prs
from .rps import RPS, rps
from .rrs import RRS, rrs

KINDS: dict[str, Kind] = {k.name: k for k in (RRS(), RPS(), PRS())}
DEFAULT_KIND = "3-RRS"


def kind_named(name: str) -> Kind:
    """The registered kind `name` (KeyError for an unknown one: the case loader names it)."""
    return KINDS[name]


__all__ = ["KINDS", "DEFAULT_KIND", "Circles", "Kind", "Mechanism", "UnreachableError",
           "kind_named", "limb_frames", "prs", "rps", "rrs"]
