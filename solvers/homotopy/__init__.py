"""`homotopy`: a complete homotopy continuation solver written here in numpy.

Mechanism cases (default start `structured`): the FKP as three biquadratic half-angle equations
(formulation.py), 16 paths by a coefficient-parameter homotopy from a generic complex instance
(parameter.py; that instance is solved once per process by the 16-path linear-product start).
`linear-product` tracks from that start directly; `total-degree` tracks the nine closure
equations (64 paths) in projective coordinates. Generic systems (start `default`): the start
of the fewest paths, the multi-homogeneous one (multihomogeneous.py: the best partition of the
variables, total degree when one group) or the polyhedral one (polyhedral_homotopy.py: mixed
volume of the supports with the origin added, toric homotopies from the mixed cells of a random
lifting, then a coefficient-parameter homotopy), polyhedral only when strictly fewer; the
mixed-cell search has a budget of LPs there, and when it is spent the multi-homogeneous start
is tracked. `auto` is the same choice with no budget; `multihomogeneous` and `polyhedral` force
one. A case that names its own start
system (`[start]`) is solved from it (start `user`, user_start.py: γ(1 − t)G + tF from the
given solutions of G) unless another start is asked for.
All paths advance together (tracker.py); endgame.py handles singular and infinite endpoints.
"""

from __future__ import annotations

import gc
from typing import Any

import numpy as np

from rrs3bench.solve.solver import (
    PATH_KEYS,
    Option,
    PathStats,
    RawSolution,
    SolveOutput,
    Solver,
)

START_CHOICES = ("default", "auto", "structured", "linear-product", "total-degree",
                 "multihomogeneous", "polyhedral", "user")



