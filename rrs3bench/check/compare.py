"""Cross-validation of the runs of one case, and regression diffs between two result files.

Distances are max-norms of the complex difference divided by max(scale, |a − o|, |b − o|) (the
case's length scale, or the solutions' own size measured from the mechanism's local origin o
(rrs3bench.model.conditioning.Frame.origin) when they are larger: a solution at 1e3·scale that
agrees to 9 digits is the same solution, and a case written 1e6 m from the world origin is
judged as the same case written at it). Solutions of two runs are paired by an optimal
one-to-one assignment (scipy's linear_sum_assignment on the distance matrix); a pair farther
apart than the tolerance is no match.

The merged list (`cross_validate`): the certified roots of the case's verdict
(rrs3bench.check.verdict) first — a run found a root when one of its points matches it (within the
tolerance and unambiguously: the midpoint of a close pair matches neither root) —, then the points
that match no certified root, merged across runs by distance; those are uncertified, and a run
that reported one is counted spurious, however many runs agree on it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy.optimize import linear_sum_assignment

from ..errors import InputError
from ..mechanisms.kinematics import pose_of
from ..model.case import Case, case_of
from ..model.conditioning import Frame
from ..store.result import ResultFile, Run
from ..store.status import RunStatus
from ..tolerance import DIGITS_FLOOR, MATCH_TOL, MOVE_WINDOW, REAL_TOL, RESIDUAL_TOL

MAX_DIGITS = 16.0


def distance(a: np.ndarray, b: np.ndarray, scale: float, origin: np.ndarray | None = None
             ) -> float:
    """Max-norm of a − b relative to max(scale, |a − origin|, |b − origin|)."""
    return float(distance_matrix([np.asarray(a)], [np.asarray(b)], scale, origin)[0, 0])


def distance_matrix(xs: list[np.ndarray], ys: list[np.ndarray], scale: float,
                    origin: np.ndarray | None = None) -> np.ndarray:
    if not xs or not ys:
        return np.zeros((len(xs), len(ys)))
    o = 0.0 if origin is None else np.asarray(origin)
    a = np.stack(xs)[:, None, :] - o
    b = np.stack(ys)[None, :, :] - o
    size = np.maximum(np.maximum(np.max(np.abs(a), axis=-1), np.max(np.abs(b), axis=-1)), scale)
    return np.max(np.abs(a - b), axis=-1) / size


def assign(xs: list[np.ndarray], ys: list[np.ndarray], scale: float, tol: float,
           origin: np.ndarray | None = None) -> list[tuple[int, int, float]]:
    """Optimal one-to-one pairs (i, j, distance) with distance ≤ tol (sizes from `origin`)."""
    d = distance_matrix(xs, ys, scale, origin)
    if d.size == 0:
        return []
    big = 1e300
    cost = np.where(d <= tol, d, big)
    rows, cols = linear_sum_assignment(cost)
    return [(int(i), int(j), float(d[i, j])) for i, j in zip(rows, cols, strict=True)
            if d[i, j] <= tol]


def digits(a: complex | float, b: complex | float, floor: float) -> float:
    """Agreement of two numbers in significant digits: −log10(|a − b| / max(|a|, |b|, floor)),
    between 0 and MAX_DIGITS."""
    diff = abs(complex(a) - complex(b))
    if diff == 0:
        return MAX_DIGITS
    m = max(abs(complex(a)), abs(complex(b)), floor)
    return float(min(MAX_DIGITS, max(0.0, -math.log10(diff / m))))


# ----------------------------------------------------------------------------- cross-validation

@dataclass
class Distinct:
    """One distinct solution of the merged list."""

    w: np.ndarray                      # the best-residual member's point
    members: dict[str, int]            # run label -> index in that run's solutions
    residual: float | None
    real: bool                         # within REAL_TOL·scale of the real space
    pose: dict[str, Any] | None = None
    coord_digits: np.ndarray | None = None   # per coordinate: worst pairwise agreement
    worst_digits: float | None = None
    certificate: Any = None            # rrs3bench.check.certify.Certificate, or None if not checked
    distinct_certified: bool = False   # certified and its box meets no other certified box

    @property
    def certified(self) -> bool:
        return bool(self.certificate is not None and self.certificate.certified)

    @property
    def trusted(self) -> bool:
        """Certified, or not checked at all: what the tables of solutions and poses show."""
        return self.certificate is None or self.certified

    @property
    def certified_real(self) -> bool:
        return bool(self.certified and self.certificate.real)

    def genuine(self) -> bool:
        """A certified root; without certificates (not checked), found by two runs or more."""
        if self.certificate is None:
            return len(self.members) >= 2
        return self.certified

    def residual_ok(self) -> bool:
        return self.residual is not None and self.residual <= RESIDUAL_TOL


@dataclass
class RunSummary:
    label: str
    solver: str
    status: str
    found: int | None = None
    real: int | None = None
    missed: list[int] = field(default_factory=list)     # indices into CrossValidation.distinct
    spurious: list[int] = field(default_factory=list)
    duplicates: int = 0


@dataclass
class PairMatch:
    """Two ok runs: how many solutions matched, and the largest matched distance."""

    a: str
    b: str
    matched: int
    only_a: int
    only_b: int
    max_distance: float | None


@dataclass
class CrossValidation:
    case: Case
    tol: float
    distinct: list[Distinct]
    runs: dict[str, RunSummary]
    pairs: list[PairMatch]
    certified_checked: bool
    verdict: Any = None                # rrs3bench.check.verdict.Verdict when certified

    @property
    def real(self) -> list[Distinct]:
        """Real solutions that are certified (or not checked): never an uncertified point."""
        return [d for d in self.distinct if d.real and d.trusted]

    @property
    def scale(self) -> float:
        return self.case.scale


def cross_validate(result: ResultFile, tol: float = MATCH_TOL, certify: bool = True
                   ) -> CrossValidation:
    """Certify what the ok runs found (rrs3bench.check.verdict), match every run to the certified
    roots, and count per run. `certify=False` skips the certificates (distance matching only:
    nothing is then called missed or spurious on proof)."""
    case = case_of(result)
    labels = [r.label for r in result.runs]
    if len(set(labels)) != len(labels):
        dup = next(lab for lab in labels if labels.count(lab) > 1)
        raise InputError("results", "runs", f"run label {dup!r} appears twice")
    ok = [r for r in result.runs if r.status == RunStatus.OK]
    n = len(case.variables)
    origin = Frame.of(case).origin
    for r in ok:
        for s in r.solutions:
            if s.w.shape[0] != n:
                raise InputError("results", f"runs.{r.label}", f"a solution has {s.w.shape[0]} "
                                 f"coordinates; the case has {n} variables")
    verdict = None
    clusters: list[dict[str, int]] = []
    reps: list[np.ndarray] = []
    roots: list[Any] = []
    if certify:
        from .verdict import verdict_of

        verdict = verdict_of(case, result.runs, tol)
        roots = list(verdict.roots)
        reps = list(verdict.points)
        clusters = [{} for _ in roots]
        for r in ok:
            for i, k in enumerate(verdict.matches[r.label]):
                if k is not None and r.label not in clusters[k]:
                    clusters[k][r.label] = i
    n_roots = len(clusters)
    for r in ok:
        taken = set(clusters[k][r.label] for k in range(n_roots) if r.label in clusters[k])
        if verdict is not None:
            taken |= {i for i, k in enumerate(verdict.matches[r.label]) if k is not None}
        rest = [i for i in range(len(r.solutions)) if i not in taken]
        pts = [r.solutions[i].w for i in rest]
        pairs = assign(pts, reps[n_roots:], case.scale, tol, origin)
        used = set()
        for i, j, _ in pairs:
            clusters[n_roots + j][r.label] = rest[i]
            used.add(i)
        for i in range(len(rest)):
            if i not in used:
                clusters.append({r.label: rest[i]})
                reps.append(pts[i])
    by_label = {r.label: r for r in ok}
    length = Frame.of(case).length
    distinct = []
    for k, members in enumerate(clusters):
        root = roots[k] if k < n_roots else None
        w = reps[k] if root is not None else None
        distinct.append(_distinct(members, by_label, case, root, w, certify, length))
    distinct.sort(key=lambda d: (not d.real, round(float(d.w[-1].real), 12),
                                 round(float(d.w[-1].imag), 12)))
    summaries = {r.label: _summary(r, distinct) for r in result.runs}
    pairs_out = []
    for a in range(len(ok)):
        for b in range(a + 1, len(ok)):
            ra, rb = ok[a], ok[b]
            m = assign([s.w for s in ra.solutions], [s.w for s in rb.solutions], case.scale, tol,
                       origin)
            pairs_out.append(PairMatch(ra.label, rb.label, len(m), len(ra.solutions) - len(m),
                                       len(rb.solutions) - len(m),
                                       max((d for _, _, d in m), default=None)))
    cv = CrossValidation(case, tol, distinct, summaries, pairs_out, certify)
    cv.verdict = verdict
    return cv


@dataclass
class Certificate:
    """What the report shows of a certificate."""

    certified: bool
    real: bool = False
    nonreal: bool = False
    radius: float | None = None
    message: str = ""


def _distinct(members: dict[str, int], runs: dict[str, Run], case: Case, root: Any,
              w_root: np.ndarray | None, checked: bool, length: float) -> Distinct:
    """One merged solution; `length` is the case frame's unit (root radii are local)."""
    sols = {lab: runs[lab].solutions[i] for lab, i in members.items()}

    def res_key(lab: str) -> float:
        r = sols[lab].residual
        return r if r is not None else math.inf

    if root is not None:
        w = w_root.real + 0j if root.real else w_root
        real = bool(root.real)
        residual = min((s.residual for s in sols.values() if s.residual is not None),
                       default=None)
        cert = Certificate(True, root.real, root.nonreal, root.radius * length,
                           f"unique root in a certified box ({root.prec} bits)")
    else:
        best = min(sols, key=res_key)
        w = sols[best].w
        real = bool(np.max(np.abs(w.imag)) <= REAL_TOL * case.scale)
        residual = sols[best].residual
        cert = (Certificate(False, message="no certified root matches this point unambiguously")
                if checked else None)
    pose = pose_of(w.real).to_json() if (real and case.is_mechanism) else None
    coord = worst = None
    if len(sols) >= 2:
        labs = list(sols)
        floor = DIGITS_FLOOR * case.scale
        coord = np.full(w.shape[0], MAX_DIGITS)
        for a in range(len(labs)):
            for b in range(a + 1, len(labs)):
                wa, wb = sols[labs[a]].w, sols[labs[b]].w
                for k in range(w.shape[0]):
                    coord[k] = min(coord[k], digits(wa[k], wb[k], floor))
        worst = float(np.min(coord))
    return Distinct(w, dict(members), residual, real, pose, coord, worst, cert,
                    bool(root is not None))


