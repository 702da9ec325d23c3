"""The flare's additions to the LQR law (fmus/autopilot/flare_control.py, docs/autopilot.md
sec. 8.1): the integral action works in the ground cushion only, the final segment starts
without a step in the height command, and the law's touchdown precision without turbulence."""

from __future__ import annotations

import math
import statistics

import pytest

from steepland.cosim.closed_loop import Scenario, fly
from steepland_autopilot.autopilot import Autopilot, load_gains
from steepland_autopilot.flare_control import GROUND_EFFECT_LAG_KEY, FlareControl


def _control() -> FlareControl:
    return FlareControl(load_gains()["guidance"], 0.1)


def _slow_until_latched(c: FlareControl, u_ref: float, u: float, U0: float) -> None:
    """The airspeed held at u (under the floor) for as long as the floor's persistence asks."""
    for _ in range(100):
        c.speed_reference(u_ref, u, U0)
        if c.speed_floor:
            return
    raise AssertionError("the speed floor never latched")


def test_integral_acts_only_in_the_ground_cushion():
    c = _control()
    top = c.int_gear_height
    assert 0.0 < top < c.retard_height + 1e-9
    # above the cushion: a 1 m error (the pull-up's lag) is not integrated
    for _ in range(50):
        assert c.height_command(31.0, 30.0, top + 5.0) == 30.0
    assert c.integral == 0.0
    # in it: 1 m above the path for 2 s lowers the command by k 1 m 2 s
    for _ in range(20):
        cmd = c.height_command(4.0, 3.0, top - 1.0)
    assert cmd == pytest.approx(3.0 - c.k_int * 2.0, rel=1e-9)
    # anti-windup: never more than the limit
    for _ in range(10_000):
        cmd = c.height_command(14.0, 3.0, top - 1.0)
    assert cmd == pytest.approx(3.0 - c.int_limit, rel=1e-12)


def test_final_segment_starts_where_the_aircraft_is():
    c = _control()
    for _ in range(30):
        c.height_command(2.5, 2.0, 1.0)           # learnt: 0.5 m too high for 3 s
    c.start_final(100.0, 2.4, 0.64)
    cmd0 = c.height_command(2.4, c.final_height(100.0), 1.2)
    assert abs(cmd0 - 2.4) < 0.05 * c.k_int      # no step (but this sample's integration)
    # then the ramp descends at the sink rate
    h1 = c.final_height(101.0)
    assert h1 - c.final_height(100.0) == pytest.approx(-0.64)


def test_final_sink_rate_brings_a_lagged_hand_over_down_before_the_target():
    """The final segment's sink rate: the paper's 0.64 m/s from the nominal hand-over
    (the gear 0.63 m up at x_1, at the approach speed) and from one a little high (a head
    wind's lag), more from a hand-over metres high (the float of the campaign's tail
    strikes): the gear then reaches the runway at the target, which lies beyond the aim
    point and inside the long limit (518 m past the GPIP); never more than the maximum."""
    c = _control()
    ap = Autopilot()
    v_td, vmax, target = 0.64, c.final_sink_max, c.final_target_x
    aim = load_gains()["guidance"]["flare_aim_x"]
    assert v_td < vmax and aim < target < 518.0
    x_1, gear_1 = ap.flare.x_1, ap.flare.end_gear_height
    assert c.final_sink_rate(v_td, gear_1, x_1, ap.v_app) == v_td               # nominal
    assert c.final_sink_rate(v_td, gear_1 + 0.5, x_1, 52.0) == v_td             # head wind, 0.5 m high
    high = c.final_sink_rate(v_td, 1.8, x_1, 50.0)
    assert high == pytest.approx(1.8 * 50.0 / (target - x_1))
    assert v_td < high < vmax
    assert c.final_sink_rate(v_td, 2.5, x_1, 55.0) == vmax
    assert c.final_sink_rate(v_td, 2.5, target + 5.0, 55.0) == vmax           # past the target
    c.final_sink_max = 0.0                                                   # off: the paper's law
    assert c.final_sink_rate(v_td, 2.5, x_1, 55.0) == v_td


