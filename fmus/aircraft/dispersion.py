"""The aircraft's dispersion parameters: mass, CG, engine lag and derivative scale factors.

`apply(data, values)` returns the data set as the trim and the equations use it for one set
of parameter values. With every parameter at its nominal value (`nominal(data)`) it returns
the data unchanged, bit for bit. The limits and their sources are in PARAMETERS (the FMU
declares them as min/max, so a value outside them is refused at initialization) and in
fmus/aircraft/README.md.

* mass: the inertias scale with the mass (constant radii of gyration: I' = I m'/m, Ixz too).
* cg_mac: the CG moves along body x by dx = (cg_mac_ref - cg_mac) cbar (forward positive);
  every body position of the data (gear, thrust line, accelerometer, aerodynamic reference
  point) is re-referred to the new CG, and the aerodynamic moments are transferred from the
  data's reference (the trim CG, cg_mac_ref) to it: M' = M - r x F with r = (dx, 0, 0), i.e.
  pitch + dx Fz, yaw - dx Fy (model.py). The inertias stay those about the data's CG and the
  rate derivatives (Cm_q, Cm_alphadot, Cn_r, ...) keep their values: both would change by the
  square of dx over the tail arm, under 1 % over the CG range.
* engine_time_constant: the lag of eq 34; its static gain (0.596 klbf/deg) is kept.
* k_<derivative>: a factor on that derivative. CL_alpha and Cm_alpha are scaled about the
  data's reference angle of attack (CL_0, Cm_0 move so that CL and Cm at alpha_ref stay):
  an uncertain slope, not an uncertain trim. The others are scaled about zero (their
  variables are zero at the reference).
* k_servo_time_constant: a factor on the aileron and elevator servo time constant.
"""

from __future__ import annotations

LB = 0.45359237  # kg per lb (exact)

#: the derivatives with a scale factor k_<name>
SCALED = ("CL_alpha", "Cm_alpha", "Cm_q", "Cm_de", "Cl_beta", "Cn_beta", "Cl_p", "Cn_r",
          "Cl_da", "Cn_dr")
#: derivatives scaled about the reference angle of attack: their intercepts
INTERCEPT = {"CL_alpha": "CL_0", "Cm_alpha": "Cm_0"}

_K_RANGE = (0.5, 1.5)
_K_SOURCE = ("+/-50 %: the uncertainty docs/b737-data.md states for the data set (JSBSim's 737 "
             "is 'publicly available data ... and guesses'; handbook fills +/-30-50 %)")

#: name, unit, description, (min, max), source of the limits. The nominal values come from
#: the data set (`nominal`).
PARAMETERS = (
    ("mass", "kg", "aircraft mass (inertias scaled with it at constant radii of gyration)",
     (83000.0 * LB, 114000.0 * LB),
     "min 83,000 lb = 37,648 kg: the empty weight of the data's airplane (737.xml emptywt); "
     "max 114,000 lb = 51,709 kg: the 737-300's maximum landing weight (Boeing 737 Classic "
     "operations manual, Limitations: 114,000 lb / 51,709 kg)"),
    ("cg_mac", "1", "CG position along body x as a fraction of the mean aerodynamic chord aft "
     "of its leading edge", (0.05, 0.35),
     "no published 737 envelope could be read (FAA TCDS A16WE defers the CG range to the "
     "airplane flight manual): 5-35 % MAC, a typical jet-transport landing envelope around the "
     "data's 28.2 %; the neutral point is at 52 %"),
    ("engine_time_constant", "s", "engine thrust lag of eq 34 (the static gain is kept)",
     (0.5, 3.0),
     "max 3.0 s, a stress bound: a first-order engine with 2.7 s reaches 95 % of a thrust step "
     "(3 time constants) in the 8 s 14 CFR 25.119(a) allows from flight idle to go-around "
     "thrust, and robustness campaigns go to 3 s, beyond that criterion; min 0.5 s, a quarter "
     "of the paper's 2 s (no published figure)"),
    *((f"k_{name}", "1", f"scale factor on {name} (1 = nominal)", _K_RANGE, _K_SOURCE)
      for name in SCALED),
    ("k_servo_time_constant", "1", "scale factor on the aileron and elevator servo time constant "
     "(1 = nominal)", (0.5, 2.0),
     "a factor of 2 either way on the assumed 0.05 s (Stevens & Lewis's hydraulic actuator, "
     "data file)"),
)


def parameters(data: dict[str, float]) -> tuple:
    """PARAMETERS for this data set: the mass limits are its mass_min and mass_max (the
    B-737's are those PARAMETERS states); the others are relative and hold for any."""
    lo, hi = data["mass_min"], data["mass_max"]
    src = "the data set's mass_min and mass_max (see their sources in its data file)"
    return tuple((n, u, d, (lo, hi), src) if n == "mass" else (n, u, d, lim, s)
                 for n, u, d, lim, s in PARAMETERS)


def nominal(data: dict[str, float]) -> dict[str, float]:
    """The parameter values that reproduce the data set."""
    values = {f"k_{name}": 1.0 for name in SCALED}
    values.update(mass=data["mass"], cg_mac=data["cg_mac_ref"],
                  engine_time_constant=data["engine_time_constant"], k_servo_time_constant=1.0)
    return values


def apply(data: dict[str, float], values: dict[str, float]) -> dict[str, float]:
    """The data set for these parameter values (missing ones nominal). Raises ValueError
    naming the parameter and its value when it is outside its limits."""
    d = dict(data)
    for name, unit, _, (lo, hi), _ in parameters(data):
        if name in values and not lo <= values[name] <= hi:
            raise ValueError(f"{name} = {values[name]!r} {unit}: outside its limits [{lo:.6g}, {hi:.6g}]")
    v = dict(nominal(data), **values)

    ratio = v["mass"] / data["mass"]
    if ratio != 1.0:
        d["mass"] = v["mass"]
        for key in ("Ixx", "Iyy", "Izz", "Ixz"):
            d[key] = data[key] * ratio

    dx = (data["cg_mac_ref"] - v["cg_mac"]) * data["cbar"]
    if dx != 0.0:
        for key in ("x_main_gear", "x_nose_gear", "x_accel", "x_thrust", "x_aero_ref"):
            d[key] = data[key] - dx
        d["cg_dx"] = dx

    tau = v["engine_time_constant"]
    if tau != data["engine_time_constant"]:
        d["engine_time_constant"] = tau
        d["engine_gain"] = data["engine_gain"] * data["engine_time_constant"] / tau

    for name in SCALED:
        k = v[f"k_{name}"]
        if k != 1.0:
            d[name] = data[name] * k
            if name in INTERCEPT:
                d[INTERCEPT[name]] = data[INTERCEPT[name]] + (1.0 - k) * data[name] * data["alpha_ref"]
    if v["k_servo_time_constant"] != 1.0:
        d["servo_time_constant"] = data["servo_time_constant"] * v["k_servo_time_constant"]
    return d
