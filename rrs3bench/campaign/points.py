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
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import InputError
from ..model.case import case_from_data
from .fields import (
    Field,
    apply,
    current,
    explicit_columns,
    explicit_values,
    input_slot,
    rules_of,
)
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


def _chunk_values(camp: Campaign, lo: int, hi: int) -> np.ndarray:
    """(hi - lo, field columns) values at points lo..hi-1, in camp.field_columns order (as
    point_values, for a range at once)."""
    s_idx, g_idx = np.divmod(np.arange(lo, hi), camp.n_grid)
    parts = []
    if camp.sample:
        parts.append(_samples(camp)[s_idx])
    if camp.grid:
        idx = np.unravel_index(g_idx, [len(a.values) for a in camp.grid])
        parts += [np.asarray(ax.values, dtype=float)[i][:, None]
                  for ax, i in zip(camp.grid, idx, strict=True)]
    return np.concatenate(parts, axis=1) if parts else np.zeros((hi - lo, 0))


@dataclass
class ChunkPoints:
    """The points lo..lo+n-1 of one chunk as arrays: what build_point makes point by point."""

    lo: int
    columns: list[str]          # camp.field_columns
    values: np.ndarray          # (n, len(columns)) field values
    explicit: np.ndarray        # (n, len(explicit_columns)); NaN on invalid points
    valid: np.ndarray           # (n,) bool
    reason: list[str | None]    # why a point is invalid (None when valid)
    data: list[dict[str, Any] | None]   # canonical case data (None when invalid)

    def __len__(self) -> int:
        return len(self.valid)

    @property
    def index(self) -> np.ndarray:
        return np.arange(self.lo, self.lo + len(self), dtype=np.int64)

    def point(self, k: int) -> Point:
        """Point lo + k as a Point."""
        ok = bool(self.valid[k])
        return Point(self.lo + k, dict(zip(self.columns, self.values[k].tolist(), strict=True)),
                     self.data[k], self.explicit[k].tolist() if ok else None,
                     "valid" if ok else "invalid", self.reason[k])


def chunk_table(camp: Campaign, chunk: int) -> ChunkPoints:
    """The points of one chunk (see the module docstring), the per-point work vectorised: one
    template per distinct geometry, the inputs as one array; only the case data of each valid
    point is a dict of its own (shallow: the template's geometry is shared)."""
    lo = chunk * camp.chunk
    hi = min(lo + camp.chunk, camp.n_points)
    n = hi - lo
    vals = _chunk_values(camp, lo, hi)
    col = {c: j for j, c in enumerate(camp.field_columns)}
    rules = rules_of(camp.kind)
    q = np.tile(np.array([float(x) for x in camp.base["inputs"][rules.input_key]]), (n, 1))
    for f in camp.fields:
        if f.kind == "input":
            i, deg = input_slot(f)
            x = vals[:, col[f.name]]
            q[:, i] = np.radians(x) if deg else x       # bit for bit math.radians
    geo_fields = [f for f in camp.fields if f.kind != "input"]
    gcols = [col[c] for f in geo_fields for c in f.columns]
    if gcols:
        which: dict[tuple, int] = {}
        tid = np.array([which.setdefault(k, len(which))
                        for k in map(tuple, vals[:, gcols].tolist())], dtype=np.int64)
        keys = list(which)
    else:
        tid, keys = np.zeros(n, dtype=np.int64), [()]
    temps = []
    for key in keys:
        geo, a = [], 0
        for f in geo_fields:
            geo.append((f, key[a:a + f.width]))
            a += f.width
        temps.append(_template(camp, tuple(v for _, v in geo), geo))
    ok_t = np.array([t.canon is not None for t in temps])[tid]
    ok_q = np.isfinite(q).all(axis=1)
    if rules.positive_inputs:
        ok_q &= (q > 0).all(axis=1)
    valid = ok_t & ok_q
    n_exp = len(explicit_columns(camp.kind))
    geo_exp = np.array([t.explicit if t.canon is not None else [np.nan] * (n_exp - 3)
                        for t in temps], dtype=float).reshape(len(temps), n_exp - 3)
    explicit = np.concatenate([geo_exp[tid], q], axis=1)
    explicit[~valid] = np.nan
    reason: list[str | None] = [None] * n
    data: list[dict[str, Any] | None] = [None] * n
    for k in np.flatnonzero(~ok_t).tolist():
        reason[k] = temps[tid[k]].reason
    for k in np.flatnonzero(ok_t & ~ok_q).tolist():
        pt = build_point(camp, lo + k)              # the case validation says why
        reason[k], data[k] = pt.reason, pt.data
        if pt.status == "valid":
            valid[k] = True
            explicit[k] = pt.explicit
    qs, key, name = q.tolist(), rules.input_key, camp.name
    for k in np.flatnonzero(ok_t & ok_q).tolist():
        d = dict(temps[tid[k]].canon)
        d["name"] = f"{name}-p{lo + k}"
        d["inputs"] = {key: qs[k]}
        data[k] = d
    return ChunkPoints(lo, list(camp.field_columns), vals, explicit, valid, reason, data)


def chunk_points(camp: Campaign, chunk: int) -> list[Point]:
    """The points of one chunk, each as build_point makes it (see the module docstring)."""
    pts = chunk_table(camp, chunk)
    return [pts.point(k) for k in range(len(pts))]


def n_chunks(camp: Campaign) -> int:
    return -(-camp.n_points // camp.chunk)


