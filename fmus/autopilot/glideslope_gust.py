"""The glideslope track's gust feed-forward (issue 11, item 5; docs/autopilot.md sec. 7.14).

The longitudinal law flies without the optimal feed-forward of the gust states
([longitudinal] gust_feedforward = 0: at the idle stop in a tail wind with high turbulence
it drove the elevator into a sustained pitch oscillation). A slow downdraft is then met by
the path feedback alone: in average turbulence a 0.4-0.9 m/s vertical gust held for 6-9 s
took the aircraft 1.5-1.7 m below the glideslope with the estimate following the truth.
This puts back `glideslope_gust_feedforward` times the optimal gust feed-forward,
-(Hw_optimal - Hw) W, on the glideslope track only, through a first-order low-pass of
`glideslope_gust_time_constant_s` so that the slow gusts pass and the fast ones do not;
outside the track it decays with the same time constant (no step at the flare).
Factor 0: nothing (the law as before)."""

from __future__ import annotations

import math

import numpy as np


class GlideslopeGust:
    def __init__(self, guidance: dict, T: float):
        self.k = float(guidance.get("glideslope_gust_feedforward", 0.0))
        tau = float(guidance.get("glideslope_gust_time_constant_s", 0.0))
        self.a = 1.0 - math.exp(-T / tau) if tau > 0.0 else 1.0
        self.u = None

    def reset(self) -> None:
        self.u = None

    def command(self, on_track: bool, dHw: np.ndarray, W) -> np.ndarray | None:
        """The extra command (the law's units) at this step, or None when there is none."""
        if self.k <= 0.0 or (self.u is None and not on_track):
            return None
        target = -self.k * (dHw @ np.asarray(W, dtype=float)) if on_track else 0.0
        prev = np.zeros(dHw.shape[0]) if self.u is None else self.u
        self.u = prev + self.a * (target - prev)
        return self.u