def test_lands_near_the_aim_point_without_turbulence_over_ground_effect():
    """The precision the law is for (docs/autopilot.md sec. 8.2), in calm air without
    turbulence, every sensor error on: over 3 seeds with nominal ground effect the touchdown
    lies within 60 m of the aim point with a seed spread under 20 m (Table 2's no-turbulence
    rows, 5 seeds through the FMI master: 3.7-23.2 m), and without ground effect and with
    1.5 x of it it stays within 80 m of the aim (the first law: 417 / 728 / 917 m)."""
    aim = load_gains()["guidance"]["flare_aim_x"]
    calm = dict(wind_speed=0.0, turbulence_level=0)
    xs, sinks = [], []
    for s in (1, 2, 3):
        f = fly(Scenario(seed=s, sensor_seed=s, **calm)).figures()
        assert f["happened"]
        xs.append(f["x"])
        sinks.append(f["sink_rate"])
    assert abs(statistics.fmean(xs) - aim) < 60.0, xs
    assert statistics.stdev(xs) < 20.0, xs
    assert all(0.3 < v < 0.9 for v in sinks), sinks
    for ge in (0.0, 1.5):
        f = fly(Scenario(seed=1, sensor_seed=1, ground_effect=ge, **calm)).figures()
        assert f["happened"] and abs(f["x"] - aim) < 80.0, (ge, f["x"])
        assert 0.2 < f["sink_rate"] < 1.0, (ge, f["sink_rate"])


def test_retard_stops_at_the_speed_floor_and_holds_it_without_the_laws_thrust():
    """Once retarded the throttle runs toward idle; at the speed floor (retard_speed_drop
    below the reference) the retard stops and the lever follows the speed hold alone: a
    PI law on the speed below the floor (the law's own throttle, which asks for thrust
    for the path too, held the MD-11 in the air at 240 kN), up to the hold's lever
    maximum above idle; with the hold off, a law asking for more thrust is not followed
    and one asking for less is (docs/autopilot.md sec. 8.4). The floor latches here on its
    first sample (persistence 0); the default's 0.3 s is the next test's."""
    g = {**load_gains()["guidance"], "flare_speed_floor_persistence_s": 0.0}
    c = FlareControl(g, 0.1)
    U0, u_ref = 61.73, 0.0
    assert c.hold_gain > 0.0 and c.hold_int_gain > 0.0 and 0.0 < c.hold_max < math.radians(10.0)
    assert c.throttle_rate(0.02) == 0.02                       # not retarded: the law's
    assert c.update_retard(c.retard_height + 1.0) is False
    assert c.update_retard(c.retard_height - 1.0) is True
    c.speed_reference(u_ref, 0.0, U0)                          # at the approach speed
    assert c.throttle_rate(0.02) == pytest.approx(-c.retard_rate)
    floor = u_ref - c.retard_drop / U0
    assert c.speed_reference(u_ref, floor - 1.0 / U0, U0) == pytest.approx(floor)   # 1 m/s below
    first = c.throttle_rate(-0.5)                              # the law's throttle is not followed
    assert first == pytest.approx(c.hold_int_gain * 1.0)       # the integral's share (no rate yet)
    c.speed_reference(u_ref, floor - 2.0 / U0, U0)             # slowing on: + the proportional share
    assert c.throttle_rate(-0.5) == pytest.approx(c.hold_gain * 1.0 / c.T + c.hold_int_gain * 2.0)
    # the lever near the hold's maximum: no more than up to it
    assert c.throttle_rate(-0.5, c.hold_max - 1e-4) == pytest.approx(1e-4 / c.T)
    # latched: back above the floor the lever is run down by the hold, not the retard
    c.speed_reference(u_ref, floor + 0.5 / U0, U0)
    assert c.throttle_rate(0.0) == pytest.approx(c.hold_gain * (-2.5) / c.T + c.hold_int_gain * (-0.5))
    # reaching the floor with the lever above the hold's maximum (still in the pull-up):
    # that lever is the ceiling, not cut down to the maximum
    high = FlareControl(g, 0.1)
    high.update_retard(0.0)
    high.speed_reference(u_ref, floor - 1.0 / U0, U0)
    assert high.throttle_rate(0.0, 3.0 * high.hold_max) == 0.0          # held there, not cut
    assert high.hold_top == pytest.approx(3.0 * high.hold_max)
    assert high.throttle_rate(0.0, 2.0 * high.hold_max) == pytest.approx(high.hold_int_gain * 1.0)
    # the hold off: the old floor (the law's cuts only)
    off = FlareControl({**g, "flare_speed_hold_gain_deg_per_mps": 0.0}, 0.1)
    off.update_retard(0.0)
    off.speed_reference(u_ref, floor - 0.01, U0)
    assert off.throttle_rate(0.02) == 0.0
    assert off.throttle_rate(-0.01) == -0.01


