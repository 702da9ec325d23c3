"""The autopilot FMU's variable table: every input, parameter and output `fmu.AutopilotFMU`
declares, in its declaration order (the value references follow it). README.md lists the
same variables (tests/test_fmu_folders.py checks both against modelDescription.xml).
autopilot.py reads its inputs and writes its outputs by these names."""

from __future__ import annotations

import math

from steepland.runtime.mls import DEFAULTS as MLS_DEFAULTS

from . import guidance as gd
from .innovation_gate import GATE_SIGMA

DEG = math.pi / 180.0

# (name, unit, description): the sensor FMU's Real outputs (fmus/mls_sensors/README.md)
MEAS_INPUTS = (
    ("mls_range", "m", "measured MLS DME range"),
    ("mls_azimuth", "rad", "measured MLS azimuth, positive left of the centerline (eq 70)"),
    ("mls_elevation", "rad", "measured MLS elevation (eq 71)"),
    ("phi_meas", "rad", "attitude gyro roll angle"),
    ("theta_meas", "rad", "attitude gyro pitch angle"),
    ("psi_meas", "rad", "attitude gyro yaw angle relative to the runway heading"),
    ("p_meas", "rad/s", "rate gyro body roll rate"),
    ("q_meas", "rad/s", "rate gyro body pitch rate"),
    ("r_meas", "rad/s", "rate gyro body yaw rate"),
    ("fx_accel_meas", "m/s2", "body-mounted accelerometer, x"),
    ("fy_accel_meas", "m/s2", "body-mounted accelerometer, y"),
    ("fz_accel_meas", "m/s2", "body-mounted accelerometer, z"),
    ("baro_altitude", "m", "barometric altitude above the runway"),
    ("baro_sink_rate", "m/s", "barometric sink rate, positive descending"),
    ("airspeed_meas", "m/s", "measured airspeed"),
    ("radar_altitude", "m", "radar altimeter height of the main gear"),
)
MEAS_NAMES = tuple(n for n, _, _ in MEAS_INPUTS)
FLAG_INPUTS = (
    ("mls_range_valid", "MLS DME range valid", True),
    ("mls_azimuth_valid", "MLS azimuth valid", True),
    ("mls_elevation_valid", "MLS elevation valid", True),
    ("radar_altitude_valid", "radar altimeter valid", False),
    ("sample_new", "the sensor outputs are a new sample", True),
)
FLAG_NAMES = tuple(n for n, _, _ in FLAG_INPUTS)

