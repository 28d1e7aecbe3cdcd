"""Turn a backend's raw candidates into the run's solutions, the same way for every solver.

Backends solve the case in its local frame (rrs3bench.model.conditioning); candidates arrive in
local coordinates x and leave in the case's coordinates w = centre + length · x.

- residual: max over the equations of |f_k(w)| / scale^deg(f_k) (scale = the case's length
  scale, 1 for a generic system): the limb-plane equations are linear, the others quadratic;
  computed from the local system, where it does not cancel catastrophically;
- real: every imaginary part below REAL_TOL · scale;
- condition: κ₂ of the Jacobian in the local frame (None when not finite);
- pose: for real solutions of mechanism cases;
- duplicates: two candidates are one solution only when their certified boxes say so
  (rrs3bench.check.certify.same_root). Candidates farther apart than DISTINCT_TOL ·
  max(scale, |w − o|) (o the local origin: the rule does not depend on the case's frame) are
  distinct without asking; closer ones are certified (a candidate counts as certified when
  Newton from it reaches a certified root within VOUCH × the distance between the two
  candidates: the midpoint of a pair reaches a root too, but not that close): one root -> a
  duplicate (the better residual kept); two disjoint boxes -> two solutions; only one
  certified -> the certified one kept; neither certified -> one solution (the old distance
  rule, said in `removed`).
  Non-finite candidates are removed with the reason.
- beyond far: a mechanism's candidate farther than FAR · scale from the local origin
  (rrs3bench.tolerance) is at infinity, whichever solver found it: removed, with its
  coordinates (`w`, [re, im] pairs) so that the verdict can prove where it is
  (rrs3bench.check.infinity).
"""

from __future__ import annotations

import math

import numpy as np

from ..mechanisms.kinematics import pose_of
from ..model.case import Case
from ..model.conditioning import Frame
from ..model.problem import PolynomialSystem
from ..store.result import Solution
from ..tolerance import DISTINCT_TOL, FAR, REAL_TOL, VOUCH
from .solver import RawSolution


def _finite_or_none(x: float) -> float | None:
    x = float(x)
    return x if math.isfinite(x) else None


def measure(system: PolynomialSystem, frame: Frame, x: np.ndarray
            ) -> tuple[float, float | None]:
    """(residual, condition κ₂ or None) at one point x of the local frame (module doc)."""
    x = np.asarray(x, dtype=complex)
    weights = frame.degree_scale(system.degrees)
    res = float(np.max(np.abs(system.residual(x)) * weights))
    try:
        cond = float(np.linalg.cond(system.jacobian(x)))
    except np.linalg.LinAlgError:
        cond = math.inf
    return res, _finite_or_none(cond) if cond < 1e300 else None


def is_real(w: np.ndarray, scale: float) -> bool:
    return bool(np.max(np.abs(np.imag(w))) <= REAL_TOL * scale)


class _Judge:
    """Certificates for close pairs, built on first need (the interval system costs ~0.2 s)."""

    def __init__(self, frame: Frame) -> None:
        self.frame = frame
        self._isys = None
        self._roots: dict[int, object] = {}

    def root(self, key: int, x: np.ndarray):
        from ..check.certify import IntervalSystem, certify_start

        if self._isys is None:
            self._isys = IntervalSystem(self.frame.exact_system())
        if key not in self._roots:
            self._roots[key] = certify_start(self._isys, x)
        return self._roots[key]

    def same(self, a, b) -> bool | None:
        from ..check.certify import same_root

        return same_root(self._isys, a, b)


def _near(x: np.ndarray, root, gap: float) -> bool:
    return float(np.max(np.abs(x - root.x))) <= VOUCH * gap


def finalize(system: PolynomialSystem, frame: Frame, raw: list[RawSolution]
             ) -> tuple[list[Solution], int, list[dict]]:
    """(distinct solutions in the case's coordinates, number of duplicates, removed candidates
    with reasons). `system` is the local system the backend solved."""
    case: Case = frame.case
    scale = case.scale
    n = len(case.variables)
    removed: list[dict] = []
    measured: list[tuple[float, int, RawSolution, float | None]] = []
    for k, r in enumerate(raw):
        x = np.asarray(r.w, dtype=complex).reshape(-1)
        if x.shape[0] != n:
            removed.append({"index": k, "reason": f"has {x.shape[0]} coordinates, expected {n}"})
            continue
        if not np.all(np.isfinite(x)):
            removed.append({"index": k, "reason": "non-finite coordinates"})
            continue
        size = float(np.max(np.abs(x))) * frame.length / scale if x.size else 0.0
        if case.is_mechanism and size > FAR:
            w = frame.to_world(x)
            removed.append({"index": k, "w": [[float(z.real), float(z.imag)] for z in w],
                            "size": size, "reason": f"at infinity: |w − local origin| = "
                            f"{size:.2g}·scale, beyond FAR = {FAR:.0e}·scale"})
            continue
        r.w = x
        res, cond = measure(system, frame, x)
        measured.append((res, k, r, cond))
    measured.sort(key=lambda t: t[0])          # better residual first
    judge = _Judge(frame)
    kept: list[tuple[float, int, RawSolution, float | None]] = []
    duplicates = 0
    for item in measured:
        _, k, r, _ = item
        verdict = "new"
        for j, other in enumerate(kept):
            d = float(np.max(np.abs(other[2].w - r.w))) * frame.length
            tol = DISTINCT_TOL * max(scale, frame.length * float(np.max(np.abs(other[2].w))))
            if d > tol:
                continue
            a, b = judge.root(other[1], other[2].w), judge.root(k, r.w)
            # a certificate vouches for a candidate only when its root is much closer to the
            # candidate than the other candidate is (a pair's midpoint reaches a root too)
            gap = d / frame.length
            a = a if a is not None and _near(other[2].w, a, gap) else None
            b = b if b is not None and _near(r.w, b, gap) else None
            if a is not None and b is not None:
                same = judge.same(a, b)
                if same is False:
                    continue
                verdict = "duplicate"
            elif b is not None:                  # only the new one is certified: it replaces
                removed.append({"index": other[1], "reason": "uncertified point next to the "
                                f"certified candidate {k} ({d / scale:.1e}·scale away)"})
                kept[j] = item
                verdict = "replaced"
            else:
                verdict = "duplicate"
                removed.append({"index": k, "reason": f"uncertified, {d:.2g} from candidate "
                                f"{other[1]}, within the tolerance {tol:.2g} ({DISTINCT_TOL:g}·"
                                "max(scale, |w − local origin|))"
                                + (" (also uncertified): counted as one solution" if a is None
                                   else " (certified): a duplicate of it")})
            break
        if verdict == "new":
            kept.append(item)
        elif verdict in ("duplicate", "replaced"):
            duplicates += 1
    out = []
    for res, _, r, cond in kept:
        w = frame.to_world(r.w)
        real = is_real(w, scale)
        if real:
            w = w.real + 0j
        pose = pose_of(w.real).to_json() if (real and case.is_mechanism) else None
        out.append(Solution(w, real, _finite_or_none(res), cond, max(1, int(r.multiplicity)),
                            pose, dict(r.extra)))
    out.sort(key=solution_order)
    return out, duplicates, removed


def solution_order(s: Solution) -> tuple:
    """Real ones first, then by the last coordinate (w9 for a mechanism), real part then imag."""
    return (not s.real, round(float(s.w[-1].real), 12), round(float(s.w[-1].imag), 12))
