"""The glideslope engagement far from the path's trim: the capture path's acceleration bounded
(guidance.capture_plan) and the longitudinal law's first elevator command continued from the
one before (Autopilot._engage_offset), docs/autopilot.md 7.15."""

from __future__ import annotations

import math

import numpy as np
import pytest

from steepland_autopilot import guidance as gd

A_MAX = gd.CAPTURE_ACCEL_MAX

#: the MD-11 campaign's run 122 (campaigns/robustness_md11.toml, its 300-run draw): MIL-F-8785C
#: severe, the free airframe climbing 4 m/s, both captures in one step 16 m below the glideslope
RUN_122 = {
    "aircraft.x0_rwy": -6090.828793229817, "aircraft.y0_rwy": -1002.1314782349734,
    "aircraft.height0": 431.3535353448157, "aircraft.psi0": 0.5914036960536994,
    "aircraft.airspeed0": 65.83210804317089, "aircraft.gamma0": 0.0, "wind.turbulence_level": 5,
    "wind.wind_speed": 6.614223926036564, "wind.wind_from": 2.347908576295078, "wind.shear_profile": 0,
    "autopilot.glideslope_angle": 0.09250245035569947, "autopilot.hold_while_armed": True,
    "wind.seed": 499173496, "sensors.seed": 859631143, "sensors.phi_bias_value": -0.0040692572050332635,
    "sensors.theta_bias_value": 0.004864438662351139, "sensors.psi_bias_value": -0.002210789960539472,
    "sensors.fx_bias_value": -0.04452760297228851, "sensors.fy_bias_value": -0.06732596984747274,
    "sensors.fz_bias_value": -0.03486811581339876, "sensors.mls_az_bias_value": -5.809400173013284e-05,
    "sensors.mls_el_bias_value": 3.240060079950413e-05, "sensors.dme_bias_value": 4.956673659772258,
    "sensors.radar_bias_value": 0.534332771981949, "sensors.baro_bias_value": -0.45038334514552725,
    "sensors.baro_sink_rate_bias_value": 0.0, "sensors.baro_sink_rate_bias_sigma": 0.0,
    "sensors.radar_bias_sigma": 0.0, "sensors.attitude_bias_sigma": 0.0, "sensors.dme_bias_sigma": 0.0,
    "sensors.accel_bias_sigma": 0.0, "sensors.mls_az_bias_sigma": 0.0, "sensors.mls_el_bias_sigma": 0.0,
    "sensors.baro_bias_sigma": 0.0, "aircraft.ground_effect": 1.094926288642506,
    "aircraft.mass": 185947.34781962182, "aircraft.cg_mac": 0.28633586795603827,
    "aircraft.k_CL_alpha": 1.0442746506000486, "aircraft.k_Cm_alpha": 0.8541367616694451,
    "aircraft.k_Cm_q": 0.8129028162132746, "aircraft.k_Cm_de": 0.8881340254985822,
    "aircraft.k_Cl_beta": 0.902311859665913, "aircraft.k_Cn_beta": 0.9043744372626534,
    "aircraft.k_Cl_p": 1.036053873072302, "aircraft.k_Cn_r": 0.8495863926821797,
    "aircraft.k_Cl_da": 0.9061581560459148, "aircraft.k_Cn_dr": 0.869445510388848,
    "aircraft.engine_time_constant": 2.7022022482212544, "aircraft.k_servo_time_constant": 1.5361795845110522,
    "autopilot.gross_weight": 185947.34781962182}


def _acceleration(e0: float, e0dot: float, tau: float, t_end: float = 80.0, dt: float = 0.01):
    """(t, e, rate, acceleration by differences of the rate) of the bounded path."""
    plan = gd.capture_plan(e0, e0dot, tau)
    t = np.arange(0.0, t_end, dt)
    e, r = np.array([gd.bounded_capture_offset(s, e0, e0dot, tau, plan) for s in t]).T
    return plan, t, e, r, np.diff(r) / dt


def test_a_capture_within_the_bound_keeps_its_path():
    """A Table 2 capture (33 m below, closing at 5.6 m/s) asks for less than the bound: the path
    is capture_offset's, to the last bit."""
    e0, e0dot = 33.0, -5.6
    tau = gd.capture_time_constant(e0, e0dot)
    assert abs(gd.capture_accel0(e0, e0dot, tau)) < A_MAX
    plan = gd.capture_plan(e0, e0dot, tau)
    assert plan[0] == 0.0
    for s in (0.0, 0.05, 1.0, 3.7, 12.0, 40.0):
        assert gd.bounded_capture_offset(s, e0, e0dot, tau, plan) == gd.capture_offset(s, e0, e0dot, tau)


