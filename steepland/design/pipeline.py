"""`steepland design`: configuration -> gains file of the autopilot FMU.

    from steepland.design import run_design, write_gains
    design = run_design()                 # steepland/data/autopilot_design.toml, the B-737
    write_gains(design)                   # fmus/autopilot/autopilot_gains.json
    write_gains(run_design(aircraft="md11"), "build/md11/autopilot_gains.json")

The design point (airspeed, flight path, density), the trim, the limits and every
aircraft constant come from the aircraft data file (steepland.runtime.aircraft_data); the design
configuration holds the weights and noise levels. Another aircraft is designed with the
default configuration, its control weights restated for that airframe's control power
(steepland.design.control_authority: the same acceleration, not the same degrees) and, if
steepland/data/<name>_design.toml exists, that file's entries in place of the default's
(its design weights, documented there).

The gains file holds everything the numpy-only runtime needs: the filters' discrete
models and gain sets, the control law's gains and the continuous matrices its
desired-path models use (zeta = z-dot - A_z z), the guidance constants and the aircraft
constants (trim, actuator limits, gear geometry). It is written deterministically
(sorted keys, shortest round-trip floats), so the same configuration gives the same
bytes and the FMU's GUID does not change.
"""

from __future__ import annotations

import hashlib
import json
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..analysis.linear_models import G0
from ..glideslope import check_design_gamma
from ..runtime import aircraft_data
from . import guidance
from .control import AxisLaw, design_laws
from .control_authority import scaled_controls
from .ground_effect import ground_effect_constants
from .kalman import (
    LAT_GAIN_SETS,
    LON_GAIN_SETS,
    FilterModel,
    GainSet,
    blend_bias_factors,
    filter_gains,
    flare_sigma_factors,
    lateral_filter_model,
    longitudinal_filter_model,
)
from .models import CONFIG_DESIGN_POINT, THRUST_UNIT, DesignPoint, design_point

HERE = Path(__file__).resolve().parent
DEFAULT_CONFIG = HERE.parent / "data" / "autopilot_design.toml"
GAINS_FILE = "autopilot_gains.json"
GAINS_PATH = HERE.parents[1] / "fmus" / "autopilot" / GAINS_FILE
FORMAT = "steepland-autopilot-gains/1"

#: the flare's long-landing protection (fmus/autopilot/flare_control.py, docs/autopilot.md 8.8)
LONG_PROTECTION_KEYS = ("flare_long_protect_x", "flare_long_protect_gear_height", "flare_long_protect_gear_height_min",
                        "flare_long_protect_sink_min",
                        "flare_long_protect_lever_deg", "flare_long_protect_sink_rate_max",
                        "flare_long_protect_elevator_deg_per_m", "flare_long_protect_elevator_deg_per_mps",
                        "flare_long_protect_elevator_max_deg", "flare_long_protect_flare_climb_rate",
                        "flare_long_protect_flare_gear_height")
#: optional flare entries of sec. 8.10: the air-path pitch rate's wind signal and the speed floor's latch
FLARE_RATE_AND_FLOOR_KEYS = ("flare_pitch_rate_steady_wind", "flare_pitch_rate_wind_time_constant_s",
                      "flare_speed_floor_persistence_s")
#: optional flare entry of docs/md11-data.md "Session 26": the law's throttle advance on the flare
#: path before the retard, deg/s at most (FlareControl.throttle_rate; absent: unbounded)
FLARE_THROTTLE_KEYS = ("flare_throttle_advance_max_dps",)

#: optional flare entries of sec. 8.20: the aim point's head-wind shift, the integral's gust hold
HEAD_WIND_KEYS = ("flare_aim_head_wind_s", "flare_integral_gust_hold", "flare_integral_gust_hold_above_only",
                  "flare_head_wind_time_constant_s",
                  "flare_final_target_head_wind_s")
#: optional flare entries of sec. 8.13: the final segment's pitch-attitude floor (FlareControl.pitch_floor)
PITCH_FLOOR_KEYS = ("flare_pitch_floor_deg", "flare_pitch_floor_gear_height", "flare_pitch_floor_elevator_deg_per_deg",
                    "flare_pitch_floor_elevator_max_deg")
#: optional flare entries of docs/autopilot.md sec. 8.19: the flare's pitch-attitude ceiling
#: (fmus/autopilot/flare_control.py pitch_ceiling; absent or gain 0: off)
PITCH_CEILING_KEYS = ("flare_pitch_ceiling_deg", "flare_pitch_ceiling_gear_height",
                      "flare_pitch_ceiling_elevator_deg_per_deg", "flare_pitch_ceiling_elevator_max_deg",
                      "flare_pitch_ceiling_relief")
