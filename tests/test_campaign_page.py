"""`campaign report --html`: the page loaded in a real headless browser (Debian's chromium) from
disk, with no network: no console message, every plot drawn, hover texts with the point's
inputs, verdict and runs, a screenshot that is not blank. The maps checked on their objects:
discrete colours with whole-number colour bars, cells centred on the grid values, blank where a
label never ran (plotly traces for the page, matplotlib figures for the Markdown report's PNGs),
lines and scatters for campaigns that are not 2-D grids, and bad --html paths."""

from __future__ import annotations

import json
import os
import shutil
import signal
import subprocess
import tempfile
import textwrap
from pathlib import Path

import numpy as np
import pytest

from helpers import cli
from rrs3bench.campaign.execute import run_campaign, start_client
from rrs3bench.campaign.maps import Grid, count_maps, draw_grid_map, real_colours
from rrs3bench.campaign.page import READY_ATTR, page_figures
from rrs3bench.campaign.spec import load_campaign
from rrs3bench.campaign.summary import summarise
from rrs3bench.store.parquet import Store

# sf (sylvester, float) on the first 8 points only: those are verified, the last 4 are not (tb's
# runs certify nothing). tb (test-batch, a toy whose one candidate is the base points) runs
# everywhere: it misses all 16 roots and its candidate is spurious where the point is verified,
# and cannot be judged on the 4 others. test-raise errs at point 0.
GRID = """
name = "page"
case = "default"
solvers = ["sf=sylvester", "tb=test-batch", "test-raise"]
options = ["sf.method=float"]
in_process = ["test-raise"]
chunk = 6
[grid]
q1_deg = [20, 80, 4]
q2_deg = [40, 100, 3]
[subset]
sf = {first = 8}
test-raise = {first = 1}
"""
LINE = """
name = "line"
case = "default"
solvers = ["sf=sylvester", "tb=test-batch"]
options = ["sf.method=float"]
chunk = 4
[grid]
q1_deg = [20, 80, 7]
[subset]
tb = {every = 3}
"""
SAMPLE = """
name = "sample"
case = "default"
solvers = ["sf=sylvester", "tb=test-batch"]
options = ["sf.method=float"]
seeds = [1, 2]
chunk = 5
[sample]
count = 10
seed = 7
upper_links = {relative = 0.1}
q1_deg = {uniform = [-90, 90]}
q2_deg = {uniform = [-90, 90]}
[subset]
tb = {every = 2}
"""

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                  "--no-first-run", "--disable-background-networking",
                  "--disable-component-update", "--disable-sync"]

# Appended to a copy of the page: hovers each plot at each (x, y) and writes what the hover
# labels say into the DOM (out[point][plot]), for --dump-dom.
PROBE = """
<script>
window.addEventListener('load', function () {
  var out = AT.map(function (at) {
    return Array.from(document.querySelectorAll('.plotly-graph-div'), function (gd) {
      Plotly.Fx.hover(gd, {xval: at[0], yval: at[1]}, 'xy');
      var h = gd.querySelector('.hoverlayer');
      var text = h ? h.textContent : '';
      Plotly.Fx.unhover(gd);
      return text;
    });
  });
  var pre = document.createElement('pre');
  pre.id = 'rrs3bench-probe';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>
"""


@pytest.fixture(scope="module")
def stores(tmp_path_factory) -> dict[str, Path]:
    """The three small campaigns, run on one LocalCluster."""
    tmp = tmp_path_factory.mktemp("stores")
    client, cluster = start_client(None, 2)
    out = {}
    try:
        for name, text in (("grid", GRID), ("line", LINE), ("sample", SAMPLE)):
            (tmp / f"{name}.toml").write_text(textwrap.dedent(text))
            camp = load_campaign(tmp / f"{name}.toml")
            st = Store(tmp / name)
            st.open_for(camp, {})
            run_campaign(camp, st, client, progress=False, cluster=cluster)
            out[name] = tmp / name
    finally:
        client.close()
        cluster.close()
    return out


