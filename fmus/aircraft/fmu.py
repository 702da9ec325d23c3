"""The aircraft as an FMI 2.0 co-simulation FMU (20 Hz): the B-737, or the aircraft of the
data file (*_landing.toml) the FMU was built with (resources/data/)."""

from __future__ import annotations

import math
import operator
import os

from steepland.aircraft_data import data_file_in, read_meta
from steepland.aircraft_data import load as load_aircraft_data
from steepland.aircraft_data import load_tables as load_aircraft_tables
from steepland.runtime.errors import ModelInputError
from steepland.runtime.slave import Fmi2Slave

from . import dispersion
from .ground_effect import NOMINAL_SCALE
from .model import THETA, Air, _air_tuple
from .trim import TrimError
from .vehicle import SUBSTEPS, Vehicle

DATA_FILE = "b737_landing.toml"

# name, unit, description (every output is a function of the state and the inputs
# held over the last step: no direct feedthrough)
OUTPUTS = (
    ("x_rwy", "m", "CG position along the runway centerline from the GPIP, runway frame"),
    ("y_rwy", "m", "CG lateral offset from the centerline (right positive), runway frame"),
    ("z_rwy", "m", "CG position, runway frame z (down positive)"),
    ("vx_rwy", "m/s", "velocity over the ground along runway x"),
    ("vy_rwy", "m/s", "velocity over the ground along runway y"),
    ("vz_rwy", "m/s", "velocity over the ground along runway z (down positive)"),
    ("u_body", "m/s", "inertial velocity along body x"),
    ("v_body", "m/s", "inertial velocity along body y"),
    ("w_body", "m/s", "inertial velocity along body z"),
    ("phi", "rad", "roll angle, body relative to the runway frame"),
    ("theta", "rad", "pitch angle, body relative to the runway frame"),
    ("psi", "rad", "yaw angle relative to the runway heading"),
    ("p_body", "rad/s", "roll rate, body axes"),
    ("q_body", "rad/s", "pitch rate, body axes"),
    ("r_body", "rad/s", "yaw rate, body axes"),
    ("airspeed_true", "m/s", "true airspeed"),
    ("alpha", "rad", "angle of attack relative to the air"),
    ("beta", "rad", "sideslip angle relative to the air"),
    ("fx_accel_body", "m/s2", "specific force at the accelerometer, body x"),
    ("fy_accel_body", "m/s2", "specific force at the accelerometer, body y"),
    ("fz_accel_body", "m/s2", "specific force at the accelerometer, body z"),
    ("height_cg", "m", "CG height above the runway"),
    ("height_main_gear", "m", "height of the lower main-gear tyre above the runway"),
    ("sink_rate", "m/s", "CG sink rate (down positive)"),
    ("flight_path_angle", "rad", "inertial flight-path angle (climb positive)"),
    ("thrust", "N", "total engine thrust"),
    ("aileron", "rad", "aileron position"),
    ("spoiler", "rad", "spoiler position slaved to the aileron, eq 16"),
    ("elevator", "rad", "elevator position"),
    ("rudder", "rad", "rudder position"),
    ("stabilizer", "rad", "stabilizer position"),
    ("throttle", "rad", "throttle lever angle"),
    ("td_time", "s", "touchdown time (0 before touchdown)"),
    ("td_x_rwy", "m", "touchdown distance past the GPIP"),
    ("td_y_rwy", "m", "touchdown lateral offset of the CG"),
    ("td_sink_rate", "m/s", "CG sink rate at touchdown"),
    ("td_theta", "rad", "pitch angle at touchdown"),
    ("td_phi", "rad", "roll angle at touchdown"),
    ("td_psi", "rad", "yaw angle at touchdown"),
    ("trim_alpha", "rad", "angle of attack of the initial trim"),
    ("trim_stabilizer", "rad", "stabilizer of the initial trim"),
    ("trim_thrust", "N", "thrust of the initial trim"),
    ("trim_throttle", "rad", "throttle of the initial trim"),
    ("trim_residual", "m/s2", "largest state-derivative residual of the initial trim"),
)

