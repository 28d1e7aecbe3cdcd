"""Reading a store back for report, diff and export: points with their length scale, runs, and
the solutions of each run grouped by (point, label, seed)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow as pa

from ..errors import InputError
from ..mechanisms import DEFAULT_KIND
from ..store.parquet import Store, w_of
from .fields import explicit_columns, rules_of


@dataclass
class StoreData:
    store: Store
    manifest: dict
    points: pa.Table
    runs: pa.Table
    solutions: pa.Table
    certified: pa.Table

    @property
    def kind(self) -> str:
        """The campaign's mechanism kind (stores made before kinds were recorded: 3-RRS)."""
        return self.manifest.get("kind", DEFAULT_KIND)

    @property
    def explicit_columns(self) -> tuple[str, ...]:
        return explicit_columns(self.kind)

    def scale(self) -> dict[int, float]:
        """Length scale of each valid point (as rrs3bench.model.case.Mechanism.scale: the
        base triangle's sides and the kind's lengths, the inputs excluded)."""
        p = self.points
        out = {}
        cols = {c: p[c].to_numpy(zero_copy_only=False) for c in self.explicit_columns}
        lengths = rules_of(self.kind).vectors
        for k, pt in enumerate(p["point"].to_pylist()):
            if p["status"][k].as_py() != "valid":
                continue
            a = np.array([[cols[f"base_points_{i}_{x}"][k] for x in "xyz"] for i in (1, 2, 3)])
            sides = [np.linalg.norm(a[i] - a[(i + 1) % 3]) for i in range(3)]
            links = [cols[f"{v}_{i}"][k] for v in lengths for i in (1, 2, 3)]
            out[pt] = float(max(*links, *sides))
        return out

    def origin(self) -> dict[int, np.ndarray]:
        """The base centroid of each valid point, tiled over C1..C3 (9,): sizes of solutions
        are measured from it (rrs3bench.model.conditioning.Frame.origin)."""
        p = self.points
        cols = {c: p[c].to_numpy(zero_copy_only=False) for c in self.explicit_columns}
        out = {}
        for k, pt in enumerate(p["point"].to_pylist()):
            if p["status"][k].as_py() != "valid":
                continue
            a = np.array([[cols[f"base_points_{i}_{x}"][k] for x in "xyz"] for i in (1, 2, 3)])
            out[pt] = np.tile(a.mean(axis=0), 3)
        return out


def load_store(path: str | Path) -> StoreData:
    st = Store(path)
    if not (Path(path) / "manifest.json").is_file():
        raise InputError(str(path), None, "not a campaign store (no manifest.json)")
    man = st.manifest()
    points = st.read("points")
    if points.num_rows == 0:
        raise InputError(str(path), "points", "the store has no points yet (run it first)")
    return StoreData(st, man, points.sort_by("point"), st.read("runs"),
                     st.read("solutions"), st.read("certified"))


def grouped_solutions(t: pa.Table) -> dict[tuple[int, str, int], np.ndarray]:
    """(point, label, seed) -> the run's solutions w (k, 9)."""
    if t.num_rows == 0:
        return {}
    w = w_of(t)
    keys = list(zip(t["point"].to_pylist(), t["label"].to_pylist(), t["seed"].to_pylist(),
                    strict=True))
    out: dict[tuple[int, str, int], list[int]] = {}
    for k, key in enumerate(keys):
        out.setdefault(key, []).append(k)
    return {key: w[idx] for key, idx in out.items()}


def certified_roots(t: pa.Table) -> dict[int, tuple[np.ndarray, np.ndarray]]:
    """point -> (roots w (16, 9), real flags) of its certified union."""
    if t.num_rows == 0:
        return {}
    w = w_of(t)
    real = t["real"].to_numpy(zero_copy_only=False)
    out: dict[int, list[int]] = {}
    for k, p in enumerate(t["point"].to_pylist()):
        out.setdefault(p, []).append(k)
    return {p: (w[idx], real[idx]) for p, idx in out.items()}


def match(a: np.ndarray, b: np.ndarray, tol: float) -> tuple[np.ndarray, np.ndarray]:
    """(for each row of a: a row of b within tol (max-norm); for each row of b: likewise)."""
    if len(a) == 0 or len(b) == 0:
        return np.zeros(len(a), bool), np.zeros(len(b), bool)
    d = np.max(np.abs(a[:, None, :] - b[None, :, :]), axis=2)
    return np.any(d <= tol, axis=1), np.any(d <= tol, axis=0)


def match_roots(roots: np.ndarray, w: np.ndarray, scale: float, tol: float = 1e-6,
                ambiguity: float = 3.0, origin: np.ndarray | float = 0.0
                ) -> tuple[np.ndarray, np.ndarray]:
    """(root found by some solution, solution matches a root), with rrs3bench.check.verdict's rule:
    within tol · max(scale, |root − origin|) of the root, and the next root at least `ambiguity`
    times farther (the midpoint of a close pair matches neither)."""
    if len(roots) == 0 or len(w) == 0:
        return np.zeros(len(roots), bool), np.zeros(len(w), bool)
    d = np.max(np.abs(w[:, None, :] - roots[None, :, :]), axis=2)       # (solutions, roots)
    order = np.argsort(d, axis=1)
    k = np.arange(len(w))
    d1 = d[k, order[:, 0]]
    d2 = d[k, order[:, 1]] if roots.shape[0] > 1 else np.full(len(w), np.inf)
    size = np.maximum(scale, np.max(np.abs(roots - origin), axis=1))[order[:, 0]]
    ok = (d1 <= tol * size) & (d2 >= ambiguity * d1)
    found = np.zeros(len(roots), bool)
    found[order[ok, 0]] = True
    return found, ok
