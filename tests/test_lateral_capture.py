"""Issue 11 item 4, mild turbulence: the localizer capture path (guidance.py) and the
lateral law's feed-forward (autopilot.py, docs/autopilot.md 7.3). Campaign runs of
campaigns/robustness.toml that rolled over in paper-average turbulence before the change
are flown again in-process with their own parameters and must now land in the box."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

import steepland
from steepland.analysis.metrics import landing_metrics
from steepland.cosim.closed_loop import Scenario, fly
from steepland.ssp.scenarios import TABLE2
from steepland_autopilot import guidance as gd
from steepland_autopilot.autopilot import Autopilot

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "tools"))
from replay_runs import figures, scenario_for  # noqa: E402

G = 9.80665


@pytest.mark.parametrize("y0, y0dot", [(-315.0, 31.0), (-480.0, 38.0), (-200.0, 35.0), (-300.0, 5.0),
                                       (60.0, 8.0), (250.0, -30.0)])
def test_localizer_capture_path_starts_where_the_aircraft_is_and_keeps_the_bank(y0, y0dot):
    """The path starts at the aircraft's offset and cross-track velocity with zero
    cross-track acceleration and jerk (no step in the bank, nor in the roll rate, asked
    for), its derivatives are
    consistent, its largest acceleration is within g tan(bank) and it converges."""
    amax = G * math.tan(gd.LOC_CAPTURE_BANK)
    tau = gd.localizer_capture_time_constant(y0, y0dot, amax)
    assert gd.LOC_TAU_MIN <= tau <= gd.LOC_TAU_MAX
    y, yd, ydd = gd.localizer_capture_path(0.0, y0, y0dot, tau)
    assert y == pytest.approx(y0, abs=1e-9) and yd == pytest.approx(y0dot, abs=1e-9)
    assert ydd == pytest.approx(0.0, abs=1e-9)
    h = 1e-4
    for t in (0.5, 3.0, 8.0, 20.0):
        ym, ydm, _ = gd.localizer_capture_path(t - h, y0, y0dot, tau)
        yp, ydp, _ = gd.localizer_capture_path(t + h, y0, y0dot, tau)
        _, yd, ydd = gd.localizer_capture_path(t, y0, y0dot, tau)
        assert (yp - ym) / (2 * h) == pytest.approx(yd, abs=1e-5)
        assert (ydp - ydm) / (2 * h) == pytest.approx(ydd, abs=1e-5)
    ts = np.linspace(0.0, 15.0 * tau, 3001)
    peak = max(abs(gd.localizer_capture_path(t, y0, y0dot, tau)[2]) for t in ts)
    assert peak <= amax * 1.001 or tau == gd.LOC_TAU_MAX
    # a quadruple pole: the offset decays as t^3 exp(-t/tau)
    assert abs(gd.localizer_capture_path(15.0 * tau, y0, y0dot, tau)[0]) < 0.01 * abs(y0)
    # and it starts without a roll rate: zero cross-track jerk
    ydd_p, ydd_0 = gd.localizer_capture_path(1e-4, y0, y0dot, tau)[2], 0.0
    assert abs(ydd_p - ydd_0) / 1e-4 == pytest.approx(0.0, abs=1e-3)


def test_the_paper_30_deg_capture_path_does_not_overshoot():
    # the default scenario's capture: 315 m left of the centerline at 31 m/s toward it
    tau = gd.localizer_capture_time_constant(-315.0, 31.0, G * math.tan(gd.LOC_CAPTURE_BANK))
    ys = [gd.localizer_capture_path(t, -315.0, 31.0, tau)[0] for t in np.linspace(0, 60, 601)]
    assert max(ys) <= 0.5


def _path_crossing_and_bank(y0, y0dot, tau):
    ts = np.linspace(0.0, 15.0 * tau, 3001)
    pts = [gd.localizer_capture_path(t, y0, y0dot, tau) for t in ts]
    side = -math.copysign(1.0, y0)
    return max(side * p[0] for p in pts), math.atan(max(abs(p[2]) for p in pts) / G)


@pytest.mark.parametrize("y0, y0dot", [(-341.0, 34.73), (-349.9, 34.73), (250.0, -30.0)])
def test_a_capture_inside_its_curve_banks_more_instead_of_crossing_the_centerline(y0, y0dot):
    """341 m off at 34.7 m/s (the 30 deg intercept engaged at once, before the wind estimate has
    converged): every 15 deg path crosses the centerline (23 m); with the ceiling the path
    stays on its side within LOC_PATH_CROSSING plus the sampling's error, inside the ceiling."""
    bank = gd.LOC_CAPTURE_BANK
    amax, ceiling = G * math.tan(bank), G * math.tan(bank + gd.LOC_CAPTURE_BANK_MARGIN)
    tau15 = gd.localizer_capture_time_constant(y0, y0dot, amax)
    tau = gd.localizer_capture_time_constant(y0, y0dot, amax, ceiling)
    cross15, _ = _path_crossing_and_bank(y0, y0dot, tau15)
    cross, peak = _path_crossing_and_bank(y0, y0dot, tau)
    assert cross15 > 5.0 * gd.LOC_PATH_CROSSING
    assert tau < tau15 and cross <= gd.LOC_PATH_CROSSING + 0.1
    assert bank < peak <= bank + gd.LOC_CAPTURE_BANK_MARGIN + 1e-3


