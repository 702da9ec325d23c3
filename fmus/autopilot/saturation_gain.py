"""Saturation-aware loop gain: a limit-cycle guard for one control surface.

The LQR gains hold their margins for the linear plant they were designed on. Over a
dispersed plant (elevator power +-20 %, a forward CG, a heavy aircraft flying its faster
approach speed, servo lags up to 2x) or in MIL-F-8785C moderate-to-severe turbulence, the
pitch loop's margin is used up: the command swings from stop to stop with a 3-4 s period
and the amplitude grows (docs/autopilot.md, "Robustness"). A surface that sits at its
travel limit is a loop whose effective gain has collapsed, with the phase lag still there.

The guard watches the law's command before the travel limit: while it is beyond the limit
the loop gain decays toward K_MIN (time constant ATTACK_S), otherwise it recovers toward 1
(a linear ramp: from K_MIN back to 1 in RELEASE_S). So a flight that never saturates the surface flies the designed law exactly
(gain 1.0, bit-identical), and a limit cycle is damped within a few of its periods: a
lower gain on the same state feedback moves the loop away from its crossover.
"""

from __future__ import annotations

import math

#: the lowest loop gain (-6 dB: the pitch loop stays stable over the robustness campaign's
#: dispersions at half gain, docs/autopilot.md), the attack time constant and the release
#: ramp's duration from K_MIN to 1, s
K_MIN = 0.5
ATTACK_S = 1.0
RELEASE_S = 20.0


class SaturationGain:
    def __init__(self, low: float, high: float, T: float):
        self.low, self.high = low, high
        self.a = 1.0 - math.exp(-T / ATTACK_S)
        self.r = T / RELEASE_S * (1.0 - K_MIN)
        self.reset()

    def reset(self) -> None:
        self.k = 1.0

    def apply(self, u: float) -> float:
        """The command scaled by the current gain; the gain then follows whether that
        command lies beyond the surface's travel."""
        v = u * self.k
        if v <= self.low or v >= self.high:
            self.k += self.a * (K_MIN - self.k)
        elif self.k < 1.0:
            self.k = min(self.k + self.r, 1.0)
        return v
