"""The verdict of a case: what is proven about its solutions, independent of how many runs agree.

Agreement between runs is evidence; a certificate is proof. The verdict pools every point that
any ok run reported (and, for a real system, their conjugates), turns each into a certified root
where it can (rrs3bench.check.certify: high-precision Newton, Krawczyk, both roots of a nearly
merged pair), and keeps the roots whose boxes are pairwise disjoint.

`verified` means a proof: as many pairwise-disjoint certified roots as a proven bound on the
number of isolated solutions, each certified real or certified non-real (real coefficients), so
that no isolated solution is missing and the real count is exact. The bound is the smallest of
rrs3bench.check.bounds: 16 for a mechanism; for a generic system the total degree, the best
m-homogeneous Bézout number, the stable mixed volume and msolve's degree (probabilistic, said in
the reason). Anything less is `unverified`, with the reason; so is a system that msolve finds
positive-dimensional, with the dimension.

A mechanism's solutions beyond FAR·scale (rrs3bench.tolerance) count as at infinity, as every
solver counts them: they are not solutions of the verdict, and when fewer than 16 finite ones are
certified, rrs3bench.check.infinity proves where the rest of the 16 are (simple roots of the
half-angle formulation beyond FAR or at infinity, the double roots at infinity of exactly
parallel axes); the bound on the solutions within FAR·scale is then 16 less those.

A run's point matches a certified root when it lies within `tol` · max(scale, |root − o|) of it
(o: the mechanism's local origin, so that the rule does not depend on the case's frame) and
the nearest other certified root is at least `AMBIGUITY` times farther: the midpoint of a close
pair matches neither root of the pair, and is reported as an uncertified point.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from ..mechanisms.base import GENERIC_SOLUTIONS as MECHANISM_BOUND
from ..model.case import Case
from ..model.conditioning import Frame
from ..store.result import Run
from ..store.status import RunStatus
from ..tolerance import AMBIGUITY, CLUSTER_TOL, FAR, MATCH_TOL
from .bounds import Bounds, bounds_of
from .certify import IntervalSystem, Root, certify_start, conjugate, pair_starts, same_root
from .infinity import account, beyond_far


@dataclass
class Verdict:
    """What is proven about a case's solutions (see the module docstring)."""

    status: str                          # "verified" | "unverified"
    solutions: int                       # certified distinct roots
    real: int | None                     # certified real (None for complex coefficients)
    bound: int | None                    # proven bound on isolated solutions
    uncertified: int                     # distinct points reported by runs, matching no root
    reason: str
    bound_source: str = ""
    bounds: dict = field(default_factory=dict)     # every bound computed, by name
    bound_kind: str = ""                            # rrs3bench.check.bounds.Bound.kind
    roots: list[Root] = field(default_factory=list, repr=False)   # local coordinates
    points: list[np.ndarray] = field(default_factory=list, repr=False)   # world coordinates
    #: per run label: for each of its solutions, the index of the matched root or None
    matches: dict[str, list[int | None]] = field(default_factory=dict, repr=False)
    #: mechanisms: roots of the half-angle formulation (with multiplicity) proven beyond
    #: FAR·scale or at infinity (rrs3bench.check.infinity), outside `solutions` and `bound`
    beyond_far: int = 0

    @property
    def verified(self) -> bool:
        return self.status == "verified"

    def to_json(self) -> dict:
        return {"status": self.status, "solutions": self.solutions, "real": self.real,
                "bound": self.bound, "uncertified": self.uncertified, "reason": self.reason,
                "bound_source": self.bound_source, "bound_kind": self.bound_kind,
                "bounds": self.bounds, "beyond_far": self.beyond_far}

    def missed_by(self, label: str) -> list[int]:
        """Certified roots that the run labelled `label` did not report."""
        found = {m for m in self.matches.get(label, []) if m is not None}
        return [k for k in range(len(self.roots)) if k not in found]

    def unmatched_of(self, label: str) -> list[int]:
        """Indices of the run's solutions that match no certified root."""
        return [i for i, m in enumerate(self.matches.get(label, [])) if m is None]


def _size(x: np.ndarray, scale: float, origin: np.ndarray | float = 0.0) -> float:
    return max(scale, float(np.max(np.abs(x - origin))))