@pytest.fixture(scope="module")
def grid_store(stores) -> Path:
    return stores["grid"]


@pytest.fixture(scope="module")
def grid_page(grid_store) -> Path:
    out = grid_store.parent / "page.html"
    r = cli("campaign", "report", str(grid_store), "--html", str(out), "-o",
            str(grid_store.parent / "report.md"))
    assert r.returncode == 0, r.stderr
    return out


def _chromium() -> str | None:
    return shutil.which("chromium") or (
        "/usr/bin/chromium" if os.access("/usr/bin/chromium", os.X_OK) else None)


def _browse(url: str, *extra: str) -> tuple[str, str]:
    """Run headless chromium on a page with a fresh profile: (stdout, stderr). The whole
    process group is killed if it does not finish."""
    exe = _chromium()
    if exe is None:
        pytest.skip("chromium not found (make setup installs Debian's chromium)")
    with tempfile.TemporaryDirectory(prefix="rrs3bench-chromium.") as profile:
        proc = subprocess.Popen([exe, *CHROMIUM_FLAGS, f"--user-data-dir={profile}",
                                 "--enable-logging=stderr", "--v=0", *extra, url],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                                start_new_session=True)
        try:
            out, err = proc.communicate(timeout=180)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
            raise
    return out, err


def _console(err: str) -> list[str]:
    """The page's console messages in chromium's log (any is a failure: the page logs none)."""
    return [line for line in err.splitlines() if ":CONSOLE" in line or "Uncaught" in line]


def _check_dom(page: Path, at: list[tuple[float, float]]) -> list[list[str]]:
    """Load a copy of the page with the hover probe and check that every plot was drawn: the
    hover text of each plot at each point of `at`."""
    probe = page.with_name(page.stem + "-probe.html")
    probe.write_text(page.read_text(encoding="utf-8") + PROBE.replace("AT", json.dumps(at)),
                     encoding="utf-8")
    dom, err = _browse(probe.as_uri(), "--dump-dom", "--virtual-time-budget=5000")
    assert not _console(err), _console(err)
    n_divs = dom.count('class="plotly-graph-div')
    assert n_divs > 0
    assert dom.count('class="plot-container plotly"') == n_divs      # plotly drew each one
    assert dom.count('class="main-svg"') >= n_divs
    assert dom.count(f'{READY_ATTR}="') == n_divs                    # hover texts handed over
    start = dom.index('<pre id="rrs3bench-probe">') + len('<pre id="rrs3bench-probe">')
    raw = dom[start:dom.index("</pre>", start)]
    import html

    return json.loads(html.unescape(raw))


@pytest.mark.slow
def test_grid_page_in_headless_chromium(grid_page, tmp_path):
    shot = tmp_path / "page.png"
    _, err = _browse(grid_page.as_uri(), f"--screenshot={shot}", "--window-size=1200,900",
                     "--virtual-time-budget=5000")
    assert not _console(err), _console(err)
    from PIL import Image

    px = np.asarray(Image.open(shot).convert("RGB")).reshape(-1, 3)
    colours, counts = np.unique(px, axis=0, return_counts=True)
    assert len(colours) > 50                                  # text, tables, a plot: not blank
    assert counts.max() < 0.9 * len(px)
    # the real-count map's colours (6 and 8 real) are on screen
    present = {"#{:02x}{:02x}{:02x}".format(*c): n for c, n in zip(colours, counts, strict=True)}
    assert sum(present.get(c, 0) for c in real_colours([6, 8])) > 2000
    # the same text on every map of the grid (real count; sf missed, sf spurious, all 0; tb
    # missed, tb spurious): at (40, 40), point 3, verified with 8 real; at (80, 100), point 11,
    # not verified and sf never ran there (blank cells that still explain themselves); at
    # (20, 40), point 0, test-raise's error run
    hover = _check_dom(grid_page, [(40, 40), (80, 100), (20, 40)])
    assert [len(h) for h in hover] == [5, 5, 5]
    for text in hover[0]:
        for part in ("point 3", "q1_deg = 40", "q2_deg = 40",
                     "verified: 16 certified roots, 8 real", "sf: 16 solutions, 8 real",
                     "tb: 1 solutions, 1 real", "tb: missed 16 certified roots, 1 spurious",
                     "test-raise: not run"):
            assert part in text, (part, text)
    assert all("point 11" in h and "unverified" in h and "sf: not run" in h for h in hover[1])
    assert all("test-raise: error: RuntimeError: test-raise was asked to fail" in h
               for h in hover[2])


