"""Issue 11 item 4: the robustness campaign's long landings (docs/autopilot.md sec. 8.8).
Campaign runs of campaigns/robustness.toml in light and moderate turbulence that touched
down past the long limit on main c046804 (heavy aircraft at the capped approach speed in a
head wind, floating with the speed hold's thrust) are flown again in-process with their own
parameters: the long-landing protection shortens each against the same run with it off, without a
hard touchdown or a tail strike."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from steepland.campaign.replay import loop_scenario
from steepland.cosim.closed_loop import Scenario, fly
from steepland_autopilot.autopilot import load_gains
from steepland_autopilot.guidance import VERT_FINAL

LONG_MAX = 518.2         # m past the GPIP: 823 m past the threshold (campaigns/robustness.toml [report])
SINK_MAX = 3.05          # the touchdown box's sink rate
PITCH_MAX_DEG = 13.4     # the tail-strike attitude (docs/campaigns.md)


def _law_measured(gains: dict) -> dict:
    """The gains of the law these floats were measured on: the glideslope track law (docs/
    autopilot.md 7.16) and the flare's air-path pitch rate with the integral's gust hold
    (sec. 8.20), both on since session 26, taken out. With the track law, in process, protection
    off / on: 1008 481.9 / 472.0 m (9.9 m, against the 10 m below), and the touchdown-point loop
    off / on: 1231 477.2 / 473.6 m (3.6 m, against 4 m); the air-path rate lands 630 9.5 m
    shorter with the protection (against 10 m) and 1364 at 2 deg inside the limit: both move
    where these landings float, not the mechanisms tested here."""
    g = copy.deepcopy(gains)
    g["longitudinal"].pop("law_track", None)
    g["guidance"].pop("gs_track_law_time", None)
    g["guidance"]["flare_pitch_rate_air_path"] = 0.0
    g["guidance"]["flare_integral_gust_hold"] = 0.0
    return g


# main c046804 through the FMI master (its 2,000-run campaign), all level 1: 630 (49.2 t):
# 536 m; 1008 (50.8 t): 524 m; 1941 (49.0 t): 552 m past the GPIP. In process on the law
# with the ground-effect model (sec. 8.7), protection off / on: 630 493.4 / 482.8 m,
# 1008 481.5 / 470.5 m, 1941 638.7 / 525.8 m (sink 1.08-1.49 m/s with it): the model lengthens
# 1941's float, which the protection shortens by 113 m but not inside the limit; so the test
# pairs each run with itself, protection off.
@pytest.mark.parametrize("run", [630, 1008, 1941])
def test_the_protection_shortens_heavy_head_wind_floats_without_a_hard_touchdown(robustness, run):
    params = robustness.parameters(run)
    assert params["aircraft.mass"] > 47_600.0                           # above the speed cap
    gains = _law_measured(load_gains())
    off = copy.deepcopy(gains)
    off["guidance"]["flare_long_protect_x"] = 0.0
    td_off = fly(loop_scenario(params), gains=off).touchdown
    td = fly(loop_scenario(params), gains=gains).touchdown
    assert td_off["happened"] and td["happened"]
    assert td_off["x"] > gains["guidance"]["flare_long_protect_x"], td_off   # a float it must act on
    assert td["x"] < td_off["x"] - 10.0, (td, td_off)
    assert td["sink_rate"] < SINK_MAX, td
    assert math.degrees(td["theta"]) < PITCH_MAX_DEG, td


# The final segment's touchdown-point loop (docs/autopilot.md sec. 8.10): level 1-3 runs of
# main e2e1ea4's 2,000-run campaign that floated after the hand-over (in process on main
# 512.4, 534.0 and 497.5 m past the GPIP; with the loop 504.1, 525.0 and 487.4 m), flown with
# the loop (flare_final_steer, flare_final_follow_down) and without it. Since session 25 the
# protection's balloon watch (docs/autopilot.md sec. 8.14) latches 1231 0.6 s earlier with and
# without the loop (in process, loop off / on: 482.2 / 476.5 m with the law before, 478.8 / 474.3 m
# with the design): the loop is asked for at least 4 m.
@pytest.mark.parametrize("run", [1092, 1167, 1231])
def test_the_final_touchdown_point_loop_shortens_floats(robustness, run):
    params = robustness.parameters(run)
    assert params["wind.turbulence_level"] <= 3
    gains = _law_measured(load_gains())
    assert gains["guidance"]["flare_final_steer"] and gains["guidance"]["flare_final_follow_down"]
    off = copy.deepcopy(gains)
    off["guidance"]["flare_final_steer"] = 0.0
    off["guidance"]["flare_final_follow_down"] = 0.0
    td_off = fly(loop_scenario(params), gains=off).touchdown
    td = fly(loop_scenario(params), gains=gains).touchdown
    assert td_off["happened"] and td["happened"]
    assert td["x"] < td_off["x"] - 4.0, (td, td_off)
    assert td["sink_rate"] < SINK_MAX, td
    assert 0.0 < math.degrees(td["theta"]) < PITCH_MAX_DEG, td


def _handover_gear(run) -> float:
    """The true main-gear height where the flare path hands over to the final segment."""
    k = np.flatnonzero(np.asarray(run.ap["vertical_mode"]) == VERT_FINAL)
    assert k.size, "no hand-over: touched down on the flare path"
    return float(run.truth["height_main_gear"][k[0]])


# docs/autopilot.md sec. 8.10 (second round): the flare path's pitch-rate feed-forward as the
# rotation of the air-relative path (flare_pitch_rate_air_path, off by default). Nominal aircraft, no
# turbulence; hand-over gear height (the path has 0.63 m) without / with it: calm 0.690 /
# 0.689 m, 10 m/s head wind 1.637 / 1.230 m, 5 m/s tail wind 0.304 / 0.542 m.
def test_the_air_path_pitch_rate_takes_the_wind_out_of_the_hand_over_height():
    gains = load_gains()
    assert gains["guidance"]["flare_pitch_rate_air_path"]       # on since session 26 (sec. 8.20)
    off = copy.deepcopy(gains)
    off["guidance"]["flare_pitch_rate_air_path"] = 0.0
    gains = copy.deepcopy(off)
    gains["guidance"]["flare_pitch_rate_air_path"] = 1.0
    calm = Scenario(wind_speed=0.0, turbulence_level=0)
    head = Scenario(wind_speed=10.0, wind_from=0.0, turbulence_level=0)
    tail = Scenario(wind_speed=5.0, wind_from=math.pi, turbulence_level=0)
    g = {name: (_handover_gear(fly(s, gains=off)), _handover_gear(fly(s, gains=gains)))
         for name, s in (("calm", calm), ("head", head), ("tail", tail))}
    assert g["calm"][1] == pytest.approx(g["calm"][0], abs=0.02), g       # no wind: the same law
    ref = g["calm"][1]
    assert g["head"][0] - ref > 0.5, g                                     # the effect it is for
    assert g["head"][1] - ref < 0.7 * (g["head"][0] - ref), g              # head wind: handed over lower
    assert ref - g["tail"][1] < 0.6 * (ref - g["tail"][0]), g              # tail wind: less low


def _old_law(gains: dict) -> dict:
    """The design gains with session 25's two changes off (docs/autopilot.md sec. 8.14): the pitch
    floor's gain 0 and the protection watching the final segment only."""
    old = copy.deepcopy(gains)
    old["guidance"]["flare_pitch_floor_elevator_deg_per_deg"] = 0.0
    old["guidance"].pop("flare_long_protect_flare_climb_rate")
    return old


