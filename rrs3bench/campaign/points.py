"""Expand a campaign into points: every sampled point combined with every grid point.

Point index p = sample_index · n_grid + grid_index, the grid index row-major with the first key
slowest. Points are built per chunk (a range of indices), so memory does not grow with the
campaign. A point whose case fails validation is kept with status `invalid` and the reason.

The validated geometry does not depend on the inputs, and finite inputs never make a case
invalid (3-RPS: positive ones; others go through build_point, which says why): a chunk
validates each distinct geometry once (a q, d or h grid on one base case: once per campaign)
and its points share that canonical geometry, with their own inputs in the kind's canonical
form (`q_rad`, `d`, `h`) — the same data build_point makes.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.case import case_from_data
from .fields import Field, apply, current, explicit_values, input_slot, rules_of
from .spec import Campaign


@dataclass
class Point:
    index: int
    values: dict[str, float]            # field columns
    data: dict[str, Any] | None         # canonical case data (None when invalid)
    explicit: list[float] | None        # fields.explicit_columns values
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


@dataclass(frozen=True)
class _Template:
    """A validated geometry: the canonical data (inputs left to each point) and its explicit
    geometry columns, or the reason it is invalid."""

    canon: dict[str, Any] | None
    explicit: list[float] | None
    reason: str | None


_MAX_TEMPLATES = 4096


def _template(camp: Campaign, key: tuple, geo: list[tuple[Field, tuple[float, ...]]]) -> _Template:
    """The template of one geometry, cached on the campaign (a bounded number of them)."""
    cache = camp.__dict__.setdefault("_point_templates", {})
    t = cache.get(key)
    if t is not None:
        return t
    data = copy.deepcopy(camp.base)
    data["name"] = f"{camp.name}-geometry"
    for f, v in geo:
        apply(data, f, v)
    try:
        canon = case_from_data(data, file=f"{camp.file} geometry").data
        t = _Template(canon, explicit_values(canon)[:-3], None)     # the inputs are the last 3
    except InputError as exc:
        t = _Template(None, None, exc.message if exc.field is None
                      else f"{exc.field}: {exc.message}")
    if len(cache) >= _MAX_TEMPLATES:
        cache.clear()
    cache[key] = t
    return t


def _chunk_values(camp: Campaign, lo: int, hi: int) -> dict[str, list[tuple[float, ...]]]:
    """Field name -> its values at points lo..hi-1 (as point_values, for a range at once)."""
    s_idx, g_idx = np.divmod(np.arange(lo, hi), camp.n_grid)
    out: dict[str, list[tuple[float, ...]]] = {}
    if camp.sample:
        rows = _samples(camp)[s_idx].tolist()
        k = 0
        for s in camp.sample:
            w = s.field.width
            out[s.field.name] = [tuple(r[k:k + w]) for r in rows]
            k += w
    if camp.grid:
        idx = np.unravel_index(g_idx, [len(a.values) for a in camp.grid])
        for ax, i in zip(camp.grid, idx, strict=True):
            out[ax.field.name] = [(ax.values[j],) for j in i.tolist()]
    return out


def chunk_points(camp: Campaign, chunk: int) -> list[Point]:
    """The points of one chunk, each as build_point makes it (see the module docstring)."""
    lo = chunk * camp.chunk
    hi = min(lo + camp.chunk, camp.n_points)
    vals = _chunk_values(camp, lo, hi)
    geo_fields = [f for f in camp.fields if f.kind != "input"]
    in_fields = [(f, *input_slot(f)) for f in camp.fields if f.kind == "input"]
    rules = rules_of(camp.kind)
    base_q = [float(x) for x in camp.base["inputs"][rules.input_key]]
    out = []
    for k, p in enumerate(range(lo, hi)):
        geo = [(f, vals[f.name][k]) for f in geo_fields]
        t = _template(camp, tuple(v for _, v in geo), geo)
        flat: dict[str, float] = {}
        for f in camp.fields:
            flat.update(zip(f.columns, vals[f.name][k], strict=True))
        if t.canon is None:
            out.append(Point(p, flat, None, None, "invalid", t.reason))
            continue
        q = list(base_q)
        for f, i, deg in in_fields:
            x = vals[f.name][k][0]
            q[i] = math.radians(x) if deg else x
        if not all(math.isfinite(x) and (x > 0 or not rules.positive_inputs) for x in q):
            out.append(build_point(camp, p))        # the case validation says why
            continue
        data = dict(t.canon)
        data["name"] = f"{camp.name}-p{p}"
        data["inputs"] = {rules.input_key: q}
        out.append(Point(p, flat, data, t.explicit + q, "valid"))
    return out


def n_chunks(camp: Campaign) -> int:
    return -(-camp.n_points // camp.chunk)


