"""A second look, in the case's own coordinates, at paths counted at infinity: a large regular
root (cohn3: |x| ~ 1e3-1e4, condition 1e7-1e8 in x) is ill-conditioned on the projective
chart (condition 1e13-1e15 there, the rows scaled by powers of |X0|/|X| ~ 1e-4 as the degrees
differ), so the endgame's loops need not close and the path is counted at infinity although it
ends on the root. Newton on the target itself decides: a point where it converges to rounding
level with a condition below 1/RCO_REGULAR is a regular root (the core certifies it later),
which no point at infinity can be."""

from __future__ import annotations

import numpy as np

from rrs3bench.tolerance import RCO_REGULAR

from .path_result import PathCode, PathResults

#: ends farther out than this are not looked at (beyond it a chart point is infinity's)
FAR = 1e8
#: Newton's last update, relative to 1 + |x|, for a settled root
SETTLED = 1e-11


def rescue_large_roots(system, res: PathResults, tol: float = 1e-8) -> int:
    """Paths of `res` counted at infinity whose end, by Newton on `system` (the polynomial
    system tracked to), is a regular root distinct from the roots already found: made
    successes in place, with the reason said. Returns how many."""
    idx = [k for k in np.flatnonzero(res.code == PathCode.AT_INFINITY)
           if np.all(np.isfinite(res.x[k])) and np.max(np.abs(res.x[k])) <= FAR]
    if not idx:
        return 0
    known = [res.x[k] for k in res.finite()]
    xs, conds = _newton(system, res.x[idx])
    done = 0
    for k, x, cond in zip(idx, xs, conds, strict=True):
        if not cond < 1.0 / RCO_REGULAR:
            continue
        scale = 1.0 + np.max(np.abs(x))
        if any(np.max(np.abs(x - y)) <= tol * scale for y in known):
            continue
        known.append(x)
        res.x[k] = x
        res.code[k] = PathCode.SUCCESS
        res.winding[k] = 1
        res.condition[k] = cond
        res.reason[k] = (f"{res.reason[k]}; but Newton in the case's coordinates converges there "
                         f"to a regular root (|x| = {np.max(np.abs(x)):.1e}, condition "
                         f"{cond:.1e})")
        done += 1
    return done


def _newton(system, x0: np.ndarray, iters: int = 6) -> tuple[np.ndarray, np.ndarray]:
    """Newton from each row of x0 (all at once): the ends, and the Jacobian's κ₂ at the ends
    that settled (inf where Newton did not)."""
    x = np.array(x0, dtype=complex)
    settled = np.zeros(len(x), bool)
    with np.errstate(all="ignore"):
        for _ in range(iters):
            go = np.flatnonzero(~settled & np.all(np.isfinite(x), axis=1))
            if not go.size:
                break
            j, f = system.jacobian(x[go]), system.residual(x[go])
            ok = np.all(np.isfinite(j), axis=(1, 2)) & np.all(np.isfinite(f), axis=1)
            ok[ok] = np.abs(np.linalg.det(j[ok])) > 0
            dx = np.full(x[go].shape, np.nan, complex)
            if ok.any():
                dx[ok] = np.linalg.solve(j[ok], -f[ok][..., None])[..., 0]
            x[go] = x[go] + dx
            small = np.max(np.abs(dx), axis=1) <= SETTLED * (1.0 + np.max(np.abs(x[go]), axis=1))
            settled[go[small]] = True
        cond = np.full(len(x), np.inf)
        done = np.flatnonzero(settled & np.all(np.isfinite(x), axis=1))
        if done.size:
            cond[done] = np.linalg.cond(system.jacobian(x[done]))
    return x, cond


def rescue_note(n: int) -> str:
    """The run message's part for n rescued roots ('' for none)."""
    return (f"; {n} large root(s) of paths counted at infinity found by Newton in the case's "
            f"coordinates" if n else "")