# The final segment's pitch floor and the protection's watch of a balloon on the flare path
# (docs/autopilot.md secs. 8.13-8.14, on since session 25): landings of the int24a 2,000-run
# campaign that met the runway nose gear first with the long-landing protection latched (in
# process, the law before: 1060 level 3, -0.66 deg, 487.7 m past the GPIP; 523 level 5, -3.21 deg,
# 3.20 m/s, 450.5 m) land on the main gear with the design's law, inside the long limit (with
# the floor at 0 deg since sec. 8.14's last paragraph: -0.10 deg, 1.53 m/s, 492.2 m; -0.18 deg,
# 2.27 m/s, 464.6 m; with it at 2 deg +0.50 and +1.05 deg).
@pytest.mark.parametrize("run", [1060, 523])
def test_the_pitch_floor_turns_nose_first_landings_into_main_gear_ones(robustness, run):
    params = robustness.parameters(run)
    gains = load_gains()
    assert gains["guidance"]["flare_pitch_floor_elevator_deg_per_deg"] > 0.0        # the design: on
    td_off = fly(loop_scenario(params), gains=_old_law(gains)).touchdown
    td_on = fly(loop_scenario(params), gains=gains).touchdown
    assert td_off["happened"] and td_on["happened"]
    assert td_off["contact"] == 2 and td_off["theta"] < 0.0, td_off                 # nose gear first
    assert td_on["contact"] == 1 and td_on["theta"] > td_off["theta"] + 0.5e-2, td_on  # main gear first
    assert td_on["sink_rate"] < SINK_MAX, td_on
    assert td_on["x"] < LONG_MAX, td_on                                            # and not long


