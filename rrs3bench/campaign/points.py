"""Expand a campaign into points: every sampled point combined with every grid point.

Point index p = sample_index · n_grid + grid_index, the grid index row-major with the first key
slowest. Points are built per chunk (a range of indices), so memory does not grow with the
campaign. A point whose case fails validation is kept with status `invalid` and the reason.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..case import case_from_data
from ..errors import InputError
from .fields import apply, current, explicit_values
from .spec import Campaign


@dataclass
class Point:
    index: int
    values: dict[str, float]            # field columns
    data: dict[str, Any] | None         # canonical case data (None when invalid)
    explicit: list[float] | None        # EXPLICIT_COLUMNS values
    status: str                         # valid | invalid
    reason: str | None = None


def sample_values(camp: Campaign) -> np.ndarray:
    """(count, total width) values of the sampled fields, drawn once from the campaign's seed
    (fields in file order, all draws of a field at once)."""
    rng = np.random.default_rng(camp.sample_seed)
    cols = []
    for s in camp.sample:
        n, w = camp.sample_count, s.field.width
        if s.kind == "uniform":
            cols.append(rng.uniform(s.params[0], s.params[1], size=(n, w)))
        elif s.kind == "normal":
            cols.append(rng.normal(s.params[0], s.params[1], size=(n, w)))
        else:
            base = np.array(current(camp.base, s.field), dtype=float)
            cols.append(base * (1 + rng.uniform(-s.params[0], s.params[0], size=(n, w))))
    return np.concatenate(cols, axis=1) if cols else np.zeros((1, 0))


_CACHE: dict[int, np.ndarray] = {}


def _samples(camp: Campaign) -> np.ndarray:
    key = id(camp)
    if key not in _CACHE:
        _CACHE.clear()
        _CACHE[key] = sample_values(camp)
    return _CACHE[key]


def point_values(camp: Campaign, p: int) -> dict[str, tuple[float, ...]]:
    """Field name -> values at point p."""
    n_grid = camp.n_grid
    s_idx, g_idx = divmod(p, n_grid)
    out: dict[str, tuple[float, ...]] = {}
    if camp.sample:
        row = _samples(camp)[s_idx]
        k = 0
        for s in camp.sample:
            out[s.field.name] = tuple(float(x) for x in row[k:k + s.field.width])
            k += s.field.width
    if camp.grid:
        idx = np.unravel_index(g_idx, [len(a.values) for a in camp.grid])
        for ax, i in zip(camp.grid, idx, strict=True):
            out[ax.field.name] = (ax.values[int(i)],)
    return out


def build_point(camp: Campaign, p: int) -> Point:
    vals = point_values(camp, p)
    flat: dict[str, float] = {}
    data = copy.deepcopy(camp.base)
    data["name"] = f"{camp.name}-p{p}"
    for f in camp.fields:
        v = vals[f.name]
        flat.update(zip(f.columns, v, strict=True))
        apply(data, f, v)
    try:
        case = case_from_data(data, file=f"{camp.file} point {p}")
    except InputError as exc:
        return Point(p, flat, None, None, "invalid", exc.message if exc.field is None
                     else f"{exc.field}: {exc.message}")
    return Point(p, flat, case.data, explicit_values(case.data), "valid")


def chunk_points(camp: Campaign, chunk: int) -> list[Point]:
    lo = chunk * camp.chunk
    hi = min(lo + camp.chunk, camp.n_points)
    return [build_point(camp, p) for p in range(lo, hi)]


def n_chunks(camp: Campaign) -> int:
    return -(-camp.n_points // camp.chunk)