def test_final_segment_restarts_the_integral_so_the_command_does_not_climb_back():
    """The final ramp starts at the estimated height with the integral cleared: kept, it
    was integrated against a ramp it had itself lifted by k x integral, unwound within
    seconds and took the command back up by that much (in the campaign's ballooned
    flares: 4-6 m; Table 2 row 4: the 0.68 m/s ramp fell at 0.1 m/s)."""
    c = _control()
    assert c.final_restart
    for _ in range(40):
        c.height_command(6.0, 2.0, 5.0)               # learnt: 4 m too high for 4 s
    assert c.k_int * c.integral > 3.0
    c.start_final(100.0, 6.0, 1.0)
    cmds = []
    for k in range(30):                               # the aircraft stays on the ramp
        t = 100.0 + 0.1 * k
        cmds.append(c.height_command(c.final_height(t), c.final_height(t), 3.0))
    assert cmds[0] == pytest.approx(6.0)
    assert cmds[-1] == pytest.approx(6.0 - 2.9, abs=1e-9)    # 1 m/s for 2.9 s, nothing added back


def test_flare_path_ends_on_the_sink_rate_at_the_scheduled_speed():
    """The flare path's end slope is the touchdown sink rate over the scheduled approach
    speed (the ground speed in calm air): a heavy aircraft flying 1.08 U0 reaches the
    constant sink-rate segment at 0.64 m/s, not 0.69 m/s; the gear still reaches the
    runway at the aim point."""
    aim = load_gains()["guidance"]["flare_aim_x"]
    design = Autopilot()
    heavy = Autopilot(gross_weight=48000.0)
    assert heavy.v_app > 1.07 * design.v_app
    for ap in (design, heavy):
        f = ap.flare
        assert f.slope(f.x_1) == pytest.approx(-ap.params["touchdown_sink_rate"] / ap.v_app, rel=1e-12)
        assert f.height(aim) - f.gear_offset == pytest.approx(0.0, abs=1e-9)
    assert heavy.flare.x_1 > design.flare.x_1         # a shallower end slope: a longer path


def test_long_landing_protection_latches_on_the_predicted_touchdown_point():
    """The protection watches the touchdown point predicted from the estimated gear height,
    sink rate (at least its minimum) and ground speed below its gear height, and latches
    when that point passes its limit: the nominal hand-over (the gear 0.63 m up at x_1 =
    320 m, 0.64 m/s at 62 m/s: 381 m) does not, a float 1.5 m up does; below the window's
    lower gear height (above the path's 0.63 m end) it does not watch (docs/autopilot.md
    sec. 8.8)."""
    c = _control()
    assert 0.0 < c.long_x < 518.2 and 0.0 < c.long_gear_height < c.retard_height
    assert c.update_long_protection(320.0, 0.63, 0.64, 62.0) is False
    assert c.update_long_protection(200.0, c.long_gear_height + 1.0, 0.0, 62.0) is False   # above it
    assert c.update_long_protection(-100.0, 0.0, 0.0, 62.0) is False                        # on the ground
    assert 0.63 < c.long_gear_height_min < 1.5
    assert c.update_long_protection(300.0, 0.63, 0.0, 62.0) is False     # below the window (engines too slow)
    assert c.long_elevator(3.0, 2.0, 0.0) == 0.0                                            # not latched
    # 1.5 m up at 250 m, sinking 0.3 m/s at 62 m/s: 560 m predicted
    assert c.update_long_protection(250.0, 1.5, 0.3, 62.0) is True
    assert c.update_long_protection(320.0, 0.63, 0.64, 62.0) is True                        # latched
    off = FlareControl({**load_gains()["guidance"], "flare_long_protect_x": 0.0}, 0.1)
    assert off.update_long_protection(250.0, 1.5, 0.0, 62.0) is False


