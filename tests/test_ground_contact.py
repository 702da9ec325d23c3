"""A ground impact is a landing outcome: the aircraft records the first contact of a main gear,
the nose gear or the airframe (the CG at the runway plane), and the master stops on it before
the wind or the sensors are handed a negative height."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_master import open_loop_ssp  # noqa: F401 - the open-loop system (aircraft, wind, sensors)

from steepland.cosim.master import Master
from steepland.runtime.aircraft_data import load
from steepland_aircraft.model import PHI, Air, Commands, Z
from steepland_aircraft.vehicle import (
    CONTACT_AIRFRAME,
    CONTACT_MAIN_GEAR,
    CONTACT_NOSE_GEAR,
    Vehicle,
)

GAMMA = math.radians(-6.0)


def _fly(veh: Vehicle, cmd: Commands, t_max: float = 60.0) -> Vehicle:
    air = Air()
    for _ in range(round(t_max / 0.05)):
        veh.step(0.05, cmd, air)
        if veh.touchdown.happened:
            break
    return veh


def test_a_steady_descent_lands_on_the_main_gear():
    veh = _fly(Vehicle.trimmed(load(), 61.73, GAMMA, 0.0, (-300.0, 0.0, -20.0)), Commands())
    td = veh.touchdown
    assert td.happened and td.contact == CONTACT_MAIN_GEAR
    assert td.sink_rate == pytest.approx(61.73 * math.sin(-GAMMA), rel=0.02)
    assert td.speed == pytest.approx(61.73, rel=0.01)


def test_a_nose_down_dive_is_recorded_as_a_nose_gear_impact():
    d = load()
    veh = _fly(Vehicle.trimmed(d, 61.73, GAMMA, 0.0, (-3000.0, 0.0, -150.0)), Commands(elevator=0.3))
    td = veh.touchdown
    assert td.happened and td.contact == CONTACT_NOSE_GEAR
    assert math.degrees(td.theta) < -15.0 and td.sink_rate > 15.0
    assert td.speed > 61.73 and td.speed >= td.sink_rate
    # the main gears never reached the runway: the nose gear, 15+ deg nose down, was lower
    assert veh.main_gear_height()[0] > 0.5 and -veh.state[Z] > 1.0
    nose_below_cg = -math.sin(td.theta) * d["x_nose_gear"] + math.cos(td.theta) * math.cos(td.phi) * d["z_nose_gear"]
    assert nose_below_cg > 1.0


def test_an_inverted_airframe_meets_the_runway_before_either_gear():
    veh = Vehicle.trimmed(load(), 61.73, GAMMA, 0.0, (-300.0, 0.0, -6.0))
    veh.state[PHI] = math.pi          # upside down: both gears point at the sky
    veh = _fly(veh, Commands(), t_max=5.0)
    td = veh.touchdown
    assert td.happened and td.contact == CONTACT_AIRFRAME
    assert abs(td.phi) == pytest.approx(math.pi, abs=0.2) and td.sink_rate > 0.0


def test_the_master_stops_on_the_impact_before_the_wind_sees_a_negative_height(open_loop_ssp):  # noqa: F811
    """Full nose-down elevator from 150 m: without the nose and CG contacts the CG went below the
    runway with both main gears still above it, and the wind FMU refused height_cg < 0."""
    ssp, _, _ = open_loop_ssp
    dive = {"aircraft.height0": 150.0, "aircraft.x0_rwy": -3000.0, "aircraft.elevator_cmd": 0.3,
            "wind.turbulence_level": 3}
    with Master(ssp, dive) as m:
        res = m.run(60.0)
    assert res.landed
    td = res.touchdown
    assert td["contact"] == CONTACT_NOSE_GEAR
    assert math.degrees(td["theta"]) < -15.0 and td["sink_rate"] > 15.0 and td["speed"] > 61.0
    assert res["aircraft.touchdown"][-2] == 0.0          # the run ended on the step of the contact
    assert res.time[-2] < td["time"] <= res.time[-1]
    assert np.all(res["aircraft.height_cg"][:-1] > 0.0)   # every height the wind stepped with
    row = res.row()
    assert row["landed"] and row["td_contact"] == CONTACT_NOSE_GEAR and row["td_sink_rate"] == td["sink_rate"]


def test_the_report_lists_the_landings_not_on_the_main_gear_first():
    from steepland.campaign.report import _impact_count, _impact_markdown, ground_impacts
    td = {"td_contact": np.array([1.0, 2.0, 3.0]), "td_time": np.array([100.0, 73.5, 80.0]),
          "td_x_rwy": np.array([300.0, -1922.0, -50.0]), "td_y_rwy": np.array([0.1, 645.4, 2.0]),
          "td_sink_rate": np.array([0.6, 62.1, 30.0]), "td_speed": np.array([70.0, 77.7, 75.0]),
          "td_theta": np.radians([5.0, -47.1, -20.0]), "td_phi": np.radians([1.0, -126.8, 95.0])}
    impacts = ground_impacts(np.array([7, 122, 9]), td, np.array([600.0, -1600.0, 250.0]))
    assert [(m["run"], m["contact"]) for m in impacts] == [(122, "nose gear"), (9, "airframe")]
    assert impacts[0]["sink_rate_mps"] == 62.1 and impacts[0]["theta_deg"] == pytest.approx(-47.1)
    assert _impact_count(impacts) == "1 of them nose gear first, 1 airframe first"
    text = "\n".join(_impact_markdown(impacts))
    assert "| 122 | nose gear | 73.50 | -1600.0 | -1922.0 | 645.40 | 62.10 | 77.7 | -47.1 | -126.8 |" in text
    # a store from before td_contact: said so, not an empty list
    assert ground_impacts(np.array([7]), {k: v[:1] for k, v in td.items() if k != "td_contact"}, np.zeros(1)) is None


def test_altitude_hold_while_armed_holds_the_height_before_the_capture():
    """altitude_hold_while_armed (with hold_while_armed): vertical mode 1 from the heading hold's
    start on, the height held; without it the vertical axis flies open loop until the capture."""
    from steepland.cosim.closed_loop import Scenario, fly
    runs = {on: fly(Scenario(turbulence_level=4, seed=3, t_max=16.0, autopilot_params={
        "hold_while_armed": True, "altitude_hold_while_armed": on}), stop_at_touchdown=True) for on in (False, True)}
    for on, r in runs.items():
        armed = (r.ap["lateral_mode"] == 0) & (r.t > 10.0)
        assert armed.sum() > 20
        assert set(np.unique(r.ap["vertical_mode"][armed])) == ({1} if on else {0})
        assert np.any(r.ap["elevator_cmd"][armed] != 0.0) == on
    def drift(r):
        h = r.truth["height_cg"]
        return float(np.max(np.abs(h[r.t > 8.0] - h[np.searchsorted(r.t, 8.0)])))
    assert drift(runs[True]) < drift(runs[False])