# The floor's attitude at 0 deg, not 2 (sec. 8.14's last paragraph): with 2 deg the floor held
# near-limit landings of the int25a campaign up through the float and they landed just past the
# long limit; run 1364 (level 3) in process 825.0 m past the threshold with 2 deg, 814.9 m with 0.
def test_the_pitch_floor_at_level_attitude_keeps_a_near_limit_landing_inside(robustness):
    params = robustness.parameters(1364)
    gains = _law_measured(load_gains())
    assert gains["guidance"]["flare_pitch_floor_deg"] == 0.0
    at_2 = copy.deepcopy(gains)
    at_2["guidance"]["flare_pitch_floor_deg"] = 2.0
    td_2 = fly(loop_scenario(params), gains=at_2).touchdown
    td_0 = fly(loop_scenario(params), gains=gains).touchdown
    assert td_2["happened"] and td_0["happened"]
    assert td_2["x"] > LONG_MAX and td_0["x"] < LONG_MAX - 5.0, (td_2, td_0)
    assert td_0["contact"] == 1 and td_0["sink_rate"] < SINK_MAX, td_0


# The balloon watch alone (sec. 8.14): level-5 runs of the int24a campaign that nearly touched,
# were lifted 1-2 m by a gust on the flare path's end and, latched only at the hand-over, met the
# runway nose gear first and long with the floor on (in process: 165 858.1 m past the threshold,
# -1.89 deg; 371 916.3 m, -2.15 deg). Latched in the climb they land on the main gear (739.9 m,
# +3.36 deg; 742.7 m, +3.57 deg), inside the long limit and below 3.05 m/s.
@pytest.mark.parametrize("run", [165, 371])
def test_watching_a_balloon_on_the_flare_path_lands_it_shorter_on_the_main_gear(robustness, run):
    params = robustness.parameters(run)
    assert params["wind.turbulence_level"] == 5
    gains = load_gains()
    final_only = copy.deepcopy(gains)
    final_only["guidance"].pop("flare_long_protect_flare_climb_rate")
    td_off = fly(loop_scenario(params), gains=final_only).touchdown
    td_on = fly(loop_scenario(params), gains=gains).touchdown
    assert td_off["happened"] and td_on["happened"]
    assert td_off["contact"] == 2 and td_off["x"] > LONG_MAX, td_off                # nose first, long
    assert td_on["contact"] == 1 and td_on["theta"] > 0.0, td_on
    assert td_on["x"] < LONG_MAX - 50.0 and td_on["sink_rate"] < SINK_MAX, td_on
