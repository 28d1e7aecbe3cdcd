"""Per-path outcome of a run, as arrays over paths (HomotopyContinuation.jl's PathResult, batched).

return codes: success (finite, regular), singular (finite, winding > 1 or ill-conditioned),
at_infinity, failed (with the reason)."""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import IntEnum
from typing import Any

import numpy as np


class PathCode(IntEnum):
    """A path's return code; the values index CODES and fill PathResults.code."""

    SUCCESS = 0
    SINGULAR = 1
    AT_INFINITY = 2
    FAILED = 3


CODES = tuple(c.name.lower() for c in PathCode)


@dataclass
class PathResults:
    x: np.ndarray                  # end points (P, N) (affine solution coordinates)
    code: np.ndarray               # (P,) index into CODES
    reason: list[str | None]
    accepted: np.ndarray
    rejected: np.ndarray
    accuracy: np.ndarray           # last Newton update at t = 1 (relative)
    residual: np.ndarray           # max |H(x, 1)|
    condition: np.ndarray          # κ₂ of ∂H/∂x at t = 1
    winding: np.ndarray            # 1 when no endgame was needed, 0 unknown
    endgame: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))

    def replace(self, idx: np.ndarray, other: PathResults) -> None:
        """Take paths idx from `other` (a re-run of those paths, in that order); step counts
        add up."""
        for name in ("x", "code", "accuracy", "residual", "condition", "winding"):
            getattr(self, name)[idx] = getattr(other, name)
        self.accepted[idx] += other.accepted
        self.rejected[idx] += other.rejected
        if self.endgame.size:
            self.endgame[idx] |= other.endgame
        for j, k in enumerate(idx):
            self.reason[k] = other.reason[j]

    def count(self, code: str) -> int:
        return int(np.sum(self.code == PathCode[code.upper()]))

    def finite(self) -> np.ndarray:
        return np.flatnonzero((self.code == PathCode.SUCCESS) | (self.code == PathCode.SINGULAR))

    def summary(self) -> dict[str, Any]:
        """Compact JSON: one short record per path."""
        out = []
        for p in range(len(self.code)):
            rec: dict[str, Any] = {"code": CODES[int(self.code[p])],
                                   "steps": [int(self.accepted[p]), int(self.rejected[p])]}
            for key, arr in (("acc", self.accuracy), ("res", self.residual),
                             ("cond", self.condition)):
                v = float(arr[p])
                rec[key] = float(f"{v:.2e}") if np.isfinite(v) else None
            if self.winding[p] != 1:
                rec["winding"] = int(self.winding[p])
            if self.reason[p]:
                rec["reason"] = self.reason[p]
            out.append(rec)
        return {"fields": "code, steps=[accepted, rejected], acc, res, cond, winding (if not 1)",
                "paths": out}


def failure_note(info: dict[str, Any], limit: int = 3) -> str | None:
    """What a run's failed paths missed, for its message: how many of how many paths, which
    (the first few indices) and why (each distinct reason with its count); None when no path
    failed. A run that says ok names what it could not reach."""
    paths = info.get("paths") or []
    failed = [(k, p.get("reason") or "no reason recorded") for k, p in enumerate(paths)
              if p.get("code") == "failed"]
    if not failed:
        return None
    why: dict[str, list[int]] = {}
    for k, r in failed:
        why.setdefault(r, []).append(k)
    parts = []
    for r, ks in sorted(why.items(), key=lambda kv: -len(kv[1])):
        shown = ", ".join(str(k) for k in ks[:limit]) + (", ..." if len(ks) > limit else "")
        parts.append(f"{len(ks)} {r} (paths {shown})")
    return (f"{len(failed)} of {len(paths)} paths failed, solutions they lead to may be missing: "
            + "; ".join(parts))


def raw_solutions(res: PathResults) -> list:
    """The finite endpoints as a solver's RawSolutions: a singular one with its winding
    number as its multiplicity, each with its path's index."""
    from rrs3bench.solve.solver import RawSolution

    sing = res.code == PathCode.SINGULAR
    return [RawSolution(res.x[k], max(int(res.winding[k]), 1) if sing[k] else 1,
                        {"path": int(k)} | ({"singular": True} if sing[k] else {}))
            for k in res.finite()]


def path_stats(res: PathResults):
    """The run's PathStats from its paths' codes."""
    from rrs3bench.solve.solver import PathStats

    return PathStats(tracked=len(res.code), success=res.count("success"),
                     at_infinity=res.count("at_infinity"), singular=res.count("singular"),
                     failed=res.count("failed"))
