"""The ground-effect model the autopilot's longitudinal filter predicts with (issue 11).

The design model has no ground effect, and the filter took the cushion's lift for an
updraft: its w-gust estimate reached -1 m/s over the runway, and the flare's gust
feed-forward (4 x) was what corrected the lift (docs/autopilot.md secs. 8.1, 8.7). This
module writes into the gains file the aircraft data set's own ground-effect model, the one
the aircraft FMU flies (fmus/aircraft/ground_effect.py: JSBSim's kCLge / kCDge tables of the
aerodynamic reference point's height over the span, and the image-vortex downwash at the
tail), as constants: the autopilot evaluates it on its estimated height, attitude, angle of
attack and airspeed (fmus/autopilot/ground_effect_model.py) and adds the increments to the
filter's forcing and to the accelerometer channels' prediction. The scale is the design
configuration's `longitudinal.filter.ground_effect_scale` (nominal 1; 0 or absent: no
block, the filter of the paper).
"""

from __future__ import annotations

import math

from ..runtime.aircraft_data import ground_effect_factors
from .models import DesignPoint


def ground_effect_constants(dp: DesignPoint, cfg: dict, tables: dict) -> dict | None:
    """The gains file's `ground_effect` block, or None when the configuration's scale is 0 or
    absent. tables: the data set's kCLge and kCDge (steepland.runtime.aircraft_data.load_tables)."""
    scale = float(cfg["longitudinal"]["filter"].get("ground_effect_scale", 0.0))
    if not 0.0 <= scale <= 2.0:
        raise ValueError(f"longitudinal.filter.ground_effect_scale = {scale!r}: outside [0, 2] "
                         f"(the aircraft FMU's ground_effect range)")
    if scale == 0.0:
        return None
    d = dp.data
    grid, kcl, kcd = ground_effect_factors(tables)     # (the aircraft FMU's grid and factors)
    b = float(d["b"])
    return {
        "scale": scale,
        "h_over_b": [float(x) for x in grid],
        "kcl_minus_1": [k - 1.0 for k in kcl],
        "kcd_minus_1": [k - 1.0 for k in kcd],
        "b": b, "S": float(d["S"]), "cbar": float(d["cbar"]), "rho": dp.rho,
        "mass": float(d["mass"]), "Iyy": float(d["Iyy"]),
        "CL_0": float(d["CL_0"]), "CL_alpha": float(d["CL_alpha"]), "CD_k": float(d["CD_k"]),
        "CL_mindrag": float(d["CL_mindrag"]), "Cm_ds": float(d["Cm_ds"]),
        "x_aero_ref": float(d["x_aero_ref"]), "z_aero_ref": float(d["z_aero_ref"]),
        # the horizontal tail's offset from the reference point, body axes (the aircraft FMU's)
        "dx_tail": -float(d["x_tail_arm"]), "dz_tail": -float(d["z_htail_above_aero_ref"]),
        # lifting-line downwash gradient 2 CL_alpha / (pi A) and the vortex span (pi/4) b
        "deps_dalpha": 2.0 * float(d["CL_alpha"]) / (math.pi * b * b / float(d["S"])),
        "vortex_span": math.pi / 4.0 * b,
    }
