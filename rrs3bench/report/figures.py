"""Figures for a report (matplotlib, Agg backend): the real poses in 3-D and the complex plane of
the last variable (w9 for a mechanism). Each is saved to the path given; the builder saves to
temporary names and renames them when everything has been written."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ..mechanisms.kinematics import elbow_points, points_of
from ..model.case import Case

MARKERS = ("o", "s", "^", "D", "v", "P", "X", "*", "<", ">", "h", "p")
LIMB_COLOURS = ("tab:red", "tab:green", "tab:blue")


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def draw_poses(case: Case, poses: list[tuple[str, np.ndarray]], path: str | Path) -> None:
    """One 3-D panel per real solution: base triangle, limbs A_i–B_i–C_i (B_i the centre of C_i's
    circle: a 3-RRS elbow, a 3-PRS slider, A_i itself for a 3-RPS), platform C1C2C3."""
    plt = _plt()
    mech = case.mechanism
    a = mech.base_points
    b = elbow_points(mech)
    n = max(1, len(poses))
    ncols = min(4, n)
    nrows = math.ceil(n / ncols)
    height = 3.4 * nrows + 0.6
    fig = plt.figure(figsize=(3.8 * ncols, height), dpi=90)
    unit = case.length_unit
    allpts = [a, b] + [points_of(w) for _, w in poses]
    cloud = np.concatenate(allpts)
    lo, hi = cloud.min(axis=0), cloud.max(axis=0)
    mid = (lo + hi) / 2
    half = float(np.max(hi - lo)) / 2 * 1.05 or 1.0
    for k, (title, w) in enumerate(poses):
        ax = fig.add_subplot(nrows, ncols, k + 1, projection="3d")
        c = points_of(w)
        tri = np.vstack([a, a[:1]])
        ax.plot(tri[:, 0], tri[:, 1], tri[:, 2], color="0.4", lw=1.5)
        for i in range(3):
            leg = np.stack([a[i], b[i], c[i]])
            ax.plot(leg[:, 0], leg[:, 1], leg[:, 2], color=LIMB_COLOURS[i], lw=1.6,
                    marker="o", ms=2.5)
        plat = np.vstack([c, c[:1]])
        ax.plot(plat[:, 0], plat[:, 1], plat[:, 2], color="k", lw=2.0)
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        ax.add_collection3d(Poly3DCollection([c], alpha=0.25, facecolor="tab:orange"))
        ax.set_xlim(mid[0] - half, mid[0] + half)
        ax.set_ylim(mid[1] - half, mid[1] + half)
        ax.set_zlim(mid[2] - half, mid[2] + half)
        ax.set_box_aspect((1, 1, 1))
        ax.set_title(title, fontsize=9)
        ax.tick_params(labelsize=6, pad=0)
        ax.locator_params(nbins=4)
        ax.set_xlabel(f"x ({unit})", fontsize=7)
        ax.set_ylabel(f"y ({unit})", fontsize=7)
        ax.set_zlabel(f"z ({unit})", fontsize=7)
    if not poses:
        ax = fig.add_subplot(1, 1, 1)
        ax.text(0.5, 0.5, "no real solution", ha="center", va="center")
        ax.set_axis_off()
    fig.suptitle(f"{case.name}: real poses", fontsize=10)
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="0.4", lw=1.5, label="base A1A2A3")]
    mid_point = mech.kind_object.mid_symbol
    handles += [Line2D([], [], color=LIMB_COLOURS[i], lw=1.6, marker="o", ms=3,
                       label=f"limb {i + 1}: A{i + 1}–" + (f"{mid_point}{i + 1}–" if mid_point
                                                          else "") + f"C{i + 1}")
                for i in range(3)]
    handles.append(Line2D([], [], color="k", lw=2.0, label="platform C1C2C3"))
    fig.legend(handles=handles, loc="lower center", ncol=5, fontsize=7, frameon=False)
    # (no tight_layout: on 3-D axes it costs a full draw per panel); margins leave room for the
    # z label on the right, the x/y labels of the bottom row and the legend below them
    fig.subplots_adjust(left=0.0, right=0.92, bottom=0.75 / height, top=1 - 0.7 / height,
                        wspace=0.25, hspace=0.25)
    fig.savefig(path, format="png")
    plt.close(fig)


def crowded_region(z: np.ndarray, near: float = 0.03) -> tuple[float, ...] | None:
    """(x0, x1, y0, y1) around the closest pair of distinct values (closer than `near` of the
    plot's span: their markers would overlap) and its other close neighbours, or None."""
    pts = np.unique(np.round(np.asarray(z, dtype=complex), 12))
    if len(pts) < 2:
        return None
    span = max(float(np.ptp(pts.real)), float(np.ptp(pts.imag)), 1e-300)
    d = np.abs(pts[:, None] - pts[None, :])
    close = (d < near * span) & (d > 1e-9 * span)
    if not close.any():
        return None
    nearest = np.where(close, d, np.inf).min(axis=1)
    k = int(np.argmin(nearest))          # the most hidden marker, and its close neighbours
    group = pts[(d[k] < near * span)]
    x0, x1 = float(group.real.min()), float(group.real.max())
    y0, y1 = float(group.imag.min()), float(group.imag.max())
    pad = max(x1 - x0, y1 - y0) * 0.25 or near * span * 0.1
    cx, cy, half = (x0 + x1) / 2, (y0 + y1) / 2, max(x1 - x0, y1 - y0) / 2 + pad
    return cx - half, cx + half, cy - half * 0.75, cy + half * 0.75


def _free_corner(ax, series, box) -> list[float]:
    """The inset's place (axes fraction): the corner with the fewest markers under it."""
    corners = [[0.05, 0.06, 0.36, 0.34], [0.59, 0.06, 0.36, 0.34], [0.05, 0.6, 0.36, 0.34],
               [0.59, 0.6, 0.36, 0.34]]
    (xa, xb), (ya, yb) = ax.get_xlim(), ax.get_ylim()
    pts = np.concatenate([np.asarray(z, dtype=complex) for _, z in series])
    fx, fy = (pts.real - xa) / (xb - xa), (pts.imag - ya) / (yb - ya)

    def covered(c: list[float]) -> int:
        return int(np.sum((fx > c[0] - 0.03) & (fx < c[0] + c[2] + 0.03)
                          & (fy > c[1] - 0.03) & (fy < c[1] + c[3] + 0.03)))
    return min(corners, key=covered)


def draw_complex_plane(case: Case, variable: str, series: list[tuple[str, np.ndarray]],
                       path: str | Path, published: dict[str, list[float]] | None = None) -> None:
    """Every solution's value of one variable in the complex plane, one marker per run (hollow,
    decreasing sizes, so coinciding points stay visible); published values on the real axis;
    an inset zooms on the closest group of distinct values, whose markers would overlap."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=100)

    def draw(target, legend: bool) -> None:
        for k, (label, z) in enumerate(series):
            z = np.asarray(z, dtype=complex)
            size = max(20, 110 - 22 * k)
            target.scatter(z.real, z.imag, s=size, marker=MARKERS[k % len(MARKERS)],
                           facecolors="none", edgecolors=f"C{k % 10}", linewidths=1.2,
                           label=f"{label} ({len(z)})" if legend else None)

    draw(ax, True)
    for k, (tool, vals) in enumerate((published or {}).items()):
        ax.scatter(vals, np.zeros(len(vals)), s=60, marker="|", color=f"C{(k + 5) % 10}",
                   label=f"published: {tool}")
    ax.axhline(0.0, color="0.7", lw=0.8, zorder=0)
    unit = f" ({case.length_unit})" if case.is_mechanism else ""
    ax.set_xlabel(f"Re {variable}{unit}")
    ax.set_ylabel(f"Im {variable}{unit}")
    ax.set_title(f"{case.name}: {variable} of every solution")
    if series or published:
        ax.legend(fontsize=8, loc="best")
    fig.tight_layout()
    box = crowded_region(np.concatenate([np.asarray(z, dtype=complex) for _, z in series])
                         if series else np.zeros(0, dtype=complex))
    if box is not None:
        inset = ax.inset_axes(_free_corner(ax, series, box))
        draw(inset, False)
        inset.set_xlim(box[0], box[1])
        inset.set_ylim(box[2], box[3])
        inset.axhline(0.0, color="0.7", lw=0.8, zorder=0)
        inset.tick_params(labelsize=6)
        inset.locator_params(nbins=3)
        inset.set_title("zoom: nearby solutions", fontsize=7)
        ax.indicate_inset_zoom(inset, edgecolor="0.4")
    fig.savefig(path, format="png")
    plt.close(fig)
