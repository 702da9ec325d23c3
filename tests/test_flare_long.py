"""Issue 11 item 4: the robustness campaign's long landings (docs/autopilot.md sec. 8.8).
Campaign runs of campaigns/robustness.toml in light and moderate turbulence that touched
down past the long limit on main c046804 (heavy aircraft at the capped approach speed in a
head wind, floating with the speed hold's thrust) are flown again in-process with their own
parameters: the long-landing protection brings them down inside the box, without a hard
touchdown or a tail strike."""

from __future__ import annotations

import math

import pytest

from steepland.campaign.replay import loop_scenario
from steepland.cosim.closed_loop import fly

LONG_MAX = 518.2         # m past the GPIP: 823 m past the threshold (campaigns/robustness.toml [report])
SINK_MAX = 3.05          # the touchdown box's sink rate
PITCH_MAX_DEG = 13.4     # the tail-strike attitude (docs/campaigns.md)


# main c046804 through the FMI master (its 2,000-run campaign), all level 1: 630 (49.2 t):
# 536 m; 1008 (50.8 t): 524 m; 1941 (49.0 t): 552 m past the GPIP; in-process with the
# protection off (flare_long_protect_x = 0) 536.1 / 523.6 / 551.9 m, with it 496.0 / 484.0 /
# 480.8 m at 1.68 / 1.84 / 1.10 m/s
@pytest.mark.parametrize("run", [630, 1008, 1941])
def test_formerly_long_heavy_head_wind_landings_touch_down_inside_the_box(robustness, run):
    params = robustness.parameters(run)
    assert params["aircraft.mass"] > 47_600.0                           # above the speed cap
    td = fly(loop_scenario(params)).touchdown
    assert td["happened"]
    assert td["x"] < LONG_MAX, td
    assert td["sink_rate"] < SINK_MAX, td
    assert math.degrees(td["theta"]) < PITCH_MAX_DEG, td
