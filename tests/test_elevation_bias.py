"""The MLS elevation-bias estimate against the barometric altimeter (docs/autopilot.md 7.8)."""

import math

import numpy as np

from steepland.cosim.closed_loop import Scenario, fly
from steepland.cosim.flight import SEEDED
from steepland_autopilot.elevation_bias import E_LIMIT, ElevationBias
from steepland_mls_sensors.sensors import SensorModel

DEG = math.pi / 180.0
GS = 6.0 * DEG


def _approach(e_true: float, c_true: float, seed: int, spike_at: int | None = None):
    """Samples of a 6 deg approach at 62 m/s and 10 Hz from 9 km out: (h_mls, h_baro, d, el)."""
    rng = np.random.default_rng(seed)
    for k in range(900):
        d = 9000.0 - 6.2 * k
        h = d * math.tan(GS)
        el = GS + e_true + rng.normal(0.0, 0.01 * DEG)
        h_mls = d * math.tan(el)
        h_baro = h - c_true + rng.normal(0.0, 0.305)
        if k == spike_at:
            h_baro += 60.0                      # a baro outlier
        yield h_mls, h_baro, d, el


def test_estimate_converges_on_a_synthetic_approach():
    """Table 1's noises, a bias of twice its sigma: within 0.003 deg after 30 s, 0.001 deg after
    90 s; the constant (baro bias) separated from it; an outlier does not move it."""
    e_true, c_true = 0.025 * DEG, 0.4
    for spike in (None, 400):
        est = ElevationBias()
        for k, s in enumerate(_approach(e_true, c_true, 7, spike)):
            e = est.update(*s)
            if k == 300:
                assert abs(e - e_true) < 0.003 * DEG
        assert abs(e - e_true) < 0.001 * DEG
        assert abs(est.c - c_true) < 0.2


def test_estimate_is_limited():
    """A height difference that grows faster than any Table 1 bias (a baro scale error, not
    modelled) is taken out at most up to E_LIMIT."""
    est = ElevationBias()
    for h_mls, h_baro, d, el in _approach(0.0, 0.0, 3):
        e = est.update(h_mls, h_baro - 0.02 * d * math.tan(GS), d, el)
    assert e == E_LIMIT


def test_closed_loop_estimate_and_height():
    """Default scenario with the sensor draws of Table 2's seed 3 (elevation bias +0.024 deg,
    1.9 sigma): the estimate is within 0.004 deg of the drawn bias from 20 s to 80 s after the
    start (measured 0.0024 deg); the height estimate's error 38-40 s after the start (the
    glideslope capture's 20 s mark) is 0.39 m with it, 2.2 m without it."""
    sseed = 3 + SEEDED["sensors"]
    b = SensorModel({"seed": sseed}).biases["mls_elevation"]
    assert b > 0.02 * DEG
    errs = {}
    for on in (True, False):
        r = fly(Scenario(seed=3, sensor_seed=sseed, autopilot_params={"elevation_bias_estimate": on}))
        t, ap = r.t, r.ap
        i20, i40 = np.searchsorted(t, 20.0), np.searchsorted(t, 40.0)
        if on:
            assert np.all(np.abs(ap["elevation_bias_est"][i20:i40 * 2] - b) < 0.004 * DEG)
        else:
            assert np.all(ap["elevation_bias_est"] == 0.0)
        errs[on] = float(np.mean(np.abs(ap["height_est"][i40 - 40:i40] - r.truth["height_cg"][i40 - 40:i40])))
    assert errs[True] < 0.5 < 1.0 < errs[False]
