"""`newton-homotopy`: the source paper's method (Gallardo-Alvarado 2019), faithfully.

H(x, t) = t f(x) + (1 − t) g(x) on the paper's six reduced quadratics (the three linear closure
equations eliminated), g(x) = x − x0 (default) or f(x) − f(x0); t goes from 0 to 1 in fixed
increments with a fixed number of Newton–Raphson iterations per increment, in real arithmetic
(complex optional), from many seeded start guesses x0 drawn in a box sized from the geometry.
Each start reaches at most one solution; nothing else is done to find the missing ones, so it
is expected to miss solutions (a finding, not a bug). Vectorised over start guesses.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rrs3bench.solve.solver import Option, PathStats, RawSolution, SolveOutput, Solver

#: Codes in info.reached for start guesses that reached no solution.
FAIL_CODES = {-1: "not converged", -2: "diverged", -3: "singular Jacobian"}


class NewtonHomotopySolver(Solver):
    name = "newton-homotopy"
    summary = ("the source paper's Newton-homotopy: H = t f + (1 − t) g, fixed increments, "
               "Newton–Raphson, many seeded start guesses (incomplete by design)")
    options = {
        "starts": Option(300, "number of seeded start guesses"),
        "steps": Option(100, "number of fixed increments of t from 0 to 1"),
        "newton_iterations": Option(3, "Newton–Raphson iterations per increment"),
        "final_iterations": Option(10, "extra Newton–Raphson iterations at t = 1"),
        "g": Option("x-x0", "auxiliary system: x-x0 or f-f0 (g = f(x) − f(x0))",
                    ("x-x0", "f-f0")),
        "complex": Option(False, "complex arithmetic (complex start guesses)"),
        "box": Option(0.0, "half-width of the start box (0: from the geometry; 2 for generic)"),
        "tol": Option(1e-10, "residual (relative to scale²) that counts as a solution"),
    }

    def version(self) -> str | None:
        return "0.1"

    def solve(self, system, case, options, seed) -> SolveOutput:
        from rrs3bench.model.problem import reduced_system

        sysr = reduced_system(case) if case.is_mechanism else system
        rng = np.random.default_rng(int(seed))
        n_starts = int(options["starts"])
        cplx = bool(options["complex"])
        centre, half = _box(case, sysr, float(options["box"]))
        x0 = centre + half * rng.uniform(-1, 1, (n_starts, sysr.n))
        if cplx:
            x0 = x0 + 1j * half * rng.uniform(-1, 1, (n_starts, sysr.n))
        x, status = newton_homotopy(sysr, x0, int(options["steps"]),
                                    int(options["newton_iterations"]),
                                    int(options["final_iterations"]), options["g"],
                                    float(options["tol"]) * case.scale ** 2)
        ok = status == "converged"
        xs = x[ok]
        w = sysr.lift(xs) if sysr.lift is not None else xs
        # which distinct solution each start reached (index into the returned list), -1 otherwise
        reps: list[np.ndarray] = []
        reached = np.full(n_starts, -1)
        tol = 1e-6 * case.scale
        for k, wk in zip(np.flatnonzero(ok), w, strict=True):
            hit = next((j for j, r in enumerate(reps) if np.max(np.abs(r - wk)) < tol), None)
            if hit is None:
                reps.append(wk)
                hit = len(reps) - 1
            reached[k] = hit
        for code, why in FAIL_CODES.items():
            reached[status == why] = code
        fails = {s: int(np.sum(status == s)) for s in np.unique(status) if s != "converged"}
        counts = np.bincount(reached[reached >= 0], minlength=len(reps))
        info: dict[str, Any] = {
            "seed": int(seed), "starts": n_starts, "box_centre": np.broadcast_to(
                centre, (sysr.n,)).tolist(), "box_half_width": np.broadcast_to(
                half, (sysr.n,)).tolist(), "variables": list(sysr.variables),
            "reached": reached.tolist(),
            "reached_legend": "per start guess: index of the solution reached; "
                              + ", ".join(f"{k} {v}" for k, v in FAIL_CODES.items()),
            "starts_per_solution": counts.tolist(), "failures": fails}
        sols = [RawSolution(np.asarray(r, dtype=complex), 1, {"starts": int(c)})
                for r, c in zip(reps, counts, strict=True)]
        paths = PathStats(tracked=n_starts, success=int(ok.sum()), at_infinity=None,
                          singular=fails.get("singular Jacobian", 0),
                          failed=int(n_starts - ok.sum()))
        return SolveOutput(sols, paths, seed=int(seed), info=info)


def _box(case, sysr, half_width: float) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half-widths of the start box, per variable."""
    if not case.is_mechanism:
        return np.zeros(sysr.n), np.full(sysr.n, half_width or 2.0)
    mech = case.mechanism
    names = list(sysr.variables)
    reach = mech.kind_object.reach(mech)
    centre, half = np.zeros(len(names)), np.zeros(len(names))
    for j, name in enumerate(names):
        k = int(name[1:]) - 1          # w1..w9: point k // 3, coordinate k % 3
        i, c = divmod(k, 3)
        centre[j] = mech.base_points[i, c]
        half[j] = half_width or reach[i]
    return centre, half


def newton_homotopy(sysr, x0: np.ndarray, steps: int, iters: int, final: int, g: str,
                    tol: float) -> tuple[np.ndarray, np.ndarray]:
    """All start guesses at once; status per start: converged, diverged, singular Jacobian,
    not converged."""
    x = x0.copy()
    f0 = sysr.residual(x0) if g == "f-f0" else None
    eye = np.eye(x0.shape[1])
    alive = np.ones(len(x), bool)
    status = np.full(len(x), "not converged", dtype=object)

    def newton_step(t: float) -> None:
        nonlocal x
        idx = np.flatnonzero(alive)
        if not idx.size:
            return
        xa = x[idx]
        f, j = sysr.residual(xa), sysr.jacobian(xa)
        if g == "x-x0":
            h = t * f + (1 - t) * (xa - x0[idx])
            hx = t * j + (1 - t) * eye
        else:
            h = f - (1 - t) * f0[idx]
            hx = j
        det_ok = np.abs(np.linalg.det(hx)) > 1e-300
        dx = np.zeros_like(xa)
        if det_ok.any():
            dx[det_ok] = np.linalg.solve(hx[det_ok], h[det_ok][..., None])[..., 0]
        x[idx] = xa - dx
        bad = ~det_ok
        status[idx[bad]] = "singular Jacobian"
        alive[idx[bad]] = False
        div = ~np.all(np.isfinite(x[idx]), axis=1) | (np.max(np.abs(x[idx]), axis=1) > 1e8)
        status[idx[div & det_ok]] = "diverged"
        alive[idx[div]] = False

    with np.errstate(all="ignore"):
        for k in range(1, steps + 1):
            for _ in range(iters):
                newton_step(k / steps)
        for _ in range(final):
            newton_step(1.0)
        idx = np.flatnonzero(alive)
        res = np.max(np.abs(sysr.residual(x[idx])), axis=1) if idx.size else np.zeros(0)
        status[idx[res < tol]] = "converged"
    return x, status
