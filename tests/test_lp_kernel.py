"""The compiled feasibility test of the mixed-cell search (rrs3bench/model/lp_kernel.py) against
an independent answer: scipy's HiGHS on the same systems of inequalities."""

import numpy as np
from scipy.optimize import linprog

from rrs3bench.model.lp_kernel import FEASIBLE, INFEASIBLE, UNSURE, phase1


def _highs(g, h) -> bool:
    res = linprog(np.zeros(g.shape[1]), A_ub=g, b_ub=h,
                  bounds=(None, None), method="highs")
    return res.status == 0


def test_phase1_agrees_with_highs_on_random_systems():
    rng = np.random.default_rng(7)
    seen = {FEASIBLE: 0, INFEASIBLE: 0}
    for _ in range(400):
        d = int(rng.integers(2, 9))
        m = int(rng.integers(d, 6 * d))
        g = rng.normal(size=(m, d))
        # half the systems around a known point (feasible), half with a random right side
        h = g @ rng.normal(size=d) + rng.uniform(0, 1, m) if rng.random() < 0.5 \
            else rng.normal(size=m) - 0.5
        r = phase1(g, h, 1e-10, 1e-6)
        if r == UNSURE:
            continue
        assert (r == FEASIBLE) == _highs(g, h)
        seen[r] += 1
    assert seen[FEASIBLE] > 100 and seen[INFEASIBLE] > 50


def test_trivial_rows():
    assert phase1(np.zeros((1, 2)), np.array([-1.0]), 1e-10, 1e-6) == INFEASIBLE
    assert phase1(np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([1.0, -2.0]), 1e-10,
                  1e-6) == INFEASIBLE          # x <= 1 and x >= 2
    assert phase1(np.array([[1.0, 0.0], [-1.0, 0.0]]), np.array([2.0, -1.0]), 1e-10,
                  1e-6) == FEASIBLE            # 1 <= x <= 2