class HomotopySolver(Solver):
    name = "homotopy"
    summary = ("hand-written homotopy continuation (numpy): 16-path structured start for the "
               "FKP, total degree for any system; gamma trick, RK4, Newton, Cauchy endgame")
    options = {
        "start": Option("default", "start system: default (structured for mechanisms; "
                                   "otherwise the fewest paths: multihomogeneous, or "
                                   "polyhedral when its mixed volume is smaller, the "
                                   "mixed-cell search within a budget of LPs; user when "
                                   "the case names a start system), auto (as default, the "
                                   "cell search without a budget), "
                                   "polyhedral (any system: mixed volume of the supports "
                                   "with the origin added; toric homotopies, then a "
                                   "coefficient-parameter homotopy; compiled), "
                                   "structured, linear-product, total-degree (numpy, "
                                   "x^d − 1), multihomogeneous (any system: the partition "
                                   "of the variables with the fewest paths, or the option "
                                   "partition; compiled), user (the case's [start]: one "
                                   "path from each given solution of its start system G, "
                                   "gamma (1 - t) G + t F; compiled)",
                        START_CHOICES),
        "partition": Option("", "variable groups of the multi-homogeneous start, e.g. "
                                "'x y | z' (empty: the fewest paths by rrs3bench.model.bezout)"),
        "step_target": Option(0.0, "wanted relative predictor error per step (0: the start's "
                                   "default, 1e-3 structured, 1e-5 total degree)"),
        "corrector_tol": Option(1e-9, "relative size of the last Newton update"),
        "h_max": Option(0.0, "largest step in t (0: the start's default)"),
        "max_steps": Option(2000, "steps per path segment before giving up"),
        "endgame_radius": Option(0.05, "the endgame starts at t = 1 − radius"),
        "campaign": Option("continuation", "in a campaign (ignored by solve): continuation "
                                           "(each FKP from its predecessor in the chunk, "
                                           "sweep.py) or isolated (each FKP alone in an "
                                           "isolate worker)", ("continuation", "isolated")),
    }

    def version(self) -> str | None:
        return "0.1"

    @classmethod
    def batch_applies(cls, options: dict[str, Any], in_process: bool) -> bool:
        """A campaign chunk by neighbour continuation (sweep.py) unless the campaign asks for
        in_process or the options ask otherwise: campaign = isolated, another start, or
        tracker settings other than the defaults (those tune the single-case solver)."""
        if in_process or options.get("campaign", "continuation") != "continuation":
            return False
        if options.get("start", "default") not in ("default", "auto", "structured"):
            return False
        return all(options.get(k, o.default) == o.default for k, o in cls.options.items()
                   if k not in ("campaign", "start"))

    def warm_up_batch(self) -> None:
        from .sweep import warm_up

        warm_up()

    def solve_batch(self, problems, options: dict[str, Any], seed: int,
                    timeout: float) -> list:
        """The batch's FKPs in order, each from its predecessor (sweep.solve_batch)."""
        from .sweep import solve_batch

        return solve_batch(problems, seed, timeout)

    def sweep_report(self, mechanisms: list, steps: int, step: float,
                     seed: int) -> list[str] | None:
        """The parameter homotopy along neighbouring inputs (sweep_report.py), for 3-RRS."""
        from .sweep_report import sweep_report

        rrs = [m for m in mechanisms if m.kind == "3-RRS"]
        return sweep_report(rrs, steps, step, seed) if rrs else None

    def warm_up(self) -> None:
        """numba's kernels (loaded, or compiled once), the generic start instance and one
        solve of the default case (rrs3bench.solve.warm_instance: the judge's and the
        closure's first calls), then one of a small generic system (the mixed cells and the
        multi-homogeneous and polyhedral kernels, ~0.35 s that a first generic solve paid),
        once per process: the worker's start-up, not any one solve's."""
        from rrs3bench.model.case import case_from_data
        from rrs3bench.model.problem import build_system
        from rrs3bench.solve.warm_instance import warm_instance

        from .generic import generic_instance
        from .parameter import track_parameter

        m, x = generic_instance()                 # shipped solutions, checked by Newton
        track_parameter(m, m, x[:1], 1.0 + 0j)   # loads the tracking kernels (numba's cache)
        system, case = warm_instance()
        HomotopySolver.solve(self, system, case, {}, 1)     # this class's, not an override's
        case = case_from_data(WARM_GENERIC, "warm_up")
        for start in ("default", "polyhedral"):
            HomotopySolver.solve(self, build_system(case), case, {"start": start}, 1)

    @classmethod
    def _default_tracking(cls, options: dict[str, Any]) -> bool:
        """No tracker setting differs from its default (those tune the Python tracker)."""
        return all(options.get(k, cls.options[k].default) == cls.options[k].default
                   for k in ("step_target", "corrector_tol", "h_max", "max_steps",
                             "endgame_radius"))

    def solve(self, system, case, options, seed) -> SolveOutput:
        start = options.get("start", "default")
        own = getattr(case, "start", None)
        if start == "user" and own is None:
            raise ValueError("start user: the case names no start system ([start] in its "
                             "file, docs/cases.md)")
        if own is not None and start in ("default", "auto"):
            start = "user"
        if start in ("default", "auto") and case.is_mechanism:
            start = "structured"
        # the start is chosen once: scaling changes coefficients, not supports or degrees
        chosen = (_choose_start(system, options, seed, start)
                  if start in ("default", "auto") else None)
        scaling = None
        if not case.is_mechanism and start != "user":
            from .scaling import choose_scaling, scaled_system
            scaling = choose_scaling(system)
            if scaling is not None:
                out = self._solve(scaled_system(system, scaling), case, options, seed, start,
                                  chosen)
                for sol in out.solutions:
                    sol.w = scaling.unscale(sol.w)
                out.info["scaling"] = {"equation_log2": scaling.equation.tolist(),
                                       "variable_log2": scaling.variable.tolist()}
                # the scaling that brings the small roots into view makes the large ones look
                # infinite (pb601es: |x| ~ 20 is |y| ~ 1e6): the equations scaled alone as
                # well, for its roots large in y only (near 0 tiny coefficients pass non-roots)
                # -- unless every path of the scaled system ended on a finite root (none
                # at infinity or failed: no root is left to be large; cyclic-7 with scaled
                # variables: 924 of 924, and 27 s saved)
                ps = out.paths
                if ps is not None and not (ps.at_infinity or ps.failed):
                    out.message = (f"{out.message}; {scaling.describe()}; every path ended on "
                                   f"a finite root (the equations not scaled alone)")
                    return _say_failures(out)
                plain = self._solve(scaled_system(system, scaling.equations_only(system)),
                                    case, options, seed, start, chosen)
                plain.solutions = [sol for sol in plain.solutions
                                   if np.max(np.abs(scaling.scale(sol.w))) > LARGE_SCALED]
                added = _add_new_roots(out, plain)
                out.message = (f"{out.message}; {scaling.describe()}; the equations scaled "
                               f"alone too: {added} more root(s)")
                out.info["scaling"]["equations_alone"] = {"paths": plain.info.get("paths"),
                                                          "message": plain.message,
                                                          "roots_added": added}
                return _say_failures(out)
        return _say_failures(self._solve(system, case, options, seed, start, chosen))

    def _solve(self, system, case, options, seed, start, chosen=None) -> SolveOutput:
        """One homotopy run at `start`; `chosen`: _choose_start's answer for default/auto."""
        from .tracker import TrackOptions

        groups = None
        sub, why, choice = None, "", {}
        if chosen is not None:
            start, groups, sub, why, choice = chosen
        generic = ("total-degree", "multihomogeneous", "polyhedral", "user")
        if start not in generic and not case.is_mechanism:
            raise ValueError(f"start {start!r} needs a mechanism case")
        fast = start not in generic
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
        # The tracker makes no reference cycles; a collection of the worker's SymPy heap in
        # the middle of a 10 ms solve would cost a third of it.
        was = gc.isenabled()
        gc.disable()
        try:
            if start == "total-degree":
                return _total_degree(system, rng, opts, radius, seed)
            if start == "user":
                from .user_start import solve_user
                return solve_user(system, case, rng, opts, radius, seed)
            if start == "multihomogeneous":
                from .multihomogeneous import solve_multihomogeneous
                out = solve_multihomogeneous(system, rng, opts, radius, seed, groups, why)
                if choice:
                    out.info["start_choice"] = choice
                return out
            if start == "polyhedral":
                from .polyhedral_homotopy import solve_polyhedral
                if sub is None:
                    from .polyhedral_homotopy import subdivision
                    sub = subdivision(system, seed)
                out = solve_polyhedral(system, rng, opts, radius, seed, sub=sub, why=why)
                if choice:
                    out.info["start_choice"] = choice
                return out
            declined = None
            if start == "structured" and self._default_tracking(options):
                out, declined = _compiled_one(case, seed)
                if out is not None:
                    return out
            out = _mechanism(case, start, rng, opts, radius, seed)
            if declined:
                out.info["compiled_declined"] = declined
            return out
        finally:
            if was:
                gc.enable()


