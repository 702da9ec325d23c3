"""The MLS elevation bias, estimated against the barometric altimeter (docs/autopilot.md 7.8).

An elevation bias e tilts the indicated glideslope about the elevation antenna: the height
from range and elevation is off by g e, g = d / cos^2(El) the height's sensitivity to the
angle at the horizontal distance d from the antenna. The barometric altimeter measures the
height with a constant bias. So the difference of the two heights,

    r = h_mls - h_baro = c + g e + noise,

is a straight line in g whose intercept c (the baro bias, and the DME bias times sin El)
is constant, while g shrinks by about 1 km every 16 s of the approach: the slope e is
observable, where the constant-gain filter (whose measurement rows cannot depend on the
range) sees only a slowly drifting baro bias. This is a two-parameter Bayesian least
squares in information form (a 2 x 2 solve per sample), its prior Table 1's sigmas. The
autopilot subtracts the estimate from the measured elevation before eqs 76-79.

It rests on the baro having no error that grows with height (the sensor model's baro is
height + bias + white noise, Table 1): a non-standard-temperature scale error, not
modelled here, would alias into e. The estimate is therefore limited to E_LIMIT.
"""

from __future__ import annotations

import math

DEG = math.pi / 180.0
# Table 1 of the paper (fmus/mls_sensors/table1.py reads it; docs/sensors.md): sigmas
EL_BIAS_SIGMA = 0.0125 * DEG        # rad, MLS elevation bias
EL_NOISE_SIGMA = 0.01 * DEG         # rad, MLS elevation noise
BARO_BIAS_SIGMA = 0.305             # m
BARO_NOISE_SIGMA = 0.305            # m
DME_SIGMA = 2.29                    # m, DME noise and bias
#: the most the estimate may take out: three of Table 1's sigmas
E_LIMIT = 3.0 * EL_BIAS_SIGMA
#: samples whose residual is farther than this many sigmas from the fit are left out
GATE = 5.0
# the prior and the constant part of a sample's variance, worked out once (the same IEEE
# operations as written out per sample)
_PRIOR_C = 1.0 / (BARO_BIAS_SIGMA ** 2 + (DME_SIGMA * math.sin(6.0 * DEG)) ** 2)
_PRIOR_E = 1.0 / EL_BIAS_SIGMA ** 2
_BARO_NOISE_VAR = BARO_NOISE_SIGMA ** 2


class ElevationBias:
    """Recursive estimate of (c, e) from r = c + g e; `e` is the elevation bias, rad."""

    def __init__(self):
        self.reset()

    def reset(self) -> None:
        # information matrix [[a, b], [b, d]] and vector (u, w): the prior, c ~ N(0, baro
        # bias^2 + (DME bias sin 6 deg)^2), e ~ N(0, EL_BIAS_SIGMA^2)
        self.a = _PRIOR_C
        self.b = 0.0
        self.d = _PRIOR_E
        self.u = self.w = 0.0
        self.c = 0.0
        self.e = 0.0
        self.n = 0

    def update(self, h_mls: float, h_baro: float, d: float, el: float) -> float:
        """One sample: h_mls the height from the measured (uncorrected) elevation, h_baro
        the baro altitude, d the horizontal distance to the elevation antenna, el the
        measured elevation; returns the elevation bias estimate, rad."""
        ce = math.cos(el)
        return self.update_at(h_mls - h_baro, d / (ce * ce), math.sin(el))

    def update_at(self, r: float, g: float, s: float) -> float:
        """`update` on the sample's residual r = h_mls - h_baro, its sensitivity g = d / cos^2(El)
        and sin(El) (the autopilot has g already)."""
        var = _BARO_NOISE_VAR + (g * EL_NOISE_SIGMA) ** 2 + (DME_SIGMA * s) ** 2
        a, b, d = self.a, self.b, self.d
        if self.n:
            # the residual against the sample's and the fit's prediction variance at g (the
            # inverse information)
            det = a * d - b * b
            if abs(r - self.c - g * self.e) > GATE * math.sqrt(var + (d - 2.0 * g * b + g * g * a) / det):
                return self.e               # an outlier of either sensor: not learnt from
        k = 1.0 / var
        self.a = a = a + k
        self.b = b = b + k * g
        self.d = d = d + k * g * g
        self.u = u = self.u + k * r
        self.w = w = self.w + k * g * r
        det = a * d - b * b
        self.c = (d * u - b * w) / det
        self.e = e = min(max((a * w - b * u) / det, -E_LIMIT), E_LIMIT)
        self.n += 1
        return e
