"""The approach speed scheduled with the gross weight (fmus/autopilot/approach_speed.py),
its coupling in campaigns (one mass for the aircraft and the autopilot's FMS, the initial
airspeed following it) and the saturation-aware elevator gain (saturation_gain.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from test_robustness_campaign import FILE

from steepland.campaign.spec import ResolvedCampaign, load
from steepland.cosim.closed_loop import Scenario, fly
from steepland.design import gains_dict, run_design
from steepland.runtime import aircraft_data
from steepland.runtime.errors import ModelInputError
from steepland_autopilot.approach_speed import approach_speed
from steepland_autopilot.autopilot import Autopilot, load_gains
from steepland_autopilot.saturation_gain import K_MIN, SaturationGain

#: the shipped (B-737) gains' design table: the schedule's design mass and mass range
DESIGN = load_gains()["design"]
DESIGN_MASS = DESIGN["mass"]


def test_speed_goes_as_the_square_root_of_the_weight():
    assert approach_speed(DESIGN_MASS, 61.73, DESIGN) == 61.73
    # constant lift coefficient: m g = 1/2 rho V^2 S CL, so V^2 / m is the same
    m = 0.95 * DESIGN_MASS
    v = approach_speed(m, 61.73, DESIGN)
    assert v * v / m == pytest.approx(61.73 ** 2 / DESIGN_MASS, rel=1e-12)
    cap = DESIGN["approach_speed_ratio_max"]
    assert approach_speed(DESIGN["mass_max"], 61.73, DESIGN) == pytest.approx(61.73 * cap)
    assert math.sqrt(DESIGN["mass_max"] / DESIGN_MASS) > cap      # the cap binds on the 737
    for bad in (0.0, -1.0, math.nan, math.inf, 0.999 * DESIGN["mass_min"], 1.001 * DESIGN["mass_max"]):
        with pytest.raises(ModelInputError, match="gross_weight") as err:
            approach_speed(bad, 61.73, DESIGN)
        assert err.value.variable == "gross_weight" and "mass range" in err.value.reason


def test_the_design_mass_and_its_range_come_from_the_aircraft_data_through_the_gains_file():
    """The B-737's shipped gains carry its data set's masses; the MD-11's design carries the
    MD-11's, and its autopilot accepts an MD-11 mass (the B-737's former 100 t limit refused
    it) and refuses one outside the MD-11's range, naming the variable, value and range."""
    for name, design in (("b737", DESIGN), ("md11", None)):
        data = aircraft_data.load(aircraft_data.resolve(name))
        g = load_gains() if design is not None else gains_dict(run_design(aircraft=name))
        d = g["design"]
        assert (d["mass"], d["mass_min"], d["mass_max"]) == (data["mass"], data["mass_min"], data["mass_max"])
    md11 = Autopilot(g)
    assert md11.params["gross_weight"] == d["mass"] == pytest.approx(185201.8)
    assert md11.v_app == d["U0"]
    heavy = Autopilot(g, gross_weight=210000.0)
    assert heavy.v_app == pytest.approx(d["U0"] * math.sqrt(210000.0 / d["mass"]), rel=1e-12)
    with pytest.raises(ModelInputError, match=r"gross_weight = 230000\.0: kg: outside the design's mass "
                                              r"range \[171593\.993571, 218404\.726155\] kg"):
        Autopilot(g, gross_weight=230000.0)
    with pytest.raises(ModelInputError, match="gross_weight = 40823.31"):
        Autopilot(g, gross_weight=40823.31)               # a B-737 mass in the MD-11's autopilot


def test_autopilot_speed_reference_follows_the_gross_weight():
    assert Autopilot().du_app == 0.0 and Autopilot().k_qbar == 1.0
    ap = Autopilot(gross_weight=46000.0)
    assert ap.v_app == pytest.approx(61.73 * math.sqrt(46000.0 / DESIGN_MASS))
    assert ap.k_qbar == pytest.approx((61.73 / ap.v_app) ** 2)


def test_campaign_gives_one_mass_to_aircraft_and_autopilot(built_system):
    r = ResolvedCampaign(load(FILE), built_system)
    assert {"autopilot.gross_weight", "aircraft.airspeed0"} <= set(r.varied())
    for i in range(20):
        p = r.parameters(i)
        assert p["autopilot.gross_weight"] == p["aircraft.mass"]
        assert p["aircraft.airspeed0"] == pytest.approx(approach_speed(p["aircraft.mass"], 61.73, DESIGN))


def _alpha_on_glideslope(mass: float, scheduled: bool) -> tuple[float, dict]:
    v = approach_speed(mass, 61.73, DESIGN) if scheduled else 61.73
    run = fly(Scenario(airspeed=v, turbulence_level=0, aircraft_params={"mass": mass},
                       autopilot_params={"gross_weight": mass} if scheduled else {}, t_max=200.0))
    x = np.asarray(run.truth["x_rwy"])
    track = (np.asarray(run.ap["vertical_mode"]) >= 2) & (x > -3000.0) & (x < -1000.0)   # on the glideslope
    return float(np.degrees(np.mean(run.truth["alpha"][track]))), run.touchdown


def test_heavy_aircraft_flies_the_design_angle_of_attack_at_its_scheduled_speed():
    """48 t at the design point's 61.73 m/s flies 3 deg more angle of attack (toward the
    stall and a tail strike); at its scheduled speed (66.7 m/s) it stays within 1.5 deg of
    the design mass's, and lands in the box with a normal pitch."""
    a_design, _ = _alpha_on_glideslope(DESIGN_MASS, True)
    a_fixed, _ = _alpha_on_glideslope(48000.0, False)
    a_sched, td = _alpha_on_glideslope(48000.0, True)
    assert a_fixed - a_design > 3.0
    assert abs(a_sched - a_design) < 1.5
    assert td["happened"] and 60.0 < td["x"] + 304.8 < 823.0 and td["sink_rate"] < 1.2
    assert 3.0 < math.degrees(td["theta"]) < 9.0


def test_saturation_gain_is_exactly_one_until_the_surface_saturates():
    g = SaturationGain(-0.3, 0.3, 0.1)
    us = [0.29 * math.sin(0.3 * k) for k in range(500)]
    assert [g.apply(u) for u in us] == us and g.k == 1.0
    for _ in range(30):                       # 3 s against the stop
        g.apply(1.0)
    assert K_MIN <= g.k < 0.55
    for _ in range(201):                      # 20 s inside the travel: back to 1
        g.apply(0.0)
    assert g.k == 1.0
