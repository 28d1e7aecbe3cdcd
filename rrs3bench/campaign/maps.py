"""The maps of a campaign report, shared by the Markdown report (matplotlib PNGs) and the HTML
page (plotly): how the points lie (a 2-D grid, a line, or scattered samples), the cells of a
2-D grid centred on their grid values, and discrete colours, one per whole count present.

A count map paints only the points where it means something: the certified real count where
the point is verified, a label's missed or spurious count where one of its ok runs was compared
with a verified point's certified roots. Elsewhere a cell stays blank (NaN, masked)."""

from __future__ import annotations

import math
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from .fields import rules_of
from .summary import Summary

#: the colour of a zero count (nothing missed, nothing spurious): pale, but not the blank white
ZERO_COLOUR = "#a8d8a0"
#: at most this many ticks along an axis (a subset of the cell centres beyond it)
MAX_TICKS = 11


def grid_fields(man: dict) -> list[str]:
    """The keys of the campaign file's [grid] table, in order (empty if it cannot be read)."""
    try:
        camp = tomllib.loads(man.get("campaign", ""))
    except tomllib.TOMLDecodeError:
        return []
    return list(camp.get("grid", {}))


def layout_of(s: Summary) -> str:
    """'grid' for a full 2-D grid and nothing else varied; 'line' for one varied field (or
    none: the points in order); 'scatter' otherwise (samples, grids of 3 or more fields, a grid
    combined with samples)."""
    grid = grid_fields(s.manifest)
    if len(grid) == 2 and len(s.fields) == 2 and set(grid) == set(s.fields):
        return "grid"
    return "line" if len(s.fields) <= 1 else "scatter"


def default_axes(s: Summary) -> tuple[str, str]:
    """The two fields a scatter shows first: the grid's fields, then the kind's inputs, then
    the others, in the campaign's order."""
    rule = rules_of(s.data.kind).input_re
    grid = [f for f in grid_fields(s.manifest) if f in s.fields]
    inputs = [f for f in s.fields if rule.fullmatch(f)]
    order = list(dict.fromkeys(grid + inputs + s.fields))
    return order[0], order[1]


@dataclass
class Grid:
    """A 2-D grid: the distinct values along each field and each point's cell."""

    fx: str
    fy: str
    xs: np.ndarray
    ys: np.ndarray
    ix: np.ndarray        # per point (summary order): its column in xs
    iy: np.ndarray

    @classmethod
    def of(cls, s: Summary, fx: str, fy: str) -> Grid:
        x, y = s.values[fx], s.values[fy]
        xs, ys = np.unique(x), np.unique(y)
        return cls(fx, fy, xs, ys, np.searchsorted(xs, x), np.searchsorted(ys, y))

    def cells(self, value: dict[int, float], point_ids: list[int]) -> np.ndarray:
        """(len(xs), len(ys)) values of the points in `value`, NaN in every other cell."""
        out = np.full((len(self.xs), len(self.ys)), np.nan)
        for k, p in enumerate(point_ids):
            v = value.get(p)
            if v is not None:
                out[self.ix[k], self.iy[k]] = v
        return out


