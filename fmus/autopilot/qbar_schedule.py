"""The surface commands scaled with the estimated dynamic pressure (gain scheduling on q-bar).

The law's gains were designed at U0; a surface's moment goes as the dynamic pressure, so
the loop gain of every surface channel goes as (V / U0)^2. approach_speed.py already scales
the commands by (U0 / V_app)^2 for the scheduled approach speed. In MIL-F-8785C moderate and
severe turbulence the airspeed itself swings by 10-20 m/s, and an overspeed feeds itself:
at 80 m/s the pitch and roll loops have 1.7 times their designed gain, past their margin with
a slow servo or a strong elevator, and the elevator and aileron go from stop to stop while
the aircraft dives further (docs/autopilot.md, 7.3). With `qbar_schedule_time` > 0 the
factor follows the autopilot's own airspeed estimate instead, low-passed over that time
(the gain must not follow each gust) and held within [V_MIN_RATIO, V_MAX_RATIO] U0:

    k = (U0 / V_lp)^2

qbar_schedule_time 0 keeps the static (U0 / V_app)^2 (the default: the paper's flights and
the mass schedule's as they were).
"""

from __future__ import annotations

import math

#: the airspeed range the schedule follows, relative to U0: from 0.85 (the floor the mass
#: schedule had before its range came from the gains file; below the slowest speed either
#: data set's mass range gives, 0.96 U0) up to the fastest airspeed seen in a recovered overspeed of the
#: robustness campaign's replays (docs/autopilot.md, 7.3)
V_MIN_RATIO, V_MAX_RATIO = 0.85, 1.4


class DynamicPressureSchedule:
    def __init__(self, U0: float, v_app: float, time_constant: float, T: float):
        if not time_constant >= 0.0:
            raise ValueError(f"qbar_schedule_time = {time_constant!r} s: expected >= 0 (0: off)")
        self.U0 = U0
        self.k_static = (U0 / v_app) ** 2
        self.on = time_constant > 0.0
        self.a = min(T / time_constant, 1.0) if self.on else 1.0
        self.lo, self.hi = V_MIN_RATIO * U0, V_MAX_RATIO * U0
        self.reset()

    def reset(self) -> None:
        self.v_lp = math.nan
        self.k = self.k_static

    def update(self, airspeed_est: float) -> float:
        """The factor for this sample's commands, from the filter's airspeed estimate (m/s)."""
        if not self.on or not math.isfinite(airspeed_est):
            return self.k
        v = min(max(airspeed_est, self.lo), self.hi)
        self.v_lp = v if math.isnan(self.v_lp) else self.v_lp + self.a * (v - self.v_lp)
        self.k = (self.U0 / self.v_lp) ** 2
        return self.k
