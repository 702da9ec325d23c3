"""The turbulence the aircraft measures on the glideslope, and the landing's margin for it
(issue 11, item 2; docs/autopilot.md sec. 8.12).

The measure is the rms of the longitudinal filter's vertical gust estimate (its w1 state,
m/s along body z) over the glideslope track: no truth from the wind model. In process over
Table 2's rows (seeds 1-2) it reads about 0.10 m/s without turbulence (the estimate's own
noise), 0.20 m/s in the paper's average and 0.37 m/s in its high turbulence (sec. 8.12).
It is mapped to a level between 0 and 1, linear between `flare_turbulence_rms_low` and
`flare_turbulence_rms_high` (m/s); the landing's margins scale with that level, each at
full level:

* `flare_turbulence_sink_cut` (m/s): the touchdown sink rate the flare path ends on and
  the final segment starts from is lowered by this much;
* `flare_turbulence_height_rise` (m): the flare engages this much higher, on a longer
  path to the same aim point;
* `flare_turbulence_aim_shift` (m): the aim point moves this far along the runway;
* `flare_turbulence_integral_factor`: the flare integral's rate (`flare_integral_rate`) is
  multiplied by this factor (1: unchanged). In high turbulence the integral, there for a
  steady lift bias, also integrates the height errors of the gusts: a head gust that lifted
  the aircraft 0.8 m above the path for 3 s left the command 0.45 m below the path when the
  next gust's airspeed loss dropped the aircraft onto it, and the law levelled it off on the
  runway 60-80 m short of the aim point (Table 2 row 15, docs/autopilot.md sec. 8.17).
* `flare_turbulence_gust_share`: the flare gust feed-forward's turbulence share
  (`flare_gust_turbulence_factor`, the filter's own wind estimate's part) is multiplied by
  this factor (1: unchanged). That share is there for the lift the ground-effect model
  misses, which builds up over seconds; in turbulence the estimate is mostly gust, and on an
  airframe whose path answers the elevator about a second later (the MD-11) the gust's
  feed-forward arrives after the gust (docs/md11-data.md, session 26, md11pc).

Airline practice adds to the approach speed half the steady head wind and the gust
increment for the same reason: a margin against a gust the aircraft meets in the last
seconds, where the flight path follows the elevator over 1-2 s (sec. 8.11). All five are
off (0, the factors 1) unless the design file sets them, and the level is 0 unless rms_high > rms_low.
"""

from __future__ import annotations

import math


class TurbulenceLevel:
    def __init__(self, guidance: dict):
        self.rms_low = float(guidance.get("flare_turbulence_rms_low", 0.0))
        self.rms_high = float(guidance.get("flare_turbulence_rms_high", 0.0))
        self.sink_cut = float(guidance.get("flare_turbulence_sink_cut", 0.0))
        self.height_rise = float(guidance.get("flare_turbulence_height_rise", 0.0))
        self.aim_shift = float(guidance.get("flare_turbulence_aim_shift", 0.0))
        self.integral_factor = float(guidance.get("flare_turbulence_integral_factor", 1.0))
        self.gust_share = float(guidance.get("flare_turbulence_gust_share", 1.0))
        # the flare integral's gust hold acts at a level above 0 (FlareControl.scale_integral)
        self.gust_hold = float(guidance.get("flare_integral_gust_hold", 0.0)) > 0.0
        for key, value in (("flare_turbulence_rms_low", self.rms_low), ("flare_turbulence_rms_high", self.rms_high),
                           ("flare_turbulence_sink_cut", self.sink_cut),
                           ("flare_turbulence_height_rise", self.height_rise),
                           ("flare_turbulence_integral_factor", self.integral_factor),
                           ("flare_turbulence_gust_share", self.gust_share)):
            if not (math.isfinite(value) and value >= 0.0):
                raise ValueError(f"gains file [guidance] {key} = {value!r}: must be finite and >= 0")
        if not math.isfinite(self.aim_shift):
            raise ValueError(f"gains file [guidance] flare_turbulence_aim_shift = {self.aim_shift!r}: must be finite")
        self.reset()

    @property
    def active(self) -> bool:
        """Whether any margin can be non-zero (the law is the plain one otherwise)."""
        return self.rms_high > self.rms_low and (self.sink_cut > 0.0 or self.height_rise > 0.0
                                                 or self.aim_shift != 0.0 or self.integral_factor != 1.0
                                                 or self.gust_share != 1.0 or self.gust_hold)

    def reset(self) -> None:
        self.sum_sq = 0.0   # (m/s)^2: the vertical gust estimate squared, summed over the samples
        self.samples = 0

    def update(self, w_gust: float) -> None:
        """One sample of the filter's vertical gust estimate (m/s), on the glideslope track."""
        self.sum_sq += w_gust * w_gust
        self.samples += 1

    @property
    def rms(self) -> float:
        """m/s: the rms of the samples so far (0 before the first)."""
        return math.sqrt(self.sum_sq / self.samples) if self.samples else 0.0

    @property
    def level(self) -> float:
        """0 at or below rms_low, 1 at or above rms_high, linear between; 0 when not active."""
        if not self.active:
            return 0.0
        return min(max((self.rms - self.rms_low) / (self.rms_high - self.rms_low), 0.0), 1.0)

    def integral_scale(self) -> float:
        """The factor on the flare integral's rate at the present level: 1 at level 0,
        flare_turbulence_integral_factor at level 1, linear between."""
        return 1.0 + (self.integral_factor - 1.0) * self.level

    def gust_share_scale(self) -> float:
        """The factor on the flare gust feed-forward's turbulence share at the present level:
        1 at level 0, flare_turbulence_gust_share at level 1, linear between."""
        return 1.0 + (self.gust_share - 1.0) * self.level

    def flare_height(self, nominal: float) -> float:
        """m: the height at which the flare engages at the present level."""
        return nominal + self.height_rise * self.level

    def landing(self, flare_height: float, sink_rate: float, aim_x: float,
                level: float | None = None) -> tuple[float, float, float]:
        """(flare height m, touchdown sink rate m/s, aim point m) at the present level (or at
        `level`), from the nominal ones; the sink rate kept at or above 0.1 m/s."""
        k = self.level if level is None else level
        return (flare_height + self.height_rise * k, max(sink_rate - self.sink_cut * k, 0.1),
                aim_x + self.aim_shift * k)