def test_a_capture_that_does_not_cross_keeps_its_bank_limited_path():
    amax = G * math.tan(gd.LOC_CAPTURE_BANK)
    for y0, y0dot in ((-315.0, 31.0), (-386.9, 34.59), (-300.0, 5.0)):
        assert gd.localizer_capture_time_constant(y0, y0dot, amax, 2.0 * amax) == \
            gd.localizer_capture_time_constant(y0, y0dot, amax)


def test_a_capture_beyond_the_ceiling_takes_the_ceiling_path():
    """200 m off at 35 m/s cannot be flown in without crossing even at 20 deg: the path is the
    ceiling's (the least crossing the ceiling allows), not the 15 deg one (199 m across)."""
    amax, ceiling = G * math.tan(gd.LOC_CAPTURE_BANK), G * math.tan(gd.LOC_CAPTURE_BANK + gd.LOC_CAPTURE_BANK_MARGIN)
    tau = gd.localizer_capture_time_constant(-200.0, 35.0, amax, ceiling)
    cross, peak = _path_crossing_and_bank(-200.0, 35.0, tau)
    cross15, _ = _path_crossing_and_bank(-200.0, 35.0, gd.localizer_capture_time_constant(-200.0, 35.0, amax))
    assert cross < 0.5 * cross15 and peak <= gd.LOC_CAPTURE_BANK + gd.LOC_CAPTURE_BANK_MARGIN + 1e-3
    assert gd.localizer_capture_time_constant(-200.0, 35.0, amax, ceiling * 1.2) < tau


def test_default_landing_with_the_capture_path_keeps_the_bank_and_the_touchdown():
    """The default scenario flies the capture within the path's bank (the paper's capture,
    localizer_capture_bank = 0, reaches 17 deg) and lands where the paper's capture does."""
    new = fly(Scenario())
    old = fly(Scenario(autopilot_params={"localizer_capture_bank": 0.0}))
    bank_new = math.degrees(float(np.max(np.abs(new.truth["phi"]))))
    bank_old = math.degrees(float(np.max(np.abs(old.truth["phi"]))))
    assert bank_new < bank_old and bank_new < 16.0
    f = new.figures()
    assert f["happened"] and abs(f["x"] - old.figures()["x"]) < 15.0
    assert f["lateral_overshoot"] < 3.0 and f["lateral_settling_time"] < 40.0


# campaign runs lost before the change (last session's 2,000-run campaign, touchdowns.csv):
# 238 (paper average, 47.9 t at 66.7 m/s, 6 kt tail wind): rolled to 73 deg in a lateral
# limit cycle from the capture on, 5.9 m/s at touchdown; 1 (paper average, 21 kt head and
# 13 kt cross wind from the left, capture at 9.8 s on an unconverged wind estimate): rolled
# over, into the ground at 107 m/s
@pytest.mark.parametrize("run", [238, 1])
def test_formerly_lost_campaign_runs_land_in_the_box(robustness, run):
    params = robustness.parameters(run)
    assert params["wind.turbulence_level"] == 1
    f = figures(fly(scenario_for(params)))
    assert f["landed"] and f["in_box"], f
    assert f["max_bank_deg"] < 30.0


# a straight-in approach 30 m left of the centerline and parallel to it, 10 kt crosswind,
# average turbulence, 30 m below the glideslope (issue 12: both modes stayed armed)
PARALLEL = dict(wind_speed=5.14, wind_from=math.pi / 2,
                start=dict(x0=-6000.0, y0=-30.0, height0=600.0, psi0=0.0))


def test_parallel_offset_is_captured_by_the_path_and_lands():
    run = fly(Scenario(**PARALLEL, t_max=200.0))
    notes = [n for n in run.notes if "parallel offset" in n]
    assert len(notes) == 1 and "capture path flies the offset in" in notes[0]
    f = figures(run)
    assert f["landed"] and f["in_box"], f
    assert f["max_bank_deg"] < 20.0 and run.figures()["lateral_overshoot"] < 3.0


