"""The flare's head-wind aim shift and the integral's gust hold (FlareControl.aim_for_head_wind,
height_command's gust; docs/autopilot.md sec. 8.20): the arithmetic, the hold, and that a
law with both at 0 is the law without them."""

from __future__ import annotations

import math

import pytest

from steepland_autopilot.flare_control import FlareControl
from steepland_autopilot.guidance import FlarePath

G = {"flare_integral_rate": 0.3, "flare_integral_limit": 8.0}


def test_the_aim_moves_short_in_a_head_wind_and_long_in_a_tail_wind():
    c = FlareControl(dict(G, flare_aim_head_wind_s=2.0), 0.1)
    assert c.aim_for_head_wind(380.0, 5.14) == pytest.approx(380.0 - 10.28)
    assert c.aim_for_head_wind(380.0, -5.14) == pytest.approx(380.0 + 10.28)
    assert FlareControl(G, 0.1).aim_for_head_wind(380.0, 5.14) == 380.0
    # the shorter aim ends the path later and lower: the final segment's height is its
    # distance to the aim, and the path's length takes up the rest of the flare height
    gs, off, v = math.radians(6.0), 2.5, 61.7
    near, far = (
        FlarePath(45.0, gs, 0.64, a, off, v) for a in (c.aim_for_head_wind(380.0, 5.14), 380.0)
    )
    assert near.x_1 > far.x_1 and near.end_gear_height < far.end_gear_height


def test_the_integral_holds_while_the_gust_is_large():
    held, free = FlareControl(dict(G, flare_integral_gust_hold=2.0), 0.1), FlareControl(G, 0.1)
    held.height_command(0.8, 0.0, 1.0, 3.0)  # no turbulence measured: no hold
    assert held.integral == pytest.approx(0.08)
    for gust in (3.0, -2.5):  # a head and a tail gust, each above the hold
        held.reset()
        held.scale_integral(1.0, 0.5)
        for _ in range(20):
            assert held.height_command(0.8, 0.0, 1.0, gust) == 0.0
        assert held.integral == 0.0
    for c in (held, free):
        c.reset()
        c.scale_integral(1.0, 1.0)
        for _ in range(20):
            h = c.height_command(0.8, 0.0, 1.0, 1.5)  # below the hold: the full rate
        assert c.integral == pytest.approx(20 * 0.1 * 0.8) and h == pytest.approx(-0.3 * 1.6)
    # above the integral's gear height neither integrates, gust or not
    held.reset()
    held.scale_integral(1.0, 1.0)
    held.int_gear_height = 8.0
    held.height_command(0.8, 0.0, 9.0, 0.0)
    assert held.integral == 0.0


def test_the_above_only_hold_stops_the_head_gusts_wind_up_and_lets_a_low_aircraft_be_lifted():
    c = FlareControl(
        dict(G, flare_integral_gust_hold=1.0, flare_integral_gust_hold_above_only=1.0), 0.1
    )
    c.scale_integral(1.0, 1.0)
    c.height_command(0.8, 0.0, 1.0, 2.0)  # above the path in a head gust: held
    assert c.integral == 0.0
    c.height_command(-0.8, 0.0, 1.0, -2.0)  # below it in a tail gust: integrates
    assert c.integral == pytest.approx(-0.08)
    c.height_command(0.8, 0.0, 1.0, -2.0)  # above it in a tail gust: integrates
    assert c.integral == pytest.approx(0.0)


#: sec. 8.16's air-path pitch rate, as sec. 8.20 flew it
AIR_PATH = {
    "flare_pitch_rate_air_path": 1.0,
    "flare_pitch_rate_steady_wind": 1.0,
    "flare_pitch_rate_wind_time_constant_s": 2.0,
}
#: the hold in both directions, as measured here (the design file holds above the path only, sec. 8.20)
HOLD = {"flare_integral_gust_hold": 1.0, "flare_head_wind_time_constant_s": 5.0,
        "flare_integral_gust_hold_above_only": 0.0}
NO_HOLD = {"flare_integral_gust_hold": 0.0}


def _row(row: int, seed: int, guidance: dict):
    """A Table 2 row flown in process with the seeds steepland.fly derives from `seed`."""
    import copy

    from steepland.campaign.replay import table2_scenario
    from steepland.cosim.closed_loop import fly
    from steepland_autopilot.autopilot import load_gains

    g = copy.deepcopy(load_gains())
    g["guidance"].update(guidance)
    return fly(table2_scenario(row, seed), gains=g)


def test_row_15_seed_5_stays_off_the_runway_with_the_hold_and_a_calm_shear_row_is_untouched():
    # measured in process: 296.5 m with the air-path rate alone, 374.0 m with the hold
    without = _row(15, 5, dict(AIR_PATH, **NO_HOLD))
    with_ = _row(15, 5, dict(AIR_PATH, **HOLD))
    assert without.touchdown["x"] < 320.0
    assert 350.0 < with_.touchdown["x"] < 420.0 and with_.touchdown["sink_rate"] < 0.6
    assert with_.autopilot.flare_ctl.gust_hold_on
    # the tail wind with shear and no turbulence: below the band, no hold, the same landing
    calm = (_row(20, 1, dict(AIR_PATH, **NO_HOLD)), _row(20, 1, dict(AIR_PATH, **HOLD)))
    assert not calm[1].autopilot.flare_ctl.gust_hold_on
    assert calm[0].touchdown["x"] == calm[1].touchdown["x"]
