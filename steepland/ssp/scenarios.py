"""The paper's scenarios (Figures 5-20) and the 20 wind conditions of Table 2, as
parameter sets of the SSP system (names component.variable, SI units).

Geometry (paper Section V): level flight at the approach speed on a straight ground
track that intercepts the runway centerline at the intercept angle; the autopilot
engages localizer capture by eq 111 and, with the initial height chosen for it,
captures the glideslope at the same time. The start point comes from
steepland.cosim.closed_loop.initial_state: on the track, `warmup` seconds of flight (the
filter runs open loop meanwhile, as the paper recommends) before the point where eq 111
engages with the designed gains, that point lying CAPTURE_X before the GPIP, at the
height where the glideslope capture criterion is met there too; the heading is the one
that flies the track in the scenario's steady wind.

Winds: every steady wind has the paper's magnitude, 5.14 m/s (10 kt). Table 2's
signs are read as: head wind +, tail wind -; cross-wind + from the right of the
runway (the air moves to -y), - from the left. A quartering wind keeps the 5.14 m/s
magnitude at 45 degrees. Turbulence levels: the paper's "average" (sigma 0.61 m/s
along x and y, 0.30 m/s vertical) and "high" (doubled), wind FMU levels 1 and 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

V_APPROACH = 61.73          # m/s (120 kt), paper
WIND = 5.14                 # m/s (10 kt), paper Table 2
CAPTURE_X = -5000.0         # m, along-track position of the capture point (before the GPIP)
LEAD_S = 20.0               # s of straight flight before the capture point

TURBULENCE = {"none": 0, "average": 1, "high": 2}
# direction the wind comes FROM, from the runway heading toward the right (wind FMU)
WIND_FROM = {"head": 0.0, "tail": math.pi, "cross+": math.pi / 2, "cross-": -math.pi / 2,
             "quartering": -math.pi / 4}  # Table 2 rows 16-18: head (+) and cross-wind (-)


@dataclass(frozen=True)
class Scenario:
    name: str
    description: str
    intercept_deg: float = 30.0
    airspeed: float = V_APPROACH
    wind: str | None = None         # key of WIND_FROM, or None for calm
    turbulence: str = "none"
    shear: bool = False
    warmup: float = LEAD_S          # s of filter-only flight before localizer capture
    extra: dict = field(default_factory=dict)
    figure: str = ""

    def parameters(self, gains: dict | None = None) -> dict[str, object]:
        """The parameter set; gains: the autopilot's whose eq 111, glideslope capture and
        glideslope angle place the start (None: the B-737's, fmus/autopilot/autopilot_gains.json).
        A design for another glideslope than the autopilot FMU's 6 deg start value sets it
        (autopilot.glideslope_angle)."""
        from ..cosim.closed_loop import Scenario as LoopScenario
        from ..cosim.closed_loop import initial_state
        from ..glideslope import autopilot_parameters

        wind_speed = WIND if self.wind else 0.0
        wind_from = WIND_FROM[self.wind] if self.wind else 0.0
        init = initial_state(LoopScenario(airspeed=self.airspeed, intercept_deg=self.intercept_deg,
                                          x_capture=CAPTURE_X, warmup=self.warmup, wind_speed=wind_speed,
                                          wind_from=wind_from), gains)
        p = {
            "aircraft.x0_rwy": init["x0"],
            "aircraft.y0_rwy": init["y0"],
            "aircraft.height0": init["height0"],
            "aircraft.psi0": init["psi0"],
            "aircraft.airspeed0": self.airspeed,
            "aircraft.gamma0": 0.0,
            "wind.turbulence_level": TURBULENCE[self.turbulence],
            "wind.wind_speed": wind_speed,
            "wind.wind_from": wind_from,
            "wind.shear_profile": 1 if self.shear else 0,
        }
        p.update({f"autopilot.{k}": v for k, v in autopilot_parameters(gains).items()})
        p.update(self.extra)
        return p


def for_aircraft(scenario: Scenario, gains: dict) -> Scenario:
    """The scenario for the aircraft of `gains`: at its design airspeed plus the scenario's
    offset from the paper's (Figure 19 flies 2.57 m/s, 5 kt, faster)."""
    offset = scenario.airspeed - V_APPROACH
    airspeed = gains["design"]["U0"] + offset
    if offset == 0.0:
        return replace(scenario, airspeed=airspeed)
    return replace(scenario, airspeed=airspeed, description=f"{airspeed:.2f} m/s approach, the design airspeed "
                   f"{offset:+.2f} m/s (the paper's Figure 19: 64.3 m/s for its 61.73 m/s)")


def _table2() -> list[Scenario]:
    rows = [("calm", None, "none", False), ("calm", None, "average", False), ("calm", None, "high", False)]
    for wind in ("head", "tail", "cross-", "cross+", "quartering"):
        for turb in ("none", "average", "high"):
            rows.append((wind, wind, turb, False))
    rows += [("head", "head", "none", True), ("tail", "tail", "none", True)]
    out = []
    for i, (label, wind, turb, shear) in enumerate(rows, 1):
        turbulence = "no turbulence" if turb == "none" else f"{turb} turbulence"
        out.append(Scenario(f"table2_{i:02d}", f"Table 2 row {i}: {label} wind, {turbulence}"
                            + (", shear" if shear else ""), wind=wind, turbulence=turb, shear=shear))
    return out


#: The paper's Table 2 rows, in its order (its sink rate and touchdown deviation per row).
TABLE2_PAPER = [
    (0.75, 21.7), (0.91, 25.3), (1.08, 31.4), (0.29, -4.5), (0.37, -32.6), (0.40, -64.6),
    (0.87, -21.0), (0.43, -9.1), (0.56, 67.7), (0.84, -8.5), (0.60, 2.19), (0.65, 38.5),
    (0.39, -18.2), (0.75, 47.0), (1.27, 54.9), (0.83, -28.3), (0.73, -26.2), (0.80, -38.7),
    (0.31, -31.7), (0.46, -12.4)]
TABLE2_PAPER_SUMMARY = {"sink_rate_mean": 0.665, "sink_rate_std": 0.26,
                        "touchdown_mean": 415.7, "touchdown_std": 34.51}

FIGURES = [
    Scenario("default", "30 deg intercept, 10 kt crosswind from the right, average turbulence "
             "(the README's landing)", wind="cross+", turbulence="average"),
    Scenario("fig05_intercept10", "10 deg localizer intercept, calm", intercept_deg=10.0, figure="5"),
    Scenario("fig07_intercept30", "30 deg localizer intercept, calm", figure="7"),
    Scenario("fig07_intercept40", "40 deg localizer intercept, calm", intercept_deg=40.0, figure="(text)"),
    Scenario("fig09_headwind", "head wind, average turbulence", wind="head", turbulence="average", figure="9"),
    Scenario("fig11_tailwind", "tail wind, average turbulence", wind="tail", turbulence="average", figure="11"),
    Scenario("fig13_crosswind", "cross-wind, average turbulence", wind="cross+", turbulence="average",
             figure="13"),
    Scenario("fig15_quartering", "quartering headwind, average turbulence", wind="quartering",
             turbulence="average", figure="15"),
    Scenario("fig16_quartering_high", "quartering headwind, high turbulence", wind="quartering",
             turbulence="high", figure="16"),
    Scenario("fig17_headwind_shear", "head wind with shear", wind="head", shear=True, figure="17"),
    Scenario("fig19_airspeed_64", "64.3 m/s (125 kt) approach", airspeed=64.30, figure="19"),
    Scenario("fig20_wind_estimate_error", "crosswind, filter engaged with a 5.14 m/s crosswind-estimate "
             "error (no open-loop filter run before capture)", wind="cross+", turbulence="average",
             warmup=0.0, figure="20"),
]
TABLE2 = _table2()
ALL = {s.name: s for s in FIGURES + TABLE2}
