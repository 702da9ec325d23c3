"""The wind FMU: steady wind with shear in the runway frame, Dryden turbulence
(translational and rotational gusts) along body axes. See README.md and docs/wind.md."""

from __future__ import annotations

import math
from pathlib import Path

from steepland.aircraft_data import DEFAULT_PATH, data_file_in
from steepland.aircraft_data import load as load_aircraft_data
from steepland.runtime.errors import ModelInputError, check_range
from steepland.runtime.slave import Fmi2Slave

from . import dryden, shear

_INPUTS = ("airspeed_true", "height_cg")

#: (name, unit, description) of the Dryden state outputs, in DrydenTurbulence.STATE_NAMES order
STATE_OUTPUTS = (
    ("dryden_state_u1", "m/s", "Dryden state: longitudinal gust (= u_gust_body)"),
    ("dryden_state_v1", "m/s", "Dryden state: side gust (= v_gust_body)"),
    ("dryden_state_v2", "m/s2", "Dryden state: second state of the side-gust filter"),
    ("dryden_state_v3", "rad/s", "Dryden state: yaw-rate gust (= r_gust_body)"),
    ("dryden_state_w1", "m/s", "Dryden state: vertical gust (= w_gust_body)"),
    ("dryden_state_w2", "m/s2", "Dryden state: second state of the vertical-gust filter"),
    ("dryden_state_w3", "rad/s", "Dryden state: pitch-rate gust (= q_gust_body)"),
    ("dryden_state_p1", "rad/s", "Dryden state: roll-rate gust (= p_gust_body)"),
)


def aircraft_design(resources=None) -> tuple[float, float, str]:
    """(span b, design airspeed, file name) of the aircraft data set shipped in resources/data/ (the one
    *_landing.toml there, checked field by field) at run time, of the B-737's
    (steepland/data/b737_landing.toml) when there are no resources: the model description is
    written from the data the FMU ships, so both give the same start values."""
    path = data_file_in(Path(resources) / "data") if resources else None
    data = load_aircraft_data(path)
    return data["b"], data["design_airspeed_mps"], Path(path or DEFAULT_PATH).name


