"""The lateral law flown in localizer track ([lateral.track_weights], guidance.LOC_TRACK_LAW_TIME,
docs/autopilot.md 7.13): its design, when it flies, and the Table 2 landings it settles."""

from __future__ import annotations

import copy

import numpy as np
import pytest

from steepland.campaign.replay import loop_scenario
from steepland.cosim.closed_loop import Scenario, fly
from steepland.design import gains_dict, run_design
from steepland.ssp.scenarios import TABLE2
from steepland_autopilot import guidance as gd
from steepland_autopilot.autopilot import Autopilot


@pytest.fixture(scope="module")
def design():
    return run_design()


def test_track_law_is_tighter_on_the_offset_and_leaves_the_capture_alone(design):
    """The track law's aileron gain on the offset is larger than the approach law's (its
    [lateral.track_weights] y_m is smaller, tests/test_decrab_law.py checks its Q and margins);
    the approach law, whose He(1,2)/He(1,6) is eq 111's, is the gains file's `law`."""
    cfg = design.config
    assert cfg["lateral"]["track_weights"]["y_m"] < cfg["lateral"]["weights"]["y_m"]
    lat, trk = design.laws["lateral"], design.laws["lateral_track"]
    iy = lat.axis.index("y'")
    assert abs(trk.He[0, iy]) > 1.5 * abs(lat.He[0, iy])
    assert np.array_equal(np.asarray(gains_dict(design)["lateral"]["law"]["He"]), lat.He)


def test_with_a_track_law_the_path_is_replanned_up_to_its_start_only(design):
    """With a track law the capture path's re-plans stop at LOC_TRACK_LAW_TIME (a re-plan moves
    the path to the aircraft, where the tighter loop has nothing to pull against); without one
    (another airframe's design) all of LOC_REPLAN_TIMES are flown."""
    ap = Autopilot(gains=gains_dict(design))
    assert ap._replan_times == tuple(k for k in gd.LOC_REPLAN_TIMES if k <= gd.LOC_TRACK_LAW_TIME)
    assert ap._replan_times[-1] == gd.LOC_TRACK_LAW_TIME and len(ap._replan_times) < len(gd.LOC_REPLAN_TIMES)
    g = copy.deepcopy(gains_dict(design))
    del g["lateral"]["law_track"]
    assert Autopilot(gains=g)._replan_times == gd.LOC_REPLAN_TIMES


def test_track_law_flies_from_its_start_time_only(design):
    """The default landing with the track law's gains set equal to the approach law's flies
    identically up to LOC_TRACK_LAW_TIME capture time constants after the capture, and
    otherwise from then on."""
    g = gains_dict(design)
    same = copy.deepcopy(g)
    same["lateral"]["law_track"] = copy.deepcopy(same["lateral"]["law"])
    a, b = fly(Scenario(), gains=g), fly(Scenario(), gains=same)
    ap = a.autopilot
    t_on = ap.t_engage_lat + gd.LOC_TRACK_LAW_TIME * ap.loc_tau
    i = int(np.searchsorted(a.t, t_on))
    aileron_a, aileron_b = np.asarray(a.truth["aileron"]), np.asarray(b.truth["aileron"])
    assert np.array_equal(aileron_a[:i], aileron_b[:i])
    assert not np.array_equal(aileron_a[i:i + 20], aileron_b[i:i + 20])
    assert a.touchdown["happened"] and abs(a.touchdown["y"]) < 3.0


@pytest.mark.parametrize("seed", [3, 4])
def test_table2_cross_wind_high_turbulence_captures_settle_within_40_s(seed):
    """Table 2 row 15 (cross wind from the right, high turbulence), in process. Seed 3: the MLS
    azimuth bias puts the indicated line 2.8 m to the approach side, and with the re-plans on to
    14 tau a gust's stall 2.3 m short of it was taken back at 0.3 m/s (40.75 s through FMI);
    seed 4: the gusts carried the aircraft 2.6 m beyond a line 1 m to the far side (50.95 s,
    3.59 m). In process without the track law 40.75 s and 50.90 s / 3.59 m; with it both settle
within 40 s (docs/autopilot.md 7.13)."""
    p = {**TABLE2[14].parameters(), "wind.seed": seed, "sensors.seed": seed + 1_000_003}
    f = fly(loop_scenario(p)).figures()
    assert f["lateral_settling_time"] <= 40.0 and f["lateral_overshoot"] <= 3.0, (seed, f)
