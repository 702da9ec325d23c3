"""The longitudinal law flown in glideslope track ([longitudinal.track_weights], [guidance]
gs_track_law_time; docs/autopilot.md 7.16): its design, when it flies, and the Table 2
landings it settles."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from steepland.analysis.metrics import landing_metrics
from steepland.campaign.replay import table2_scenario
from steepland.cosim.closed_loop import Scenario, fly
from steepland.design import gains_dict, load_config, run_design
from steepland.design.pipeline import aircraft_config
from steepland.design.report import loop_margins

H_TRACK = 0.75  # m: the track law's glideslope-error weight chosen in 7.16
START = 3.0  # capture time constants after the glideslope capture


def _config(track: bool) -> dict:
    cfg = copy.deepcopy(load_config()[0])
    cfg["longitudinal"].pop("track_weights", None)
    cfg["guidance"].pop("gs_track_law_time", None)
    if track:
        cfg["longitudinal"]["track_weights"] = {"h_m": H_TRACK}
        cfg["guidance"]["gs_track_law_time"] = START
    return cfg


@pytest.fixture(scope="module")
def designs():
    return run_design(_config(False)), run_design(_config(True))


def test_track_law_is_the_longitudinal_law_with_a_tighter_glideslope_error(designs):
    """Its Q differs from the approach law's in the h_gs entry only, by the Bryson factor of the
    two weights; the glideslope-error gains grow; its loop (implemented, at the elevator) keeps
    at least 10 dB and 45 deg; the gains file holds it as longitudinal.law_track and the
    approach law as before."""
    off, on = designs
    cfg = on.config
    lon, trk = on.laws["longitudinal"], on.laws["longitudinal_track"]
    ih = lon.axis.index("h_gs")
    diff = np.argwhere(~np.isclose(lon.Q, trk.Q, rtol=1e-12, atol=0.0))
    assert {tuple(d) for d in diff} == {(ih, ih)}
    ratio = (cfg["longitudinal"]["weights"]["h_m"] / H_TRACK) ** 2
    assert trk.Q[ih, ih] / lon.Q[ih, ih] == pytest.approx(ratio, rel=1e-12)
    # elevator and throttle rate on the glideslope error (the stabilizer's trim rate hardly has one)
    assert abs(trk.He[0, ih]) > 1.5 * abs(lon.He[0, ih]) and abs(trk.He[2, ih]) > abs(lon.He[2, ih])
    assert np.max(np.abs(trk.closed_loop_eigenvalues)) < 1.0
    ele = loop_margins(on, "longitudinal_track")[0]
    assert (
        ele["input"] == "delta_e"
        and ele["gm_db"] > 10.0
        and ele["gm_low_db"] < -10.0
        and ele["pm_deg"] > 45.0
    )
    g_on, g_off = gains_dict(on), gains_dict(off)
    assert np.array_equal(np.asarray(g_on["longitudinal"]["law_track"]["He"]), trk.He)
    assert g_on["longitudinal"]["law"] == g_off["longitudinal"]["law"]
    assert "law_track" not in g_off["longitudinal"] and "gs_track_law_time" not in g_off["guidance"]
    assert g_on["guidance"]["gs_track_law_time"] == START


def test_unknown_track_weight_is_refused():
    cfg = _config(False)
    cfg["longitudinal"]["track_weights"] = {"hm": 1.0}
    with pytest.raises(ValueError, match=r"longitudinal.track_weights\] \['hm'\]"):
        run_design(cfg)


def test_other_airframes_fly_without_it():
    """The weight was chosen on the B-737's landings: another airframe's configuration drops it
    (as the lateral phase laws')."""
    cfg, _ = aircraft_config("md11")
    assert "track_weights" not in cfg["longitudinal"]


def test_track_law_flies_from_its_start_to_the_flare(designs):
    """The default landing: with the track law's gains equal to the approach law's it is the
    landing without a track law, bit for bit; with the designed track law the elevator is the
    same up to START capture time constants after the glideslope capture and not after."""
    off, on = designs
    g_off, g_on = gains_dict(off), gains_dict(on)
    same = copy.deepcopy(g_on)
    same["longitudinal"]["law_track"] = copy.deepcopy(same["longitudinal"]["law"])
    a, b, c = fly(Scenario(), gains=g_off), fly(Scenario(), gains=same), fly(Scenario(), gains=g_on)
    ele_a, ele_b, ele_c = (np.asarray(r.ap["elevator_cmd"]) for r in (a, b, c))
    assert np.array_equal(ele_a, ele_b)
    ap = c.autopilot
    i = int(np.searchsorted(c.t, ap.t_engage_vert + START * ap.gs_tau))
    assert np.array_equal(ele_a[:i], ele_c[:i])
    assert not np.array_equal(ele_a[i : i + 20], ele_c[i : i + 20])
    assert c.touchdown["happened"]


def _settling(row: int, seed: int, gains: dict) -> float:
    return landing_metrics(fly(table2_scenario(row, seed), gains=gains).flight)["glideslope_settling"]


@pytest.mark.parametrize("row, seed, without", [(14, 5, 58.3), (13, 5, 20.45)])
def test_table2_misses_settle_within_20_s(designs, row, seed, without):
    """Table 2 row 14 seed 5 (cross wind, average turbulence): a 0.4-0.9 m/s downdraft 49-57 s
    after the capture took the aircraft 1.67 m below the glideslope with the estimate right
    (58.35 s through FMI, 58.3 s in process); row 13 seed 5 (no turbulence): the aircraft trails
    the capture path by 0.7 m and enters the band at 20.45 s (20.5 s through FMI). With the
    track law both within 20 s (in process)."""
    off, on = designs
    t_off = _settling(row, seed, gains_dict(off))
    assert t_off == pytest.approx(without, abs=0.2)
    t_on = _settling(row, seed, gains_dict(on))
    assert math.isfinite(t_on) and t_on <= 20.0
