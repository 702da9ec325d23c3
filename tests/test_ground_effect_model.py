"""The autopilot's ground-effect model (fmus/autopilot/ground_effect_model.py) against the
aircraft FMU's, and what it does to the longitudinal filter: in calm air its w-gust estimate
no longer takes the cushion's lift for an updraft (docs/autopilot.md 8.7)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from steepland.cosim.closed_loop import Scenario, fly
from steepland.design.ground_effect import ground_effect_constants
from steepland.design.models import design_point
from steepland.design.pipeline import load_config
from steepland.runtime.aircraft_data import load, load_tables
from steepland_aircraft.model import N_STATE, THETA, Air, Aircraft, Airframe, Commands, U, W, Z
from steepland_autopilot.autopilot import load_gains
from steepland_autopilot.ground_effect_model import GroundEffectModel

TABLES = load_tables()
DATA = dict(load(), CL_alphadot=0.0, Cm_alphadot=0.0)
V = 61.73


def _aircraft(scale: float, h_cg: float, alpha: float, theta: float):
    """(CL, CD, Cm) of the aircraft FMU's model at CG height h_cg, wings level."""
    ac = Aircraft(Airframe(DATA, 1.225, TABLES, scale))
    s = [0.0] * N_STATE
    s[THETA] = theta
    s[U], s[W] = V * math.cos(alpha), V * math.sin(alpha)
    s[Z] = -h_cg
    out = {}
    ac.derivatives(s, Commands(), Air(), out)
    return out["cl"], out["cd"], out["cm"]


def _model(scale: float = 1.0) -> GroundEffectModel:
    cfg, _ = load_config()
    cfg["longitudinal"]["filter"]["ground_effect_scale"] = scale
    c = ground_effect_constants(design_point(cfg), cfg, TABLES)
    return GroundEffectModel(c, DATA["mass"], V, 9.80665)


@pytest.mark.parametrize("h_cg", [3.5, 6.0, 10.0, 20.0])
@pytest.mark.parametrize("scale", [1.0, 1.5])
def test_lift_and_moment_increments_are_the_aircraft_fmus(h_cg, scale):
    alpha, theta = 0.12, 0.08
    cl1, cd1, cm1 = _aircraft(scale, h_cg, alpha, theta)
    cl0, cd0, cm0 = _aircraft(0.0, h_cg, alpha, theta)
    dD, dL, dM = _model(scale).increments(h_cg, 0.0, theta, alpha, V)
    qs = 0.5 * 1.225 * V * V * DATA["S"]
    assert dL / qs == pytest.approx(cl1 - cl0, rel=1e-9)
    # the moment's drag part uses the weight's lift on the polar (the FMU the state's): a few %
    assert dM / (qs * DATA["cbar"]) == pytest.approx(cm1 - cm0, rel=0.05)
    assert dM < 0.0                     # less downwash at the tail: nose down
    if h_cg <= 10.0:
        assert dD < 0.0                 # low down the induced-drag factor wins over the extra lift


def test_nothing_above_the_tables_and_the_scale_is_checked():
    assert _model().increments(40.0, 0.0, 0.05, 0.1, V) is None
    cfg, _ = load_config()
    cfg["longitudinal"]["filter"]["ground_effect_scale"] = 2.5
    with pytest.raises(ValueError, match="ground_effect_scale = 2.5"):
        ground_effect_constants(design_point(cfg), cfg, TABLES)


def test_the_filter_no_longer_reads_the_cushion_as_an_updraft():
    """Calm air, sensor errors off, ground effect 1: below 5 m of gear height the w-gust estimate
    stays within 0.1 m/s of the (zero) gust; the paper's filter read -0.7 to -1.3 m/s there."""
    assert "ground_effect" in load_gains()
    scn = Scenario(wind_speed=0.0, turbulence_level=0, ground_effect=1.0,
                   sensor_params={"bias_enabled": 0, "noise_enabled": 0})
    f = fly(scn)
    ap, tr, td = f.ap, f.truth, f.touchdown
    assert td["happened"]
    low = (ap["vertical_mode"] >= 4) & (tr["height_main_gear"] <= 5.0) & (f.t < td["time"])
    assert low.sum() > 20
    assert float(np.max(np.abs(ap["w_gust_est"][low]))) < 0.1
    assert 330.0 < td["x"] < 480.0


def test_no_attitude_in_the_domain_puts_the_model_back_on_above_h_cg_above():
    # the autopilot skips the model where the CG is at or above h_cg_above (one comparison a
    # state, Autopilot._ge_z_min): there the model must give None for every attitude, and just
    # under the tables' end it must still answer, or the skip would leave out a real forcing
    model = _model()
    rng = np.random.default_rng(15)
    n_none = 0
    for h in model.h_cg_above + np.concatenate(([0.0, 1e-9], rng.uniform(0.0, 50.0, 200))):
        for phi, theta, alpha in rng.uniform(-0.999, 0.999, (50, 3)) * (1.0, 1.0, 0.5):
            n_none += model.increments(float(h), float(phi), float(theta), float(alpha), V) is None
    assert n_none == 202 * 50
    # level, the reference point is at h_cg - z_ref (z_aero_ref is negative: above the CG)
    assert model.increments(model.h_max + model.z_ref - 0.01, 0.0, 0.0, 0.05, V) is not None


def test_the_autopilot_evaluates_the_model_only_below_h_cg_above():
    # the z' threshold is the CG height's, rounding included: a state just under it is
    # evaluated, one at it is not; NaN is left out (the model's answer to it is None)
    from steepland_autopilot.autopilot import Autopilot

    ap = Autopilot()
    U0, z_min = ap.U0, ap._ge_z_min
    assert -z_min * U0 == pytest.approx(ap.ground_effect.h_cg_above, rel=1e-15)
    calls = []
    ap.ground_effect.forcing = lambda *a: calls.append(a[0]) or None
    xl, xo = [0.0] * 20, [0.0] * 20
    for z in (z_min, math.nextafter(z_min, -math.inf), math.nan, math.nextafter(z_min, 0.0), 0.0):
        xo[5] = z
        ap._ground_effect(xl, xo, (0.0, 0.0, 0.0))
    assert calls == [-math.nextafter(z_min, 0.0) * U0, -0.0 * U0]




def test_a_height_rounding_onto_the_tables_end_is_above_them():
    """A reference height just under the tables' end whose h/b rounds onto their last entry
    is beyond the tables (None), not an index past their end (an IndexError before)."""
    m = _model()
    m.x_ref = m.z_ref = 0.0              # the reference point at the CG: h_ref is h_cg exactly
    edge = []
    for k in range(200):                 # spans near the data set's, until one has such heights
        m.b = 28.0 + 0.01 * k
        m.h_max = m.xs[-1] * m.b
        h = math.nextafter(m.h_max, 0.0)
        if h / m.b >= m.xs[-1]:
            edge.append(h)
            break
    assert edge, "no height rounds onto the tables' end: the test does not reach the guard"
    assert m.increments(edge[0], 0.0, 0.0, 0.1, V) is None
    assert m.increments(m.h_max * 0.999, 0.0, 0.0, 0.1, V) is not None