_G = MLS_DEFAULTS
#: kg: the gross_weight range declared in modelDescription.xml, the same for every aircraft
#: (FMI min/max are static): the range any aircraft data file's mass may have
#: (steepland.runtime.aircraft_data); the start value and the range the autopilot accepts are
#: the design's (the gains file's design.mass, mass_min, mass_max)
MASS_RANGE = (1.0e3, 1.0e6)
# (name, unit, description, default, min, max): what a partner sets (default None: the
# gains file's value, gross_weight's design mass)
PARAMETERS = (
    ("glideslope_angle", "rad", "glideslope angle (positive; the path descends at this angle to the GPIP)",
     6.0 * DEG, 1.0 * DEG, 12.0 * DEG),
    ("runway_length", "m", "runway length, threshold to stop end (as the sensor FMU)", _G["runway_length"], 300.0, 6000.0),
    ("gpip_from_threshold", "m", "GPIP (runway-frame origin) distance past the threshold", _G["gpip_from_threshold"], 0.0, 3000.0),
    ("az_antenna_beyond_stop_end", "m", "azimuth antenna distance beyond the stop end", _G["az_antenna_beyond_stop_end"], 0.0, 3000.0),
    ("az_antenna_height", "m", "azimuth antenna phase centre height above the runway", 0.0, -10.0, 30.0),
    ("el_antenna_x", "m", "elevation antenna runway x (0 = at the GPIP)", 0.0, -1000.0, 3000.0),
    ("el_antenna_y", "m", "elevation antenna runway y (offset from the centerline, + right)", _G["el_antenna_y"], -1000.0, 1000.0),
    ("el_antenna_height", "m", "elevation antenna phase centre height above the runway", 0.0, -10.0, 30.0),
    ("dme_offset_x", "m", "DME phase centre relative to the azimuth one, MLS frame x", 0.0, -3000.0, 3000.0),
    ("dme_offset_y", "m", "DME phase centre relative to the azimuth one, MLS frame y", 0.0, -3000.0, 3000.0),
    ("dme_offset_z", "m", "DME phase centre relative to the azimuth one, MLS frame z", 0.0, -30.0, 30.0),
    ("decrab_height", "m", "estimated CG height at which decrab engages", 76.2, 0.0, 1000.0),
    ("flare_height", "m", "estimated CG height at which the flare engages", 45.0, 5.0, 500.0),
    ("touchdown_sink_rate", "m/s", "constant sink-rate command at the end of the flare", 0.64, 0.05, 5.0),
    ("radar_blend_height", "m", "radar altimeter used (and its bias calibrated) below this estimated height", 150.0, 0.0, 762.0),
    ("radar_switch_height", "m", "MLS elevation no longer used below this estimated height", 10.0, 0.0, 762.0),
    ("initial_wind_x_est", "m/s", "initial steady-wind estimate along runway x (air velocity, head wind < 0)", 0.0, -60.0, 60.0),
    ("initial_wind_y_est", "m/s", "initial steady-wind estimate along runway y (air velocity)", 0.0, -60.0, 60.0),
    ("gross_weight", "kg", "aircraft gross weight, as a host (FMS) sets it: the approach speed is scheduled "
     "with it, U0 sqrt(gross_weight / design mass) (approach_speed.py); outside the design's mass range "
     "(the gains file's) it is refused at initialization", None, *MASS_RANGE),
    ("capture_delay", "s", "the localizer capture is not engaged before this time after the filters start "
     "(their steady-wind estimate converges first; 0: the paper's eq 111 at once)", 0.0, 0.0, 600.0),
    ("qbar_schedule_time", "s", "time constant of the airspeed estimate the surface commands are scaled "
     "with, (U0 / airspeed)^2 (qbar_schedule.py); 0: the static (U0 / V_app)^2 of the approach speed",
     0.0, 0.0, 60.0),
    ("innovation_gate_sigma", "1", "a filter channel whose innovation exceeds this many of its standard "
     "deviations is rejected (coasts); 0 turns the gate off", GATE_SIGMA, 0.0, 1.0e6),
    ("localizer_capture_bank", "rad", "bank angle of the localizer capture path: from eq 111 on, the desired "
     "offset from the centerline decays from the aircraft's offset and cross-track velocity, wings level, "
     "with a cross-track acceleration of at most g tan of this (guidance.localizer_capture_path); 0: the "
     "paper's capture, the law takes the offset and heading error as it finds them", gd.LOC_CAPTURE_BANK,
     0.0, 35.0 * DEG),
)
#: (name, description, default) of the Boolean parameters
BOOL_PARAMETERS = (
    ("hold_while_armed", "before the localizer capture the lateral law holds the heading estimated 5 s after "
     "the filters start (HDG hold, localizer armed); false (the paper's open-loop filter run): its commands "
     "stay at trim until the capture", False),
    ("elevation_bias_estimate", "the MLS elevation bias is estimated against the barometric altimeter "
     "(the height difference's slope over the distance to the elevation antenna) and taken off the "
     "measured elevation (elevation_bias.py); false: the elevation is used as measured", True),
    ("outputs_at_step_end", "the master passes this FMU's outputs on when its 0.1 s step ends (libcosim, "
     "steepland's master); false: at the next 0.05 s communication point", True),
    ("altitude_hold_while_armed", "with hold_while_armed, the vertical axis holds the altitude estimated when "
     "the heading hold engages (ALT hold, glideslope armed) instead of leaving its commands at trim until the "
     "localizer capture", False),
)
PARAMETER_DEFAULTS = {p[0]: p[3] for p in PARAMETERS}
PARAMETER_DEFAULTS.update({p[0]: p[2] for p in BOOL_PARAMETERS})

