"""In-process closed loop: aircraft + wind + sensors + autopilot, stepped as the FMU
master steps the FMUs, without FMI (for tuning, tests and cross-check inputs).

Scheme (the same as a Jacobi co-simulation master with a 0.05 s base step and the
autopilot every second step): at each communication point every model's inputs are set
from the outputs the others have at that point, then every model steps. So the sensor
outputs lag the aircraft by one step (they sample their inputs at the start of the step),
the wind's gusts too, and the autopilot's commands reach the aircraft at the next point.

    from steepland.cosim.closed_loop import Scenario, fly
    run = fly(Scenario())          # the paper's default: 30 deg intercept, 10 kt crosswind
    run.summary()
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np

from steepland_aircraft import dispersion
from steepland_aircraft.ground_effect import NOMINAL_SCALE
from steepland_aircraft.interface import OUTPUTS as AIRCRAFT_OUTPUTS
from steepland_aircraft.model import Air, Commands
from steepland_aircraft.vehicle import SUBSTEPS, Vehicle
from steepland_autopilot.autopilot import Autopilot, load_gains
from steepland_autopilot.interface import COMMAND_OUTPUTS as AP_COMMAND_OUTPUTS
from steepland_autopilot.interface import ESTIMATE_OUTPUTS as AP_ESTIMATE_OUTPUTS
from steepland_autopilot.interface import FLAG_NAMES, MEAS_NAMES
from steepland_mls_sensors.interface import INPUT_NAMES as SENSOR_INPUTS
from steepland_mls_sensors.interface import OUTPUT_NAMES as SENSOR_OUTPUTS
from steepland_mls_sensors.interface import OUTPUTS as SENSOR_OUTPUT_TABLE
from steepland_mls_sensors.sensors import SensorModel
from steepland_wind.dryden import DrydenTurbulence
from steepland_wind.interface import OUTPUTS as WIND_OUTPUT_TABLE
from steepland_wind.shear import SteadyWind

from ..analysis.metrics import landing_metrics
from ..glideslope import autopilot_parameters, glideslope_angle
from ..runtime.aircraft_data import load as load_aircraft_data
from ..runtime.aircraft_data import load_tables as load_aircraft_tables
from .result import TOUCHDOWN, Flight

DT = 0.05
KT = 1852.0 / 3600.0
#: the wind FMU's outputs the loop records (Air's wx, wy, ug, vg, wg, pg, qg, rg)
WIND_OUTPUTS = ("wind_x_rwy", "wind_y_rwy", "u_gust_body", "v_gust_body", "w_gust_body", "p_gust_body",
                "q_gust_body", "r_gust_body")
#: the aircraft FMU's touchdown outputs (Touchdown's happened, time, x, y, sink_rate, theta, phi, psi,
#: speed, contact)
TOUCHDOWN_OUTPUTS = ("touchdown", *(f"td_{k}" for k in TOUCHDOWN))

#: Run.figures()' names for three of landing_metrics' figures (the rest keep theirs): the
#: names the in-process tests and tools have always read
FIGURE_NAMES = {"localizer_capture_time": "capture_time", "localizer_settling": "lateral_settling_time",
                "glideslope_settling": "vertical_settling_time"}

#: component.variable -> unit, as the FMUs declare them (their interface tables); None: an
#: Integer or Boolean output
UNITS = {**{f"aircraft.{n}": u for n, u, _ in AIRCRAFT_OUTPUTS},
         **{f"wind.{n}": u for n, u, _ in WIND_OUTPUT_TABLE},
         **{f"sensors.{n}": u for n, kind, u, _ in SENSOR_OUTPUT_TABLE if kind == "Real"},
         **{f"autopilot.{n}": u for n, u, _ in AP_COMMAND_OUTPUTS + AP_ESTIMATE_OUTPUTS}}


@dataclass
class Scenario:
    airspeed: float = 61.73
    intercept_deg: float = 30.0          # ground-track angle to the centerline (from the left)
    x_capture: float = -5000.0           # runway x where eq 111 should engage
    warmup: float = 20.0                 # s of filter-only flight before the capture point
    wind_speed: float = 10.0 * KT        # 5.14 m/s
    wind_from: float = math.pi / 2       # from the right: a crosswind
    turbulence_level: int = 1            # the paper's average turbulence
    shear_profile: int = 0
    seed: int = 1                        # turbulence
    sensor_seed: int = 1
    sensor_params: dict = field(default_factory=dict)
    ground_effect: float = NOMINAL_SCALE  # the aircraft FMU's parameter (0 off, 1 nominal)
    # the aircraft FMU's dispersion parameters (others: the FMU's defaults); a ground_effect
    # key here wins over the field above
    aircraft_params: dict = field(default_factory=dict)
    autopilot_params: dict = field(default_factory=dict)
    height0: float | None = None         # None: simultaneous localizer and glideslope capture
    start: dict | None = None            # explicit x0, y0, height0, psi0 (overrides the above)
    t_max: float = 250.0
    record_every: int = 1
    # the master passes the autopilot's outputs on when the autopilot's own step ends
    # (t + 0.1 s: libcosim's fixed-step algorithm and steepland's master), or (False) at the
    # next 0.05 s point; the autopilot's parameter outputs_at_step_end follows it
    hold_autopilot_outputs: bool = True
    # the plant's aircraft data file (steepland.runtime.aircraft_data.resolve's; None: the
    # default data set, the aircraft FMU's own)
    aircraft_file: str | None = None


@dataclass
class Run:
    """One in-process landing: its signals are `flight`, a Flight (steepland.cosim.result) with
    the names and units the FMUs declare (aircraft.*, wind.*, sensors.*, autopilot.*), the type
    `steepland.fly` returns; `t`, `truth`, `wind`, `sensors` and `ap` are views of it (time, and
    each component's variable -> array). Beside it what only an in-process run has: the
    vehicle's touchdown record (keys happened, time, x, y, sink_rate, theta, phi, psi, speed,
    contact: the first contact with the runway plane, vehicle.CONTACT_*), the
    autopilot's notes and warnings, its inputs at every step and the autopilot itself."""
    scenario: Scenario
    flight: Flight
    touchdown: dict
    notes: list
    warnings: list
    ap_inputs: list                        # (t, {input: value}) at every autopilot step
    autopilot: Autopilot | None = None    # the autopilot as it ended the flight

    @property
    def t(self) -> np.ndarray:
        return self.flight.time

    # each component's outputs, variable -> array: views of the flight (the same arrays)
    truth = cached_property(lambda self: self.flight.component("aircraft"))
    wind = cached_property(lambda self: self.flight.component("wind"))
    sensors = cached_property(lambda self: self.flight.component("sensors"))
    ap = cached_property(lambda self: self.flight.component("autopilot"))

    def figures(self) -> dict:
        """The vehicle's touchdown record and the capture figures of the flight, the one
        definition (analysis.metrics.landing_metrics; docs/results.md, "Capture figures"),
        three of them under the names the in-process callers read (FIGURE_NAMES)."""
        out = dict(self.touchdown)
        out.update({FIGURE_NAMES.get(k, k): v for k, v in landing_metrics(self.flight).items()})
        return out

    def summary(self) -> str:
        f = self.figures()
        keys = ("happened", "x", "y", "sink_rate", "theta", "phi", "psi", "time", "capture_time",
                "localizer_engage_offset", "lateral_overshoot", "lateral_settling_time",
                "glideslope_capture_time", "vertical_settling_time")
        return ", ".join(f"{k} {f[k]:.3f}" if isinstance(f.get(k), float) else f"{k} {f.get(k)}"
                         for k in keys if k in f)