def test_page_is_self_contained(grid_page):
    text = grid_page.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    assert "<script src" not in text and "<link" not in text        # nothing to fetch
    assert text.count("plotly.js v") == 1                           # the library inline, once
    assert "Near-singular points" in text and "<table>" in text


def test_grid_page_figures_discrete_and_blank_where_not_run(grid_store):
    s = summarise(grid_store)
    intro, figs = page_figures(s)
    assert "2-D grid" in intro
    by = {title: (fig, note) for title, fig, note in figs}
    real, _ = by["certified real solutions (blank: not verified)"]
    hm = real.data[0]
    assert hm.type == "heatmap"
    assert list(hm.x) == [20, 40, 60, 80] and list(hm.y) == [40, 70, 100]   # cells centred
    assert list(hm.colorbar.ticktext) == ["6", "8"] and list(hm.colorbar.tickvals) == [0, 1]
    assert (hm.zmin, hm.zmax) == (-0.5, 1.5)
    z = np.array(hm.z, dtype=object)                       # rows: q2_deg, columns: q1_deg
    assert z[2, 2] is None and z[2, 3] is None             # points 8..11 not verified: blank
    assert z[0, 1] == 1 and z[1, 1] == 0                   # point 3: 8 real, point 4: 6 real
    sf, note = by["sf: certified roots missed (blank: not run)"]
    z = np.array(sf.data[0].z, dtype=object)
    assert list(sf.data[0].colorbar.ticktext) == ["0"]
    assert [z[k % 3, k // 3] for k in range(12)] == [0] * 8 + [None] * 4
    assert "no certified root missed at the 8 verified points" in note
    tb, _ = by["tb: certified roots missed (blank: not run)"]
    assert list(tb.data[0].colorbar.ticktext) == ["16"]
    crosses = tb.data[1]
    assert crosses.marker.symbol == "x"
    assert sorted(zip(crosses.x, crosses.y, strict=True)) == [(60, 100), (80, 40), (80, 70),
                                                              (80, 100)]
    assert "`test-raise`: no maps" in by["test-raise: certified roots missed (blank: not run)"][1]


def test_markdown_maps_discrete_centred_masked(grid_store, grid_page):
    s = summarise(grid_store)
    grid = Grid.of(s, "q1_deg", "q2_deg")
    maps = {m.name: m for m in count_maps(s)}
    import matplotlib.pyplot as plt

    for name, ticks in (("real-count", ["6", "8"]), ("missed-tb", ["16"]),
                        ("spurious-tb", ["1"])):
        drawn = draw_grid_map(grid, s, maps[name])
        try:
            labels = [t.get_text() for t in drawn.colorbar.ax.get_yticklabels()]
            assert labels == ticks                                 # one per whole count
            assert all(float(t) == int(t) for t in drawn.colorbar.get_ticks())
            assert len(drawn.colorbar.cmap.colors) == len(ticks)   # discrete colours
            ax = drawn.figure.axes[0]
            assert set(ax.get_xticks()) <= {20.0, 40.0, 60.0, 80.0}    # ticks on cell centres
            assert set(ax.get_yticks()) <= {40.0, 70.0, 100.0}
            edges = drawn.mesh.get_coordinates()
            assert np.allclose(edges[0, :, 0], [10, 30, 50, 70, 90])
            mask = np.ma.getmaskarray(drawn.mesh.get_array()).reshape(3, 4)   # (q2, q1)
            blank = [bool(mask[k % 3, k // 3]) for k in range(12)]
            assert blank == [False] * 8 + [True] * 4, name         # points 8..11: blank
        finally:
            plt.close(drawn.figure)
    # nothing missed: a sentence, not a solid field
    assert maps["missed-sf"].empty.startswith("`sf`: no certified root missed")
    md = (grid_page.parent / "report.md").read_text(encoding="utf-8")
    assert "`sf`: no certified root missed at the 8 verified points it ran on." in md
    assert "![tb: certified roots missed (blank: not run)](report-missed-tb.png)" in md
    for name in ("real-count", "missed-tb", "spurious-tb"):
        assert (grid_page.parent / f"report-{name}.png").stat().st_size > 0
    assert not (grid_page.parent / "report-missed-sf.png").exists()


def test_line_and_scatter_layouts(stores):
    s = summarise(stores["line"])
    intro, figs = page_figures(s)
    assert intro.startswith("The points along q1_deg")
    real = figs[0][1]
    assert {t.type for t in real.data} == {"scatter"}
    assert [t.name for t in real.data[1:]] == [f"{c} real" for c in sorted(
        {n for n in s.n_real if n is not None})]
    missed = next(f for t, f, _ in figs if t.startswith("certified roots missed"))
    tb = next(t for t in missed.data if t.name == "tb")
    ran = [y is not None for y in tb.y]
    assert ran == [k % 3 == 0 for k in range(7)]            # gaps where tb did not run
    s = summarise(stores["sample"])
    intro, figs = page_figures(s)
    assert intro.startswith("Not a 2-D grid (5 fields vary)")
    real = figs[0][1]
    assert real.layout.xaxis.title.text == "q1_deg" and real.layout.yaxis.title.text == "q2_deg"
    menus = real.layout.updatemenus
    assert [b.label for b in menus[0].buttons] == [f"x: {f}" for f in s.fields]
    assert sum(len(t.x) for t in real.data) == 10
    tb = next(f for t, f, _ in figs if t.startswith("tb: certified roots missed"))
    assert sum(len(t.x) for t in tb.data) == 5              # only where tb ran (every 2nd)
    out = stores["sample"].parent / "sample.md"
    r = cli("campaign", "report", str(stores["sample"]), "-o", str(out))
    assert r.returncode == 0, r.stderr
    assert "No PNG maps: the points are not a 2-D grid" in out.read_text(encoding="utf-8")


@pytest.mark.slow
def test_line_and_scatter_pages_in_headless_chromium(stores, tmp_path):
    line, sample = summarise(stores["line"]), summarise(stores["sample"])
    for name, at in (("line", (line.values["q1_deg"][0], line.n_real[0])),
                     ("sample", (sample.values["q1_deg"][0], sample.values["q2_deg"][0]))):
        page = tmp_path / f"{name}.html"
        r = cli("campaign", "report", str(stores[name]), "--html", str(page))
        assert r.returncode == 0, r.stderr
        hover = _check_dom(page, [at])[0]
        assert any("point 0" in h and "q1_deg = " in h and "sf:" in h for h in hover), hover


def test_bad_html_paths_are_one_line_errors_and_write_nothing(grid_store, tmp_path):
    (tmp_path / "afile").write_text("x")
    cases = [(str(tmp_path), "is a folder"),
             (str(tmp_path / "afile" / "p.html"), "is a file, not a folder")]
    for arg, why in cases:
        r = cli("campaign", "report", str(grid_store), "--html", arg, "-o",
                str(tmp_path / "r.md"))
        assert r.returncode == 2, r.stderr
        lines = r.stderr.strip().splitlines()
        assert len(lines) == 1 and "--html" in lines[0] and why in lines[0], r.stderr
    same = tmp_path / "same.html"
    r = cli("campaign", "report", str(grid_store), "--html", str(same), "-o", str(same))
    assert r.returncode == 2 and "--html" in r.stderr and "-o" in r.stderr
    r = cli("campaign", "report", str(tmp_path), "--html", str(tmp_path / "p.html"))
    assert r.returncode == 2 and "not a campaign store" in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["afile"]     # nothing half-written
