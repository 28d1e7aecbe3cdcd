"""Multi-homogeneous Bézout numbers (against PHCpack's published ones), the linear-product start
(its points solve it; as many as the Bézout number), and the compiled kernels of the general
homotopy against its numpy reference."""

from __future__ import annotations

import numpy as np
import pytest

from rrs3bench.model.bezout import best_partition, bezout_number, group_degrees
from rrs3bench.model.case import CASES_DIR, load_case
from rrs3bench.model.problem import build_system

DEMO = CASES_DIR / "phcpack-demo"
SMALL = ("mickey", "sendra", "rose", "conform1", "rediff3", "solotarev", "lorentz", "lumped",
         "fourbar", "proddeco", "chemequ", "quadgrid", "cyclic5", "katsura5", "geneig", "rbpl")


def _system(name):
    return build_system(load_case(DEMO / f"{name}.toml"))


def test_bezout_numbers_match_phcpack():
    """Ours is the minimum over all partitions: equal to PHCpack's published bz on these (its
    heuristic finds the best partition there), below it on redeco7 (64 published, 32 = D)."""
    for name in SMALL:
        s = _system(name)
        pub = load_case(DEMO / f"{name}.toml").published["counts"]["bz"]
        assert best_partition(s.polys, s.n)[0] == pub, name
    s = _system("redeco7")
    assert best_partition(s.polys, s.n)[0] == 32 == s.total_degree
    # the published partition of rbpl, {u v w}{a b c}, gives 160 (against D = 486)
    rb = _system("rbpl")
    part = [[rb.variables.index(v) for v in "uvw"], [rb.variables.index(v) for v in "abc"]]
    assert bezout_number(group_degrees(rb.polys, part), [3, 3]) == 160 and rb.total_degree == 486


def test_start_points_solve_the_start_system():
    from solvers.homotopy.multihomogeneous import multihomogeneous

    for name in ("rbpl", "geneig", "chemequ"):
        s = _system(name)
        bz, groups = best_partition(s.polys, s.n)
        hom, x0, _, layout = multihomogeneous(s.polys, groups, np.random.default_rng(5),
                                              compiled=False)
        assert x0.shape == (bz, s.n + len(groups))
        h, _ = hom.evaluate_h(x0, np.zeros(bz, complex))
        assert np.max(np.abs(h)) < 1e-10
        d = np.abs(x0[:, None, :] - x0[None, :, :]).max(axis=2) + np.eye(bz)
        assert d.min() > 1e-6                                 # all distinct


def test_compiled_kernels_match_numpy():
    pytest.importorskip("numba")
    from solvers.homotopy.corrector import newton
    from solvers.homotopy.multihomogeneous import multihomogeneous
    from solvers.homotopy.predictor import rk4, tangent

    s = _system("lumped")                   # complex coefficients, four groups
    rng = np.random.default_rng(11)
    _, groups = best_partition(s.polys, s.n)
    hom, x0, _, _ = multihomogeneous(s.polys, groups, rng)
    p = len(x0)
    x = x0 + 0.01 * (rng.normal(size=x0.shape) + 1j * rng.normal(size=x0.shape))
    t, dt, hs = np.full(p, 0.3 + 0.01j), np.ones(p, complex), np.full(p, 0.01)
    a = hom.rk4(x, t, dt, hs)
    b = rk4(hom, x, t, dt, hs, tangent(hom, x, t, dt))
    assert np.max(np.abs(a - b)) <= 1e-12 * np.max(np.abs(b))
    xc, first, last, ok = hom.newton(a, t + 0.01, 3, 1e-9)
    ref = newton(hom, a, t + 0.01, 3, 1e-9)
    assert np.max(np.abs(xc - ref.x)) <= 1e-10 and np.array_equal(ok, ref.converged)


def test_condition_numbers_of_broken_paths_do_not_stop_the_run():
    """A path whose Jacobian holds NaN (a breakdown) gets κ = inf; the others their κ₂."""
    from solvers.homotopy.run import _cond

    a = np.array([np.eye(2), [[1.0, 0.0], [0.0, np.nan]], [[2.0, 0.0], [0.0, 0.5]]])
    assert np.allclose(_cond(a), [1.0, np.inf, 4.0])
