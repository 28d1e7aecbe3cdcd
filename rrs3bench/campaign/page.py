"""`campaign report STORE --html FILE.html`: one self-contained HTML page to explore a campaign,
with plotly.js inline (it opens with no network).

The maps follow how the points lie (rrs3bench.campaign.maps.layout_of): over a 2-D grid,
heatmaps with cells centred on the grid values; along one field, line plots; for samples (and
grids of three or more fields, or a grid combined with samples), scatter plots over two fields
chosen from menus. Counts get discrete colours, one per whole count present. Hovering a point
shows its inputs (every field of the campaign), its verdict (and why, when it is not verified)
and each label's runs there (solutions and real solutions, or the status and message), with
the certified roots it missed and the spurious solutions it reported. A label's missed and
spurious maps paint only the points where one of its ok runs met a verified point; crosses
mark where it ran but could not be judged; where it never ran, the map stays blank.

The hover texts are stored once in the page (a JSON array) and handed to each plot when it is
drawn, so that a 100 x 100 grid's seven maps do not each carry 10,000 copies of them.
"""

from __future__ import annotations

import html
import importlib.util
import json
import math
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..store.atomic import write_text_atomic
from .maps import (
    CountMap,
    Grid,
    centre_ticks,
    classes,
    count_maps,
    default_axes,
    grid_fields,
    layout_of,
    real_colours,
    tick_labels,
)
from .summary import Summary

#: plotly's options for every plot: no logo, no link to an online editor
CONFIG = {"displaylogo": False, "responsive": True}
#: hover lines quote at most this many characters of a run's message
MESSAGE_CHARS = 90
#: the attribute a plot's div gets once its hover texts are in (the tests look for it)
READY_ATTR = "data-rrs3bench-hover"

# Hands each trace the hover texts of its points: `customdata` holds point positions (a 2-D
# list for a heatmap, -1 for a cell without a point), RRS3BENCH_HOVER the texts.
_POST_SCRIPT = """
(function () {
  var gd = document.getElementById('{plot_id}');
  var text = function (k) { return k < 0 ? 'no point here' : RRS3BENCH_HOVER[k]; };
  var idx = [], texts = [];
  gd.data.forEach(function (t, i) {
    if (!t.customdata) { return; }
    var c = Array.from(t.customdata);
    texts.push(c.length && typeof c[0] === 'object'
      ? c.map(function (row) { return Array.from(row, text); }) : c.map(text));
    idx.push(i);
  });
  if (idx.length) { Plotly.restyle(gd, {text: texts}, idx); }
  gd.setAttribute('READY_ATTR', String(idx.length));
})();
""".replace("READY_ATTR", READY_ATTR)

_STYLE = """
body { font-family: system-ui, sans-serif; color: #222; max-width: 1150px; margin: 1.5em auto;
       padding: 0 1em; }
table { border-collapse: collapse; font-size: 0.85em; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 2px 6px; }
th { background: #f3f3f3; }
td.r { text-align: right; }
p.note { color: #555; font-size: 0.9em; }
code { font-size: 0.9em; }
"""


def require_plotly() -> None:
    """An input error (before any work) when plotly, which only the page needs, is missing."""
    if importlib.util.find_spec("plotly") is None:
        raise InputError("command line", "--html", "needs plotly, which is not installed "
                         "(pip install 'plotly>=7.1'; make setup installs it)")


def write_page(s: Summary, path: str | Path) -> None:
    """Write the page, whole or not at all."""
    write_text_atomic(path, page_html(s))