#: optional entries of sec. 7.15: the glideslope capture path's acceleration bound (g; absent: the
#: autopilot's guidance.CAPTURE_ACCEL_MAX) and the bumpless engagement's time constant (s; absent: none)
CAPTURE_BOUND_KEYS = ("gs_capture_accel_max_g", "engage_offset_tau_s")
#: [guidance] keys of the glideslope track law's start (fmus/autopilot/autopilot.py
#: _longitudinal_law; docs/autopilot.md 7.16), written when the design file sets them
GS_TRACK_LAW_KEYS = ("gs_track_law_time",)
#: optional flare entries of sec. 8.12: the landing's margins for the turbulence measured on the glideslope
#: (fmus/autopilot/turbulence_level.py)
TURBULENCE_MARGIN_KEYS = ("flare_turbulence_rms_low", "flare_turbulence_rms_high", "flare_turbulence_sink_cut",
                          "flare_turbulence_height_rise", "flare_turbulence_aim_shift",
                          "flare_turbulence_integral_factor", "flare_turbulence_gust_share")


@dataclass
class Design:
    config: dict
    config_text: str
    dp: DesignPoint
    laws: dict[str, AxisLaw]
    filters: dict[str, FilterModel]
    gain_sets: dict[str, dict[str, GainSet]]
    ground_effect: dict | None = None   # the filter's ground-effect model (ground_effect.py), or None


def load_config(path: str | Path | None = None) -> tuple[dict, str]:
    p = Path(path) if path else DEFAULT_CONFIG
    text = p.read_text()
    return tomllib.loads(text), text


def _merge(base: dict, over: dict) -> dict:
    out = dict(base)
    for k, v in over.items():
        out[k] = _merge(base[k], v) if isinstance(v, dict) and isinstance(base.get(k), dict) else v
    return out


def aircraft_config(aircraft, config: str | Path | None = None) -> tuple[dict, str]:
    """The design configuration of an aircraft data set (a name or a data file): the default
    one (or `config`) without its repeated B-737 design point, its control weights scaled
    from the B-737's control power to this airframe's (control_authority), with the entries
    of <name>_design.toml beside the data file, if there is one, in place of its own. The
    text (for the gains file's hash) is the configuration's, the scaled entries, then the
    override's. The default data set gets the configuration unchanged."""
    path = aircraft_data.resolve(aircraft)
    cfg, text = load_config(config)
    if path.resolve() == aircraft_data.DEFAULT_PATH.resolve():
        return cfg, text
    cfg = dict(cfg, design={k: v for k, v in cfg["design"].items() if k not in CONFIG_DESIGN_POINT})
    # the phase laws' weights were chosen on the B-737's landings (docs/autopilot.md 7.10, 7.13):
    # another airframe flies its one lateral law to touchdown unless its own file sets them
    cfg["lateral"] = {k: v for k, v in cfg["lateral"].items() if k not in ("decrab_weights", "track_weights")}
    cfg["longitudinal"] = {k: v for k, v in cfg["longitudinal"].items() if k != "track_weights"}
    cfg, text = _scale_controls(cfg, text, aircraft_data.load(path))
    over = path.with_name(path.name[: -len(aircraft_data.SUFFIX)] + "_design.toml")
    if over.is_file():
        over_text = over.read_text()
        try:
            cfg = _merge(cfg, tomllib.loads(over_text))
        except tomllib.TOMLDecodeError as exc:
            raise ValueError(f"{over}: not valid TOML: {exc}") from None
        text += f"\n# ---- {over.name} ----\n" + over_text
    return cfg, text


def _scale_controls(cfg: dict, text: str, data: dict) -> tuple[dict, str]:
    """The configuration's control weights (tuned on the default data set) restated for the
    airframe `data` by its control power (steepland.design.control_authority); the scaled
    entries are appended to the text so that the gains file's hash covers them."""
    scaled = scaled_controls(cfg, data, aircraft_data.load(aircraft_data.DEFAULT_PATH))
    over: dict = {}
    lines = ["", "# ---- control weights scaled to this airframe's control power ----"]
    for (table, key), v in scaled.items():
        over.setdefault(table, {}).setdefault("control", {})[key] = v
        lines.append(f"{table}.control.{key} = {v!r}")
    return _merge(cfg, over), text + "\n".join(lines) + "\n"


