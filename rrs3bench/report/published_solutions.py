"""A generic case's published solutions (PHCpack's lists, `[published]`) matched to the runs,
and the flags that say why a count differs from the published one (solutions with zero
coordinates lie outside (C*)^n; singular or positive-dimensional pieces; path failures).

A published point whose relative residual on the case's system is above RESIDUAL_BAD is not
a solution (a misprint, a doctored file): it is reported as such, once per case, and no run is
required to find it, so that it is not blamed on the solvers as a path failure."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..model.case import Case
from ..store.result import Run
from ..tolerance import PUBLISHED_TOL, RCO_REGULAR, RESIDUAL_BAD, ZERO_TOL
from .markdown import table

#: Per case (name, file, sha256, system): each polynomial's coefficients and exponents.
_TERMS: dict[tuple, list[tuple[np.ndarray, np.ndarray]]] = {}


@dataclass
class Match:
    """How one run reproduces a case's published solutions."""

    required: int            # published regular solutions (rco above RCO_REGULAR, or no rco)
    matched: int             # of those, found within PUBLISHED_TOL
    digits: float | None     # worst agreement over the matched ones (significant digits)
    missed: list[int]        # indices of the required ones not found
    not_solutions: list[int] = field(default_factory=list)   # published, not solutions


def published_points(case: Case) -> tuple[list[np.ndarray], list[bool]]:
    """Published solutions of a generic case as complex vectors, and whether each is regular."""
    pub = case.published or {}
    sols = [np.array([complex(re, im) for re, im in s]) for s in pub.get("solutions", [])]
    rco = pub.get("rco")
    regular = [True] * len(sols) if rco is None else [r > RCO_REGULAR for r in rco]
    return sols, regular


def not_solutions(case: Case) -> list[tuple[int, float]]:
    """(index, relative residual) of each published point that does not solve the case's
    system (relative residual above RESIDUAL_BAD)."""
    sols, _ = published_points(case)
    out = []
    for k, p in enumerate(sols):
        r = relative_residual(case, p)
        if not r <= RESIDUAL_BAD:
            out.append((k, r))
    return out


def not_solution_flags(case: Case) -> list[str]:
    """One line per published point that is not a solution (1-based, as the report's table
    numbers them)."""
    return [f"published point {k + 1} is not a solution (residual {r:.1e}): left out of "
            f"the comparison" for k, r in not_solutions(case)]


def match_run(case: Case, run: Run) -> Match | None:
    """How the run reproduces the published regular solutions (those that are solutions)."""
    sols, regular = published_points(case)
    if not sols or run.status != "ok":
        return None
    bogus = [k for k, _ in not_solutions(case)]
    regular = [reg and k not in bogus for k, reg in enumerate(regular)]
    found = [np.asarray(s.w, dtype=complex) for s in run.solutions]
    worst, matched, missed = math.inf, 0, []
    for k, (p, reg) in enumerate(zip(sols, regular, strict=True)):
        if not reg:
            continue
        rel = min((float(np.max(np.abs(f - p))) for f in found), default=math.inf)
        rel /= max(1.0, float(np.max(np.abs(p))))
        if rel <= PUBLISHED_TOL:
            matched += 1
            worst = min(worst, 16.0 if rel == 0 else min(16.0, -math.log10(rel)))
        else:
            missed.append(k)
    return Match(sum(regular), matched, None if matched == 0 else worst, missed, bogus)


def relative_residual(case: Case, w) -> float:
    """max_k |f_k(x)| / Σ |terms of f_k| (the terms at moduli max(|x_i|, 1)): the residual
    relative to the size of the terms, so that systems with large coefficients or large
    solutions are judged alike (and a solution with zero coordinates is not penalised)."""
    key = (case.name, case.file, case.sha256, case.system)
    if key not in _TERMS:
        from ..model.problem import build_system
        system = build_system(case)
        _TERMS[key] = [(np.array([complex(c) for c in p.coeffs()]),
                        np.array(p.monoms(), dtype=int)) for p in system.polys]
    x = np.asarray(w, dtype=complex)
    if x.ndim == 2:                      # [[re, im], ...] pairs
        x = x[:, 0] + 1j * x[:, 1]
    big = np.maximum(np.abs(x), 1.0)
    worst = 0.0
    for coeffs, exps in _TERMS[key]:
        terms = coeffs * np.prod(x[None, :] ** exps, axis=1)
        denom = float(np.sum(np.abs(coeffs) * np.prod(big[None, :] ** exps, axis=1)))
        if denom == 0:
            continue
        worst = max(worst, abs(complex(np.sum(terms))) / denom)
    return worst


def pub_generating(case: Case) -> bool:
    return bool((case.published or {}).get("generating"))


def distinct_published(case: Case) -> int:
    """The number of distinct published points (within PUBLISHED_TOL relative)."""
    sols, _ = published_points(case)
    reps: list[np.ndarray] = []
    for p in sols:
        scale = max(1.0, float(np.max(np.abs(p))))
        if not any(float(np.max(np.abs(p - q))) <= PUBLISHED_TOL * scale for q in reps):
            reps.append(p)
    return len(reps)


def zero_coordinate_count(run: Run, exclude: list | None = None) -> int:
    """Solutions with a coordinate that is zero (outside (C*)^n)."""
    skip = {id(x) for x in exclude or []}
    return sum(1 for s in run.solutions if id(s) not in skip
               and np.min(np.abs(np.asarray(s.w, dtype=complex))) <= ZERO_TOL)