def page_html(s: Summary) -> str:
    """The page's text."""
    from .report import DISAGREEMENT_ROWS, disagreement_table, near_singular_table, solver_table

    man = s.manifest
    esc = html.escape
    name = str(man.get("name"))
    status, verdict = s.status, s.verdict
    body = [f"<h1>Campaign {esc(name)}</h1>",
            f"<p>Store <code>{esc(s.store)}</code>, campaign file "
            f"<code>{esc(str(man.get('campaign_file')))}</code> (SHA-256 "
            f"<code>{esc(str(man.get('campaign_sha256'))[:16])}…</code>), created "
            f"{esc(str(man.get('created')))}; seeds {esc(str(man.get('seeds')))}; mechanism "
            f"kind {esc(s.data.kind)} (base case <code>{esc(str(man.get('case')))}</code>).</p>",
            "<ul>",
            f"<li>points: {len(s.point_ids)} ({status.count('valid')} valid, "
            f"{status.count('invalid')} invalid geometries)</li>",
            f"<li>verdicts (union of every run's Krawczyk-certified solutions): "
            f"{verdict.count('verified')} verified, {verdict.count('unverified')} "
            "unverified</li>", "</ul>"]
    if s.runs_left_out:
        body.append(f"<p class='note'>{s.runs_left_out} runs of points whose chunk is not "
                    "finished are left out (the store is partial).</p>")
    head, rows = solver_table(s)
    body += ["<h2>Per solver</h2>", _table(head, rows, "llrrrrrrllrr")]
    body += ["<h2>Maps</h2>", *_maps(s)]
    head, rows = near_singular_table(s)
    if rows:
        body += ["<h2>Near-singular points</h2>",
                 "<p>The points with the largest Jacobian condition number κ₂ among the "
                 "solutions found there (near the assembly-mode boundaries, where real "
                 "solutions meet):</p>",
                 _table(head, rows, "r" * (len(head) - 1) + "l")]
    head, rows, n_dis = disagreement_table(s)
    body += ["<h2>Disagreements</h2>",
             f"<p>{n_dis} points where ok runs differ in their solution or real counts, or a "
             "run missed a certified root.</p>"]
    if rows:
        body.append(_table(head, rows, "r" * (1 + len(s.fields)) + "llc"))
        if n_dis > DISAGREEMENT_ROWS:
            body.append(f"<p>… and {n_dis - DISAGREEMENT_ROWS} more.</p>")
    hover = json.dumps([hover_text(s, k) for k in range(len(s.point_ids))],
                       ensure_ascii=False).replace("</", "<\\/")
    return "\n".join(["<!DOCTYPE html>", "<html lang='en'>", "<head>",
                      "<meta charset='utf-8'>", f"<title>Campaign {esc(name)}</title>",
                      f"<style>{_STYLE}</style>", "</head>", "<body>",
                      f"<script>var RRS3BENCH_HOVER = {hover};</script>", *body,
                      "</body>", "</html>", ""])


def _table(head: list[str], rows: list[list[str]], align: str) -> str:
    """An HTML table; `align` has a letter a column: l, r, or c (code)."""
    out = ["<table>", "<tr>" + "".join(f"<th>{html.escape(h)}</th>" for h in head) + "</tr>"]
    for r in rows:
        cells = []
        for a, v in zip(align, r, strict=True):
            v = html.escape(v)
            cells.append(f"<td class='r'>{v}</td>" if a == "r" else
                         f"<td><code>{v}</code></td>" if a == "c" else f"<td>{v}</td>")
        out.append("<tr>" + "".join(cells) + "</tr>")
    return "\n".join(out + ["</table>"])


# ------------------------------------------------------------------------------ hover text


def hover_text(s: Summary, k: int) -> str:
    """Point k's hover text (plotly's subset of HTML): inputs, verdict, each label's runs."""
    esc = html.escape
    p = s.point_ids[k]
    lines = [f"<b>point {p}</b>"] + [f"{esc(f)} = {s.values[f][k]:.6g}" for f in s.fields]
    if s.status[k] == "invalid":
        lines.append(f"invalid geometry: {esc(_short(s.reason[k]))}")
    elif s.verdict[k] == "verified":
        lines.append(f"verified: {s.n_certified[k]} certified roots, {s.n_real[k]} real")
    else:
        lines.append(f"{esc(str(s.verdict[k]))}: {esc(_short(s.verdict_reason[k]))}")
    several = len(s.manifest.get("seeds", [])) > 1
    for lab in s.labels:
        runs = s.runs_at(lab, p)
        if not runs:
            lines.append(f"{esc(lab)}: not run")
            continue
        for r in runs:
            who = esc(f"{lab}/{r['seed']}" if several else lab)
            if r["status"] == "ok":
                lines.append(f"{who}: {r['n_solutions']} solutions, {r['n_real']} real")
            else:
                lines.append(f"{who}: {esc(r['status'])}: {esc(_short(r['message']))}")
        lp = s.at[lab][p]
        if lp.judged:
            most = " (most over the seeds)" if several and len(runs) > 1 else ""
            lines.append(f"{esc(lab)}: missed {lp.missed} certified roots, {lp.spurious} "
                         f"spurious{most}")
    return "<br>".join(lines)


