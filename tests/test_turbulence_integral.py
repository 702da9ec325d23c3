"""The flare integral's rate in the turbulence measured on the glideslope (turbulence_level.py
integral_scale, FlareControl.scale_integral; docs/autopilot.md sec. 8.17): the mapping, the
rate restored at reset, and Table 2 row 15 seed 5 in process, the landing that levelled off on
the runway 60 m short of the aim point whenever its approach was perturbed."""

from __future__ import annotations

import copy

import pytest

from steepland.campaign.replay import table2_scenario
from steepland.cosim.closed_loop import fly
from steepland_autopilot.autopilot import load_gains
from steepland_autopilot.flare_control import FlareControl
from steepland_autopilot.turbulence_level import TurbulenceLevel

BAND = {"flare_turbulence_rms_low": 0.3, "flare_turbulence_rms_high": 0.4}
#: the perturbation that flipped the landing (sec. 8.10's air-path pitch rate, as sec. 8.16 flew it)
AIR_PATH = {"flare_pitch_rate_air_path": 1.0, "flare_pitch_rate_steady_wind": 1.0,
            "flare_pitch_rate_wind_time_constant_s": 2.0}
#: the factor measured in sec. 8.17 (committed at 1, off: the campaign's lift-bias landings)
FACTOR = {"flare_turbulence_integral_factor": 0.5}
#: the flare integral's gust hold (on since session 26, sec. 8.20) off: the law sec. 8.17 measured on
NO_HOLD = {"flare_integral_gust_hold": 0.0}


def test_the_factor_is_mapped_with_the_level_and_the_rate_restored_at_reset():
    t = TurbulenceLevel(dict(BAND, flare_turbulence_integral_factor=0.5))
    assert t.active and t.integral_scale() == 1.0
    for w in (0.35, -0.35):
        t.update(w)
    assert t.level == pytest.approx(0.5) and t.integral_scale() == pytest.approx(0.75)
    c = FlareControl({"flare_integral_rate": 0.3}, 0.1)
    c.scale_integral(t.integral_scale())
    assert c.k_int == pytest.approx(0.225)
    c.reset()
    assert c.k_int == 0.3


def _row(row: int, seed: int, guidance: dict):
    """A Table 2 row flown in process with the seeds steepland.fly derives from `seed`."""
    g = copy.deepcopy(load_gains())
    g["guidance"].update(guidance)
    return fly(table2_scenario(row, seed), gains=g)


def test_row_15_seed_5_keeps_its_touchdown_near_the_aim_point_when_perturbed():
    k = load_gains()["guidance"]["flare_integral_rate"]
    without = _row(15, 5, dict(AIR_PATH, **NO_HOLD, flare_turbulence_integral_factor=1.0))
    with_ = _row(15, 5, dict(AIR_PATH, **NO_HOLD, **FACTOR))
    # measured: 298.9 m without the factor (main 357.5 m through FMI), 375.6 m with it
    assert without.touchdown["x"] < 320.0
    assert 350.0 < with_.touchdown["x"] < 420.0
    assert with_.touchdown["sink_rate"] < 0.6
    assert with_.autopilot.turb.level == 1.0
    assert with_.autopilot.flare_ctl.k_int == pytest.approx(k * 0.5)
    # a calm row reads below the band: the integral's rate is the nominal one
    calm = _row(1, 5, FACTOR)
    assert calm.autopilot.turb.level == 0.0 and calm.autopilot.flare_ctl.k_int == k


def test_the_integrators_input_is_clipped_and_a_small_error_integrates_at_full_rate():
    g = {"flare_integral_rate": 0.3, "flare_integral_limit": 8.0}
    clipped, free = FlareControl(dict(g, flare_integral_error_limit=0.25), 0.1), FlareControl(g, 0.1)
    for h in (0.1, 0.86):   # a lift bias's steady 0.1 m, a gust's 0.86 m
        clipped.reset(), free.reset()
        for _ in range(30):
            hc, hf = clipped.height_command(h, 0.0, 1.0), free.height_command(h, 0.0, 1.0)
        e = min(h, 0.25)
        assert clipped.integral == pytest.approx(30 * 0.1 * e)
        assert hc == pytest.approx(-0.3 * 30 * 0.1 * e) and hf == pytest.approx(-0.3 * 30 * 0.1 * h)


def test_row_15_seed_5_lands_near_the_aim_point_with_the_clipped_input():
    # measured in process: 319.1 m unclipped (FMI 319 m), 406.6 m at 0.25 m (sec. 8.17)
    law = dict(NO_HOLD, flare_pitch_rate_air_path=0.0)      # sec. 8.17's law: inertial rate, no hold
    without = _row(15, 5, dict(law, flare_integral_error_limit=0.0))
    with_ = _row(15, 5, dict(law, flare_integral_error_limit=0.25))
    assert without.touchdown["x"] < 330.0
    assert 360.0 < with_.touchdown["x"] < 440.0
