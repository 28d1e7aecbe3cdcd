"""The campaign's per-solution measures (rrs3bench.model.batched.measure, κ₂ from numba's
kernel measure_kernel.py) against numpy's batched SVD (batched.measure_numpy): on the
solutions of grid points of the default case (sylvester's float path and the homotopy sweep),
on near-fold and badly scaled stress cases (κ up to 1e11: the kernel's J⁻¹ route and the rows
it leaves to the SVD), and on rows that are not finite or whose Jacobian is singular."""

from __future__ import annotations

import numpy as np
import pytest

from rrs3bench.campaign.bench import campaign_text
from rrs3bench.campaign.points import chunk_points
from rrs3bench.campaign.spec import load_campaign
from rrs3bench.model.batched import Geometry, measure, measure_numpy, point_arrays
from rrs3bench.model.case import load_case
from rrs3bench.model.measure_kernel import KAPPA_INVERSE, KAPPA_MAX, measure_rows

STRESS = ["fold-p3e11", "fold-m3e11", "default-fold-q2m1e11", "nearpar3", "far1e4", "s1e8"]


def _solved(datas: list[dict]) -> tuple[Geometry, np.ndarray]:
    """All solutions of the points with their geometry rows: sylvester's float path, and its
    exact path where the float path declines (next to a fold)."""
    from rrs3bench.model.case import Case
    from solvers.sylvester.batched import solve_fast_batch
    from solvers.sylvester.exact import solve_exact

    arr = point_arrays(datas)
    out = []
    for d, (w, _) in zip(datas, solve_fast_batch(arr, 0, 1), strict=True):
        if w is None:
            sols = solve_exact(None, Case.from_canonical(d, "point"), 0, "flint", 1).solutions
            w = np.array([np.asarray(r.w, dtype=complex).reshape(9) for r in sols])
        out.append(w)
    slot = np.concatenate([np.full(len(w), k) for k, w in enumerate(out)])
    return arr.geometry().take(slot), np.concatenate(out)


@pytest.fixture(scope="module")
def grid(tmp_path_factory):
    path = tmp_path_factory.mktemp("grid") / "c.toml"
    path.write_text(campaign_text("sf=sylvester", ["sf.method=float"], 64, 64))
    return [p.data for p in chunk_points(load_campaign(path), 0)]


def _agree(g: Geometry, w: np.ndarray, rtol: float = 1e-9) -> np.ndarray:
    """measure equals measure_numpy: residual and real flag bit for bit, κ to rtol (NaN where
    it is NaN); returns numpy's κ."""
    res, cond, real = measure(g, w)
    res0, cond0, real0 = measure_numpy(g, w)
    assert np.array_equal(res, res0, equal_nan=True)
    assert np.array_equal(real, real0)
    assert np.array_equal(np.isnan(cond), np.isnan(cond0))
    ok = ~np.isnan(cond0)
    assert np.all(np.abs(cond[ok] / cond0[ok] - 1) <= rtol)
    return cond0


def _kernel(g: Geometry, w: np.ndarray, cond0: np.ndarray) -> np.ndarray:
    """The kernel's own κ (before closure.measure redoes rows) agrees with numpy's SVD to 1e-9
    on every row it keeps, and it hands over just the rows of κ above KAPPA_INVERSE (J
    finite); returns its redo flags."""
    n = len(w)
    cond, real, redo = np.full(n, np.nan), np.zeros(n, bool), np.zeros(n, bool)
    x = np.ascontiguousarray(g.to_local(w), dtype=complex)      # the kernel works locally
    measure_rows(g.u, g.b, g.local_scale, x, cond, real, redo)
    big = ~(cond0 <= KAPPA_INVERSE)
    assert np.all(redo[cond0 > 1.01 * KAPPA_INVERSE])
    assert not np.any(redo[cond0 < 0.99 * KAPPA_INVERSE])
    keep = ~redo & ~np.isnan(cond0)
    assert np.all(np.abs(cond[keep] / cond0[keep] - 1) <= 1e-9)
    assert np.isnan(cond[~redo & big]).all()
    return redo


def test_grid_points_agree_with_numpy_svd(grid):
    g, w = _solved(grid)
    exact_real = np.all(w.imag == 0, axis=1)
    assert exact_real.any() and (~exact_real).any()        # both of the kernel's paths
    cond0 = _agree(g, w)
    assert not _kernel(g, w, cond0).any()
    assert np.mean(cond0 > KAPPA_MAX) > 0.01    # near singular rows (q near 0° or 90°): J⁻¹
    # a real-flagged row that is not exactly real takes the complex path: same κ
    wt = w[exact_real] + 1e-12j * g.scale[exact_real, None]
    assert measure(g.take(exact_real), wt)[2].all()
    _agree(g.take(exact_real), wt)


def test_homotopy_sweep_rows_agree(grid):
    from solvers.homotopy.sweep import Geometries, sweep

    datas = grid[:3]
    out = sweep(Geometries.of(datas), [1, 0])
    ks = [k for k, r in enumerate(out) if r.error is None and r.w is not None and len(r.w)]
    assert ks
    w = np.concatenate([out[k].w for k in ks])
    g = point_arrays(datas).geometry().take(np.concatenate([np.full(len(out[k].w), k)
                                                            for k in ks]))
    keep = np.all(np.isfinite(w), axis=1)
    g, w = g.take(keep), w[keep]
    assert not np.all(w.imag == 0, axis=1).any()     # all on the kernel's complex path
    _kernel(g, w, _agree(g, w))


@pytest.mark.parametrize("name", STRESS)
def test_near_singular_cases(name):
    """Near folds (two solutions ~5e-7·scale apart), near-parallel axes, far and tiny scales:
    κ from 1e3 to 1e11: J⁻¹'s norm up to KAPPA_INVERSE, numpy's SVD beyond."""
    case = load_case(f"cases/stress/{name}.toml")
    g, w = _solved([case.data])
    cond0 = _agree(g, w)
    _kernel(g, w, cond0)
    if name not in ("far1e4", "s1e8"):      # in the local frame a scale alone is harmless
        assert np.nanmax(cond0) > 1e5


def test_non_finite_and_singular_rows(grid):
    g, w = _solved(grid)
    g, w = g.take(np.arange(4)), w[:4].copy()
    bad = np.array([w[0], w[0], w[0], w[1], w[2], w[3]])
    bad[0, 2] = np.nan
    bad[1, 4] = complex(0.0, np.inf)
    bad[2, 1] = 1e308                 # finite, but 2 (c - b) overflows in J
    bad[3] *= 1e100                   # finite J, κ far above KAPPA_INVERSE
    gb = g.take([0, 0, 0, 1, 2, 3])
    gb.u = gb.u.copy()
    gb.u[5, 1] = 0.0                  # a zero row of J (u_2 = 0): J singular
    with np.errstate(all="ignore"):          # numpy's residual overflows, as before
        res, cond, real = measure(gb, bad)
        _kernel(gb, bad, _agree(gb, bad))
    assert np.isnan(cond[:3]).all() and np.isfinite(cond[[3, 4]]).all()
    assert not cond[5] < 1e15                 # NaN or rounding-level (both numpy's SVD)
    assert not real[1] and np.isnan(res[0])