#: a generic system solved by warm_up at both generic starts: two circles, 2 solutions
WARM_GENERIC = {"name": "warm-generic", "system": {
    "variables": ["x", "y"], "equations": ["x^2 + y^2 - 4", "x^2 - 2*x + y^2 - 1"]}}

#: the default start's budget for the mixed-cell search, in LP solves (about 5 µs each): a
#: base, and per path of the best partition's start (a path costs ~1–10 ms to track)
CELL_BUDGET_BASE = 50_000
CELL_BUDGET_PER_PATH = 400


def _choose_start(system, options: dict[str, Any], seed: int, start: str
                  ) -> tuple[str, Any, Any, str, dict[str, Any]]:
    """Start default or auto of a generic system: the multi-homogeneous start (best partition;
    its one-group case is the total degree) or the polyhedral one, whichever tracks fewer
    paths (a tie keeps the multi-homogeneous start). auto searches the mixed cells to the end;
    default gives the search a budget (CELL_BUDGET_*) and keeps the multi-homogeneous start
    when it is spent (katsura10's cells take minutes). Returns (start, groups, subdivision,
    why: appended to the run's message, the choice for the run's info)."""
    from rrs3bench.model.mixedvolume import CellSearchBudget

    from .multihomogeneous import choose_partition
    from .polyhedral_homotopy import subdivision

    groups, bz = choose_partition(system, options.get("partition", ""))
    budget = None if start == "auto" else CELL_BUDGET_BASE + CELL_BUDGET_PER_PATH * bz
    choice: dict[str, Any] = {"multihomogeneous_paths": int(bz), "cell_budget_lps": budget}
    try:
        sub = subdivision(system, seed, budget)
    except CellSearchBudget as e:
        choice |= {"polyhedral_paths": None, "cell_lps": int(e.lps), "chosen_by": start}
        return "multihomogeneous", groups, None, (
            f"; chosen by {start}: the mixed-cell search stopped unfinished after {e.lps} "
            f"LPs, its budget for {bz} paths"), choice
    choice |= {"polyhedral_paths": int(sub.mixed_volume), "cell_lps": int(sub.lps),
               "chosen_by": start}
    if sub.mixed_volume < bz:
        return "polyhedral", groups, sub, f"; chosen by {start}: multi-homogeneous {bz}", choice
    return "multihomogeneous", groups, sub, (
        f"; chosen by {start}: polyhedral {sub.mixed_volume}"), choice


