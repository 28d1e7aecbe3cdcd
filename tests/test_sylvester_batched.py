"""sylvester's batched float path (solvers/sylvester/batched.py), the one campaigns run, against
the exact path (rational elimination, certified roots: an independent computation).

On the default grid's symmetric lines (q1 = q2, q1 = q3, q2 = q3) two distinct solutions
share an angle in every elimination order, and the float path can pick no single (t_b, t_c)
per root of P: the batch's rescue must give all 16 solutions, equal to the exact path's. On the
stress cases (folds, no real solution, tiny links, points at infinity ...), every answer the
batch vouches for, rescued or not, must be the exact path's."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest

from rrs3bench.model.case import case_from_data, load_case
from solvers.sylvester.batched import solve_fast_batch
from solvers.sylvester.exact import solve_exact

STRESS = Path(__file__).resolve().parents[1] / "cases" / "stress"


def _exact_w(case, var: int, seed: int) -> np.ndarray:
    out = solve_exact(None, case, var, "flint", seed)
    return np.array([np.asarray(r.w, dtype=complex).reshape(9) for r in out.solutions])


def _same_sets(w: np.ndarray, ref: np.ndarray, scale: float, tol: float = 1e-8) -> bool:
    if w.shape != ref.shape:
        return False
    d = np.max(np.abs(w[:, None, :] - ref[None, :, :]), axis=2) / scale
    return bool(np.all(np.min(d, axis=1) < tol) and np.all(np.min(d, axis=0) < tol))


def _n_real(w: np.ndarray, scale: float) -> int:
    return int(np.sum(np.max(np.abs(w.imag), axis=1) <= 1e-8 * scale))


def _default_at(q_deg: list[float]):
    data = copy.deepcopy(load_case("default").data)
    data["name"] = "symmetric"
    data["inputs"] = {"q_deg": q_deg}
    return case_from_data(data, file="test")


@pytest.mark.parametrize("q_deg", [[0.909, 50, 50], [0.909, 0.909, 50], [50, 11.818, 50],
                                   [36.364, 36.364, 50], [89.091, 89.091, 50]])
def test_symmetric_inputs_are_rescued_with_the_exact_paths_solutions(q_deg):
    case = _default_at(q_deg)
    ref = _exact_w(case, 0, 1)
    assert len(ref) == 16
    for var in range(3):
        w, note = solve_fast_batch([case.mechanism], var, 1)[0]
        assert w is not None, note
        assert note is not None and "rescued" in note     # the plain float path declines here
        assert _same_sets(w, ref, case.scale)
        assert _n_real(w, case.scale) == _n_real(ref, case.scale)


def test_a_chunk_mixing_symmetric_and_generic_points_keeps_each_answer():
    """The rescue changes nothing for an FKP the float path vouched for by itself."""
    cases = [_default_at(q) for q in ([60, 75, 50], [0.909, 50, 50], [20, 30, 50])]
    both = solve_fast_batch([c.mechanism for c in cases], 0, 1)
    for c, (w, note) in zip(cases, both, strict=True):
        alone, note_alone = solve_fast_batch([c.mechanism], 0, 1)[0]
        np.testing.assert_array_equal(w, alone)
        assert note == note_alone
        assert _same_sets(w, _exact_w(c, 0, 1), c.scale)


@pytest.mark.parametrize("name", sorted(p.stem for p in STRESS.glob("*.toml")))
def test_what_the_batch_vouches_for_on_stress_cases_is_the_exact_answer(name):
    """Every elimination order, three seeds (other shifts): next to a fold the float path
    must decline (the near pair's real count is not decided in double precision) and the
    rescue must not take over; elsewhere its answer is the exact one."""
    case = load_case(str(STRESS / f"{name}.toml"))
    if not case.is_mechanism:
        pytest.skip("not a mechanism case")
    for var in range(3):
        for seed in (1, 2, 3):
            w, why = solve_fast_batch([case.mechanism], var, seed)[0]
            if w is None:
                continue    # declined: the campaign falls back to the exact path itself
            ref = _exact_w(case, var, seed)
            assert _same_sets(w, ref, case.scale, 1e-7), (var, seed, why)
            assert _n_real(w, case.scale) == _n_real(ref, case.scale)
