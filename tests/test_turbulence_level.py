"""The turbulence the aircraft measures on the glideslope and the landing's margins for it
(fmus/autopilot/turbulence_level.py, docs/autopilot.md sec. 8.12): the level's mapping, off
by default, bad constants refused, the measure separating Table 2's turbulence levels in
flight, and the flare path rebuilt on the lowered sink rate only when the level is up."""

from __future__ import annotations

import copy
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from flare_sink_estimate import _row_scenario  # noqa: E402

from steepland.cosim.closed_loop import fly  # noqa: E402
from steepland.design.pipeline import TURBULENCE_MARGIN_KEYS  # noqa: E402
from steepland_autopilot.autopilot import load_gains  # noqa: E402
from steepland_autopilot.turbulence_level import TurbulenceLevel  # noqa: E402

ON = {"flare_turbulence_rms_low": 0.25, "flare_turbulence_rms_high": 0.35, "flare_turbulence_sink_cut": 0.3}


def test_off_unless_the_design_file_sets_it():
    g = load_gains()["guidance"]
    # the design file sets the band and the integral's factor (sec. 8.17), no path margin
    path_margins = ("flare_turbulence_sink_cut", "flare_turbulence_height_rise", "flare_turbulence_aim_shift")
    assert not any(k in g for k in path_margins)
    assert {k for k in TURBULENCE_MARGIN_KEYS if k in g} == {
        "flare_turbulence_rms_low", "flare_turbulence_rms_high", "flare_turbulence_integral_factor"}
    off = {k: v for k, v in g.items() if k not in ("flare_turbulence_integral_factor", "flare_integral_gust_hold")}
    t = TurbulenceLevel(off)
    for _ in range(10):
        t.update(1.0)
    assert not t.active and t.level == 0.0
    assert t.flare_height(45.0) == 45.0 and t.integral_scale() == 1.0
    assert TurbulenceLevel(g).active         # the gust hold, on since session 26 (sec. 8.20)
    assert not TurbulenceLevel(dict(g, flare_integral_gust_hold=0.0)).active   # factor 1, sec. 8.17
    on = TurbulenceLevel(dict(g, flare_turbulence_integral_factor=0.5))
    on.update(1.0)
    assert on.active and on.level == 1.0 and on.flare_height(45.0) == 45.0
    assert on.landing(45.0, 0.64, 380.0) == (45.0, 0.64, 380.0)
    # the margins without a band, or a band without margins, stay off too
    assert not TurbulenceLevel({"flare_turbulence_sink_cut": 0.3}).active
    assert not TurbulenceLevel({"flare_turbulence_rms_low": 0.2, "flare_turbulence_rms_high": 0.3}).active


def test_level_is_the_rms_mapped_linearly_between_the_band():
    t = TurbulenceLevel(dict(ON, flare_turbulence_height_rise=10.0, flare_turbulence_aim_shift=-20.0))
    assert t.rms == 0.0 and t.level == 0.0
    for w in (0.3, -0.3, 0.3, -0.3):
        t.update(w)
    assert t.rms == pytest.approx(0.3) and t.level == pytest.approx(0.5)
    assert t.landing(45.0, 0.64, 380.0) == pytest.approx((50.0, 0.49, 370.0))
    for _ in range(100):
        t.update(1.0)
    assert t.level == 1.0
    assert t.landing(45.0, 0.64, 380.0) == pytest.approx((55.0, 0.34, 360.0))
    t.reset()
    assert t.samples == 0 and t.level == 0.0
    # the sink rate is never cut below 0.1 m/s
    assert TurbulenceLevel(dict(ON, flare_turbulence_sink_cut=2.0)).landing(45.0, 0.64, 380.0)[1] == 0.64
    big = TurbulenceLevel(dict(ON, flare_turbulence_sink_cut=2.0))
    big.update(1.0)
    assert big.landing(45.0, 0.64, 380.0)[1] == pytest.approx(0.1)


@pytest.mark.parametrize("key, value", [("flare_turbulence_sink_cut", -0.1), ("flare_turbulence_rms_high", math.nan),
                                        ("flare_turbulence_aim_shift", math.inf),
                                        ("flare_turbulence_integral_factor", -0.5)])
