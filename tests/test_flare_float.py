"""Issue 11 items 1 and 4: the float and tail strike of the robustness campaign's strong
head-wind, low ground-effect landings (docs/autopilot.md sec. 8.3). The final segment's
constant sink rate is the one that reaches the runway at the aim point
(FlareControl.final_sink_rate): campaign runs of campaigns/robustness.toml that entered the
final segment 2.4-4.1 m high and floated at idle to a tail-strike pitch are flown again
in-process with their own parameters."""

from __future__ import annotations

import math

import pytest

from steepland.campaign.replay import loop_scenario
from steepland.cosim.closed_loop import fly

SINK_MAX = 3.05          # the touchdown box's sink rate (campaigns/robustness.toml [report])
PITCH_MAX_DEG = 13.4     # the tail-strike attitude (docs/campaigns.md)


# with the paper's constant 0.64 m/s (main 5b03f3a, in-process): 420 (level 1, head wind
# 11 m/s): 16.5 deg at 0.41 m/s; 421 (level 4): 18.1 deg at 2.23 m/s; 1688 (level 4):
# 15.2 deg at 2.90 m/s, each after 9.6-14.0 s in the final segment
@pytest.mark.parametrize("run", [420, 421, 1688])
def test_formerly_floating_head_wind_landings_touch_down_below_the_tail_strike_pitch(robustness, run):
    params = robustness.parameters(run)
    assert params["wind.wind_speed"] * math.cos(params["wind.wind_from"]) > 9.0      # a head wind
    td = fly(loop_scenario(params)).touchdown
    assert td["happened"]
    assert math.degrees(td["theta"]) < PITCH_MAX_DEG, td
    assert td["sink_rate"] < SINK_MAX, td