# name, unit, description, start, min, max
INPUTS = (
    ("aileron_cmd", "rad", "aileron position command (positive rolls right)", 0.0, -1.0, 1.0),
    ("elevator_cmd", "rad", "elevator position command (positive nose down)", 0.0, -1.0, 1.0),
    ("rudder_rate_cmd", "rad/s", "rudder rate command (positive nose left)", 0.0, -2.0, 2.0),
    ("stabilizer_rate_cmd", "rad/s", "stabilizer rate command (positive nose down)", 0.0, -1.0, 1.0),
    ("throttle_rate_cmd", "rad/s", "throttle lever rate command", 0.0, -2.0, 2.0),
    ("wind_x_rwy", "m/s", "steady wind plus shear, air velocity along runway x", 0.0, -60.0, 60.0),
    ("wind_y_rwy", "m/s", "steady wind plus shear, air velocity along runway y", 0.0, -60.0, 60.0),
    ("wind_z_rwy", "m/s", "steady wind plus shear, air velocity along runway z", 0.0, -30.0, 30.0),
    ("u_gust_body", "m/s", "translational gust, air velocity along body x", 0.0, -30.0, 30.0),
    ("v_gust_body", "m/s", "translational gust, air velocity along body y", 0.0, -30.0, 30.0),
    ("w_gust_body", "m/s", "translational gust, air velocity along body z", 0.0, -30.0, 30.0),
    ("p_gust_body", "rad/s", "rotational gust about body x", 0.0, -2.0, 2.0),
    ("q_gust_body", "rad/s", "rotational gust about body y", 0.0, -2.0, 2.0),
    ("r_gust_body", "rad/s", "rotational gust about body z", 0.0, -2.0, 2.0),
)


