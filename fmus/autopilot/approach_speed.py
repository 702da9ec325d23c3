"""The approach speed scheduled with the gross weight, as an FMS computes it.

The reference speed is a fixed multiple of the stall speed in the landing configuration
(14 CFR 25.125(b)(2): V_REF >= 1.23 V_SR), and the stall speed at a fixed maximum lift
coefficient goes as the square root of the weight (lift = weight: m g = 1/2 rho V^2 S
CL_max). So at a fixed flap setting V_REF(m) = V_REF(m0) sqrt(m / m0); an FMS computes
it from the gross weight it is given, and a manufacturer's V_REF tables follow the same
rule (docs/autopilot.md, "Approach speed"). Flying that speed keeps the lift coefficient,
hence the angle of attack and the pitch attitude on the glideslope, at the design
point's for every mass: the law's gains were designed at m0 and U0.

The wind additive of airline practice (half the steady head wind plus the gust, 5-20 kt)
is not added: the paper flies one airspeed in every wind, and the campaign's winds are
steady and known to the filter only through its estimate.
"""

from __future__ import annotations

import math

#: kg: the mass the design point (U0 = 61.73 m/s) belongs to, the aircraft data set's
#: (steepland/data/b737_landing.toml [mass], from JSBSim's 737: 83,000 lb empty + 7,000 lb fuel)
DESIGN_MASS = 40823.31
#: the slowest and fastest scheduled speed relative to the design point's (the schedule
#: is not extrapolated further than the aircraft data set's mass range supports)
RATIO_MIN, RATIO_MAX = 0.85, 1.08


def approach_speed(gross_weight: float, design_speed: float, design_mass: float = DESIGN_MASS) -> float:
    """m/s: the approach speed for gross_weight (kg), design_speed at design_mass."""
    if not (math.isfinite(gross_weight) and gross_weight > 0.0):
        raise ValueError(f"gross_weight = {gross_weight!r} kg: not a positive finite mass")
    ratio = math.sqrt(gross_weight / design_mass)
    return design_speed * min(max(ratio, RATIO_MIN), RATIO_MAX)