class WindFMU(Fmi2Slave):
    model_identifier = "steepland_wind"
    description = ("Wind for the TCV B-737 steep approach: steady wind and shear (runway frame) and "
                   "Dryden turbulence with rotational gusts (body axes), exactly discretised, seeded")
    step_size = 0.05
    stop_time = 30.0
    resource_files = (("steepland.data", "b737_landing.toml"),)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._turb = None
        self._wind = None
        r = self.real
        span, airspeed, data_file = aircraft_design(self.resources)
        # inputs
        r("airspeed_true", "input", "m/s", "true airspeed of the aircraft", airspeed, min=0.0, max=300.0)
        r("height_cg", "input", "m", "height of the aircraft CG above the runway", 100.0,
          min=0.0, max=10000.0)
        # turbulence
        self.integer("turbulence_level", "parameter",
                     "turbulence: 0 none, 1 paper average, 2 paper high, 3/4/5 MIL-F-8785C low-altitude "
                     "light/moderate/severe, 6 explicit sigma_u/v/w and L_u/v/w", dryden.PAPER_AVERAGE,
                     min=0, max=6)
        for ax, s in zip("uvw", dryden.PAPER_SIGMA):
            r(f"sigma_{ax}", "parameter", "m/s", f"rms {ax} gust (turbulence_level 6 only)", s,
              min=0.0, max=30.0)
        for ax in "uvw":
            r(f"L_{ax}", "parameter", "m", f"Dryden scale length of the {ax} gust (turbulence_level 6 only)",
              dryden.L_HIGH, min=1.0, max=100000.0)
        r("wingspan", "parameter", "m", "wing span b of the rotational-gust filters (default: b of "
          f"steepland/data/{data_file})", span, min=1.0, max=100.0)
        self.integer("seed", "parameter", "seed of the turbulence; one PCG64 stream per axis (u, v, w, p) "
                     "is spawned from it", 1, min=0, max=2147483647)
        # steady wind and shear
        r("wind_speed", "parameter", "m/s", "steady wind speed above the shear layer (W20 for the log "
          "profile); the paper uses 5.14 m/s (10 kt)", 10.0 * shear.KT, min=0.0, max=60.0)
        r("wind_from", "parameter", "rad", "direction the steady wind comes FROM, from the runway heading "
          "toward the right: 0 head, pi tail, pi/2 from the right, -pi/2 from the left, pi/4 quartering "
          "head wind from the right", 0.0, min=-2.0 * math.pi, max=2.0 * math.pi)
        self.integer("shear_profile", "parameter",
                     "shear: 0 none, 1 the paper's piecewise-linear profile, 2 logarithmic", shear.NONE,
                     min=0, max=2)
        r("shear_h_top", "parameter", "m", "paper profile: height where the shear starts", shear.PAPER_H_TOP,
          min=0.1, max=1000.0)
        r("shear_h_mid", "parameter", "m", "paper profile: height where the shear rate changes",
          shear.PAPER_H_MID, min=0.05, max=1000.0)
        r("shear_drop_upper", "parameter", "m/s", "paper profile: wind speed lost from shear_h_top to "
          "shear_h_mid (4 kt)", shear.PAPER_DROP_UPPER, min=-60.0, max=60.0)
        r("shear_drop_lower", "parameter", "m/s", "paper profile: wind speed lost from shear_h_mid to the "
          "ground (8 kt)", shear.PAPER_DROP_LOWER, min=-60.0, max=60.0)
        r("shear_z0", "parameter", "m", "log profile: roughness length (0.15 ft)", shear.LOG_Z0,
          min=1e-5, max=10.0)
        r("shear_h_ref", "parameter", "m", "log profile: reference height of wind_speed (20 ft)",
          shear.LOG_H_REF, min=0.1, max=1000.0)
        # outputs: no direct feedthrough (updated by doStep from the inputs at the step's start);
        # the initial values depend on the initial inputs
        out = dict(depends_on=(), init_depends_on=_INPUTS)
        for name, d in (("wind_x_rwy", "steady wind plus shear along runway x (landing direction); "
                                       "velocity of the air, head wind < 0"),
                        ("wind_y_rwy", "steady wind plus shear along runway y (right)"),
                        ("wind_z_rwy", "steady wind along runway z (down); always 0")):
            r(name, "output", "m/s", d, **out)
        for ax, d in (("u", "x (forward)"), ("v", "y (right)"), ("w", "z (down)")):
            r(f"{ax}_gust_body", "output", "m/s", f"turbulence: air velocity along body {d}", **out)
        for ax, d in (("p", "roll, dw_g/dy"), ("q", "pitch, -dw_g/dx"), ("r", "yaw, dv_g/dx")):
            r(f"{ax}_gust_body", "output", "rad/s", f"rotational turbulence ({d}); the rates relative to the "
              f"air are the body rates minus this", **out)
        r("steady_wind_speed", "output", "m/s", "signed steady wind speed W(h) along wind_from (negative: "
          "the shear reversed the wind)", **out)
        r("dwind_x_dh", "output", "1/s", "height gradient of wind_x_rwy (shear)", **out)
        r("dwind_y_dh", "output", "1/s", "height gradient of wind_y_rwy (shear)", **out)
        for name, unit, d in STATE_OUTPUTS:
            r(name, "output", unit, d, **out)
        for ax in "uvw":
            r(f"sigma_{ax}_eff", "output", "m/s", f"rms {ax} gust in effect (at the filters' design height)",
              **out)
        for ax in "uvw":
            r(f"L_{ax}_eff", "output", "m", f"scale length of the {ax} gust in effect", **out)

    # ---- model ---------------------------------------------------------------

    def initialize(self) -> None:
        V = check_range("airspeed_true", self.airspeed_true, 0.0, 300.0, "m/s")
        h = check_range("height_cg", self.height_cg, 0.0, 10000.0, "m")
        if not self.shear_h_mid < self.shear_h_top:
            raise ModelInputError("shear_h_mid", self.shear_h_mid,
                                  f"must be below shear_h_top = {self.shear_h_top!r} m")
        if not self.shear_z0 < self.shear_h_ref:
            raise ModelInputError("shear_z0", self.shear_z0,
                                  f"must be below shear_h_ref = {self.shear_h_ref!r} m")
        self._wind = shear.SteadyWind(
            self.wind_speed, self.wind_from, int(self.shear_profile), h_top=self.shear_h_top,
            h_mid=self.shear_h_mid, drop_upper=self.shear_drop_upper, drop_lower=self.shear_drop_lower,
            z0=self.shear_z0, h_ref=self.shear_h_ref)
        self._turb = dryden.DrydenTurbulence(
            self.step_size, int(self.turbulence_level), self.wingspan, int(self.seed),
            (self.sigma_u, self.sigma_v, self.sigma_w), (self.L_u, self.L_v, self.L_w))
        self._turb.start(V, h)
        self._publish(h)

    def _publish(self, h: float) -> None:
        (self.wind_x_rwy, self.wind_y_rwy, self.wind_z_rwy, self.dwind_x_dh, self.dwind_y_dh,
         self.steady_wind_speed) = self._wind.runway(h)
        t = self._turb
        x = t.x
        (self.dryden_state_u1, self.dryden_state_v1, self.dryden_state_v2, self.dryden_state_v3,
         self.dryden_state_w1, self.dryden_state_w2, self.dryden_state_w3, self.dryden_state_p1) = x
        self.u_gust_body, self.v_gust_body, self.r_gust_body = x[0], x[1], x[3]
        self.w_gust_body, self.q_gust_body, self.p_gust_body = x[4], x[6], x[7]
        (self.sigma_u_eff, self.sigma_v_eff, self.sigma_w_eff,
         self.L_u_eff, self.L_v_eff, self.L_w_eff) = t.params

    def step(self, t: float, dt: float) -> None:
        h = self.height_cg
        self._turb.step(self.airspeed_true, h)
        self._publish(h)