def positive_dimensional_count(case: Case, run: Run, exclude: list | None = None) -> int:
    """Solutions of the run in (C*)^n, none of the published points, that lie on a
    positive-dimensional solution set (rrs3bench.check.localdim)."""
    from ..check.localdim import on_positive_dimensional
    from ..model.problem import build_system

    skip = {id(x) for x in exclude or []}
    pub, _ = published_points(case)
    system = build_system(case)
    count = 0
    for s in run.solutions:
        w = np.asarray(s.w, dtype=complex)
        if id(s) in skip or np.min(np.abs(w)) <= ZERO_TOL:
            continue
        scale = max(1.0, float(np.max(np.abs(w))))
        if any(float(np.max(np.abs(w - p))) <= PUBLISHED_TOL * scale for p in pub):
            continue
        count += on_positive_dimensional(system, w)
    return count


def published_count(case: Case) -> int | None:
    c = (case.published or {}).get("counts", {})
    return c.get("sols")


def flags(case: Case, runs: list[Run]) -> list[str]:
    """Published points that are not solutions, then the differences between the published
    counts and each run's, with the reasons found."""
    out: list[str] = not_solution_flags(case)
    sols = published_count(case)
    for r in runs:
        if r.status != "ok":
            if r.status in ("error", "timeout"):
                out.append(f"{r.label}: {r.status}: {(r.message or '').strip()[:100]}")
            continue
        n = len(r.solutions)
        m = match_run(case, r)
        if m is not None and m.matched < m.required:
            out.append(f"{r.label}: missed {m.required - m.matched} of the {m.required} "
                       f"published regular solutions (a path failure)")
        if sols is None:
            continue
        bad = [x for x in r.solutions if relative_residual(case, x.w) > RESIDUAL_BAD]
        good = n - len(bad)
        z = zero_coordinate_count(r, exclude=bad)
        listed = len((case.published or {}).get("solutions", []))
        parts = []
        if bad:
            parts.append(f"{len(bad)} with residual above {RESIDUAL_BAD:g} (not solutions: "
                         f"diverging or failed paths reported as finite)")
        if good == sols:
            if parts:
                out.append(f"{r.label}: {n} found = {sols} + " + " + ".join(parts))
            continue
        if z and good - z == sols:
            parts.append(f"{z} affine solutions with zero coordinates (outside (C*)^n, not "
                         f"counted in #sols)")
            out.append(f"{r.label}: {n} found = {sols} + " + " + ".join(parts))
            continue
        if z:
            parts.append(f"{z} with zero coordinates")
        all_found = m is not None and m.matched == m.required
        if (not pub_generating(case) and listed and listed != sols and all_found
                and good == distinct_published(case)):
            parts.append(f"all {listed} solutions the source lists, which disagrees with its "
                         f"own count {sols} (see the note)")
        elif good < sols:
            d = distinct_published(case)
            if all_found and good == d:
                parts.append(f"the published list holds only {d} distinct points (a multiple "
                             f"root listed once per path)")
            else:
                parts.append("a path failure")
        elif good - z > sols:
            more = good - z - sols
            on = positive_dimensional_count(case, r, exclude=bad)
            if on >= more:
                parts.append(f"{on} on a positive-dimensional solution set (points where "
                             f"paths ended on it, not isolated: outside #sols)")
            elif on:
                parts.append(f"{more} more in (C*)^n than published, {on} of them on a "
                             f"positive-dimensional solution set")
            else:
                parts.append(f"{more} more in (C*)^n than published (singular?)")
        else:
            parts.append("fewer in (C*)^n than published (a path failure)")
        out.append(f"{r.label}: {n} found, {sols} published: " + "; ".join(parts))
    return out


def published_section(case: Case, runs: list[Run]) -> tuple[str, list[str]]:
    """A generic case's report: the published counts and, per run, its published solutions."""
    pub = case.published or {}
    warns: list[str] = []
    parts = []
    counts = pub.get("counts")
    if counts:
        cols = [k for k in ("n", "D", "bz", "bs", "mv", "sols") if k in counts]
        parts.append("**Published counts**" + (f" ({pub['source']})" if pub.get("source")
                                               else "") + ":\n\n"
                     + table(cols, [[counts[k] for k in cols]]))
    for key in ("note",):
        if pub.get(key):
            parts.append(f"Note (source): {pub[key]}.\n")
    if counts and counts.get("note"):
        parts.append(f"Note (counts): {counts['note']}.\n")
    sols, regular = published_points(case)
    if sols:
        what = ("generating solutions (a subset: the rest follow by symmetry)"
                if pub.get("generating") else "solutions")
        rows = []
        for r in runs:
            m = match_run(case, r)
            if m is None:
                rows.append([r.label, r.status, "–", "–", "–"])
                continue
            missed = ", ".join(str(k + 1) for k in m.missed[:12]) + (
                " …" if len(m.missed) > 12 else "")
            rows.append([r.label, len(r.solutions), f"{m.matched}/{m.required}",
                         "–" if m.digits is None else f"{m.digits:.1f}", missed or "none"])
            if m.missed:
                warns.append(f"{r.label} missed published solution(s) {missed}")
        bogus = not_solutions(case)
        wrong = (f", {len(bogus)} not {'a solution' if len(bogus) == 1 else 'solutions'} "
                 f"of the system (point{'s' if len(bogus) > 1 else ''} "
                 f"{', '.join(str(k + 1) for k, _ in bogus)}: left out)" if bogus else "")
        regular = [reg and k not in {j for j, _ in bogus} for k, reg in enumerate(regular)]
        parts.append(f"**Published {what}**: {len(sols)} listed, {sum(regular)} regular "
                     f"(rco > {RCO_REGULAR:g}){wrong}; matched within {PUBLISHED_TOL:g} relative "
                     f"(max-norm / max(1, |published|)):\n\n"
                     + table(["run", "found", "matched", "digits (worst)", "missed (index)"],
                             rows))
    for f in flags(case, list(runs)):
        warns.append(f)
    return "\n".join(parts), warns