def test_long_landing_protection_cuts_the_thrust_and_pushes_the_nose_down():
    """Once latched: the lever runs to idle (past the speed hold and its ceiling), the final
    segment may sink faster, and the elevator gets a nose-down share for the height above
    the command and the sink rate below the command's, never nose-up, at most its maximum."""
    c = _control()
    c.update_retard(0.0)
    floor = -c.retard_drop / 61.73
    _slow_until_latched(c, 0.0, floor - 1.0 / 61.73, 61.73)              # at the floor, slow
    assert c.throttle_rate(0.0, math.radians(20.0)) == 0.0               # held at the pull-up's lever
    assert c.hold_top == pytest.approx(math.radians(20.0))
    v_before = c.final_sink_rate(0.64, 3.0, 400.0, 55.0)
    assert v_before == pytest.approx(c.final_sink_max)
    assert c.update_long_protection(250.0, 3.0, 0.2, 55.0)
    assert c.throttle_rate(0.0, math.radians(20.0)) == pytest.approx(-c.retard_rate)    # to idle
    assert c.throttle_rate(0.0, c.long_lever) <= 0.0 + 1e-12                           # no more
    assert c.long_sink_max > c.final_sink_max
    assert c.final_sink_rate(0.64, 3.0, 400.0, 55.0) == pytest.approx(min(3.0 * 55.0 / 40.0, c.long_sink_max))
    de = c.long_elevator(1.0, 1.0, 0.5)
    assert de == pytest.approx(c.long_k_h * 1.0 + c.long_k_v * 0.5)
    assert c.long_elevator(-2.0, 0.5, 1.2) == 0.0                        # below and sinking: none
    assert c.long_elevator(3.0, 2.0, c.long_sink_max) == 0.0             # sinking at the maximum: none
    assert c.long_elevator(10.0, 2.0, 0.0) == pytest.approx(c.long_elevator_max)


def test_ground_effect_lift_part_has_its_own_low_pass():
    """gust_command's model-lift part (W_ge) is low-passed with flare_ground_effect_time_constant_s,
    by default the gust feed-forward's own time constant (the design file's law); 0 passes it
    at once. The filter's wind estimate W keeps its own low-pass either way."""
    import numpy as np

    gu = dict(load_gains()["guidance"])
    gu.pop("flare_ground_effect_time_constant_s", None)
    dHw = np.array([[0.0, 0.5], [0.0, 0.0], [0.0, 0.0]])
    W, W_ge = np.zeros(2), np.array([0.0, 1.0])
    default = FlareControl(gu, 0.1)
    assert default.ge_tau == default.gust_tau > 0.0
    first = default.gust_command(dHw, W, W_ge)[0]
    full = -default.gust_ff * 0.5
    assert first == pytest.approx(full * 0.1 / default.gust_tau, rel=1e-12)
    now = FlareControl({**gu, "flare_ground_effect_time_constant_s": 0.0}, 0.1)
    assert now.gust_command(dHw, W, W_ge)[0] == pytest.approx(full, rel=1e-12)
    # the turbulence part is unchanged by it: a unit estimate with no lift
    a, b = FlareControl(gu, 0.1), FlareControl({**gu, "flare_ground_effect_time_constant_s": 0.0}, 0.1)
    est = np.array([0.0, 1.0])
    assert a.gust_command(dHw, est, np.zeros(2))[0] == b.gust_command(dHw, est, np.zeros(2))[0] != 0.0