class AircraftFMU(Fmi2Slave):
    model_identifier = "steepland_aircraft"
    description = ("Nonlinear 6-DOF B-737 (landing flaps, gear down) with actuators, engine and "
                   "touchdown detection; runway frame at the GPIP, z down")
    step_size = 0.05
    stop_time = 20.0  # the cross-check files; fmpy simulate keeps the 0.05 s step up to 1000 steps
    runtime_packages = ("numpy",)
    resource_files = (("steepland.data", DATA_FILE),)
    state_exclude = frozenset({"_data", "_tables"})
    # the inputs in the orders of model._cmd_tuple and model._air_tuple (INPUTS lists the
    # five commands, then the nine air values, in those orders)
    _cmd_inputs = operator.attrgetter(*(name for name, *_ in INPUTS[:5]))
    _air_inputs = operator.attrgetter(*(name for name, *_ in INPUTS[5:]))

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._data, self._tables, meta = self._load_data()
        self.description = (f"Nonlinear 6-DOF {meta['aircraft']} (landing flaps, gear down) with actuators, "
                            f"engine and touchdown detection; runway frame at the GPIP, z down")
        for name, unit, desc, start, lo, hi in INPUTS:
            self.real(name, "input", unit, desc, start, min=lo, max=hi)
        self.real("x0_rwy", "parameter", "m", "initial CG x in the runway frame", -3000.0,
                  min=-50000.0, max=5000.0)
        self.real("y0_rwy", "parameter", "m", "initial CG y in the runway frame", 0.0,
                  min=-20000.0, max=20000.0)
        self.real("height0", "parameter", "m", "initial CG height above the runway", 300.0,
                  min=1.0, max=10000.0)
        self.real("psi0", "parameter", "rad", "initial heading relative to the runway", 0.0,
                  min=-math.pi, max=math.pi)
        self.real("airspeed0", "parameter", "m/s", "initial true airspeed (trimmed)",
                  self._data["design_airspeed_mps"],
                  min=40.0, max=120.0)
        self.real("gamma0", "parameter", "rad", "initial air-relative flight-path angle (trimmed)",
                  0.0, min=-0.3, max=0.3)
        self.real("air_density", "parameter", "kg/m3", "air density", 1.225, min=0.3, max=1.5)
        self.real("ground_effect", "parameter", "1",
                  "scale of the ground effect on lift, induced drag and pitching moment "
                  "(0 off, 1 nominal: JSBSim's 737 tables and the image-vortex tail downwash)",
                  NOMINAL_SCALE, min=0.0, max=2.0)
        nominal = dispersion.nominal(self._data)
        for name, unit, desc, (lo, hi), _ in dispersion.parameters(self._data):
            self.real(name, "parameter", unit, desc, nominal[name], min=lo, max=hi)
        self.integer("substeps", "parameter", "RK4 sub-steps per communication step", SUBSTEPS,
                     min=1, max=100)
        self.boolean("touchdown", "output", "a main gear has touched the runway (latched)")
        for name, unit, desc in OUTPUTS:
            self.real(name, "output", unit, desc)
        self.vehicle: Vehicle | None = None

    def _load_data(self) -> tuple[dict[str, float], dict, dict]:
        """The data set shipped in resources/data (the one *_landing.toml there), checked
        field by field; outside an FMU the B-737's."""
        path = data_file_in(os.path.join(self.resources, "data")) if self.resources else None
        return load_aircraft_data(path), load_aircraft_tables(path), read_meta(path)

    def initialize(self) -> None:
        air = Air(*self._air_inputs(self))
        values = {name: getattr(self, name) for name, *_ in dispersion.PARAMETERS}
        try:
            data = dispersion.apply(self._data, values)
        except ValueError as exc:
            name = str(exc).split(" ", 1)[0]
            raise ModelInputError(name, values[name], str(exc)) from None
        try:
            self.vehicle = Vehicle.trimmed(
                data, self.airspeed0, self.gamma0, self.psi0,
                (self.x0_rwy, self.y0_rwy, -self.height0), air, int(self.substeps),
                self.air_density, self._tables, self.ground_effect)
        except TrimError as exc:
            # no trim this low may be the runway's fault: say so first (at the data's alpha)
            self._refuse_a_start_on_the_runway(data, self.gamma0 + data["alpha_ref"])
            raise ModelInputError("airspeed0", self.airspeed0, str(exc)) from None
        self._refuse_a_start_on_the_runway(data, self.vehicle.state[THETA])
        tr = self.vehicle.trim_point
        self.trim_alpha, self.trim_stabilizer = tr.alpha, tr.stabilizer
        self.trim_thrust, self.trim_throttle, self.trim_residual = tr.thrust, tr.throttle, tr.residual
        self._publish(_air_tuple(air))

    def _refuse_a_start_on_the_runway(self, data: dict[str, float], theta: float) -> None:
        """ModelInputError naming height0 if the lower main gear would start at or below the
        runway at pitch attitude theta, wings level."""
        gear = self.height0 - (-math.sin(theta) * data["x_main_gear"] + math.cos(theta) * data["z_main_gear"])
        if gear <= 0.0:
            raise ModelInputError(
                "height0", self.height0,
                f"the main gear would start at {gear:.3f} m, at or below the runway (pitch "
                f"{math.degrees(theta):.2f} deg): the CG must start above {self.height0 - gear:.3f} m")

    def step(self, t: float, dt: float) -> None:
        # the inputs straight into the tuples the model unpacks (no Commands/Air objects)
        air = self._air_inputs(self)
        self.vehicle._step(dt, self._cmd_inputs(self), air)
        self._publish(air)

    def _publish(self, air: tuple) -> None:
        """The outputs after a step in the air `air` (as _air_tuple gives it)."""
        veh = self.vehicle
        # One unpacking into plain instance attributes (the layer's get_real reads them with
        # attrgetter): about a seventh of the cost of building a dict and merging it into
        # vars(self). The targets are OUTPUT_NAMES in its order (a test checks it).
        (self.x_rwy, self.y_rwy, self.z_rwy, self.vx_rwy, self.vy_rwy, self.vz_rwy, self.u_body,
         self.v_body, self.w_body, self.phi, self.theta, self.psi, self.p_body, self.q_body,
         self.r_body, self.airspeed_true, self.alpha, self.beta, self.fx_accel_body,
         self.fy_accel_body, self.fz_accel_body, self.height_cg, self.height_main_gear,
         self.sink_rate, self.flight_path_angle, self.thrust, self.aileron, self.spoiler,
         self.elevator, self.rudder, self.stabilizer, self.throttle) = veh._output_values(air)
        td = veh.touchdown
        if td.happened and not self.touchdown:
            self.touchdown = True
            self.td_time, self.td_x_rwy, self.td_y_rwy = td.time, td.x, td.y
            self.td_sink_rate, self.td_theta, self.td_phi, self.td_psi = (td.sink_rate, td.theta,
                                                                          td.phi, td.psi)