def _track_heading(V: float, track: float, wx: float, wy: float) -> float:
    """Heading whose ground track (air velocity V at the heading plus the wind) is `track`."""
    psi = track
    for _ in range(20):
        gx, gy = V * math.cos(psi) + wx, V * math.sin(psi) + wy
        psi += track - math.atan2(gy, gx)
    return psi


def initial_state(scn: Scenario, gains: dict | None = None) -> dict:
    """Start point for the scenario: on the intercept track, `warmup` seconds before the
    point where eq 111 engages, at the height that makes the glideslope capture criterion
    true there too (simultaneous capture), for the glideslope the gains were designed for."""
    g = gains or load_gains()
    U0 = g["design"]["U0"]
    gu = g["guidance"]
    wind = SteadyWind(scn.wind_speed, scn.wind_from, 0)
    wx, wy, _, _, _, _ = wind.runway(500.0)
    track = math.radians(scn.intercept_deg)
    V = scn.airspeed
    psi = _track_heading(V, track, wx, wy)
    gx, gy = V * math.cos(psi) + wx, V * math.sin(psi) + wy
    psi_crab = -math.asin(max(-1.0, min(1.0, wy / V)))   # the crab heading on the centerline
    d_loc = U0 * abs(gu["eq111_ratio"]) * abs(psi - psi_crab)
    y_c = -d_loc
    x_c = scn.x_capture
    x0, y0 = x_c - scn.warmup * gx, y_c - scn.warmup * gy
    gs = glideslope_angle(g)
    if scn.height0 is None:
        lead = U0 * abs(gu["gs_capture_ratio"]) * gs
        h0 = -x_c * math.tan(gs) - lead + 1.0
    else:
        h0 = scn.height0
    out = dict(x0=x0, y0=y0, height0=h0, psi0=psi, x_capture=x_c, y_capture=y_c)
    out.update(scn.start or {})
    return out


