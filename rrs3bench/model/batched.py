"""The batched problem: the mechanisms of many FKPs as arrays (PointArrays: inputs, circles,
sides; a single case is a batch of one), and the nine closure equations (design.md §
Conventions) in numpy, vectorised over many solutions of many FKPs at once: no SymPy per case.
Row k of a `Geometry` belongs to solution k.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..mechanisms import DEFAULT_KIND, kind_named
from ..mechanisms.base import PAIRS
from ..tolerance import REAL_TOL

if TYPE_CHECKING:
    from .case import Case


@dataclass
class Geometry:
    """Per-row data of the closure system in each row's local frame (rrs3bench.model.conditioning:
    w = origin + length · x, origin the base centroid, length a power of two near the scale): a
    point of each limb plane (A_i, or a 3-PRS's slider: the plane through the joint), u_i, B_i
    (n, 3, 3), l2_i, s_ij (n, 3), all lengths in units of `length`; `scale` (n,) is the case's
    length scale in its own units. The circles are computed from the local data, so that a
    mechanism far from the world origin is not rounded there. Functions of this module take
    and return points in the case's coordinates."""

    a: np.ndarray
    u: np.ndarray
    b: np.ndarray
    l2: np.ndarray
    s: np.ndarray
    scale: np.ndarray
    origin: np.ndarray | None = None     # (n, 3); None: the identity frame
    length: np.ndarray | None = None     # (n,)

    def take(self, idx: np.ndarray) -> Geometry:
        return Geometry(self.a[idx], self.u[idx], self.b[idx], self.l2[idx], self.s[idx],
                        self.scale[idx], None if self.origin is None else self.origin[idx],
                        None if self.length is None else self.length[idx])

    @property
    def local_scale(self) -> np.ndarray:
        return self.scale if self.length is None else self.scale / self.length

    def to_local(self, w: np.ndarray) -> np.ndarray:
        """Points (n, 9) of the case's coordinates in the rows' local frames."""
        if self.origin is None:
            return w
        w = np.asarray(w)
        inv = 1.0 / self.length[:, None]       # powers of two: exact
        re = (w.real - np.tile(self.origin, 3)) * inv
        return _complex(re, w.imag * inv) if np.iscomplexobj(w) else re

    def to_world(self, x: np.ndarray) -> np.ndarray:
        if self.origin is None:
            return x
        x = np.asarray(x)
        re = np.tile(self.origin, 3) + self.length[:, None] * x.real
        return _complex(re, self.length[:, None] * x.imag) if np.iscomplexobj(x) else re


def _complex(re: np.ndarray, im: np.ndarray) -> np.ndarray:
    """re + i·im with the parts kept apart (a complex product would spread a NaN to both)."""
    out = np.empty(re.shape, dtype=complex)
    out.real, out.imag = re, im
    return out


@dataclass
class PointArrays:
    """The mechanisms of many points of one kind as arrays (leading axis: point): geometry
    rows built once per distinct geometry block (points of a q grid share one), inputs per
    point. The circles B_i, r_i come from the kind (Kind.batch_circles)."""

    a: np.ndarray          # (n, 3, 3) A_i
    u: np.ndarray          # (n, 3, 3) u_i (unit, as validated)
    s: np.ndarray          # (n, 3) platform sides
    q: np.ndarray          # (n, 3) inputs (q in radians, d or h)
    e: np.ndarray          # (n, 3, 3) limb frames (rrs3bench.mechanisms.kinematics.limb_frames)
    f: np.ndarray
    scale: np.ndarray      # (n,) Mechanism.scale
    links: dict[str, np.ndarray]    # the kind's Mechanism.links, leading axis n
    kind: str = DEFAULT_KIND

    @property
    def l1(self) -> np.ndarray:
        """Lower links (3-RRS; solvers.sylvester.batched reads them)."""
        return self.links["lower_links"]

    @property
    def l2(self) -> np.ndarray:
        """Upper links (3-RRS)."""
        return self.links["upper_links"]

    def take(self, idx: Any) -> PointArrays:
        return PointArrays(*(getattr(self, k)[idx] for k in
                             ("a", "u", "s", "q", "e", "f", "scale")),
                           {k: v[idx] for k, v in self.links.items()}, self.kind)

    def circles(self) -> tuple[np.ndarray, np.ndarray]:
        """(B_i (n, 3, 3), r_i (n, 3)); for 3-RRS B_i as
        rrs3bench.mechanisms.kinematics.elbow_points computes it."""
        return kind_named(self.kind).batch_circles(self.a, self.u, self.e, self.f, self.links,
                                                   self.q)

    def geometry(self) -> Geometry:
        """The closure Geometry of the circles, in each row's local frame (as
        rrs3bench.model.conditioning.Frame makes it: base centroid, power-of-two length)."""
        kind = kind_named(self.kind)
        origin = np.mean(self.a, axis=1)
        length = 2.0 ** np.round(np.log2(self.scale)) if len(self.scale) else np.ones(0)
        inv = 1.0 / length
        a = (self.a - origin[:, None, :]) * inv[:, None, None]
        links = {k: (v * inv.reshape((-1,) + (1,) * (v.ndim - 1)) if k in kind.length_links
                     else v) for k, v in self.links.items()}
        q = self.q * inv[:, None] if kind.inputs_are_lengths else self.q
        b, r = kind.batch_circles(a, self.u, self.e, self.f, links, q)
        planes = kind.batch_plane_points(a, b)
        return Geometry(planes, self.u, b, r, self.s * inv[:, None], self.scale, origin, length)


@dataclass
class BatchProblem:
    """The problems of a batch (a campaign chunk; a single case is a batch of one), what
    Solver.solve_batch receives: their ids (campaign points), their canonical case data
    (validated when the points were made) and their mechanisms as arrays."""

    ids: list[int]
    datas: list[dict[str, Any]]
    arrays: PointArrays

    @classmethod
    def of(cls, datas: list[dict[str, Any]], ids: list[int] | None = None) -> BatchProblem:
        """From canonical case data blocks of one kind (ids: 0, 1, ... unless given)."""
        return cls(list(range(len(datas))) if ids is None else [int(p) for p in ids],
                   list(datas), point_arrays(datas))

    def __len__(self) -> int:
        return len(self.ids)

    def take(self, idx: list[int]) -> BatchProblem:
        """The problems at positions idx, as a batch of their own."""
        return BatchProblem([self.ids[k] for k in idx], [self.datas[k] for k in idx],
                            self.arrays.take(idx))

    def case(self, k: int) -> Case:
        """Problem k as a Case (Case.from_canonical), for a per-case path."""
        from .case import Case

        return Case.from_canonical(self.datas[k], f"point {self.ids[k]}")


def point_arrays(datas: list[dict[str, Any]]) -> PointArrays:
    """PointArrays of canonical case data blocks (one row each, all of one kind)."""
    from ..mechanisms.kinematics import limb_frames

    kinds = {d.get("kind", DEFAULT_KIND) for d in datas}
    if len(kinds) > 1:
        raise ValueError(f"points of one mechanism kind only, got {sorted(kinds)}")
    kind = kind_named(kinds.pop() if kinds else DEFAULT_KIND)
    keys = kind.link_keys
    slot: dict[int, int] = {}
    rows: list[int] = []
    geo: list[tuple] = []
    for d in datas:
        g = d["geometry"]
        k = slot.get(id(g))
        if k is None:
            k = slot[id(g)] = len(geo)
            m = kind.from_canonical(g, d["inputs"])
            e, f = limb_frames(m)
            geo.append((m.base_points, m.joint_axes, m.platform_sides, e, f, m.scale,
                        *(m.links[n] for n in keys)))
        rows.append(k)
    q = np.array([d["inputs"][kind.canonical_input] for d in datas], dtype=float).reshape(-1, 3)
    if not geo:
        z3, z33 = np.zeros((0, 3)), np.zeros((0, 3, 3))
        return PointArrays(z33, z33, z3, q, z33, z33, np.zeros(0), {n: z3 for n in keys},
                           kind.name)
    idx = np.array(rows, dtype=np.intp)
    a, u, s, e, f, scale, *links = (np.array([x[j] for x in geo], dtype=float)[idx]
                                    for j in range(6 + len(keys)))
    return PointArrays(a, u, s, q, e, f, scale, dict(zip(keys, links, strict=True)), kind.name)


def geometry_of(datas: list[dict[str, Any]]) -> Geometry:
    """The Geometry of canonical case data blocks (one row each)."""
    return point_arrays(datas).geometry()


def residual(g: Geometry, w: np.ndarray) -> np.ndarray:
    """f(w) for w (n, 9) complex: (n, 9), the order of rrs3bench.model.problem.closure_equations,
    in the local frame (f_k(w) / length^deg f_k)."""
    c = g.to_local(w).reshape(-1, 3, 3)
    out = np.empty((c.shape[0], 9), dtype=np.result_type(w.dtype, float))
    out[:, 0:3] = np.sum((c - g.a) * g.u, axis=2)
    d = c - g.b
    out[:, 3:6] = np.sum(d * d, axis=2) - g.l2 ** 2
    for k, (i, j) in enumerate(PAIRS):
        e = c[:, i] - c[:, j]
        out[:, 6 + k] = np.sum(e * e, axis=1) - g.s[:, k] ** 2
    return out


def jacobian(g: Geometry, w: np.ndarray) -> np.ndarray:
    """Jacobian (n, 9, 9) of the local f at w (n, 9)."""
    c = g.to_local(w).reshape(-1, 3, 3)
    n = c.shape[0]
    jac = np.zeros((n, 9, 9), dtype=np.result_type(w.dtype, float))
    for i in range(3):
        jac[:, i, 3 * i:3 * i + 3] = g.u[:, i]
        jac[:, 3 + i, 3 * i:3 * i + 3] = 2 * (c[:, i] - g.b[:, i])
    for k, (i, j) in enumerate(PAIRS):
        e = 2 * (c[:, i] - c[:, j])
        jac[:, 6 + k, 3 * i:3 * i + 3] = e
        jac[:, 6 + k, 3 * j:3 * j + 3] = -e
    return jac


def measure(g: Geometry, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(residual / scale², condition κ₂ (NaN when undefined), real flag) per row, as
    rrs3bench.solve.finalize computes them: measure_numpy's numbers, κ₂ from numba's kernel
    (measure_kernel.py, a fraction of numpy's batched SVD's time) except on the rows it
    leaves to the SVD (κ above measure_kernel.KAPPA_INVERSE)."""
    # numba is imported where the kernels run (Dask workers), not by the main process
    from .measure_kernel import measure_rows

    res = np.max(np.abs(residual(g, w)), axis=1) / g.local_scale ** 2
    n = w.shape[0]
    cond = np.full(n, np.nan)
    real = np.zeros(n, dtype=bool)
    redo = np.zeros(n, dtype=bool)
    if n:
        measure_rows(*(np.ascontiguousarray(x, dtype=float) for x in (g.u, g.b, g.local_scale)),
                     np.ascontiguousarray(g.to_local(w), dtype=complex), cond, real, redo)
    if redo.any():
        k = np.flatnonzero(redo)
        cond[k] = _svd_condition(g.take(k), w[k])
    cond[~np.isfinite(cond) | (cond >= 1e300)] = np.nan
    return res, cond, real


def _svd_condition(g: Geometry, w: np.ndarray) -> np.ndarray:
    """κ₂ of each row's Jacobian by numpy's batched SVD, NaN where J is not finite (before
    measure's NaN rule for κ ≥ 1e300)."""
    with np.errstate(all="ignore"):
        jac = jacobian(g, w)
        finite = np.all(np.isfinite(jac), axis=(1, 2))
        cond = np.full(w.shape[0], np.nan)
        if np.any(finite):
            sv = np.linalg.svd(jac[finite], compute_uv=False)
            cond[finite] = sv[:, 0] / sv[:, -1]
    return cond


def measure_numpy(g: Geometry, w: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """measure in numpy (batched SVD): the reference, and the path of the rows the kernel
    leaves."""
    res = np.max(np.abs(residual(g, w)), axis=1) / g.local_scale ** 2
    cond = _svd_condition(g, w)
    cond[~np.isfinite(cond) | (cond >= 1e300)] = np.nan
    real = np.max(np.abs(w.imag), axis=1) <= REAL_TOL * g.scale
    return res, cond, real
