"""The glideslope track's gust feed-forward (fmus/autopilot/glideslope_gust.py,
docs/autopilot.md sec. 7.14)."""

import copy
import math

import numpy as np

from steepland.analysis.metrics import GLIDESLOPE_BAND
from steepland.campaign.replay import loop_scenario
from steepland.cosim.closed_loop import fly
from steepland.cosim.flight import SEEDED
from steepland.ssp.scenarios import TABLE2
from steepland_autopilot.autopilot import load_gains
from steepland_autopilot.glideslope_gust import GlideslopeGust

T = 0.1
DHW = np.array([[0.0, 2.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]])
W = [0.3, -0.5, 0.0, 0.0, 0.0, 0.0]


def test_off_is_nothing():
    g = GlideslopeGust({"glideslope_gust_feedforward": 0.0, "glideslope_gust_time_constant_s": 2.0}, T)
    assert g.command(True, DHW, W) is None


def test_low_pass_on_the_track_and_decay_after_it():
    g = GlideslopeGust({"glideslope_gust_feedforward": 2.0, "glideslope_gust_time_constant_s": 2.0}, T)
    assert g.command(False, DHW, W) is None              # not yet on the track: nothing
    target = -2.0 * (DHW @ np.array(W))                   # [2.0, 0, -0.6]
    u = None
    for _ in range(20):                                   # 2 s: one time constant
        u = g.command(True, DHW, W)
    assert np.allclose(u, target * (1.0 - math.exp(-1.0)), rtol=1e-9)
    first = g.command(False, DHW, W)                      # off the track: no step, a decay
    assert np.allclose(first, u * math.exp(-T / 2.0), rtol=1e-9)
    for _ in range(199):
        last = g.command(False, DHW, W)
    assert np.all(np.abs(last) < 1e-3 * np.abs(target).max())
    g.reset()
    assert g.command(False, DHW, W) is None


def _row5_seed16(factor: float):
    params = TABLE2[4].parameters()                       # head wind, average turbulence
    params.update({f"{c}.seed": 16 + SEEDED[c] for c in ("wind", "sensors")})
    g = copy.deepcopy(load_gains())
    g["guidance"].update(glideslope_gust_feedforward=factor, glideslope_gust_time_constant_s=2.0)
    # without the glideslope track law (sec. 7.16), which settles this landing in 17.9 s by itself
    g["longitudinal"].pop("law_track", None)
    r = fly(loop_scenario(params, t_max=80.0), gains=g)
    f = r.flight
    i = int(np.flatnonzero(f["autopilot.glideslope_engaged"] > 0.5)[0])
    err = f["aircraft.height_cg"][i:] + f["aircraft.x_rwy"][i:] * math.tan(math.radians(6.0))
    t = f.time[i:] - f.time[i]
    out = np.flatnonzero(np.abs(err) > GLIDESLOPE_BAND)
    return float(t[out[-1] + 1]), float(np.min(err[t > 20.0]))


def test_row5_seed16_downdraft():
    """Table 2 row 5 (head wind, average turbulence), seed 16: a 0.4-0.8 m/s downdraft
    23-29 s after the glideslope capture took the aircraft 1.5 m below the glideslope
    (settled 29.2 s after the capture through FMI); with the feed-forward at 2 (2 s) it
    stays in the band from 17.6 s on (in process: 29.1 s and 17.5 s; lowest 20 s after the
    capture -1.55 m without, -1.26 m with it)."""
    settle_on, low_on = _row5_seed16(2.0)
    settle_off, low_off = _row5_seed16(0.0)
    assert settle_on <= 20.0 < 25.0 < settle_off
    assert low_off < -GLIDESLOPE_BAND < low_on
