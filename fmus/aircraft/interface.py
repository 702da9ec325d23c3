"""The aircraft FMU's variable table: every input, parameter and output `fmu.AircraftFMU`
declares, in its declaration order (the value references follow it). README.md lists the
same variables (tests/test_fmu_folders.py checks both against modelDescription.xml)."""

from __future__ import annotations

import math

from . import dispersion
from .ground_effect import NOMINAL_SCALE
from .vehicle import SUBSTEPS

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
    ("td_speed", "m/s", "CG speed relative to the runway at touchdown (all three components)"),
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

# name, unit, description, start, min, max of the Real parameters (start None: the design
# airspeed of the data file the FMU ships); then the dispersion parameters (dispersion.PARAMETERS:
# their limits depend on the data set) and SUBSTEPS_PARAMETER
PARAMETERS = (
    ("x0_rwy", "m", "initial CG x in the runway frame", -3000.0, -50000.0, 5000.0),
    ("y0_rwy", "m", "initial CG y in the runway frame", 0.0, -20000.0, 20000.0),
    ("height0", "m", "initial CG height above the runway", 300.0, 1.0, 10000.0),
    ("psi0", "rad", "initial heading relative to the runway", 0.0, -math.pi, math.pi),
    ("airspeed0", "m/s", "initial true airspeed (trimmed)", None, 40.0, 120.0),
    ("gamma0", "rad", "initial air-relative flight-path angle (trimmed)", 0.0, -0.3, 0.3),
    ("air_density", "kg/m3", "air density", 1.225, 0.3, 1.5),
    ("ground_effect", "1", "scale of the ground effect on lift, induced drag and pitching moment "
     "(0 off, 1 nominal: JSBSim's 737 tables and the image-vortex tail downwash)", NOMINAL_SCALE, 0.0, 2.0),
)
#: name, description, start, min, max of the Integer parameter
SUBSTEPS_PARAMETER = ("substeps", "RK4 sub-steps per communication step", SUBSTEPS, 1, 100)
#: name, description of the Boolean output, declared before OUTPUTS
TOUCHDOWN_OUTPUT = ("touchdown", "the airframe has touched the runway plane (latched): a gear or the CG")
#: name, description of the Integer output, declared after OUTPUTS (vehicle.CONTACT_*)
CONTACT_OUTPUT = ("td_contact", "what touched first: 0 nothing yet, 1 a main gear, 2 the nose gear, "
                  "3 the airframe (CG at or below the runway plane)")

#: causality -> variable names in declaration order (the same contract in every fmus/<name>/interface.py)
NAMES = {
    "input": tuple(name for name, *_ in INPUTS),
    "parameter": (tuple(name for name, *_ in PARAMETERS) + tuple(name for name, *_ in dispersion.PARAMETERS)
                  + (SUBSTEPS_PARAMETER[0],)),
    "output": (TOUCHDOWN_OUTPUT[0],) + tuple(name for name, *_ in OUTPUTS) + (CONTACT_OUTPUT[0],),
}