def test_150_m_parallel_offset_keeps_the_bank_within_20_deg():
    """From 150 m the parallel-offset capture engages at 5 s on estimates that have not
    converged; with the 15 deg path of a converging intercept the aircraft banked 24.6 deg
    (seed 1), at the 25 deg airline limit. The parallel path's 10 deg budget
    (guidance.PARALLEL_CAPTURE_BANK) keeps it at 17.3 deg (docs/autopilot.md 7.7)."""
    run = fly(Scenario(**{**PARALLEL, "start": {**PARALLEL["start"], "y0": -150.0}}, t_max=200.0))
    f = figures(run)
    assert f["landed"] and f["in_box"], f
    assert f["max_bank_deg"] < 20.0, f


def test_parallel_offset_beyond_the_capture_range_says_why_it_stays_armed():
    """From 300 m the crosswind drift takes the aircraft beyond PARALLEL_OFFSET_MAX by 5 s;
    the localizer then stays armed, and the log says so (issue 12: no silent armed modes)."""
    run = fly(Scenario(**{**PARALLEL, "start": {**PARALLEL["start"], "y0": -300.0}}, t_max=12.0))
    assert not np.any(np.asarray(run.ap["lateral_mode"]) > 0)
    warned = [w for w in run.warnings if "beyond the 300 m" in w]
    assert len(warned) == 1 and "stays armed" in warned[0]


def test_parallel_offset_without_the_path_says_why_it_stays_armed():
    run = fly(Scenario(**PARALLEL, t_max=30.0, autopilot_params={"localizer_capture_bank": 0.0}))
    assert not np.any(np.asarray(run.ap["lateral_mode"]) > 0)
    warned = [w for w in run.warnings if "parallel offset" in w]
    assert len(warned) == 1 and "stays armed" in warned[0]


@pytest.mark.parametrize("wind_y, tc", [(0.0, 4.0), (0.0, 9.0), (-5.14, 6.0), (7.7, 6.0)])
def test_capture_path_desired_state_flies_the_path_cross_track_velocity(wind_y, tc):
    """The desired lateral state on the capture path (heading, sideslip, bank) gives, by the
    filter's own kinematics (Kinematics.velocity), exactly the path's cross-track velocity,
    also in the turn: the bank turns part of the body-z velocity sideways (the -0.106 phi of
    the linear model's y row). Without it the desired state flew 13 % faster across the track
    than the path (docs/autopilot.md 7.6)."""
    ap = Autopilot()
    ap.loc_y0, ap.loc_y0dot = -339.0, 30.7
    ap.loc_tau = gd.localizer_capture_time_constant(ap.loc_y0, ap.loc_y0dot, G * math.tan(gd.LOC_CAPTURE_BANK))
    e = {"theta": ap.theta0 + 0.01, "u": 0.02, "alpha": 0.005}
    z = ap._capture_z(tc, e, 0.0, wind_y)
    _, ydot_d, _ = gd.localizer_capture_path(tc, ap.loc_y0, ap.loc_y0dot, ap.loc_tau)
    vy = ap.kin.velocity(float(z[0]), e["theta"], float(z[1]), e["u"], float(z[2]), e["alpha"])[1] * ap.U0
    assert abs(math.degrees(z[0])) > 8.0          # in the turn: the bank term matters
    assert vy == pytest.approx(ydot_d, rel=1e-6, abs=1e-6)


def test_table2_calm_captures_settle_within_40_s(built_system):
    """Table 2 row 1 (calm, no turbulence) through the FMI master, seeds 1-5: the localizer
    settles within 3 m in 40 s after the capture (docs/results.md, "Capture figures") in
    seed 2, whose MLS azimuth bias (+0.013 deg) puts the indicated centerline 1.2 m right of
    the true one at 5.4 km (45.4 s before the path's kinematics were made consistent), and
    the overshoot stays within 5 m in all five."""
    figs = {s: landing_metrics(steepland.fly(TABLE2[0].parameters(), seed=s, stop_time=400.0,
                                             ssp=built_system))
            for s in range(1, 6)}
    assert figs[2]["localizer_settling"] < 40.0, figs[2]
    assert all(f["lateral_overshoot"] <= 5.0 for f in figs.values()), figs
    assert np.median([f["localizer_settling"] for f in figs.values()]) < 30.0, figs