def run_design(config: str | Path | dict | None = None, aircraft=None) -> Design:
    """Design for the aircraft data set `aircraft` (a known name or a data file; None: the
    B-737). Raises DesignError (a ValueError) naming the axis when no stabilizing control
    or filter gain exists, ValueError naming the file and field for bad aircraft data (and
    for a design flight path outside the autopilot's 1-12 deg glideslope range)."""
    data = None
    if isinstance(config, dict):
        cfg, text = config, json.dumps(config, sort_keys=True)
    elif aircraft is not None:
        cfg, text = aircraft_config(aircraft, config)
    else:
        cfg, text = load_config(config)
    if aircraft is not None:
        path = aircraft_data.resolve(aircraft)
        data = aircraft_data.load(path)
        check_design_gamma(path, data["design_gamma_rad"])   # the glideslope the autopilot flies
    dp = design_point(cfg, data)
    laws = design_laws(dp, cfg)
    fl = lateral_filter_model(dp, cfg)
    fo = longitudinal_filter_model(dp, cfg)
    sets = {"lateral": filter_gains(fl, LAT_GAIN_SETS),
            "longitudinal": filter_gains(fo, LON_GAIN_SETS, blend_bias_factors(cfg), flare_sigma_factors(cfg, dp))}
    ge = ground_effect_constants(dp, cfg, aircraft_data.load_tables(
        aircraft_data.resolve(aircraft) if aircraft is not None else None))
    return Design(cfg, text, dp, laws, {"lateral": fl, "longitudinal": fo}, sets, ge)


def _m(a) -> list:
    a = np.asarray(a, dtype=float)
    a = np.where(np.abs(a) < 1e-300, 0.0, a)      # no denormals / negative zeros in the file
    return (a + 0.0).tolist()


def _filter_json(fm: FilterModel, sets: dict[str, GainSet]) -> dict:
    return {
        "states": list(fm.states), "meas": list(fm.meas), "n_x": fm.n_x, "n_w": fm.n_w,
        "Phi": _m(fm.Phi), "Gamma": _m(fm.Gamma), "Psi": _m(fm.Psi), "C": _m(fm.C), "Du": _m(fm.Du),
        "Phi_half": _m(fm.Phi_half), "Gamma_half": _m(fm.Gamma_half), "Psi_half": _m(fm.Psi_half),
        "sigma": _m(fm.sigma),
        "gains": {name: {"F": _m(g.F), "meas_used": list(g.meas_used), "frozen": list(g.frozen),
                         "max_eig": float(np.max(np.abs(g.eig)))} for name, g in sets.items()},
    }


def _law_json(law: AxisLaw) -> dict:
    ax = law.axis
    return {
        "states": list(ax.states), "inputs": list(ax.inputs), "wind_states": list(ax.wind_states),
        "A": _m(ax.A), "B": _m(ax.B), "D": _m(ax.D), "Cw": _m(ax.Cw), "Aw": _m(ax.Aw),
        "Az": _m(law.Az), "Phi_z": _m(law.Phi_z), "Psi_z": _m(law.Psi_z),
        "He": _m(law.He), "Hw": _m(law.Hw), "Hz": _m(law.Hz), "Hzeta": _m(law.Hzeta),
        "Hw_optimal": _m(law.Hw if law.Hw_optimal is None else law.Hw_optimal),
        "Q": _m(law.Q), "R": _m(law.R),
        "closed_loop_max_eig": float(np.max(np.abs(law.closed_loop_eigenvalues))),
    }