def _short(msg: str | None) -> str:
    if not msg:
        return "–"
    line = str(msg).strip().splitlines()[0] if str(msg).strip() else "–"
    return line if len(line) <= MESSAGE_CHARS else line[:MESSAGE_CHARS - 1] + "…"


# ------------------------------------------------------------------------------ the maps


def page_figures(s: Summary) -> tuple[str, list[tuple[str, object, str | None]]]:
    """What the maps section shows: a sentence on the layout, then (title, plotly figure or
    None, note or None) per map."""
    import plotly.graph_objects as go  # only for --html

    lay = layout_of(s)
    if lay == "grid":
        fx, fy = grid_fields(s.manifest)
        return (f"A 2-D grid of {fx} × {fy}: each cell is centred on its grid values, one "
                "colour per whole count.", _grid_figures(go, s, Grid.of(s, fx, fy)))
    if lay == "line":
        return (f"The points along {s.fields[0]}." if s.fields else
                "The campaign varies no field: the points in order.", _line_figures(go, s))
    return (f"Not a 2-D grid ({len(s.fields)} fields vary): scatter plots over two of them, "
            "chosen with the menus above each plot; one colour per whole count.",
            _scatter_figures(go, s))


def _maps(s: Summary) -> list[str]:
    """The maps' HTML: a plot (or a sentence) each, with plotly.js inline once."""
    intro, figs = page_figures(s)
    out = [f"<p>{html.escape(intro)} A label's maps paint only the points where one of its "
           "ok runs met a verified point; a cross marks where it ran but could not be judged "
           "(no ok run, or the point is not verified); where it never ran, nothing is drawn. "
           "Hover a point for its inputs, verdict and runs.</p>"]
    first = True
    for _title, fig, note in figs:
        if note:
            out.append(f"<p class='note'>{_md_code(note)}</p>")
        if fig is None:
            continue
        out.append(fig.to_html(full_html=False, include_plotlyjs=first, config=CONFIG,
                               post_script=_POST_SCRIPT))
        first = False
    return out


def _md_code(text: str) -> str:
    """A sentence of maps.count_maps (Markdown backticks) as HTML."""
    parts = html.escape(text).split("`")
    return "".join(f"<code>{p}</code>" if k % 2 else p for k, p in enumerate(parts))


def _colourscale(colours: list[str]) -> list[list]:
    """A stepped colour scale: value i in [i − ½, i + ½] gets colours[i]."""
    n = len(colours)
    out: list[list] = []
    for k, c in enumerate(colours):
        out += [[k / n, c], [(k + 1) / n, c]]
    return out


def _layout(title: str, xt: str, yt: str, **kw) -> dict:
    """A plot's layout: white, axes titled, legend below; `kw` adds to or updates it."""
    out = dict(title=dict(text=html.escape(title), font=dict(size=14)), template="plotly_white",
               height=520, margin=dict(l=70, r=30, t=50, b=90),
               xaxis=dict(title=dict(text=html.escape(xt)), showgrid=False, zeroline=False),
               yaxis=dict(title=dict(text=html.escape(yt)), showgrid=False, zeroline=False),
               legend=dict(orientation="h", y=-0.18), hoverlabel=dict(align="left"))
    for key, value in kw.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key].update(value)
        else:
            out[key] = value
    return out


