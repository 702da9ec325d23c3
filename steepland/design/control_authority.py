"""The control weights of another airframe, from its control power.

The control entries of the design configuration (steepland/data/autopilot_design.toml,
Bryson's rule: the largest acceptable deflection or rate of each control) were tuned on
the reference airframe, the B-737 of the default data set. In degrees they do not carry
over: a degree of the MD-11 data's elevator pitches that aircraft with a quarter of the
B-737's angular acceleration (qbar S cbar Cm_de / Iyy = 0.127 against 0.510 1/s^2 at
each design point), so the same 3 deg weight designs a law with a quarter of the pitch
authority, which lags the flare path and balloons out of it (docs/md11-data.md).

What the configuration states is taken as an acceptable *effect*: for another airframe
each control's entry is the reference's times authority_ref / authority, the deflection
(or rate) that produces the same acceleration on this airframe as the configured one on
the reference. It is capped at the airframe's own actuator limit (no acceptable
deflection beyond the stop; the smaller elevator travel). The reference design is not
touched: its weights are the configuration's, bit for bit.

Authorities at the airframe's design point (qbar = rho U0^2 / 2), per rad (per deg of
throttle lever):
  delta_A      roll:  qbar S b (Cl_da + gearing Cl_dsp) / Ixx   (spoilers slaved, eq 16)
  delta_R_dot  yaw:   qbar S b Cn_dr / Izz   (the rate of a rudder position; same ratio)
  delta_e      pitch: qbar S cbar Cm_de / Iyy
  delta_s_dot  pitch: qbar S cbar Cm_ds / Iyy (the rate of a stabilizer position)
  delta_th_dot axial: engine_static_gain / mass (per deg of lever; its rate likewise)
"""

from __future__ import annotations

import math

DEG = math.pi / 180.0


def _qbar(d: dict) -> float:
    return 0.5 * d["design_rho_kgm3"] * d["design_airspeed_mps"] ** 2


def _roll(d):
    return _qbar(d) * d["S"] * d["b"] * (d["Cl_da"] + d["spoiler_aileron_gearing"] * d["Cl_dsp"]) / d["Ixx"]


def _yaw(d):
    return _qbar(d) * d["S"] * d["b"] * d["Cn_dr"] / d["Izz"]


def _pitch_elevator(d):
    return _qbar(d) * d["S"] * d["cbar"] * d["Cm_de"] / d["Iyy"]


def _pitch_stabilizer(d):
    return _qbar(d) * d["S"] * d["cbar"] * d["Cm_ds"] / d["Iyy"]


def _axial(d):
    return d["engine_static_gain"] / d["mass"]


#: (configuration table, key) -> (authority, the actuator limit in the key's unit)
CONTROLS = {
    ("lateral", "delta_A_deg"): (_roll, lambda d: d["da_max"] / DEG),
    ("lateral", "delta_R_dot_dps"): (_yaw, lambda d: d["dr_rate_max"] / DEG),
    ("longitudinal", "delta_e_deg"): (_pitch_elevator, lambda d: min(-d["de_min"], d["de_max"]) / DEG),
    ("longitudinal", "delta_s_dot_dps"): (_pitch_stabilizer, lambda d: d["ds_rate_max"] / DEG),
    ("longitudinal", "delta_th_dot_dps"): (_axial, lambda d: d["throttle_rate_max"]),
}


def authorities(data: dict) -> dict[tuple[str, str], float]:
    """|acceleration per unit control| of each configured control at the design point."""
    return {k: abs(f(data)) for k, (f, _) in CONTROLS.items()}


def scaled_controls(cfg: dict, data: dict, reference: dict) -> dict[tuple[str, str], float]:
    """The configuration's control entries for the airframe `data`, the configuration being
    tuned on `reference`: each scaled by the ratio of authorities, capped at the airframe's
    actuator limit. An entry of 0 (no weight) stays 0; a control without authority (its
    derivative 0) keeps the configured entry: the design then finds out, and says by axis,
    whether the airframe can be stabilized without it."""
    mine, ref = authorities(data), authorities(reference)
    out = {}
    for (table, key), (_, limit) in CONTROLS.items():
        v = float(cfg[table]["control"][key])
        a = mine[(table, key)]
        out[(table, key)] = min(v * ref[(table, key)] / a, limit(data)) if v and a else v
    return out