class Certifier:
    """Certified roots of one case, grown from candidate points (world coordinates)."""

    def __init__(self, case: Case) -> None:
        self.case = case
        self.frame = Frame.of(case)
        self.isys = IntervalSystem(self.frame.exact_system())
        self.roots: list[Root] = []
        self.clashes = 0          # overlapping boxes that no single box certifies
        self._tried: list[np.ndarray] = []

    def _seen(self, x: np.ndarray) -> bool:
        for y in self._tried:
            if float(np.max(np.abs(x - y))) <= CLUSTER_TOL * max(1.0, float(np.max(np.abs(y)))):
                return True
        self._tried.append(x)
        return False

    def add(self, root: Root | None) -> int | None:
        """Keep a certified root unless it is one already kept; its index."""
        if root is None:
            return None
        for k, r in enumerate(self.roots):
            if float(np.max(np.abs(r.x - root.x))) > 1e-3 * max(1.0, float(np.max(np.abs(r.x)))):
                continue
            same = same_root(self.isys, r, root)
            if same:
                return k
            if same is None:
                self.clashes += 1
                return k
        self.roots.append(root)
        return len(self.roots) - 1

    def feed(self, w: np.ndarray) -> None:
        """Certify the root reached from a world point, and the partners of a nearly merged
        pair around it."""
        x = self.frame.to_local(np.asarray(w, dtype=complex))
        if not np.all(np.isfinite(x)) or self._seen(x):
            return
        k = self.add(certify_start(self.isys, x))
        starts = pair_starts(self.isys, x)
        if k is not None:
            starts += pair_starts(self.isys, self.roots[k].x)
        for s in starts:
            if not self._seen(s):
                self.add(certify_start(self.isys, s))

    def close(self) -> None:
        """Conjugates of non-real roots (real systems), and partners of ill-conditioned roots."""
        k = 0
        while k < len(self.roots):
            r = self.roots[k]
            self.add(conjugate(self.isys, r))
            for s in pair_starts(self.isys, r.x):
                if not self._seen(s):
                    self.add(certify_start(self.isys, s))
            k += 1

    def world(self, k: int) -> np.ndarray:
        return self.frame.to_world(self.roots[k].x)


def match(points: Sequence[np.ndarray], roots_w: Sequence[np.ndarray], scale: float,
          tol: float = MATCH_TOL, origin: np.ndarray | float = 0.0) -> list[int | None]:
    """For each point, the index of the certified root it matches (module docstring) or None."""
    out: list[int | None] = []
    if not roots_w:
        return [None] * len(points)
    r = np.stack(roots_w)
    for p in points:
        d = np.max(np.abs(r - np.asarray(p)[None, :]), axis=1)
        order = np.argsort(d)
        k = int(order[0])
        ok = d[k] <= tol * _size(r[k], scale, origin)
        if ok and len(order) > 1 and d[order[1]] < AMBIGUITY * d[k]:
            ok = False
        out.append(k if ok else None)
    return out


def verdict_of(case: Case, runs: Sequence[Run], tol: float = MATCH_TOL) -> Verdict:
    """Certify what the ok runs reported and judge the case (module docstring)."""
    cert = Certifier(case)
    ok = [r for r in runs if r.status == RunStatus.OK]
    far_points: list[np.ndarray] = []          # mechanisms: candidates beyond FAR·scale
    for r in ok:
        for s in sorted(r.solutions, key=lambda s: s.residual if s.residual is not None
                        else math.inf):
            if case.is_mechanism and beyond_far(cert.frame, s.w):
                far_points.append(np.asarray(s.w, dtype=complex))
            else:
                cert.feed(s.w)
        far_points += _removed_points(r, len(case.variables))
    cert.close()
    if case.is_mechanism:                      # beyond FAR is at infinity, for every solver
        far = {k for k in range(len(cert.roots)) if beyond_far(cert.frame, cert.world(k))}
        far_points += [cert.world(k) for k in sorted(far)]
        cert.roots = [r for k, r in enumerate(cert.roots) if k not in far]
    order = sorted(range(len(cert.roots)), key=lambda k: _root_order(cert.roots[k]))
    cert.roots = [cert.roots[k] for k in order]
    roots_w = [cert.world(k) for k in range(len(cert.roots))]
    origin = cert.frame.origin
    matches = {r.label: match([s.w for s in r.solutions], roots_w, case.scale, tol, origin)
               for r in ok}
    unmatched = [s.w for r in ok for s, m in zip(r.solutions, matches[r.label], strict=True)
                 if m is None]
    uncertified = _count_clusters(unmatched, case.scale, tol, origin)
    n = len(cert.roots)
    beyond = None
    if case.is_mechanism and ok and n < MECHANISM_BOUND:
        beyond = account(case, cert.frame, far_points)
    bounds = bounds_of(case, cert.isys, ok, found=n, beyond=beyond)
    bound, source = bounds.best.count, bounds.best.source
    real_coef = cert.isys.real_coefficients
    n_real = sum(r.real for r in cert.roots) if real_coef else None
    undecided = sum(not (r.real or r.nonreal) for r in cert.roots) if real_coef else 0
    status, reason = _judge(n, n_real, undecided, bounds, uncertified, cert.clashes,
                            bool(ok), real_coef)
    return Verdict(status, n, n_real, bound, uncertified, reason, source, bounds.counts,
                   bounds.best.kind, cert.roots, roots_w, matches,
                   beyond.count if beyond else 0)