@pytest.mark.parametrize("e0, e0dot", [(16.0, -10.5), (40.0, -12.0), (-30.0, 9.0), (0.5, -15.0),
                                       (60.0, -14.0), (-10.0, 12.0), (8.0, -6.0)])
def test_the_bounded_path_starts_at_the_state_and_stays_within_the_bound(e0, e0dot):
    """Far from trim (run 122's 16 m below closing at 10.5 m/s asked for 5.2 m/s^2): the path
    starts at the height and rate it finds, never asks for more than the bound, has no step
    in height or rate, and still converges onto the glideslope."""
    tau = gd.capture_time_constant(e0, e0dot)
    plan, t, e, r, acc = _acceleration(e0, e0dot, tau)
    assert abs(gd.capture_accel0(e0, e0dot, tau)) > A_MAX      # (these all need the bound)
    assert plan[0] > 0.0
    assert (e[0], r[0]) == (e0, e0dot)
    assert np.max(np.abs(acc)) <= A_MAX * (1.0 + 1e-6)
    t1 = plan[0]
    before = gd.bounded_capture_offset(t1 * (1.0 - 1e-12), e0, e0dot, tau, plan)
    assert before == pytest.approx(gd.bounded_capture_offset(t1, e0, e0dot, tau, plan), abs=1e-9)
    assert abs(e[-1]) < 0.5 and abs(r[-1]) < 0.1


def test_md11_run_122_engages_without_a_step_in_the_elevator():
    """The MD-11 run that was lost (both captures in one step far below the path, the elevator
    commanded to 5.6 times its stop, docs/md11-data.md session 24): the law's first elevator
    command continues the one before, the capture path keeps the pitch within +-12 deg, and
    the aircraft is back on the glideslope."""
    from dataclasses import replace

    import steepland.cosim.closed_loop as cl
    from steepland.campaign.replay import loop_scenario
    from steepland.design.pipeline import gains_dict, run_design
    from steepland.runtime import aircraft_data

    md11 = str(aircraft_data.resolve("md11"))
    gains = gains_dict(run_design(aircraft="md11"))
    r = cl.fly(replace(loop_scenario(RUN_122, t_max=60.0), aircraft_file=md11), gains=gains)
    vm, ele = r.ap["vertical_mode"], np.degrees(r.ap["elevator_cmd"])
    k = int(np.argmax(vm >= gd.VERT_GS_CAPTURE))
    assert vm[k - 1] == gd.VERT_ARMED and 17.0 < r.t[k] < 20.0        # (engaged from armed)
    first = int(np.argmax(ele != 0.0))
    assert first >= k - 2
    # (main before: the stop, +17.2 deg, from a law command of +96 deg; now the law's +57 deg
    # continued from 0 by the decaying offset: 5.4 deg)
    stop = math.degrees(gains["aircraft"]["elevator_max"])
    assert abs(ele[first]) < 0.5 * stop, f"first elevator command {ele[first]:+.2f} deg after 0"
    after = (r.t > r.t[k]) & (r.t < r.t[k] + 40.0)
    theta = np.degrees(r.truth["theta"][after])
    assert np.max(np.abs(theta)) < 12.0, f"pitch {theta.min():.1f} to {theta.max():.1f} deg"
    x, h = r.truth["x_rwy"], r.truth["height_cg"]
    below = -x * math.tan(RUN_122["autopilot.glideslope_angle"]) - h
    late = (r.t > r.t[k] + 30.0) & (r.t < r.t[k] + 40.0)
    assert np.max(np.abs(below[late])) < 15.0


def test_the_bound_is_the_aircraft_designs():
    """The MD-11's design file bounds its capture path at 0.1 g (gs_capture_accel_max_g) and sets
    the bumpless engagement's 2 s; the B-737's has neither: the autopilot's default bound, 0.2 g,
    above every Table 2 capture's demand, and no offset (docs/autopilot.md 7.15)."""
    from steepland.design.pipeline import gains_dict, run_design
    from steepland_autopilot.autopilot import Autopilot, load_gains

    md11 = gains_dict(run_design(aircraft="md11"))
    assert md11["guidance"]["gs_capture_accel_max_g"] == 0.1
    assert Autopilot(md11).gs_accel_max == pytest.approx(0.1 * 9.80665, rel=1e-3)
    assert Autopilot(md11).engage_tau == 2.0
    b737 = load_gains()
    assert "gs_capture_accel_max_g" not in b737["guidance"]
    assert Autopilot(b737).gs_accel_max == gd.CAPTURE_ACCEL_MAX == 0.2 * 9.80665
    assert Autopilot(b737).engage_tau == 0.0      # (no bumpless offset: main's engagement)
