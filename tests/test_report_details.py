"""Report details: which markers get a zoom inset, pose titles without round-off noise, and
which run the report names as limiting the agreement."""

from __future__ import annotations

import numpy as np

from rrs3bench.model.case import load_case
from rrs3bench.report.builder import _centre_text, _limiting_run, _title
from rrs3bench.report.figures import crowded_region


def test_zoom_goes_to_the_closest_group():
    # three real values 0.005 apart (as default's w9 near -0.12) and a looser pair far away
    z = np.array([-0.1195, -0.1136, -0.1094, 0.2 - 0.46j, 0.21 - 0.5j, 2.1 + 0.07j])
    x0, x1, y0, y1 = crowded_region(z)
    assert x0 < -0.1195 and x1 > -0.1094 and y0 < 0 < y1
    assert x1 < 0.0                                     # not the pair near 0.2 - 0.5i
    assert crowded_region(np.array([0, 1, 2, 3j])) is None
    assert crowded_region(np.array([0.5, 0.5, 0.5])) is None   # one value found by many runs


def test_centre_in_titles_shows_round_off_as_zero():
    assert _centre_text([2.368e-15, -0.04555, 0.45], 0.6) == "0, -0.04555, 0.45"


def test_the_run_that_limits_the_agreement_is_named():
    agree = {("phcpy", "sylvester"): 14.2, ("bertini", "phcpy"): 10.4,
             ("bertini", "sylvester"): 10.5, ("homotopy", "phcpy"): 13.7,
             ("homotopy", "sylvester"): 13.8, ("bertini", "homotopy"): 10.4}
    text = _limiting_run(agree)
    assert text.startswith("The agreement is limited by `bertini`: ") and "10.5 digits" in text
    assert "at least 13.7" in text
    # two runs, or no run clearly behind: nothing to say
    assert _limiting_run({("a", "b"): 9.0}) is None
    assert _limiting_run({("a", "b"): 13.0, ("a", "c"): 12.5, ("b", "c"): 13.2}) is None


def test_titles_say_what_the_report_is_about():
    assert _title(load_case("t2")) == ("t2: forward kinematics of a 3-RRS parallel manipulator, "
                                       "cross-validated")
    assert _title(load_case("noon-3")) == ("noon-3: a polynomial system of 3 equations in 3 "
                                           "variables, cross-validated")