def edges(v: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres v: midway between neighbours, half a step beyond the
    ends (a single value gets a cell of width 1, or of 10% of its size)."""
    if len(v) == 1:
        h = 0.05 * abs(v[0]) or 0.5
        return np.array([v[0] - h, v[0] + h])
    mid = (v[1:] + v[:-1]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def centre_ticks(v: np.ndarray, most: int = MAX_TICKS) -> np.ndarray:
    """Tick positions on cell centres: all of them, or every n-th from the first."""
    step = max(1, math.ceil(len(v) / most))
    return v[::step]


def tick_labels(t: np.ndarray) -> list[str]:
    """Labels of ticks on cell centres, to one digit beyond their spacing (9.1, 18.2 for every
    tenth of 100 steps from 0 to 90); the hover texts give the values in full."""
    gaps = np.diff(t)
    gap = float(np.min(gaps[gaps > 0])) if np.any(gaps > 0) else abs(float(t[0])) or 1.0
    decimals = min(8, max(0, math.ceil(-math.log10(gap)) + 1))
    out = []
    for v in t:
        text = f"{v:.{decimals}f}"
        if "." in text:
            text = text.rstrip("0").rstrip(".")
        out.append("0" if text == "-0" else text)
    return out


def classes(values) -> list[int]:
    """The whole counts present (NaN and None left out), ascending."""
    arr = np.array([np.nan if v is None else v for v in values], dtype=float).ravel()
    return sorted({int(v) for v in arr[~np.isnan(arr)]})


def _hex(rgba) -> str:
    return "#{:02x}{:02x}{:02x}".format(*(round(255 * c) for c in rgba[:3]))


def real_colours(cls: list[int]) -> list[str]:
    """One colour per real count present, spread over viridis."""
    from matplotlib import colormaps

    cm = colormaps["viridis"]
    n = len(cls)
    return [_hex(cm(k / (n - 1) if n > 1 else 0.5)) for k in range(n)]


def count_colours(cls: list[int]) -> list[str]:
    """One colour per missed (spurious) count present: zero pale green, the others reds that
    darken from the smallest count present to the largest (by rank, so that neighbours stay
    apart)."""
    from matplotlib import colormaps

    cm = colormaps["Reds"]
    pos = [c for c in cls if c != 0]
    shade = {c: 0.35 + 0.6 * (k / (len(pos) - 1) if len(pos) > 1 else 1.0)
             for k, c in enumerate(pos)}
    return [ZERO_COLOUR if c == 0 else _hex(cm(shade[c])) for c in cls]


@dataclass
class CountMap:
    """One map: a count per point where it applies, and the points that were run but could
    not be judged (failed runs, unverified points), drawn as crosses."""

    name: str                        # file-name part: real-count, missed-LABEL, spurious-LABEL
    title: str
    quantity: str                    # the colour bar's title
    value: dict[int, int]            # point -> count, only where it applies
    colours: Callable[[list[int]], list[str]]
    crossed: list[int] = field(default_factory=list)
    crossed_name: str = ""
    empty: str | None = None         # when set: no map, this sentence instead ("": nothing)

    @property
    def classes(self) -> list[int]:
        return classes(self.value.values())


def count_maps(s: Summary) -> list[CountMap]:
    """The real-count map, then per label its missed and its spurious map. A label's map is
    replaced by a sentence when the label was judged nowhere or found nothing to paint."""
    real = {p: n for p, v, n in zip(s.point_ids, s.verdict, s.n_real, strict=True)
            if v == "verified" and n is not None}
    out = [CountMap("real-count", "certified real solutions (blank: not verified)",
                    "real solutions", real, real_colours,
                    empty=None if real else "No verified point: no real-count map.")]
    for lab in s.labels:
        at = s.at.get(lab, {})
        judged = {p: lp for p, lp in at.items() if lp.judged}
        crossed = sorted(p for p, lp in at.items() if lp.runs and not lp.judged)
        for what, noun, none in (("missed", "certified roots missed", "no certified root "
                                  "missed"),
                                 ("spurious", "spurious solutions (matching no certified root)",
                                  "no spurious solution")):
            value = {p: getattr(lp, what) for p, lp in judged.items()}
            empty = None
            if not judged:         # one sentence for both maps
                empty = ("" if what == "spurious" else f"`{lab}`: no maps: none of its runs "
                         "was ok at a verified point.")
            elif not any(value.values()):
                empty = f"`{lab}`: {none} at the {len(judged)} verified points it ran on."
            out.append(CountMap(f"{what}-{lab}", f"{lab}: {noun} (blank: not run)", what, value,
                                count_colours, crossed, f"{lab} ran, not judged "
                                "(no ok run, or the point is not verified)", empty))
    return out


# ------------------------------------------------------------------------ matplotlib (PNG)


@dataclass
class MapFigure:
    """A drawn map: the figure, its colour bar and the mesh (for tests and for saving)."""

    figure: object
    colorbar: object
    mesh: object


def draw_grid_map(grid: Grid, s: Summary, m: CountMap) -> MapFigure:
    """A 2-D grid map as a matplotlib figure: one colour per count present (colour bar ticks
    at the whole counts), cells centred on the grid values (ticks on cell centres), blank cells
    where the count does not apply, crosses where the label ran but was not judged."""
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt
    from matplotlib.colors import BoundaryNorm, ListedColormap

    cls = m.classes
    cells = grid.cells(m.value, s.point_ids)
    idx = np.zeros(cells.shape)
    for k, c in enumerate(cls):
        idx[cells == c] = k
    arr = np.ma.masked_where(np.isnan(cells), idx)
    n = max(1, len(cls))
    cmap = ListedColormap(m.colours(cls) or ["white"])
    norm = BoundaryNorm(np.arange(-0.5, n), n)
    fig, ax = plt.subplots(figsize=(5.6, 4.4), dpi=110)
    ax.set_facecolor("white")
    mesh = ax.pcolormesh(edges(grid.xs), edges(grid.ys), arr.T, cmap=cmap, norm=norm,
                         edgecolors="face", linewidth=0)
    cross = [s.index(p) for p in m.crossed]
    if cross:
        ax.plot(grid.xs[grid.ix[cross]], grid.ys[grid.iy[cross]], "x", color="0.2", ms=5,
                mew=1.2, label=m.crossed_name, linestyle="none")
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=7, frameon=False)
    for setter, v, most in ((ax.set_xticks, grid.xs, 7), (ax.set_yticks, grid.ys, MAX_TICKS)):
        t = centre_ticks(v, most)
        setter(t, tick_labels(t))
    ax.set_xlabel(grid.fx)
    ax.set_ylabel(grid.fy)
    ax.set_title(m.title, fontsize=10)
    cb = fig.colorbar(mesh, ax=ax, ticks=list(range(len(cls))), label=m.quantity)
    cb.set_ticklabels([str(c) for c in cls])
    cb.ax.minorticks_off()
    fig.tight_layout()
    return MapFigure(fig, cb, mesh)