def _summary(run: Run, distinct: list[Distinct]) -> RunSummary:
    s = RunSummary(run.label, run.solver, run.status, duplicates=run.duplicates)
    if run.status != RunStatus.OK:
        return s
    s.found = len(run.solutions)
    s.real = len(run.real)
    for k, d in enumerate(distinct):
        if run.label in d.members:
            if d.certificate is not None and not d.certified:
                s.spurious.append(k)
            elif d.certificate is None and len(d.members) == 1 and not d.residual_ok():
                s.spurious.append(k)
        elif d.genuine():
            s.missed.append(k)
    return s


# ----------------------------------------------------------------------------- regression diff

@dataclass
class RunDiff:
    """One run label in two result files."""

    label: str
    old_status: str | None
    new_status: str | None
    same: int = 0
    moved: list[tuple[int, int, float]] = field(default_factory=list)   # (old i, new j, dist)
    lost: list[int] = field(default_factory=list)                       # old indices
    new: list[int] = field(default_factory=list)                        # new indices

    @property
    def regressed(self) -> bool:
        return bool(self.lost or self.moved)


def check_same_case(old: ResultFile, new: ResultFile, old_name: str, new_name: str) -> None:
    """InputError unless both files are about the same case (name and parsed data)."""
    if old.case.get("name") != new.case.get("name"):
        raise InputError(new_name, "case.name", f"different cases: {old.case.get('name')!r} "
                         f"in {old_name}, {new.case.get('name')!r} here")
    if old.case.get("data") != new.case.get("data"):
        raise InputError(new_name, "case.data", f"case {new.case.get('name')!r} has different "
                         f"data than in {old_name} (geometry, inputs or equations changed)")


def diff_results(old: ResultFile, new: ResultFile, tol: float = MATCH_TOL,
                 window: float = MOVE_WINDOW) -> list[RunDiff]:
    """Per run label: solutions the same (≤ tol), moved (tol < d ≤ window), lost and new."""
    case = case_of(old)
    scale, origin = case.scale, Frame.of(case).origin
    window = max(window, tol)
    labels = [r.label for r in old.runs] + [r.label for r in new.runs
                                           if old.run(r.label) is None]
    out = []
    for lab in labels:
        ro, rn = old.run(lab), new.run(lab)
        d = RunDiff(lab, ro.status if ro else None, rn.status if rn else None)
        xs = [s.w for s in ro.solutions] if ro else []
        ys = [s.w for s in rn.solutions] if rn else []
        pairs = assign(xs, ys, scale, window, origin)
        for i, j, dist in pairs:
            if dist <= tol:
                d.same += 1
            else:
                d.moved.append((i, j, dist))
        d.lost = sorted(set(range(len(xs))) - {i for i, _, _ in pairs})
        d.new = sorted(set(range(len(ys))) - {j for _, j, _ in pairs})
        out.append(d)
    return out