def test_ground_effect_lag_shrinks_with_the_gear_height_below_its_option_height():
    """flare_ground_effect_lag_gear_height (docs/autopilot.md sec. 8.18, round 2): off (0,
    the design file's) the model-lift part's low-pass is the same at any gear height, a negative
    gear estimate too; on, above its height the same, at half of it half the time constant, at
    or below the runway none."""
    import numpy as np

    gu = dict(load_gains()["guidance"])
    assert GROUND_EFFECT_LAG_KEY not in gu
    dHw = np.array([[0.0, 0.5], [0.0, 0.0], [0.0, 0.0]])
    W, W_ge = np.zeros(2), np.array([0.0, 1.0])
    tau, full = FlareControl(gu, 0.1).ge_tau, -FlareControl(gu, 0.1).gust_ff * 0.5
    first = full * 0.1 / tau
    for gear in (math.nan, 5.0, 0.2, -0.3):
        assert FlareControl(gu, 0.1).gust_command(dHw, W, W_ge, gear)[0] == first
    on = {**gu, GROUND_EFFECT_LAG_KEY: 4.0}
    assert FlareControl(on, 0.1).gust_command(dHw, W, W_ge, 4.0)[0] == first
    assert FlareControl(on, 0.1).gust_command(dHw, W, W_ge, 2.0)[0] == pytest.approx(2.0 * first, rel=1e-12)
    assert FlareControl(on, 0.1).gust_command(dHw, W, W_ge, -0.3)[0] == pytest.approx(full, rel=1e-12)


def test_the_final_ramp_slides_down_to_an_aircraft_below_it_and_re_aims_its_sink_rate():
    """docs/autopilot.md sec. 8.10: while the aircraft sinks slower than the ramp, steer_final
    re-anchors the ramp without a step and asks for the sink rate that reaches the re-aim's
    target from where the aircraft is (never less than the segment's), and a ramp above an
    aircraft sinking no faster than it follows it down instead of pulling it back up."""
    g = {**load_gains()["guidance"], "flare_final_steer": 1.0, "flare_final_follow_down": 1.0}
    fc = FlareControl(g, 0.1)
    target, v_max = fc.steer_target_x, fc.final_sink_max
    fc.start_final(10.0, 3.0, 0.64)
    # the aircraft 1 m above the ramp, 2 m of gear, 80 m before the target at 60 m/s
    fc.steer_final(11.0, 3.0, 0.5, 0.64, 2.0, target - 80.0, 60.0)
    assert fc.final_height(11.0) == pytest.approx(3.0 - 0.64)           # no step in the command
    assert fc.v_final == pytest.approx(min(2.0 * 60.0 / 80.0, v_max))   # re-aimed
    # the aircraft below the ramp and sinking faster than it: the ramp stays
    fc.steer_final(11.1, 1.5, 1.2, 0.64, 0.3, target - 70.0, 60.0)
    assert fc.final_height(11.1) == pytest.approx(3.0 - 0.64 - 0.1 * min(1.5, v_max))
    assert fc.v_final == pytest.approx(min(1.5, v_max))                 # not re-aimed: sinking fast
    # below it and sinking no faster: the ramp comes down to it
    fc.steer_final(11.2, 1.5, 0.5, 0.64, 0.3, target - 64.0, 60.0)
    assert fc.final_height(11.2) == pytest.approx(1.5)
    assert fc.v_final == pytest.approx(min(1.5, v_max))                 # re-aimed never lower
    # off: the ramp and its sink rate stay those of the hand-over
    off = FlareControl({**g, "flare_final_steer": 0.0, "flare_final_follow_down": 0.0}, 0.1)
    off.start_final(10.0, 3.0, 0.64)
    off.steer_final(11.0, 1.0, 0.2, 0.64, 2.0, target - 80.0, 60.0)
    assert off.final_height(11.0) == pytest.approx(3.0 - 0.64) and off.v_final == 0.64


def test_the_pitch_rate_factor_is_the_air_relative_path_s_and_one_when_off():
    """docs/autopilot.md sec. 8.10: the flare path's pitch-rate feed-forward times V_g / V_air
    (the air-relative path's rotation), head wind positive; 1 with the option off."""
    g = load_gains()["guidance"]
    on = FlareControl({**g, "flare_pitch_rate_air_path": 1.0}, 0.1)
    off = FlareControl({**g, "flare_pitch_rate_air_path": 0.0}, 0.1)
    assert off.pitch_rate_factor(50.0, 10.0) == 1.0
    assert on.pitch_rate_factor(50.0, 10.0) == pytest.approx(50.0 / 60.0)   # head wind: slower
    assert on.pitch_rate_factor(60.0, -5.0) == pytest.approx(60.0 / 55.0)   # tail wind: faster
    assert on.pitch_rate_factor(60.0, 0.0) == 1.0