def _compiled_one(case, seed: int) -> tuple[SolveOutput | None, str | None]:
    """The FKP as a campaign's batch of one (sweep.py: the 16 paths from the generic instance,
    each tracked whole in compiled code), accepted when all 16 arrive distinct; else (None,
    why) and the caller tracks them in Python with the judge's refinements."""
    from rrs3bench.tolerance import REAL_TOL

    from .closure import Closure
    from .generic import GENERIC_SEED
    from .mechanism import COND_SPLIT, RES_OK
    from .sweep import Geometries, sweep

    rng_seed = [int(seed), 0]
    r = sweep(Geometries.of([case.data]), rng_seed)[0]
    if r.error is not None:
        return None, f"the compiled sweep raised: {r.error}"
    if r.how != "scratch" or r.gamma is None:
        return None, f"the compiled sweep needed its complete tracker ({r.message})"
    if r.w is None or len(r.w) != 16 or r.paths.get("success") != 16:
        return None, (f"the compiled sweep found {0 if r.w is None else len(r.w)} of 16 "
                      f"({r.message or 'no message'})")
    # the judge's acceptance of a double-Newton root (mechanism.judge), on the nine closure
    # equations; a root it would refine at 140 bits (ill-conditioned, near a fold) sends the
    # whole FKP to the Python tracker
    cl = Closure.of(case.mechanism)
    x, step = cl.newton(r.w / cl.scale, 4)
    resid, cond = cl.residual(x), cl.condition(x)
    good = (resid <= RES_OK) & (cond <= COND_SPLIT) & (step <= 1e-10)
    if not good.all():
        return None, (f"{int(np.sum(~good))} of its 16 endpoints need more than double "
                      f"Newton (normalised residual up to {np.max(resid):.1e}, condition up to "
                      f"{np.max(cond):.1e})")
    gap = np.max(np.abs(x[:, None, :] - x[None, :, :]), axis=2)
    np.fill_diagonal(gap, np.inf)
    if gap.min() <= 1e-6 * (1 + np.max(np.abs(x))):
        return None, "two of its endpoints meet after Newton"
    w = x * cl.scale
    p = r.paths
    stats = PathStats(tracked=p["tracked"], success=p["success"],
                      at_infinity=p["at_infinity"], singular=p["singular"], failed=p["failed"])
    real = int(np.sum(np.max(np.abs(w.imag), axis=1) <= REAL_TOL * cl.scale))
    info: dict[str, Any] = {
        "start": "structured", "seed": int(seed), "path": "compiled (sweep.py, a batch of one)",
        "gamma": [r.gamma.real, r.gamma.imag],
        "rng": f"numpy default_rng({rng_seed})", "roots": 16, "real_roots": real,
        "generic_instance_seed": GENERIC_SEED, "steps": r.steps,
        "formulation": "half-angle biquadratics (3 variables), from the generic instance",
        "fields": "code, res, cond (the compiled sweep keeps no per-path step counts)",
        "paths": [{"code": "success", "res": float(f"{resid[j]:.2e}"),
                   "cond": float(f"{cond[j]:.2e}")} for j in range(16)]}
    # a clean run has no message (as the Python tracker's); the sweep's note when it had to
    # re-solve or retry says why
    note = None if (r.message or "").startswith("solved from scratch") else r.message
    return SolveOutput([RawSolution(wj, 1, {"path": j, "refined": "double Newton"})
                        for j, wj in enumerate(w)], stats,
                       seed=int(seed), info=info, message=note), None


#: |y| of a root of a scaled system above which its tracking may take it for one at infinity:
#: such roots come from the equations scaled alone (HomotopySolver.solve)
LARGE_SCALED = 1e3


