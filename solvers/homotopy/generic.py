"""The generic complex instance of the 3-RRS half-angle formulation (three biquadratics with
random complex coefficients, GENERIC_SEED) and its 16 solutions, which the structured start and
every parameter homotopy track from; the tracking presets FAST and CAREFUL.

Its solutions are shipped in generic_start.py and checked by Newton here;
`python -m solvers.homotopy.generic` solves the instance again and rewrites that file.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

import numpy as np

from rrs3bench.mechanisms.base import GENERIC_SOLUTIONS

from .path_result import PathCode
from .run import run_paths
from .start_systems import structured
from .tracker import TrackOptions

#: Seed of the generic complex instance (fixed: same instance in every process).
GENERIC_SEED = 20261212
#: |t_i| beyond this: change the turned bases so that the solution is well inside the chart.
RECHART = 30.0
FAST = TrackOptions(step_target=1e-3, step_max_error=1e-2, h_max=1.0, h_init=0.1,
                    max_norm=1e8)
CAREFUL = TrackOptions(step_target=1e-6, step_max_error=1e-4, h_max=0.1, h_init=0.01,
                       max_norm=1e8)


@lru_cache(maxsize=1)
def generic_instance() -> tuple[np.ndarray, np.ndarray]:
    """(coefficients (3, 3, 3) complex, its 16 solutions (16, 3)): a random complex instance
    (GENERIC_SEED). Its solutions are shipped (generic_start.py) and checked here by Newton on
    the instance; on a mismatch they are computed again (solve_generic, ~0.3 s)."""
    m = _generic_coefficients(np.random.default_rng(GENERIC_SEED))
    x = _shipped(m)
    return (m, x) if x is not None else solve_generic()


def _generic_coefficients(rng: np.random.Generator) -> np.ndarray:
    return rng.normal(size=(3, 3, 3)) + 1j * rng.normal(size=(3, 3, 3))


def solve_generic() -> tuple[np.ndarray, np.ndarray]:
    """The generic instance solved by the 16-path linear-product homotopy with careful
    settings, checked distinct."""
    rng = np.random.default_rng(GENERIC_SEED)
    m = _generic_coefficients(rng)
    hom, x0, _ = structured(m, rng)
    res = run_paths(hom, x0, CAREFUL)
    x = res.x[res.code == PathCode.SUCCESS]
    d = np.abs(x[:, None] - x[None]).max(-1) + np.eye(len(x))
    if len(x) != GENERIC_SOLUTIONS or d.min() < 1e-6:
        raise RuntimeError("the generic instance did not give 16 distinct solutions")
    return m, x


def _shipped(m: np.ndarray) -> np.ndarray | None:
    """The shipped solutions after two Newton steps on m, or None unless they are 16 distinct
    roots of m to rounding level (another numpy stream, an edited file)."""
    from .evaluator import biquadratic
    from .generic_start import SEED, SOLUTIONS

    if SEED != GENERIC_SEED or len(SOLUTIONS) != GENERIC_SOLUTIONS:
        return None
    x = np.array([[complex(*c) for c in row] for row in SOLUTIONS])
    with np.errstate(all="ignore"):
        for _ in range(2):
            f, jac = biquadratic(x, m)
            try:
                x = x - np.linalg.solve(jac, f[..., None])[..., 0]
            except np.linalg.LinAlgError:
                return None
        f, _ = biquadratic(x, m, jacobian=False)
    size = 1.0 + np.abs(x).max(axis=1)
    if not np.all(np.abs(f).max(axis=1) <= 1e-12 * size ** 4) or not distinct(x, 1e-6):
        return None
    return x


def distinct(x: np.ndarray, tol: float = 1e-7) -> bool:
    """No two rows within tol (relative, max-norm)."""
    if len(x) < 2:
        return True
    d = np.abs(x[:, None] - x[None]).max(-1) / (1 + np.abs(x).max())
    return bool((d + np.eye(len(x))).min() > tol)


def write_shipped() -> None:
    """Solve the generic instance and rewrite generic_start.py with its 16 solutions."""
    _, x = solve_generic()
    rows = "".join("    (" + ",\n     ".join(f"({float(v.real)!r}, {float(v.imag)!r})"
                                           for v in r) + "),\n" for r in x)
    path = Path(__file__).with_name("generic_start.py")
    head = path.read_text().split("SEED = ", 1)[0]
    path.write_text(f"{head}SEED = {GENERIC_SEED}\n\n#: ((re, im) of t1, (re, im) of t2, (re, "
                    f"im) of t3) for each of the 16 solutions\nSOLUTIONS: tuple = (\n{rows})\n")


if __name__ == "__main__":
    write_shipped()
