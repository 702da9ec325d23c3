"""The lateral law flown from the decrab on ([lateral.decrab_weights], docs/autopilot.md 7.10)
and the rudder-moment noise option of the lateral filter's design (7.10)."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from steepland.cosim.closed_loop import Scenario, fly
from steepland.design import gains_dict, load_config, run_design
from steepland.design.kalman import DEG, lateral_filter_model
from steepland.design.report import loop_margins
from steepland_autopilot import guidance as gd


@pytest.fixture(scope="module")
def design():
    return run_design()


@pytest.mark.parametrize("law, table, state, weight", [("lateral_decrab", "decrab_weights", "p", "p_dps"),
                                                       ("lateral_track", "track_weights", "y'", "y_m")])
def test_phase_law_is_the_lateral_law_with_its_weights(design, law, table, state, weight):
    """The decrab law's (track law's) Q is [lateral.weights] with [lateral.decrab_weights]
    ([lateral.track_weights], docs/autopilot.md 7.13) replaced: only the roll-rate (offset)
    entry differs, by the Bryson factors of the two weights; its loop is stable with margins
    (implemented loop, aileron) of at least 10 dB and 45 deg; the gains file holds it."""
    cfg = design.config
    lat, dec = design.laws["lateral"], design.laws[law]
    ip = lat.axis.index(state)
    diff = np.argwhere(~np.isclose(lat.Q, dec.Q, rtol=1e-12, atol=0.0))
    assert {tuple(d) for d in diff} == {(ip, ip)}
    ratio = (cfg["lateral"]["weights"][weight] / cfg["lateral"][table][weight]) ** 2
    assert dec.Q[ip, ip] / lat.Q[ip, ip] == pytest.approx(ratio, rel=1e-12)
    assert np.max(np.abs(dec.closed_loop_eigenvalues)) < 1.0
    ail = loop_margins(design, law)[0]
    assert ail["input"] == "delta_A" and ail["gm_db"] > 10.0 and ail["pm_deg"] > 45.0
    g = gains_dict(design)
    assert np.allclose(g["lateral"]["law_" + law.split("_")[1]]["He"], dec.He, rtol=0, atol=0)


@pytest.mark.parametrize("table, key", [("decrab_weights", "p_dsp"), ("track_weights", "ym")])
def test_unknown_phase_law_weight_is_refused(table, key):
    """A misspelt weight of the decrab law or of the track law (docs/autopilot.md 7.13)."""
    cfg, _ = load_config()
    cfg = copy.deepcopy(cfg)
    cfg["lateral"][table] = {key: 3.0}
    with pytest.raises(ValueError, match=rf"{table}\] \['{key}'\]"):
        run_design(cfg)


def test_decrab_law_flies_from_the_decrab_only(design):
    """The default landing with the decrab law's gains set equal to the approach law's lands
    elsewhere than with the design's decrab law, and identically up to the decrab."""
    g = gains_dict(design)
    same = copy.deepcopy(g)
    same["lateral"]["law_decrab"] = copy.deepcopy(same["lateral"]["law"])
    a, b = fly(Scenario(), gains=g), fly(Scenario(), gains=same)
    mode = np.asarray(a.ap["lateral_mode"])
    i = int(np.flatnonzero(mode == gd.LAT_DECRAB)[0])
    assert np.array_equal(np.asarray(a.truth["phi"])[:i], np.asarray(b.truth["phi"])[:i])
    assert a.touchdown["phi"] != b.touchdown["phi"]
    assert abs(a.touchdown["y"]) < 3.0 and abs(a.touchdown["phi"]) < 5.0 * DEG


def test_rudder_moment_noise_adds_the_rudder_effect_column(design):
    cfg = copy.deepcopy(design.config)
    base = lateral_filter_model(design.dp, cfg)
    cfg["lateral"]["filter"]["process"]["rudder_moment_noise_deg"] = 2.0
    fm = lateral_filter_model(design.dp, cfg)
    assert fm.G.shape[1] == base.G.shape[1] + 1
    ir = fm.index("delta_R")
    col = fm.A[:, ir] * 2.0 * DEG
    col[ir] = 0.0
    assert np.array_equal(fm.G[:, -1], col)
    assert np.array_equal(fm.G[:, :-1], base.G)
    assert np.any(col != 0.0)


def test_another_airframe_keeps_one_lateral_law():
    """The decrab and track weights were chosen on the B-737's landings: the MD-11's design (its
    own file sets none) has neither phase law, and its gains file neither."""
    md11 = run_design(aircraft="md11")
    assert "lateral_decrab" not in md11.laws and "lateral_track" not in md11.laws
    lat = gains_dict(md11)["lateral"]
    assert "law_decrab" not in lat and "law_track" not in lat