def _drawn(s: Summary, out: list[tuple]) -> Iterator:
    """The maps (maps.count_maps) with something to paint; a map without one gets its
    sentence appended to `out` in its place, so the page keeps the maps' order."""
    for m in count_maps(s):
        if m.value:
            yield m
        elif m.empty:
            out.append((m.title, None, m.empty))


def _grid_figures(go, s: Summary, grid: Grid) -> list[tuple]:
    """Heatmaps over the grid; per label its missed and spurious maps."""
    nx, ny = len(grid.xs), len(grid.ys)
    where = np.full((ny, nx), -1, dtype=int)         # point position of each cell, or -1
    where[grid.iy, grid.ix] = np.arange(len(s.point_ids))
    axis = {}
    for name, v in (("xaxis", grid.xs), ("yaxis", grid.ys)):
        t = centre_ticks(v)
        axis[name] = dict(tickmode="array", tickvals=t.tolist(), ticktext=tick_labels(t))
    out = []
    for m in _drawn(s, out):
        cls = m.classes
        cells = grid.cells(m.value, s.point_ids).T                     # (ny, nx)
        z = np.searchsorted(cls, np.nan_to_num(cells, nan=cls[0])).astype(object)
        z[np.isnan(cells)] = None
        traces = [go.Heatmap(
            x=grid.xs.tolist(), y=grid.ys.tolist(), z=z.tolist(), customdata=where.tolist(),
            zmin=-0.5, zmax=len(cls) - 0.5, colorscale=_colourscale(m.colours(cls)),
            hovertemplate="%{text}<extra></extra>", hoverongaps=True, name=m.quantity,
            colorbar=dict(title=dict(text=m.quantity), tickmode="array",
                          tickvals=list(range(len(cls))), ticktext=[str(c) for c in cls]))]
        traces += _crosses(go, s, m, lambda k: (grid.xs[grid.ix[k]], grid.ys[grid.iy[k]]))
        lay = _layout(m.title, grid.fx, grid.fy)
        for name, extra in axis.items():
            lay[name].update(extra)
        out.append((m.title, go.Figure(traces, lay), m.empty))
    return out


def _crosses(go, s: Summary, m: CountMap, at) -> list:
    """The points where a label ran but was not judged, as crosses (none for the real map)."""
    if not m.crossed:
        return []
    ks = [s.index(p) for p in m.crossed]
    xy = [at(k) for k in ks]
    return [go.Scatter(x=[float(a) for a, _ in xy], y=[float(b) for _, b in xy], mode="markers",
                       marker=dict(symbol="x", size=8, color="#333"), name=m.crossed_name,
                       showlegend=True, customdata=ks, hovertemplate="%{text}<extra></extra>")]


def _line_figures(go, s: Summary) -> list[tuple]:
    """One field (or none): the real count along it, and per quantity one plot with a line per
    label (gaps where the label was not judged)."""
    f = s.fields[0] if s.fields else "point"
    x = s.values[f] if s.fields else np.array(s.point_ids, dtype=float)
    order = np.argsort(x, kind="stable")
    xs = x[order].tolist()
    maps = count_maps(s)
    real = maps[0]
    out = []
    unverified = sum(1 for v in s.verdict if v != "verified")
    note = f"{unverified} points are not verified and not drawn." if unverified else None
    if real.value:
        cls = real.classes
        colours = dict(zip(cls, real_colours(cls), strict=True))
        y = [real.value.get(s.point_ids[k]) for k in order]
        traces = [go.Scatter(x=xs, y=y, mode="lines", line=dict(color="#bbb", width=1),
                             hoverinfo="skip", showlegend=False, connectgaps=False)]
        for c in cls:
            ks = [int(k) for k in order if real.value.get(s.point_ids[k]) == c]
            traces.append(go.Scatter(x=[float(x[k]) for k in ks], y=[c] * len(ks),
                                     mode="markers", name=f"{c} real",
                                     marker=dict(color=colours[c], size=8), customdata=ks,
                                     hovertemplate="%{text}<extra></extra>"))
        out.append((real.title, go.Figure(traces, _layout(real.title, f, real.quantity,
                                                          **_int_axis(cls))), note))
    elif real.empty:
        out.append((real.title, None, real.empty))
    for what in ("missed", "spurious"):
        ms = [m for m in maps[1:] if m.name.startswith(what + "-")]
        drawn = [m for m in ms if m.value]
        notes = [m.empty for m in ms if m.empty]
        title = ("certified roots missed" if what == "missed" else "spurious solutions") + \
            " per label (gaps: not judged)"
        if not drawn:
            if notes:
                out.append((title, None, " ".join(notes)))
            continue
        traces = []
        for m in drawn:
            y = [m.value.get(s.point_ids[k]) for k in order]
            traces.append(go.Scatter(x=xs, y=y, mode="lines+markers", name=m.name[len(what) + 1:],
                                     connectgaps=False, customdata=[int(k) for k in order],
                                     hovertemplate="%{text}<extra></extra>"))
            traces += _crosses(go, s, m, lambda k: (x[k], 0.0))
        cls = classes(v for m in drawn for v in m.value.values())
        out.append((title, go.Figure(traces, _layout(title, f, what, **_int_axis(cls))),
                    " ".join(notes) or None))
    return out