def test_the_pitch_rate_head_wind_is_the_steady_part_or_all_low_passed_as_asked():
    """docs/autopilot.md sec. 8.10: rate_head_wind gives the steady-wind estimate alone or with
    the gust states' part, through a first-order low-pass that starts at its first value."""
    g = load_gains()["guidance"]
    raw = FlareControl({**g, "flare_pitch_rate_steady_wind": 0.0, "flare_pitch_rate_wind_time_constant_s": 0.0}, 0.1)
    assert raw.rate_head_wind(0.08, 0.03) == pytest.approx(0.11)
    steady = FlareControl({**g, "flare_pitch_rate_steady_wind": 1.0, "flare_pitch_rate_wind_time_constant_s": 0.0}, 0.1)
    assert steady.rate_head_wind(0.08, 0.03) == 0.08
    lp = FlareControl({**g, "flare_pitch_rate_steady_wind": 0.0, "flare_pitch_rate_wind_time_constant_s": 2.0}, 0.1)
    assert lp.rate_head_wind(0.1, 0.0) == pytest.approx(0.1)            # starts at its first value
    for _ in range(20):                                                 # 2 s of a step to 0: e^-1 left
        w = lp.rate_head_wind(0.0, 0.0)
    assert w == pytest.approx(0.1 * (1.0 - 0.05) ** 20)
    lp.reset()
    assert lp.rate_head_wind(-0.05, 0.0) == pytest.approx(-0.05)        # a new flare starts afresh


def test_the_speed_floor_latches_after_its_persistence_and_at_once_without():
    """docs/autopilot.md sec. 8.10: with flare_speed_floor_persistence_s the floor latches only
    once the airspeed has stayed at or below it that long; one sample under it does not
    (0.3 s by default: sec. 8.10, round 2)."""
    g = load_gains()["guidance"]
    assert FlareControl(g, 0.1).floor_persist == pytest.approx(0.3)
    once = FlareControl({**g, "flare_speed_floor_persistence_s": 0.0}, 0.1)
    assert once.at_floor(True)
    fc = FlareControl({**g, "flare_speed_floor_persistence_s": 0.3}, 0.1)
    assert not fc.at_floor(True) and not fc.at_floor(False)            # one sample, then above
    assert [fc.at_floor(True) for _ in range(3)] == [False, False, True]
    floor = 1.0 - 3.0 / 61.73                                            # u' of the floor at u_ref 1
    fc.reset()
    fc.speed_reference(1.0, floor - 1e-4, 61.73)
    assert not fc.speed_floor                                            # a sample under: not latched
    for _ in range(3):
        fc.speed_reference(1.0, floor - 1e-4, 61.73)
    assert fc.speed_floor


def test_pitch_floor_bounds_the_nose_down_share_by_the_attitude():
    """The final segment's pitch floor (docs/autopilot.md sec. 8.13): above its gear height
    or with its gain 0 the protection's share passes unchanged; below, the share is at most
    the gain times the pitch's margin above the floor, and under the floor the elevator goes
    nose up (negative) by the gain times the deficit, at most its maximum."""
    g = {**load_gains()["guidance"], "flare_pitch_floor_deg": 1.0, "flare_pitch_floor_gear_height": 10.0,
         "flare_pitch_floor_elevator_deg_per_deg": 2.0, "flare_pitch_floor_elevator_max_deg": 10.0}
    c = FlareControl(g, 0.1)
    d = math.radians
    assert c.pitch_floor(d(6.0), d(-3.0), 10.5) == d(6.0)                      # above its height
    assert c.pitch_floor(d(6.0), d(5.0), 2.0) == d(6.0)                        # 4 deg margin: 8 deg allowed
    assert c.pitch_floor(d(6.0), d(2.0), 2.0) == pytest.approx(d(2.0))         # 1 deg margin: 2 deg
    assert c.pitch_floor(0.0, d(2.0), 2.0) == 0.0                              # never adds a push
    assert c.pitch_floor(d(6.0), d(-1.0), 2.0) == pytest.approx(-d(4.0))       # 2 deg under: 4 nose up
    assert c.pitch_floor(d(6.0), d(-9.0), 2.0) == pytest.approx(-d(10.0))      # at most its maximum
    off = FlareControl({**g, "flare_pitch_floor_elevator_deg_per_deg": 0.0}, 0.1)
    assert off.pitch_floor(d(6.0), d(-3.0), 2.0) == d(6.0)
    design = FlareControl(load_gains()["guidance"], 0.1)                       # design: on (sec. 8.14)
    assert design.pitch_floor(d(6.0), d(1.0), 2.0) == pytest.approx(d(2.0))    # 0 deg floor, gain 2
    assert design.pitch_floor(d(6.0), d(-3.0), 2.0) == pytest.approx(-d(6.0))


