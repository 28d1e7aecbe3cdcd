"""regular_missed, the corpus bench's measure, on runs whose answer is known by construction:
the roots of x^2 = 1, y = 2 (two regular solutions) and a singular point."""

from __future__ import annotations

import numpy as np

from rrs3bench.check.regular_missed import regular_missed
from rrs3bench.store.result import Run, Solution


def _run(points: list[tuple[complex, complex]], conds: list[float | None]) -> Run:
    return Run("s", "s", "ok", solutions=[
        Solution(np.array(p, dtype=complex), True, 0.0, c) for p, c in zip(points, conds,
                                                                           strict=True)])


def test_regular_missed_counts_only_regular_reference_points():
    ref = _run([(1, 2), (-1, 2), (0, 0)], [3.0, 3.0, 1e12])    # the last one singular
    assert len(regular_missed(_run([(1, 2), (-1, 2)], [3.0, 3.0]), ref)) == 0
    miss = regular_missed(_run([(1 + 1e-9, 2)], [3.0]), ref)    # within 1e-6: found
    assert len(miss) == 1 and np.allclose(miss[0], [-1, 2])
    assert len(regular_missed(_run([(1 + 1e-3, 2)], [3.0]), ref)) == 2
    assert len(regular_missed(_run([], []), ref)) == 2
    # no condition reported: not counted as regular
    assert regular_missed(_run([], []), _run([(1, 2)], [None])) == []