def test_bad_constants_are_refused_by_name(key, value):
    with pytest.raises(ValueError, match=key):
        TurbulenceLevel(dict(ON, **{key: value}))


def _landing(row: int, guidance: dict):
    g = copy.deepcopy(load_gains())
    g["guidance"].update(guidance)
    scn = _row_scenario(row, 1.0, {})
    scn.seed, scn.sensor_seed = 1, 1001
    return fly(scn, gains=g)


def test_the_measure_separates_the_turbulence_and_lowers_the_path_in_high_turbulence():
    calm, high = _landing(1, ON), _landing(3, ON)
    t_calm, t_high = calm.autopilot.turb, high.autopilot.turb
    # on the glideslope track for over 40 s in both (10 samples a second)
    assert t_calm.samples > 400 and t_high.samples > 400
    # the calm row reads the estimate's own noise, below the band; the paper's high level above it
    assert t_calm.rms < 0.15 < 0.3 < t_high.rms
    assert t_calm.level == 0.0 and t_high.level == 1.0
    nominal = load_gains()
    assert calm.autopilot.flare is calm.autopilot._flare_nominal
    assert high.autopilot.v_td == pytest.approx(0.34)
    assert high.autopilot.flare.v_td == pytest.approx(0.34)
    assert high.autopilot.flare.aim_x == nominal["guidance"]["flare_aim_x"]
    assert any("turbulence measured" in n for n in high.notes)
    assert not any("turbulence measured" in n for n in calm.notes)
    assert calm.touchdown["happened"] and high.touchdown["happened"]


def test_a_margin_with_no_flare_path_is_refused_when_the_autopilot_is_made():
    from steepland_autopilot.autopilot import Autopilot
    g = copy.deepcopy(load_gains())
    g["guidance"].update(ON, flare_turbulence_height_rise=10.0)   # ends below the runway at full level
    with pytest.raises(ValueError, match="flare_turbulence_.*no path"):
        Autopilot(g)
    g["guidance"]["flare_turbulence_height_rise"] = 0.0
    assert Autopilot(g).turb.active


def test_gust_share_scales_only_the_turbulence_part_of_the_flare_feed_forward():
    """flare_turbulence_gust_share (docs/md11-data.md, session 26, md11pc): absent (1), the
    feed-forward's turbulence share is flare_gust_turbulence_factor in every landing; set, it
    goes linearly with the measured level to that factor times the share, for one landing
    (FlareControl.reset puts it back); the model-lift part is not touched."""
    import numpy as np

    from steepland_autopilot.flare_control import FlareControl

    g = dict(load_gains()["guidance"], flare_gust_turbulence_factor=0.5)
    assert TurbulenceLevel(g).gust_share_scale() == 1.0
    t = TurbulenceLevel(dict(ON, flare_turbulence_sink_cut=0.0, flare_turbulence_gust_share=0.0))
    assert t.active and t.gust_share_scale() == 1.0
    for w in (0.3, -0.3):
        t.update(w)
    assert t.level == pytest.approx(0.5) and t.gust_share_scale() == pytest.approx(0.5)
    dHw = np.array([[0.0, 0.5], [0.0, 0.0], [0.0, 0.0]])
    est, lift = np.array([0.0, 1.0]), np.array([0.0, 0.3])
    plain, scaled = FlareControl(g, 0.1), FlareControl(g, 0.1)
    scaled.scale_turbulence_share(0.0)
    assert scaled.turb_factor == 0.0 and plain.turb_factor == 0.5
    u_plain, u_scaled = plain.gust_command(dHw, est, lift)[0], scaled.gust_command(dHw, est, lift)[0]
    assert u_scaled == FlareControl(g, 0.1).gust_command(dHw, np.zeros(2), lift)[0] != u_plain
    scaled.reset()
    assert scaled.turb_factor == 0.5
    with pytest.raises(ValueError, match="flare_turbulence_gust_share"):
        TurbulenceLevel(dict(ON, flare_turbulence_gust_share=-1.0))