def test_pitch_ceiling_pushes_above_the_attitude_and_stops_the_nose_up_trim():
    """The flare's pitch ceiling (docs/autopilot.md sec. 8.19): with its gain 0, above its
    gear height or at or under the ceiling the elevator passes unchanged and the stabilizer's
    rate too; above, the nose-down share is at least the gain times the excess, at most its
    maximum, and the stabilizer gets no nose-up (negative) rate."""
    g = {**load_gains()["guidance"], "flare_pitch_ceiling_deg": 9.0, "flare_pitch_ceiling_gear_height": 10.0,
         "flare_pitch_ceiling_elevator_deg_per_deg": 2.0, "flare_pitch_ceiling_elevator_max_deg": 6.0,
         "flare_pitch_ceiling_relief": 1.0}
    c = FlareControl(g, 0.1)
    d = math.radians
    assert c.pitch_ceiling(d(1.0), d(12.0), 10.5) == d(1.0) and not c.ceiling_on    # above its height
    assert c.stabilizer_rate(-0.01) == -0.01
    assert c.pitch_ceiling(d(1.0), d(9.0), 2.0) == d(1.0) and not c.ceiling_on      # at the ceiling
    assert c.pitch_ceiling(0.0, d(10.0), 2.0) == pytest.approx(d(2.0)) and c.ceiling_on   # 1 deg over: 2
    assert c.stabilizer_rate(-0.01) == 0.0 and c.stabilizer_rate(0.01) == 0.01
    assert c.pitch_ceiling(d(3.0), d(10.0), 2.0) == d(3.0)                          # a larger share kept
    assert c.pitch_ceiling(0.0, d(14.0), 2.0) == pytest.approx(d(6.0))              # at most its maximum
    assert c.pitch_ceiling(-d(4.0), d(9.5), 2.0) == pytest.approx(d(1.0))           # over a floor's nose-up
    assert c.ceiling_relief
    off = FlareControl({**g, "flare_pitch_ceiling_elevator_deg_per_deg": 0.0}, 0.1)
    assert off.pitch_ceiling(d(1.0), d(14.0), 2.0) == d(1.0) and not off.ceiling_on
    assert off.stabilizer_rate(-0.01) == -0.01


def test_flare_throttle_advance_bound_only_caps_the_laws_advance_before_the_retard():
    """flare_throttle_advance_max_dps (docs/md11-data.md, "Session 26"): on the flare path,
    before the retard, the law's throttle advance is capped at the bound and its reduction
    passes; absent (both airframes' designs), the law's rate is returned as it is."""
    g = dict(load_gains()["guidance"])
    assert "flare_throttle_advance_max_dps" not in g
    free = FlareControl(g, 0.1)
    assert free.throttle_rate(0.3) == 0.3 and free.throttle_rate(-0.2) == -0.2
    bounded = FlareControl({**g, "flare_throttle_advance_max_dps": 1.0}, 0.1)
    assert bounded.throttle_rate(0.3) == pytest.approx(math.radians(1.0))
    assert bounded.throttle_rate(-0.2) == -0.2
    assert FlareControl({**g, "flare_throttle_advance_max_dps": 0.0}, 0.1).throttle_rate(0.3) == 0.0
    bounded.update_retard(0.5 * g["flare_retard_gear_height"])   # retarded: toward idle as before
    assert bounded.throttle_rate(0.3) == pytest.approx(-math.radians(g["flare_retard_rate_dps"]))
