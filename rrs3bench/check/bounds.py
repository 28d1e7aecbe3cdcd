"""Proven bounds on the number of isolated solutions of a case, and what else is known about its
solution set, for the verdict (rrs3bench.check.verdict), which uses the smallest and names it.

- mechanisms: 16, the multihomogeneous Bézout number of the half-angle formulation (three
  biquadratics in (P¹)³); on the solutions within FAR·scale, 16 less the roots of that
  formulation proven beyond FAR·scale or at infinity (rrs3bench.check.infinity);
- generic systems: the total degree; the smallest m-homogeneous Bézout number over the partitions
  of the variables (rrs3bench.model.bezout); the stable mixed volume (Huber–Sturmfels, Li–Wang:
  it bounds the isolated solutions in C^n counted with multiplicity; the plain mixed volume
  bounds (C*)^n only and is kept for information), from the toolkit's own mixed cells
  (rrs3bench.model.mixedvolume), cross-checked against phcpy's when a phcpy run reports it;
- msolve's degree, when an ok msolve run found the ideal zero-dimensional on the case's own
  (exact, rational) equations: the number of solutions in C^n with multiplicity. msolve's
  modular algorithm is probabilistic, and the bound says so. For a mechanism msolve sees
  rational approximations of cos q_i and sin q_i, so its degree is evidence, not a bound.
  A positive dimension found by msolve is reported as such: no finite count is then complete.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from ..mechanisms.base import GENERIC_SOLUTIONS as MECHANISM_BOUND

#: Mixed volumes are computed for systems of at most this many variables (cost grows fast).
MAX_MIXED_VOLUME_VARIABLES = 12


@dataclass(frozen=True)
class Bound:
    """A proven bound on the isolated solutions in C^n (with multiplicity) and its source."""

    count: int
    source: str
    kind: str   # bezout | multihomogeneous | stable_mixed_volume | msolve_degree | mechanism
                #   | mechanism_beyond_far


@dataclass
class Bounds:
    """Every bound found, the smallest first, and what is known beside them."""

    bounds: list[Bound]
    counts: dict[str, Any]               # every number, for the result file
    dimension: int | None = None         # msolve's, when it ran (0: zero-dimensional)
    notes: list[str] | None = None

    @property
    def best(self) -> Bound:
        return self.bounds[0]


def bounds_of(case: Any, isys: Any, runs: Sequence[Any] = (), found: int | None = None,
              beyond: Any = None) -> Bounds:
    """The proven bounds of the case (module docstring); `runs` are the ok runs, whose msolve
    and phcpy information is used. The mixed volumes (seconds on large systems) are computed
    only when the Bézout numbers and msolve's degree stay above `found`, the number of
    certified roots (always when `found` is None). `beyond` (a mechanism's
    rrs3bench.check.infinity.Beyond): roots of the half-angle system proven beyond FAR·scale or
    at infinity, which the bound on the solutions within FAR·scale leaves out."""
    if case.is_mechanism:
        b = Bound(MECHANISM_BOUND, "the multihomogeneous Bézout number of the half-angle "
                  "formulation: three biquadratics in (P¹)³", "mechanism")
        counts: dict[str, Any] = {"mechanism": MECHANISM_BOUND}
        out = [b]
        if beyond is not None and beyond.count:
            counts["beyond_far"] = beyond.to_json()
            out.insert(0, Bound(MECHANISM_BOUND - beyond.count,
                                f"the multihomogeneous Bézout number {MECHANISM_BOUND} of the "
                                "half-angle formulation (three biquadratics in (P¹)³), less "
                                f"{beyond.describe()}", "mechanism_beyond_far"))
        return Bounds(out, counts, _msolve_dimension(runs), list(beyond.notes) if beyond
                      else [])
    counts: dict[str, Any] = {}
    notes: list[str] = []
    total = int(math.prod(isys.degrees))
    out = [Bound(total, "the total degree (Bézout)", "bezout")]
    counts["total_degree"] = total
    polys = isys.system.polys
    try:
        from ..model.bezout import best_partition

        mh, part = best_partition(polys, isys.n)
    except Exception:          # a bound we cannot compute is no reason to fail the verdict
        mh, part = total, []
    if 0 < mh < total:
        names = isys.system.variables
        groups = " | ".join(", ".join(names[k] for k in g) for g in part)
        out.append(Bound(mh, f"the {len(part)}-homogeneous Bézout number for the partition "
                         f"{{{groups}}}", "multihomogeneous"))
        counts["multihomogeneous"] = mh
    dim = _msolve_dimension(runs)
    deg = _msolve_degree(runs, counts)
    if deg is not None:
        out.append(Bound(deg, "msolve's degree of the zero-dimensional ideal (Gröbner bases over "
                         "Q; its modular algorithm is probabilistic, msolve 0.10 has no "
                         "certified mode)", "msolve_degree"))
    # msolve's degree is probabilistic: the stable mixed volume is still wanted when only that
    # degree reaches the certified count
    if found is None or min(b.count for b in out if b.kind != "msolve_degree") > found:
        smv = _stable_mixed_volume(isys, runs, counts, notes)
        if smv is not None:
            out.append(Bound(smv, "the stable mixed volume (its own mixed cells; "
                             "Huber–Sturmfels)", "stable_mixed_volume"))
    out.sort(key=lambda b: (b.count, b.kind == "msolve_degree"))
    return Bounds(out, counts, dim, notes)


def _stable_mixed_volume(isys: Any, runs: Sequence[Any], counts: dict, notes: list[str]
                         ) -> int | None:
    if isys.n > MAX_MIXED_VOLUME_VARIABLES:
        return None
    try:
        from ..model.mixedvolume import root_counts

        rc = root_counts(isys.system, check=True)   # a second lifting: no missed cell
    except Exception as exc:   # noqa: BLE001 - a bound we cannot compute is only missing
        notes.append(f"no mixed volume: {type(exc).__name__}: {exc}")
        return None
    counts["mixed_volume"] = rc.mixed_volume
    counts["stable_mixed_volume"] = rc.stable_mixed_volume
    counts["mixed_volume_seed"] = rc.seed
    for r in runs:
        theirs = (getattr(r, "info", None) or {}).get("root_counts") or {}
        for key in ("mixed_volume", "stable_mixed_volume"):
            if key in theirs and theirs[key] is not None:
                counts[f"{key}_{r.label}"] = theirs[key]
                if int(theirs[key]) != counts[key]:
                    notes.append(f"the {key.replace('_', ' ')} is {counts[key]} here but "
                                 f"{theirs[key]} for {r.label}: the bound is not used")
                    return None
    return rc.stable_mixed_volume


def _msolve_runs(runs: Sequence[Any]) -> list[Any]:
    return [r for r in runs if getattr(r, "solver", None) == "msolve"
            and getattr(r, "status", None) == "ok"]


def _msolve_dimension(runs: Sequence[Any]) -> int | None:
    dims = [(r.info or {}).get("dimension") for r in _msolve_runs(runs)]
    dims = [d for d in dims if d is not None]
    return max(dims) if dims else None


def _msolve_degree(runs: Sequence[Any], counts: dict) -> int | None:
    """msolve's degree, when it is one of the case's own equations (exact input)."""
    degs = []
    for r in _msolve_runs(runs):
        info = r.info or {}
        if info.get("dimension") == 0 and info.get("degree") is not None \
                and not info.get("digits"):
            degs.append(int(info["degree"]))
    if not degs:
        return None
    counts["msolve_degree"] = min(degs)
    distinct = [int(r.info["distinct_solutions"]) for r in _msolve_runs(runs)
                if (r.info or {}).get("distinct_solutions") is not None]
    if distinct:
        counts["msolve_distinct"] = min(distinct)
    return min(degs) if len(set(degs)) == 1 else None