def test_a_replanned_capture_path_starts_at_the_estimate_with_the_path_s_bank_and_converges():
    """guidance.localizer_replanned_state: the re-planned tail starts at the given offset, rate,
    acceleration and jerk (the bank and roll rate asked for do not jump), its derivatives are
    consistent and it converges on the line within ten of its time constants without crossing
    it (docs/autopilot.md 7.12); the plain path is the first three of localizer_capture_state."""
    tau = 3.2
    start = (-6.0, 0.8, -0.05, 0.01)
    s0 = gd.localizer_replanned_state(0.0, start, tau)
    assert s0 == pytest.approx(start, abs=1e-12)
    h = 1e-4
    for t in (0.5, 2.0, 6.0):
        ym, ydm, _, _ = gd.localizer_replanned_state(t - h, start, tau)
        yp, ydp, _, _ = gd.localizer_replanned_state(t + h, start, tau)
        _, yd, ydd, _ = gd.localizer_replanned_state(t, start, tau)
        assert (yp - ym) / (2 * h) == pytest.approx(yd, abs=1e-5)
        assert (ydp - ydm) / (2 * h) == pytest.approx(ydd, abs=1e-5)
    tail = gd.LOC_REPLAN_RATIO * tau
    ys = [gd.localizer_replanned_state(t, start, tau)[0] for t in np.linspace(0.0, 10.0 * tail, 401)]
    assert max(ys) <= 0.05 and abs(ys[-1]) < 0.01 * abs(start[0])
    for t in (1.0, 12.0, 40.0):
        assert gd.localizer_capture_path(t, -339.0, 30.7, tau) == gd.localizer_capture_state(t, -339.0, 30.7, tau)[:3]


def test_the_autopilot_replans_the_capture_path_from_its_estimates_at_the_replan_times():
    """Autopilot._replan_capture: no re-plan before the first of its re-plan times; at
    it the path continues from the estimated offset and cross-track velocity with the old path's
    acceleration and jerk; one re-plan per time; a new capture (another y0, y0dot, tau) starts
    over on its own path."""
    ap = Autopilot()
    ap.loc_y0, ap.loc_y0dot, ap.loc_tau = -339.0, 30.7, 3.2
    tau, first = ap.loc_tau, gd.LOC_REPLAN_TIMES[0]
    e = {"theta": ap.theta0, "u": 0.0, "alpha": 0.0, "y": -7.5, "vy": 0.9}
    ap._replan_capture(first * tau - 0.1, e)
    assert ap.loc_replan is None
    before = gd.localizer_capture_state(first * tau, -339.0, 30.7, tau)
    ap._replan_capture(first * tau, e)
    key, n, t_r, st = ap.loc_replan
    assert n == 1 and t_r == first * tau and st == (-7.5, 0.9, before[2], before[3])
    assert ap._capture_state(t_r, None) == pytest.approx(st, abs=1e-12)
    z = ap._capture_z(t_r, e, 0.0, 0.0)
    assert z[5] * ap.U0 == pytest.approx(-7.5, abs=1e-9)
    ap._replan_capture(t_r + 0.1, {**e, "y": 50.0})        # not a re-plan time: kept
    assert ap.loc_replan[1] == 1 and ap.loc_replan[3][0] == -7.5
    for k in gd.LOC_REPLAN_TIMES[1:]:        # (with a track law only those up to its start: 7.13)
        ap._replan_capture(k * tau, e)
    assert ap.loc_replan[1] == len(ap._replan_times)
    ap._replan_capture(100.0 * tau, {**e, "y": 50.0})      # after the last: kept
    assert ap.loc_replan[3][0] == -7.5
    ap.loc_y0 = -300.0                                      # another capture: its own path
    assert ap._capture_state(t_r, None) == gd.localizer_capture_state(t_r, -300.0, 30.7, tau)


def test_table2_head_wind_captures_settle_within_40_s():
    """Table 2 row 4 (head wind, no turbulence), seeds 2 and 3, in process: before the capture
    path was re-planned from the estimates the aircraft trailed the path by 3.5 m when it
    reached the line and took that back at about 0.4 m/s, and both settled in 42-45 s; seed 3's
    azimuth bias (+0.030 deg) puts the indicated line 2.9 m on the approach side 40 s after
    the capture (docs/autopilot.md 7.12)."""
    from steepland.campaign.replay import loop_scenario
    for seed in (2, 3):
        p = {**TABLE2[3].parameters(), "wind.seed": seed, "sensors.seed": seed + 1_000_003}
        f = fly(loop_scenario(p)).figures()
        assert f["lateral_settling_time"] <= 40.0 and f["lateral_overshoot"] <= 5.0, (seed, f)
