"""The flare's head-wind aim shift and the integral's gust hold (FlareControl.aim_for_head_wind,
height_command's gust; docs/autopilot.md sec. 8.18-tsd): the arithmetic, the hold, and that a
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