def _int_axis(cls: list[int]) -> dict:
    """A y axis of whole numbers."""
    top = max(cls, default=1)
    return {"yaxis": dict(tickformat="d", dtick=max(1, math.ceil(top / 10)), rangemode="tozero",
                          showgrid=True)}


def _scatter_figures(go, s: Summary) -> list[tuple]:
    """Scatter plots over two fields (menus pick them): a trace per whole count present."""
    fx, fy = default_axes(s)
    vals = {f: s.values[f] for f in s.fields}
    out = []
    for m in _drawn(s, out):
        cls = m.classes
        groups: list[tuple[str, list[int], dict]] = []
        for c, colour in zip(cls, m.colours(cls), strict=True):
            ks = [s.index(p) for p, v in m.value.items() if v == c]
            groups.append((f"{c} {'real' if m.name == 'real-count' else m.quantity}", ks,
                           dict(color=colour, size=7, line=dict(width=0.5, color="#555"))))
        if m.name == "real-count":
            rest = [k for k, v in enumerate(s.verdict) if v != "verified" and
                    s.status[k] != "invalid"]
            bad = [k for k, st in enumerate(s.status) if st == "invalid"]
            groups.append(("not verified", rest, dict(symbol="circle-open", color="#888")))
            groups.append(("invalid geometry", bad, dict(symbol="x", color="#888")))
        else:
            groups.append((m.crossed_name, [s.index(p) for p in m.crossed],
                           dict(symbol="x", size=8, color="#333")))
        groups = [g for g in groups if g[1]]
        traces = [go.Scatter(x=vals[fx][ks].tolist(), y=vals[fy][ks].tolist(), mode="markers",
                             name=name, marker=marker, customdata=ks,
                             hovertemplate="%{text}<extra></extra>")
                  for name, ks, marker in groups]
        menus = [_axis_menu(s, groups, "x", 0.0, fx), _axis_menu(s, groups, "y", 0.35, fy)]
        lay = _layout(m.title, fx, fy, updatemenus=menus, margin=dict(t=115))
        lay["title"].update(y=0.98, yref="container", yanchor="top")
        out.append((m.title, go.Figure(traces, lay), m.empty))
    return out


def _axis_menu(s: Summary, groups, axis: str, at: float, current: str) -> dict:
    """A drop-down that puts another field on an axis of a scatter."""
    buttons = [dict(label=f"{axis}: {f}", method="update",
                    args=[{axis: [s.values[f][ks].tolist() for _, ks, _ in groups]},
                          {f"{axis}axis.title.text": html.escape(f)}])
               for f in s.fields]
    return dict(buttons=buttons, direction="down", x=at, xanchor="left", y=1.2,
                yanchor="top", active=s.fields.index(current), showactive=True)
