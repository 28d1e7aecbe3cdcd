"""The campaign report's PNG maps, checked on their matplotlib objects: discrete colours with
whole-number colour bars, cells centred on the grid values (ticks on cell centres), blank where a
label never ran or the point is not verified, a sentence where a label missed nothing."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import pytest

from helpers import cli
from rrs3bench.campaign.execute import run_campaign, start_client
from rrs3bench.campaign.maps import Grid, count_maps, draw_grid_map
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


@pytest.fixture(scope="module")
def grid_store(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("stores")
    (tmp / "grid.toml").write_text(textwrap.dedent(GRID))
    camp = load_campaign(tmp / "grid.toml")
    st = Store(tmp / "grid")
    st.open_for(camp, {})
    client, cluster = start_client(None, 2)
    try:
        run_campaign(camp, st, client, progress=False, cluster=cluster)
    finally:
        client.close()
        cluster.close()
    return tmp / "grid"


@pytest.fixture(scope="module")
def grid_report(grid_store) -> Path:
    out = grid_store.parent / "report.md"
    r = cli("campaign", "report", str(grid_store), "-o", str(out))
    assert r.returncode == 0, r.stderr
    return out


def test_markdown_maps_discrete_centred_masked(grid_store, grid_report):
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
    md = grid_report.read_text(encoding="utf-8")
    assert "`sf`: no certified root missed at the 8 verified points it ran on." in md
    assert "![tb: certified roots missed (blank: not run)](report-missed-tb.png)" in md
    for name in ("real-count", "missed-tb", "spurious-tb"):
        assert (grid_report.parent / f"report-{name}.png").stat().st_size > 0
    assert not (grid_report.parent / "report-missed-sf.png").exists()
