"""The aircraft as an FMI 2.0 co-simulation FMU (20 Hz): the B-737, or the aircraft of the
data file (*_landing.toml) the FMU was built with (resources/data/)."""

from __future__ import annotations

import math
import operator
import os

from steepland.runtime.aircraft_data import data_file_in, read_meta
from steepland.runtime.aircraft_data import load as load_aircraft_data
from steepland.runtime.aircraft_data import load_tables as load_aircraft_tables
from steepland.runtime.errors import ModelInputError
from steepland.runtime.slave import Fmi2Slave

from . import dispersion
from .interface import (
    CONTACT_OUTPUT,
    INPUTS,
    OUTPUTS,
    PARAMETERS,
    SUBSTEPS_PARAMETER,
    TOUCHDOWN_OUTPUT,
)
from .model import THETA, Air, air_tuple
from .trim import TrimError
from .vehicle import Vehicle

DATA_FILE = "b737_landing.toml"


class AircraftFMU(Fmi2Slave):
    model_identifier = "steepland_aircraft"
    description = ("Nonlinear 6-DOF B-737 (landing flaps, gear down) with actuators, engine and "
                   "touchdown detection; runway frame at the GPIP, z down")
    step_size = 0.05
    stop_time = 20.0  # the cross-check files; fmpy simulate keeps the 0.05 s step up to 1000 steps
    runtime_packages = ("numpy",)
    resource_files = (("steepland.data", DATA_FILE),)
    state_exclude = frozenset({"_data", "_tables"})
    # the inputs in the orders of model.cmd_tuple and model.air_tuple (INPUTS lists the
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
        for name, unit, desc, start, lo, hi in PARAMETERS:
            start = self._data["design_airspeed_mps"] if start is None else start
            self.real(name, "parameter", unit, desc, start, min=lo, max=hi)
        nominal = dispersion.nominal(self._data)
        for name, unit, desc, (lo, hi), _ in dispersion.parameters(self._data):
            self.real(name, "parameter", unit, desc, nominal[name], min=lo, max=hi)
        name, desc, start, lo, hi = SUBSTEPS_PARAMETER
        self.integer(name, "parameter", desc, start, min=lo, max=hi)
        name, desc = TOUCHDOWN_OUTPUT
        self.boolean(name, "output", desc)
        for name, unit, desc in OUTPUTS:
            self.real(name, "output", unit, desc)
        name, desc = CONTACT_OUTPUT
        self.integer(name, "output", desc, min=0, max=3)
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
        self._publish(air_tuple(air))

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
        self.vehicle.step_tuples(dt, self._cmd_inputs(self), air)
        self._publish(air)

    def _publish(self, air: tuple) -> None:
        """The outputs after a step in the air `air` (as air_tuple gives it)."""
        veh = self.vehicle
        # One unpacking into plain instance attributes (the layer's get_real reads them with
        # attrgetter): about a seventh of the cost of building a dict and merging it into
        # vars(self). The targets are OUTPUT_NAMES in its order (a test checks it).
        (self.x_rwy, self.y_rwy, self.z_rwy, self.vx_rwy, self.vy_rwy, self.vz_rwy, self.u_body,
         self.v_body, self.w_body, self.phi, self.theta, self.psi, self.p_body, self.q_body,
         self.r_body, self.airspeed_true, self.alpha, self.beta, self.fx_accel_body,
         self.fy_accel_body, self.fz_accel_body, self.height_cg, self.height_main_gear,
         self.sink_rate, self.flight_path_angle, self.thrust, self.aileron, self.spoiler,
         self.elevator, self.rudder, self.stabilizer, self.throttle) = veh.output_values(air)
        td = veh.touchdown
        if td.happened and not self.touchdown:
            self.touchdown = True
            self.td_time, self.td_x_rwy, self.td_y_rwy = td.time, td.x, td.y
            self.td_sink_rate, self.td_theta, self.td_phi, self.td_psi = (td.sink_rate, td.theta,
                                                                          td.phi, td.psi)
            self.td_speed, self.td_contact = td.speed, td.contact