def aircraft_data(params: dict, path=None) -> tuple[dict[str, float], float]:
    """The data set (the file `path`; None: the default one) and ground-effect scale for the
    aircraft FMU's parameters `params` (ground_effect and the dispersion parameters; the others
    take the FMU's defaults)."""
    params = dict(params)
    ground_effect = params.pop("ground_effect", NOMINAL_SCALE)
    known = {name for name, *_ in dispersion.PARAMETERS}
    unknown = sorted(set(params) - known)
    if unknown:
        raise ValueError(f"aircraft_params: {', '.join(unknown)}: not a parameter of the aircraft "
                         f"(ground_effect, {', '.join(sorted(known))})")
    return dispersion.apply(load_aircraft_data(path), params), ground_effect


def fly(scn: Scenario | None = None, gains: dict | None = None, stop_at_touchdown: bool = True) -> Run:
    scn = scn or Scenario()
    g = gains or load_gains()
    init = initial_state(scn, g)
    # aircraft_params is the FMU's parameter set: a ground_effect there wins over the field
    data, ground_effect = aircraft_data({"ground_effect": scn.ground_effect, **scn.aircraft_params},
                                        scn.aircraft_file)
    wind = SteadyWind(scn.wind_speed, scn.wind_from, scn.shear_profile)
    turb = DrydenTurbulence(DT, scn.turbulence_level, data["b"], scn.seed)
    h0 = init["height0"]
    turb.start(scn.airspeed, h0)
    wx, wy, wz, _, _, _ = wind.runway(h0)
    air = Air(wx, wy, wz, turb.u, turb.v, turb.w, turb.p, turb.q, turb.r)
    veh = Vehicle.trimmed(data, scn.airspeed, 0.0, init["psi0"], (init["x0"], init["y0"], -h0), air,
                          SUBSTEPS, 1.225, load_aircraft_tables(scn.aircraft_file), ground_effect)
    out = veh.outputs(air, Commands())
    sp = dict(scn.sensor_params)
    sp.setdefault("seed", scn.sensor_seed)
    sens = SensorModel(sp)
    s_out = dict(zip(SENSOR_OUTPUTS, sens.initial([out[n] for n in SENSOR_INPUTS])))
    ap_params = {"outputs_at_step_end": scn.hold_autopilot_outputs}
    glideslope = autopilot_parameters(g)        # the design's glideslope, if not the FMU's 6 deg
    ap_params.update(glideslope)
    ap_params.update(scn.autopilot_params)
    ap = Autopilot(g, ap_params)
    ap_out = ap.outputs()
    ap_next = None                         # computed but not yet passed on (hold_autopilot_outputs)
    rec_t, rec = [], {"aircraft": {}, "wind": {}, "sensors": {}, "autopilot": {}}
    notes, warnings, ap_inputs = [], [], []

    def record(t):
        rec_t.append(t)
        for k, v in out.items():
            rec["aircraft"].setdefault(k, []).append(v)
        td = veh.touchdown   # as the FMU publishes it: td_* 0 until the touchdown, then latched
        values = ((True, td.time, td.x, td.y, td.sink_rate, td.theta, td.phi, td.psi, td.speed, td.contact)
                  if td.happened else (False,) + (0.0,) * (len(TOUCHDOWN) - 1) + (0,))
        for k, v in zip(TOUCHDOWN_OUTPUTS, values):
            rec["aircraft"].setdefault(k, []).append(v)
        for k, v in zip(WIND_OUTPUTS, (air.wx, air.wy, air.ug, air.vg, air.wg, air.pg, air.qg, air.rg)):
            rec["wind"].setdefault(k, []).append(v)
        for k, v in s_out.items():
            rec["sensors"].setdefault(k, []).append(v)
        for k, v in ap_out.items():
            rec["autopilot"].setdefault(k, []).append(v)

    n_max = int(round(scn.t_max / DT))
    record(0.0)
    for n in range(n_max):
        t = n * DT
        if n % 2 == 0 and ap_next is not None:
            ap_out = ap_next                   # the autopilot step that ended at t
        # exchange at t: every model's inputs from the outputs available at t
        c = Commands(ap_out["aileron_cmd"], ap_out["elevator_cmd"], ap_out["rudder_rate_cmd"],
                     ap_out["stabilizer_rate_cmd"], ap_out["throttle_rate_cmd"])
        V, h = out["airspeed_true"], out["height_cg"]
        s_in = [out[k] for k in SENSOR_INPUTS]
        m = {k: s_out[k] for k in MEAS_NAMES + FLAG_NAMES}
        # step every model from t to t + DT
        veh.step(DT, c, air)
        turb.step(V, max(h, 0.0))
        wx, wy, wz, _, _, _ = wind.runway(max(h, 0.0))
        s_out = dict(zip(SENSOR_OUTPUTS, sens.update(s_in)))
        if n % 2 == 0:
            ap_inputs.append((t, m))
            if scn.hold_autopilot_outputs:
                ap_next = ap.step(t, m)       # passed on at t + 0.1 s (below)
            else:
                ap_out = ap.step(t, m)
            notes += ap.notes
            warnings += ap.warnings
        out = veh.outputs(air, c)          # the aircraft FMU reports with the inputs of its step
        air = Air(wx, wy, wz, turb.u, turb.v, turb.w, turb.p, turb.q, turb.r)
        if (n + 1) % scn.record_every == 0:
            record((n + 1) * DT)
        if stop_at_touchdown and veh.touchdown.happened:
            break
    td = veh.touchdown
    tdd = dict(happened=td.happened, time=td.time, x=td.x, y=td.y, sink_rate=td.sink_rate,
               theta=td.theta, phi=td.phi, psi=td.psi, speed=td.speed, contact=td.contact)
    columns = {f"{comp}.{n}": np.asarray(v) for comp, d in rec.items() for n, v in d.items()}
    flight = Flight(np.asarray(rec_t), columns, {"backend": "in-process", "step": DT},
                    {k: UNITS.get(k) for k in columns}, seed=scn.seed,
                    scenario={f"autopilot.{k}": v for k, v in glideslope.items()})
    return Run(scn, flight, tdd, notes, warnings, ap_inputs, autopilot=ap)


if __name__ == "__main__":
    run = fly()
    print("\n".join(run.notes))
    print("\n".join(run.warnings[:20]))
    print(run.summary())