def _removed_points(run: Run, n: int) -> list[np.ndarray]:
    """The points a run removed with their coordinates (finalize: those beyond FAR·scale)."""
    out = []
    for e in run.removed or []:
        w = e.get("w") if isinstance(e, dict) else None
        try:
            x = np.array([complex(a, b) for a, b in w]) if w else None
        except (TypeError, ValueError):
            x = None
        if x is not None and x.shape == (n,):
            out.append(x)
    return out


def _root_order(r: Root) -> tuple:
    return (not r.real, round(float(r.x[-1].real), 12), round(float(r.x[-1].imag), 12))


def _count_clusters(points: list[np.ndarray], scale: float, tol: float,
                    origin: np.ndarray | float = 0.0) -> int:
    reps: list[np.ndarray] = []
    for p in points:
        if not any(float(np.max(np.abs(p - q))) <= tol * _size(q, scale, origin) for q in reps):
            reps.append(p)
    return len(reps)


def _judge(n: int, n_real: int | None, undecided: int, bounds: Bounds,
           uncertified: int, clashes: int, any_ok: bool, real_coef: bool) -> tuple[str, str]:
    bits = ("Krawczyk test in ball arithmetic on the case's own system: exact rational "
            "coefficients, transcendental ones enclosed in balls")
    bound, source = bounds.best.count, bounds.best.source
    extra = ""
    if bounds.notes:
        extra += " " + "; ".join(bounds.notes) + "."
    if uncertified:
        extra = (f" {uncertified} point(s) reported by runs match no certified solution "
                 "(not solutions, or the uncertified midpoint of a close pair).")
    if not any_ok:
        return "unverified", "no run ended ok: nothing to certify."
    if bounds.dimension is not None and bounds.dimension > 0:
        return "unverified", (f"msolve finds a positive-dimensional component (dimension "
                              f"{bounds.dimension}) beside the {n} certified isolated "
                              f"solutions: no finite count is complete.{extra}")
    if clashes:
        return "unverified", (f"{clashes} pair(s) of certified boxes overlap without a single box "
                              f"certifying one root: distinctness not proven.{extra}")
    if n > bound:
        return "unverified", (f"{n} certified solutions exceed the bound {bound} ({source}): "
                              f"a contradiction; please report it.{extra}")
    if n < bound:
        why = ("missing or multiple roots (msolve's degree counts multiplicity)"
               if bounds.best.kind == "msolve_degree" else
               "missing, singular, at infinity or on a positive-dimensional component")
        deg, dist = bounds.counts.get("msolve_degree"), bounds.counts.get("msolve_distinct")
        if deg is not None and dist is not None and dist < deg:
            extra = (f" msolve (probabilistic) finds {dist} distinct solutions of the degree "
                     f"{deg} counted with multiplicity: there are multiple roots, which a "
                     f"Krawczyk box cannot certify.") + extra
        return "unverified", (f"{n} certified distinct solutions, fewer than the bound {bound} "
                              f"({source}): {bound - n} may be {why}.{extra}")
    if undecided:
        return "unverified", (f"{n} certified distinct solutions (= the bound {bound}, {source}), "
                              f"but {undecided} neither certified real nor non-real: the real "
                              f"count is not proven.{extra}")
    real_part = (f"; {n_real} certified real, {n - n_real} certified non-real" if real_coef
                 else "; complex coefficients: no real count")
    far = bounds.counts.get("beyond_far") or {}
    within = f" within {FAR:.0e}·scale" if far.get("far") else ""
    return "verified", (f"{n} pairwise-disjoint certified solution boxes ({bits}), as many as "
                        f"the bound {bound} ({source}): every isolated solution{within} is "
                        f"accounted for{real_part}.{extra}")


def judge(result) -> Verdict:
    """Compute the verdict of a result file's runs and store it in the file (`result.verdict`)."""
    from ..model.case import case_of

    v = verdict_of(case_of(result), result.runs)
    result.verdict = v.to_json()
    return v


def summary_lines(v: Verdict, runs: Sequence[Run]) -> list[str]:
    """Plain-text lines: the verdict, then each ok run that missed a certified solution or
    reported a point that matches none."""
    real = "" if v.real is None else f", {v.real} real"
    lines = [f"verdict: {v.status} — {v.solutions} certified solutions{real} "
             f"(bound {v.bound}); {v.reason}"]
    for r in runs:
        if r.status != RunStatus.OK:
            continue
        missed, unmatched = len(v.missed_by(r.label)), len(v.unmatched_of(r.label))
        if missed or unmatched:
            lines.append(f"  {r.label}: missed {missed} certified solution(s), "
                         f"{unmatched} point(s) match no certified solution")
    return lines
