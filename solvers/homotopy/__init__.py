"""`homotopy`: a complete homotopy continuation solver written here in numpy.

Mechanism cases (default start `structured`): the FKP as three biquadratic half-angle equations
(formulation.py), 16 paths by a coefficient-parameter homotopy from a generic complex instance
(parameter.py; that instance is solved once per process by the 16-path linear-product start).
`linear-product` tracks from that start directly; `total-degree` tracks the nine closure
equations (64 paths) in projective coordinates. Generic systems: total degree, projective.
All paths advance together (tracker.py); endgame.py handles singular and infinite endpoints.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rrs3bench.solver import Option, PathStats, RawSolution, SolveOutput, Solver

START_CHOICES = ("auto", "structured", "linear-product", "total-degree")
#: A chart is redone when a solution has |t_i| beyond this (φ_i within 2e-3 rad of π).
CHART_MAX = 1e3


class HomotopySolver(Solver):
    name = "homotopy"
    summary = ("hand-written homotopy continuation (numpy): 16-path structured start for the "
               "FKP, total degree for any system; gamma trick, RK4, Newton, Cauchy endgame")
    options = {
        "start": Option("auto", "start system: auto (structured for mechanisms, total-degree "
                                "otherwise), structured, linear-product, total-degree",
                        START_CHOICES),
        "step_target": Option(0.0, "wanted relative predictor error per step (0: the start's "
                                   "default, 1e-3 structured, 1e-5 total degree)"),
        "corrector_tol": Option(1e-9, "relative size of the last Newton update"),
        "h_max": Option(0.0, "largest step in t (0: the start's default)"),
        "max_steps": Option(2000, "steps per path segment before giving up"),
        "endgame_radius": Option(0.05, "the endgame starts at t = 1 − radius"),
    }

    def version(self) -> str | None:
        return "0.1"

    def solve(self, system, case, options, seed) -> SolveOutput:
        from .tracker import TrackOptions

        start = options.get("start", "auto")
        if start == "auto":
            start = "structured" if case.is_mechanism else "total-degree"
        if start != "total-degree" and not case.is_mechanism:
            raise ValueError(f"start {start!r} needs a mechanism case")
        fast = start != "total-degree"
        opts = TrackOptions(
            step_target=options.get("step_target") or (1e-3 if fast else 1e-5),
            step_max_error=1e-2 if fast else 1e-3,
            corrector_tol=options.get("corrector_tol", 1e-9),
            h_max=options.get("h_max") or (1.0 if fast else 0.1),
            h_init=0.1 if fast else 0.02,
            max_steps=int(options.get("max_steps", 2000)),
            max_norm=1e8 if fast else np.inf)
        radius = float(options.get("endgame_radius", 0.05))
        rng = np.random.default_rng(int(seed))
        if start == "total-degree":
            return _total_degree(system, rng, opts, radius, seed)
        return _mechanism(case, start, rng, opts, radius, seed)


def _stats(res) -> PathStats:
    return PathStats(tracked=len(res.code), success=res.count("success"),
                     at_infinity=res.count("at_infinity"), singular=res.count("singular"),
                     failed=res.count("failed"))


def _mechanism(case, start: str, rng, opts, radius: float, seed: int) -> SolveOutput:
    """Up to three charts (random turns of the limb bases); in each, the paths that failed or
    landed on another path's solution are re-run with careful settings. A chart is good when
    all 16 paths succeed at distinct points well inside it (|t_i| small)."""
    from .formulation import HalfAngle, random_turns
    from .homotopy import CoefficientHomotopy
    from .parameter import CAREFUL, GENERIC_SEED, generic_instance, normalised
    from .run import run_paths
    from .start_systems import random_gamma, structured

    tries: list[dict[str, Any]] = []
    best = None
    for _attempt in range(3):
        alpha = random_turns(rng)
        frame = HalfAngle.of(case.mechanism, alpha)
        m = normalised(frame.coefficients())
        gamma = random_gamma(rng)
        if start == "structured":
            m_g, x0 = generic_instance()
            hom = CoefficientHomotopy(m_g, m - m_g, gamma)
        else:
            hom, x0, gamma = structured(m, rng)
        res = run_paths(hom, x0, opts, endgame_radius=radius)
        suspect = _suspects(res)
        rerun = suspect.size
        if rerun:
            res.replace(suspect, run_paths(hom, x0[suspect], CAREFUL, endgame_radius=radius))
        fin = res.finite()
        big = float(np.abs(res.x[fin]).max()) if fin.size else 0.0
        good = res.count("success") == 16 and not _suspects(res).size and big < CHART_MAX
        tries.append({"turns_rad": alpha.tolist(), "gamma": [gamma.real, gamma.imag],
                      "rerun_careful": int(rerun), "success": res.count("success"),
                      "max_abs_t": big})
        score = (len(fin) - _suspects(res).size, good)
        if best is None or score > best[0]:
            best = (score, frame, res, alpha, gamma)
        if good:
            break
    _, frame, res, alpha, gamma = best
    fin = res.finite()
    w = frame.lift(res.x[fin])
    sols = [RawSolution(w[j], 1, {"path": int(k), "t": _pairs(res.x[k])}
                        | ({"singular": True} if res.code[k] == 1 else {}))
            for j, k in enumerate(fin)]
    info: dict[str, Any] = {
        "start": start, "seed": int(seed), "gamma": [gamma.real, gamma.imag],
        "turns_rad": alpha.tolist(), "charts_tried": tries,
        "formulation": "half-angle biquadratics (3 variables)", **res.summary()}
    if start == "structured":
        info["generic_instance_seed"] = GENERIC_SEED
    return SolveOutput(sols, _stats(res), seed=int(seed), info=info)


def _suspects(res, tol: float = 1e-7) -> np.ndarray:
    """Paths that did not succeed, or succeeded at the same point as another path (one of the
    two jumped): both are re-run."""
    ok = res.code == 0
    x = res.x
    bad = ~ok
    idx = np.flatnonzero(ok)
    if idx.size > 1:
        d = np.abs(x[idx][:, None] - x[idx][None]).max(-1)
        d /= 1.0 + np.abs(x[idx]).max(-1)[:, None]
        d += np.eye(idx.size)
        bad[idx[np.any(d < tol, axis=1)]] = True
    return np.flatnonzero(bad)


def _total_degree(system, rng, opts, radius: float, seed: int) -> SolveOutput:
    from .evaluator import MonomialSystem
    from .run import run_paths
    from .start_systems import total_degree

    target = MonomialSystem.from_polys(system.polys)
    hom, x0, gamma = total_degree(target, rng)

    def to_affine(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        with np.errstate(all="ignore"):
            return x[:, 1:] / x[:, :1], np.abs(x[:, 0]) / np.max(np.abs(x), axis=1)

    res = run_paths(hom, x0, opts, endgame_radius=radius, to_affine=to_affine)
    fin = res.finite()
    sols = [RawSolution(res.x[k], max(int(res.winding[k]), 1) if res.code[k] == 1 else 1,
                        {"path": int(k)} | ({"singular": True} if res.code[k] == 1 else {}))
            for k in fin]
    info = {"start": "total-degree", "seed": int(seed), "gamma": [gamma.real, gamma.imag],
            "total_degree": int(len(x0)), "coordinates": "projective, random affine chart",
            **res.summary()}
    return SolveOutput(sols, _stats(res), seed=int(seed), info=info)


def _pairs(x: np.ndarray) -> list[list[float]]:
    return [[float(v.real), float(v.imag)] for v in x]