# (name, unit, description) of the Real outputs besides the commands
ESTIMATE_OUTPUTS = (
    ("x_est", "m", "estimated CG position along the runway from the GPIP"),
    ("y_est", "m", "estimated CG offset from the centerline (right positive)"),
    ("height_est", "m", "estimated CG height above the runway"),
    ("height_main_gear_est", "m", "estimated height of the lower main gear"),
    ("vx_est", "m/s", "estimated velocity over the ground, runway x"),
    ("vy_est", "m/s", "estimated velocity over the ground, runway y"),
    ("vz_est", "m/s", "estimated velocity over the ground, runway z (down)"),
    ("phi_est", "rad", "estimated roll angle"),
    ("theta_est", "rad", "estimated pitch angle"),
    ("psi_est", "rad", "estimated yaw angle relative to the runway heading"),
    ("p_est", "rad/s", "estimated body roll rate"),
    ("q_est", "rad/s", "estimated body pitch rate"),
    ("r_est", "rad/s", "estimated body yaw rate"),
    ("beta_est", "rad", "estimated inertial sideslip angle (stability axes)"),
    ("alpha_est", "rad", "estimated inertial angle of attack (body x to the inertial velocity)"),
    ("airspeed_est", "m/s", "estimated airspeed"),
    ("sideslip_aero_est", "rad", "estimated aerodynamic sideslip (inertial + wind)"),
    ("wind_x_est", "m/s", "estimated steady wind along runway x (air velocity, head wind < 0)"),
    ("wind_y_est", "m/s", "estimated steady wind along runway y (air velocity)"),
    ("u_gust_est", "m/s", "estimated gust along body x (air velocity)"),
    ("v_gust_est", "m/s", "estimated gust along body y (air velocity)"),
    ("w_gust_est", "m/s", "estimated gust along body z (air velocity)"),
    ("thrust_delta_est", "N", "estimated thrust perturbation from the design trim"),
    ("stabilizer_est", "rad", "estimated stabilizer position (design trim + perturbation)"),
    ("rudder_est", "rad", "estimated rudder position"),
    ("phi_bias_est", "rad", "estimated roll-gyro bias"),
    ("theta_bias_est", "rad", "estimated pitch-gyro bias"),
    ("fx_bias_est", "m/s2", "estimated accelerometer bias, stability-axis x pseudo-measurement"),
    ("fy_bias_est", "m/s2", "estimated accelerometer bias, y"),
    ("fz_bias_est", "m/s2", "estimated accelerometer bias, stability-axis z pseudo-measurement"),
    ("baro_bias_est", "m", "estimated barometric-altitude bias"),
    ("radar_bias_est", "m", "estimated radar-altimeter bias"),
    ("elevation_bias_est", "rad", "estimated MLS elevation bias (taken off the measured elevation)"),
    ("glideslope_error_est", "m", "estimated CG height above the glideslope (negative below)"),
    ("height_cmd", "m", "desired CG height of the active vertical path"),
    ("psi_cmd", "rad", "desired yaw angle (crab / decrab)"),
    ("phi_cmd", "rad", "desired roll angle (decrab)"),
    ("beta_cmd", "rad", "desired inertial sideslip (minus the steady-crosswind sideslip)"),
)
COMMAND_OUTPUTS = (
    ("aileron_cmd", "rad", "aileron position command (positive rolls right)"),
    ("elevator_cmd", "rad", "elevator position command (positive nose down)"),
    ("rudder_rate_cmd", "rad/s", "rudder rate command (positive yaws nose left)"),
    ("stabilizer_rate_cmd", "rad/s", "stabilizer rate command (positive nose down)"),
    ("throttle_rate_cmd", "rad/s", "throttle lever rate command"),
)

#: start values of the measurement inputs: a consistent sample of the default scenario's
#: level flight before localizer capture (any finite values would do: the filters start
#: from the first sample they are stepped with)
INPUT_STARTS = {
    "mls_range": 8900.0, "mls_azimuth": 0.13, "mls_elevation": 0.057, "phi_meas": 0.0,
    "theta_meas": 0.104, "psi_meas": 0.6, "p_meas": 0.0, "q_meas": 0.0, "r_meas": 0.0,
    "fx_accel_meas": 1.02, "fy_accel_meas": 0.0, "fz_accel_meas": -9.75, "baro_altitude": 500.0,
    "baro_sink_rate": 0.0, "radar_altitude": 0.0,
}

BOOLEAN_OUTPUTS = (
    ("engaged", "the 3D law is engaged (from localizer capture on)"),
    ("localizer_engaged", "localizer capture engaged (eq 111 met)"),
    ("glideslope_engaged", "glideslope capture engaged"),
    ("decrab_active", "decrab mode (estimated height below decrab_height)"),
    ("flare_active", "flare path or final constant sink rate"),
    ("radar_altimeter_active", "the filter uses the radar altimeter instead of the MLS elevation"),
    ("filter_initialized", "the filters have started from a valid sample"),
)
INTEGER_OUTPUTS = (
    ("lateral_mode", "lateral mode: 0 armed, 1 localizer capture, 2 localizer track, 3 decrab"),
    ("vertical_mode", "vertical mode: 0 armed, 1 altitude hold, 2 glideslope capture, 3 glideslope "
                      "track, 4 flare path, 5 constant sink rate, 6 touchdown (estimated)"),
    ("bad_measurements", "number of measurements the filters need that are now NaN or flagged invalid"),
)

#: causality -> variable names in declaration order (the same contract in every fmus/<name>/interface.py)
NAMES = {
    "input": MEAS_NAMES + FLAG_NAMES,
    "parameter": tuple(p[0] for p in PARAMETERS + BOOL_PARAMETERS),
    "output": tuple(o[0] for o in COMMAND_OUTPUTS + ESTIMATE_OUTPUTS + INTEGER_OUTPUTS + BOOLEAN_OUTPUTS),
}