def _add_new_roots(out: SolveOutput, other: SolveOutput, tol: float = 1e-6) -> int:
    """Add to `out` the roots of `other` that differ from each of out's in some coordinate by
    more than tol relative to that coordinate (roots of an ill-scaled system may differ only
    in coordinates near 1e-6), and other's path counts to out's; how many roots were added."""
    mine = [np.asarray(sol.w) for sol in out.solutions]
    added = 0

    def same(w: np.ndarray, v: np.ndarray) -> bool:
        floor = 1e-14 * (1.0 + np.max(np.abs(v)))
        return bool(np.all(np.abs(w - v) <= tol * np.maximum(np.abs(w), np.abs(v)) + floor))

    for sol in other.solutions:
        w = np.asarray(sol.w)
        if not any(same(w, v) for v in mine):
            out.solutions.append(sol)
            mine.append(w)
            added += 1
    if out.paths is not None and other.paths is not None:
        for key in PATH_KEYS:
            a, b = getattr(out.paths, key), getattr(other.paths, key)
            setattr(out.paths, key, None if a is None or b is None else a + b)
    return added


def _say_failures(out: SolveOutput) -> SolveOutput:
    """The run's message names its failed paths and why (path_result.failure_note), when the
    run's own count says paths failed: a mechanism's path that failed in one chart and whose
    root another chart found is not a failure of the run."""
    from .path_result import failure_note

    if out.paths is None or not out.paths.failed:
        return out
    note = failure_note(out.info or {})
    if note and note not in (out.message or ""):
        out.message = f"{out.message}; {note}" if out.message else note
    return out


def _mechanism(case, start: str, rng, opts, radius: float, seed: int) -> SolveOutput:
    from .generic import GENERIC_SEED
    from .mechanism import PATHS, solve_mechanism

    sol = solve_mechanism(case.mechanism, rng, start, opts, radius)
    w = sol.w()
    sols = [RawSolution(w[j], r.mult, {"chart": r.source[0], "path": r.source[1],
                                       "refined": r.how})
            for j, r in enumerate(sol.pool.roots)]
    from rrs3bench.tolerance import REAL_TOL

    n_inf = sol.at_infinity
    found = len(sol.pool.roots)
    real = int(sum(np.max(np.abs(r.x.imag)) <= REAL_TOL for r in sol.pool.roots))
    stats = PathStats(tracked=PATHS, success=found, at_infinity=n_inf, singular=0,
                      failed=max(PATHS - n_inf - sol.pool.count(), 0))
    info: dict[str, Any] = {
        "start": start, "seed": int(seed), "gamma": [sol.gamma.real, sol.gamma.imag],
        "turns_rad": sol.alpha.tolist(), "charts_tried": sol.tries, "roots": found,
        "real_roots": real,
        "formulation": "half-angle biquadratics (3 variables); endpoints judged and refined "
                       "on the nine closure equations",
        **sol.res.summary()}
    if start == "structured":
        info["generic_instance_seed"] = GENERIC_SEED
    return SolveOutput(sols, stats, seed=int(seed), info=info, message=sol.message())


def _total_degree(system, rng, opts, radius: float, seed: int) -> SolveOutput:
    from .evaluator import MonomialSystem
    from .large_roots import rescue_large_roots, rescue_note
    from .path_result import path_stats, raw_solutions
    from .run import run_paths
    from .start_systems import total_degree

    target = MonomialSystem.from_polys(system.polys)
    hom, x0, gamma = total_degree(target, rng)

    def to_affine(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        with np.errstate(all="ignore"):
            return x[:, 1:] / x[:, :1], np.abs(x[:, 0]) / np.max(np.abs(x), axis=1)

    res = run_paths(hom, x0, opts, endgame_radius=radius, to_affine=to_affine)
    rescued = rescue_large_roots(system, res)
    sols = raw_solutions(res)
    info = {"start": "total-degree", "seed": int(seed), "gamma": [gamma.real, gamma.imag],
            "total_degree": int(len(x0)), "coordinates": "projective, random affine chart",
            "large_roots_rescued": rescued, **res.summary()}
    return SolveOutput(sols, path_stats(res), seed=int(seed), info=info,
                       message=f"start total-degree: {len(x0)} paths"
                       + rescue_note(rescued))

