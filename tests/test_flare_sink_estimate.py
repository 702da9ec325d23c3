"""The flare gain set's measurement and process model is consistent with the aircraft: with
every sensor error switched off and no ground effect, its sink-rate and height estimates
over the flare (GPIP to x = 300 m) match the truth at the filter's sample instants
(tools/flare_sink_estimate.py, docs/autopilot.md sec. 8.2). A sample-timing error (the
flare's 0.8 m/s^2 deceleration over a 0.05 s offset: 0.04 m/s), a wrong sink-rate or
specific-force model, a wrong gear lever arm of the radar altimeter or a jump at the switch
from the blend set would show here. With the ground effect on, the estimate sinks faster by
the lift increment the filter's model lacks, in proportion to the ground effect's scale, unless
the flare set weights the baro sink rate at its flare noise (eq 75; the design file's
baro_sink_flare_sink_rate_mps, on since issue 11's precision work), which takes that bias out."""

from __future__ import annotations

import copy
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from flare_sink_estimate import SOURCES, flare_estimate_error  # noqa: E402

from steepland.cosim.closed_loop import Scenario, fly  # noqa: E402
from steepland.design.kalman import (  # noqa: E402
    LON_GAIN_SETS,
    LON_MEAS,
    filter_gains,
    flare_sigma_factors,
    longitudinal_filter_model,
)
from steepland.design.models import design_point  # noqa: E402
from steepland.design.pipeline import dumps, gains_dict, load_config, run_design  # noqa: E402
from steepland_autopilot.autopilot import load_gains  # noqa: E402


@pytest.fixture(scope="module")
def gains():
    """The design file's gains with the paper's filter: without the ground-effect model of
    docs/autopilot.md sec. 8.7 (the gains file's `ground_effect` block), whose consistency
    with the aircraft is the last test's."""
    g = copy.deepcopy(load_gains())
    g.pop("ground_effect")
    return g


@pytest.fixture(scope="module")
def gains_without_option():
    """The gains designed from the design file without baro_sink_flare_sink_rate_mps (the
    flare set weighting the baro sink rate with the approach's 0.305 m/s)."""
    cfg, _ = load_config()
    cfg = copy.deepcopy(cfg)
    del cfg["longitudinal"]["filter"]["measurement"]["baro_sink_flare_sink_rate_mps"]
    cfg["longitudinal"]["filter"]["ground_effect_scale"] = 0.0
    return json.loads(dumps(gains_dict(run_design(cfg))))


def _error(gains, ground_effect: float) -> dict:
    r = fly(Scenario(wind_speed=0.0, turbulence_level=0, ground_effect=ground_effect,
                     sensor_params=SOURCES["all off"]), gains=gains)
    return flare_estimate_error(r, gains)


def test_flare_set_estimates_match_the_truth_without_sensor_errors_or_ground_effect(gains):
    e = _error(gains, 0.0)
    # measured with the design file's flare set (baro sink rate weighted at 0.64 m/s): sink
    # -0.0003 m/s (largest 0.0008), height +0.0106 m (largest 0.026); with the approach's
    # weighting the sink was +0.0018 m/s and the height +0.0025 m (largest 0.0064)
    assert abs(e["sink"]) < 0.005 and e["sink_max"] < 0.005, e
    assert abs(e["height"]) < 0.02 and e["height_max"] < 0.04, e


def test_the_consistency_check_sees_a_gear_lever_arm_error(gains):
    g = copy.deepcopy(gains)
    x, y, z = g["aircraft"]["gear"]
    g["aircraft"]["gear"] = [x + 3.0, y, z]       # the filter's gear 3 m further forward
    base, moved = _error(gains, 0.0), _error(g, 0.0)
    # measured: the mean height error moves by -0.0059 m per metre of arm (+0.0106 -> -0.0071 m)
    assert abs(moved["height"] - base["height"]) > 0.012, (base, moved)


def test_without_the_option_the_bias_is_in_proportion_to_the_ground_effect(gains_without_option):
    half, full = _error(gains_without_option, 0.5), _error(gains_without_option, 1.0)
    # measured (before the option was on): +0.029 and +0.056 m/s, the height 0.034 and 0.068 m low
    assert 0.0 < full["sink"] < 0.08, full
    assert full["height"] < 0.0, full
    assert full["sink"] == pytest.approx(2.0 * half["sink"], rel=0.15), (half, full)


def test_the_design_file_s_flare_set_takes_the_ground_effect_bias_out(gains, gains_without_option):
    on, off = _error(gains, 1.0), _error(gains_without_option, 1.0)
    # measured: +0.0035 m/s against +0.0521 (height -0.023 m against -0.064 m; GE 0.5: +0.0015
    # against +0.0273 m/s)
    assert abs(on["sink"]) < 0.015 and abs(on["sink"]) < off["sink"] / 3.0, (on, off)
    assert abs(on["height"]) < 0.5 * abs(off["height"]), (on, off)


def test_flare_set_option_weights_the_baro_sink_rate_at_its_flare_noise():
    cfg, _ = load_config()
    dp = design_point(cfg)
    nominal = dp.U0 * math.sin(-dp.gamma0)
    f = flare_sigma_factors(cfg, dp)                      # on in the design file, at 0.64 m/s
    assert f == {"flare": {"baro_sink": pytest.approx(0.64 / nominal, rel=1e-12)}}
    off = copy.deepcopy(cfg)
    del off["longitudinal"]["filter"]["measurement"]["baro_sink_flare_sink_rate_mps"]
    assert flare_sigma_factors(off, dp) == {}
    gs = filter_gains(longitudinal_filter_model(dp, cfg), LON_GAIN_SETS, sigma_factors=f)
    base = filter_gains(longitudinal_filter_model(dp, off), LON_GAIN_SETS)
    k = LON_MEAS.index("baro_sink")
    # only the flare set changes, and it takes the sink rate more than 10x as strongly
    assert np.array_equal(gs["blend"].F, base["blend"].F)
    assert np.abs(gs["flare"].F[:, k]).max() > 10.0 * np.abs(base["flare"].F[:, k]).max()
    bad = copy.deepcopy(cfg)
    bad["longitudinal"]["filter"]["measurement"]["baro_sink_flare_sink_rate_mps"] = -1.0
    with pytest.raises(ValueError, match="baro_sink_flare_sink_rate_mps = -1.0"):
        flare_sigma_factors(bad, dp)


def test_with_the_ground_effect_model_the_flare_set_matches_the_truth_in_ground_effect():
    """The design file's filter predicts the ground effect (docs/autopilot.md sec. 8.7): with
    the aircraft's nominal ground effect and every sensor error off, its flare-set estimates
    match the truth as the paper's filter's do without ground effect (measured: sink +0.0008
    m/s, height +0.003 m; the paper's filter in ground effect, first test above: -0.023 m)."""
    e = _error(load_gains(), 1.0)
    assert abs(e["sink"]) < 0.005 and e["sink_max"] < 0.005, e
    assert abs(e["height"]) < 0.02 and e["height_max"] < 0.04, e