def gains_dict(design: Design) -> dict:
    dp, cfg = design.dp, design.config
    d = dp.data
    lo = dp.lon_model.params
    lat_law, lon_law = design.laws["lateral"], design.laws["longitudinal"]
    A9 = dp.lon.A
    ial, iq, ith = dp.lon.index("alpha"), dp.lon.index("q"), dp.lon.index("theta_p")
    k_ss = d["engine_gain"] * d["engine_time_constant"] * 180.0 / math.pi   # N per rad of throttle
    thr_design = (dp.trim.thrust - d["thrust_idle"]) / k_ss
    eq = guidance.longitudinal_equilibrium(dp)
    gd = cfg["guidance"]
    out = {
        "format": FORMAT,
        "config_sha256": hashlib.sha256(design.config_text.encode()).hexdigest(),
        "design": {
            "U0": dp.U0, "gamma0": dp.gamma0, "alpha0": dp.alpha0, "theta0": dp.theta0,
            "rho": dp.rho, "T": float(cfg["design"]["sample_time"]), "g": G0,
            "thrust_unit": THRUST_UNIT,
            "computation_delay_samples": int(cfg["design"]["computation_delay_samples"]),
            # alpha-dot row scale al3/(al3 + CL_alphadot cbar/2U0) and q-dot per alpha-dot
            "kappa_alpha": lo["alpha3"] * lo["alpha4"],
            "q_per_alphadot": float(A9[iq, ith] / A9[ial, ith]) if A9[ial, ith] != 0.0 else 0.0,
            # the approach-speed schedule's design mass and the gross weights it accepts
            # (fmus/autopilot/approach_speed.py), from the aircraft data set
            "mass": d["mass"], "mass_min": d["mass_min"], "mass_max": d["mass_max"],
            "approach_speed_ratio_max": float(gd["approach_speed_ratio_max"]),
        },
        "aircraft": {
            "gear": [d["x_main_gear"], d["y_main_gear"], d["z_main_gear"]],
            "thrust_design": dp.trim.thrust, "stabilizer_design": dp.trim.stabilizer,
            "throttle_design": thr_design, "throttle_min": math.radians(d["throttle_min_deg"]),
            "throttle_max": math.radians(d["throttle_max_deg"]),
            "throttle_rate_max": math.radians(d["throttle_rate_max"]),
            "aileron_max": d["da_max"], "elevator_min": d["de_min"], "elevator_max": d["de_max"],
            "rudder_max": d["dr_max"], "rudder_rate_max": d["dr_rate_max"],
            "stabilizer_min": d["ds_min"], "stabilizer_max": d["ds_max"],
            "stabilizer_rate_max": d["ds_rate_max"],
        },
        "lateral": {"law": _law_json(lat_law),
                    "filter": _filter_json(design.filters["lateral"], design.gain_sets["lateral"]),
                    **{f"law_{ph}": _law_json(design.laws[f"lateral_{ph}"])
                       for ph in ("decrab", "track") if f"lateral_{ph}" in design.laws}},
        "longitudinal": {"law": _law_json(lon_law), "A9": _m(dp.lon.A), "B9": _m(dp.lon.B),
                         "D9": _m(dp.lon.D), "Cw9": _m(dp.lon.Cw),
                         "filter": _filter_json(design.filters["longitudinal"],
                                                design.gain_sets["longitudinal"]),
                         **({"law_track": _law_json(design.laws["longitudinal_track"])}
                            if "longitudinal_track" in design.laws else {})},
        "guidance": {
            "K_slip": _m(guidance.sideslip_map(dp)), "K_rates": _m(guidance.rate_map(dp)),
            "eq_M_inv": _m(eq["M_inv"]), "eq_S": _m(eq["S"]), "eq_a_u": _m(eq["a_u"]),
            "eq_DCw": _m(eq["DCw"]), "eq_rows": eq["rows"],
            "flare_aim_x": float(gd["flare_aim_x"]),
            **{k: float(gd[k]) for k in ("flare_integral_rate", "flare_integral_limit", "flare_gust_feedforward", "flare_gust_time_constant_s",
                                         "flare_retard_gear_height", "flare_retard_rate_dps",
                                         "flare_retard_speed_drop", "flare_integral_gear_height", "flare_integral_error_limit",
                                         "flare_final_sink_rate_max", "flare_final_target_x", "flare_final_steer",
                                         "flare_final_follow_down", "flare_final_steer_target_x", "flare_pitch_rate_air_path",
                                         "flare_final_integral_restart", "flare_speed_hold_gain_deg_per_mps",
                                         "flare_speed_hold_time_constant_s", "flare_speed_hold_max_deg",
                                         "flare_ground_effect_feedforward", "flare_gust_turbulence_factor",
                                         "flare_gust_turbulence_time_constant_s",
                                         "flare_ground_effect_time_constant_s", "flare_ground_effect_lag_gear_height", "flare_ground_effect_lag_runway_s",
                                         "glideslope_gust_feedforward", "glideslope_gust_time_constant_s",
                                         *LONG_PROTECTION_KEYS, *FLARE_RATE_AND_FLOOR_KEYS, *FLARE_THROTTLE_KEYS,
                                         *PITCH_FLOOR_KEYS, *PITCH_CEILING_KEYS, *HEAD_WIND_KEYS,
                                         *TURBULENCE_MARGIN_KEYS, *CAPTURE_BOUND_KEYS,
                                         *GS_TRACK_LAW_KEYS) if k in gd},
            "flare_touchdown_pitch_rise": float(gd["flare_touchdown_pitch_rise"]),
            "decrab_tau": float(gd["decrab_tau"]), "decrab_easy_on": float(gd["decrab_easy_on"]),
            "bank_limit": math.radians(float(gd["bank_limit_deg"])),
            "radar_blend_height": float(gd["radar_blend_height"]),
            "radar_switch_height": float(gd["radar_switch_height"]),
            "eq111_ratio": float(lat_law.He[0, 1] / lat_law.He[0, 5]),
            "gs_capture_ratio": float(lon_law.He[0, 0] / lon_law.He[0, 4]),
        },
    }
    if design.ground_effect is not None:
        out["ground_effect"] = design.ground_effect
    return out


def dumps(obj: dict) -> str:
    return json.dumps(obj, sort_keys=True, indent=1, allow_nan=False) + "\n"


def write_gains(design: Design, path: str | Path | None = None) -> Path:
    p = Path(path) if path else GAINS_PATH
    text = dumps(gains_dict(design))
    if not p.exists() or p.read_text() != text:
        p.write_text(text)
    return p
