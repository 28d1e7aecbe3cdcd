"""Exact translations and power-of-two rescalings of mechanism cases, for the invariance tests.

A translation by T is exact in floating point only when every base coordinate is a multiple of
the spacing of the doubles near |T|: `snapped` rounds the base points to that grid first (a
slightly different mechanism, the same one in every frame), `translated` then adds T exactly.
A rescaling by 2^k is always exact. Translated cases keep the same roots moved by T; rescaled
ones the same roots times 2^k.
"""

from __future__ import annotations

import copy
import math

import numpy as np

from rrs3bench.mechanisms import kind_named
from rrs3bench.model.case import Case, case_from_data


def _grid(t: float, base: np.ndarray) -> float:
    """The spacing of the doubles at the largest translated coordinate."""
    big = abs(t) + float(np.max(np.abs(base)))
    return 2.0 ** (math.floor(math.log2(big)) + 1 - 52)


def _case(data: dict, name: str) -> Case:
    data["name"] = name
    return case_from_data(data, f"{name}.toml")


def snapped(case: Case, t: float) -> Case:
    """The case with its base points rounded to the grid on which a translation by t is exact."""
    data = copy.deepcopy(case.data)
    a = np.array(data["geometry"]["base_points"], dtype=float)
    g = _grid(t, a)
    data["geometry"]["base_points"] = (np.round(a / g) * g).tolist()
    data.pop("expected", None)      # a moved base point can move a fold: the truth may change
    return _case(data, f"{case.name}-snapped")


def translated(case: Case, t: float, direction=(1.0, -1.0, 1.0)) -> Case:
    """The case moved by t · direction (entries ±1); raises if that is not exact."""
    data = copy.deepcopy(case.data)
    a = np.array(data["geometry"]["base_points"], dtype=float)
    shift = t * np.asarray(direction, dtype=float)
    moved = a + shift
    if not np.array_equal(moved - shift, a):
        raise ValueError(f"translating {case.name} by {t} is not exact: snap it first")
    data["geometry"]["base_points"] = moved.tolist()
    return _case(data, f"{case.name}-t{t:g}")


def rescaled(case: Case, k: int) -> Case:
    """Every length of the case times 2^k (inputs too where they are lengths)."""
    data = copy.deepcopy(case.data)
    kind = kind_named(case.mechanism.kind)
    g = data["geometry"]
    f = 2.0 ** k
    for key in ("base_points", "platform_sides", *kind.length_links):
        g[key] = (np.array(g[key], dtype=float) * f).tolist()
    if kind.inputs_are_lengths:
        key = kind.canonical_input
        data["inputs"][key] = (np.array(data["inputs"][key], dtype=float) * f).tolist()
    return _case(data, f"{case.name}-x2^{k}")


def to_original(w: np.ndarray, t: float = 0.0, k: int = 0, direction=(1.0, -1.0, 1.0)
                ) -> np.ndarray:
    """Points of a translated (t) or rescaled (k) variant mapped back to the original case."""
    shift = np.tile(t * np.asarray(direction, dtype=float), 3)
    return (np.asarray(w) - shift) / 2.0 ** k
