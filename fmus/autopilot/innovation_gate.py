"""Outlier screening of the autopilot's measurements (numpy only; docs/autopilot.md,
"Outliers").

Two layers, both before anything reaches the filters' arithmetic:

1. Plausibility: a measurement input outside MEAS_LIMITS (a range no working sensor on
   an aircraft in this simulation can produce) is treated like a NaN: the filter
   coasts on its prediction for every channel computed from it. Such a value never
   reaches a math function.
2. Innovation gate: each channel i of a constant-gain Kalman filter is accepted only if
   its innovation nu_i is within GATE_SIGMA standard deviations of the filter's own
   steady-state innovation covariance S = C P C' + R (a one-degree-of-freedom
   chi-square test, nu_i^2 / S_ii <= GATE_SIGMA^2). A rejected channel gets nu_i = 0,
   exactly as a NaN does. For the first WARMUP_SAMPLES samples a channel is in use
   (after the filters start, after the channel was invalid or unused) the gate is
   WARMUP_WIDENING times wider: S describes the filter in steady state, not its start-up
   transient. After MAX_CONSECUTIVE_REJECTIONS rejections in a row the channel is
   re-accepted until its innovation is back inside the gate: a real step (a bias jump,
   or an estimate that has diverged) must not be locked out for ever.

   Turbulence heavier than the design's (MIL-F-8785C moderate or severe against the
   paper's average) makes the accelerometer, rate and airspeed innovations several
   times larger than S says. The gate therefore widens with the channel's own accepted
   innovations: its width is GATE_SIGMA * scale_i sqrt(S_ii), scale_i = max(1, m_i / E|z|),
   m_i the running mean (time constant 10 s, restarted when the channel comes into use)
   of the accepted |nu_i| / sqrt(S_ii), each clipped at SCALE_CLIP, E|z| = sqrt(2/pi)
   that of a normal innovation.
   A rejected sample does not move it; one accepted spike moves it by at most
   SCALE_WEIGHT * SCALE_CLIP; scale_i is at most SCALE_CLIP / E|z| = 10.

S comes from the gains file without a new entry: for the steady-state gain
F = P C' S^-1 of each gain set, C F = C P C' S^-1 = (S - R) S^-1 = I - R S^-1, so

    S = (I - C_u F_u)^-1 R_u          (u: the channels the gain set uses).
"""

from __future__ import annotations

import math

import numpy as np

#: innovation gate, in standard deviations of the filter's own innovation (per channel)
GATE_SIGMA = 20.0
#: samples a channel is used before its gate closes to GATE_SIGMA (0.1 s each), and
#: how much wider it is until then
WARMUP_SAMPLES = 100
WARMUP_WIDENING = 3.0
#: rejections in a row after which a channel is re-accepted (0.1 s each)
MAX_CONSECUTIVE_REJECTIONS = 10
#: weight of a new sample in the running mean of |nu_i| / sqrt(S_ii) (time constant
#: 1 / SCALE_WEIGHT samples = 10 s), and the clip of each sample in it
SCALE_WEIGHT = 0.01
SCALE_CLIP = 8.0
_MEAN_ABS_NORMAL = math.sqrt(2.0 / math.pi)     # E|z| of a standard normal z

_TWO_PI = 2.0 * math.pi
#: (lo, hi) of each measurement input: the sensor FMU's input ranges (its
#: modelDescription.xml, fmus/mls_sensors/README.md) widened by the largest error its
#: parameters can add (bias values and sigmas, relative noise up to 100 %, scale error
#: up to 50 %). A value outside cannot come from a working sensor.
MEAS_LIMITS = {
    "mls_range": (0.0, 3.0e5),                  # the 200 km position box's diagonal
    "mls_azimuth": (-2.0, 2.0),                 # asin of eq 70 is within +-pi/2
    "mls_elevation": (-2.0, 2.0),               # atan of eq 71 is within +-pi/2
    "phi_meas": (-_TWO_PI - 2.0, _TWO_PI + 2.0),
    "theta_meas": (-0.5 * math.pi - 2.0, 0.5 * math.pi + 2.0),
    "psi_meas": (-_TWO_PI - 2.0, _TWO_PI + 2.0),
    "p_meas": (-_TWO_PI - 1.0, _TWO_PI + 1.0),
    "q_meas": (-_TWO_PI - 1.0, _TWO_PI + 1.0),
    "r_meas": (-_TWO_PI - 1.0, _TWO_PI + 1.0),
    "fx_accel_meas": (-200.0, 200.0),
    "fy_accel_meas": (-200.0, 200.0),
    "fz_accel_meas": (-200.0, 200.0),
    "baro_altitude": (-5000.0, 20000.0),
    "baro_sink_rate": (-1000.0, 1000.0),
    "airspeed_meas": (-1000.0, 1000.0),
    "radar_altitude": (-5000.0, 20000.0),
}


def implausible(name: str, value: float) -> str | None:
    """Why a finite measurement cannot be true, or None if it is plausible."""
    lo, hi = MEAS_LIMITS[name]
    if lo <= value <= hi:
        return None
    return f"{value!r} (outside its physical range [{lo:.6g}, {hi:.6g}])"


def innovation_sd(C: np.ndarray, F: np.ndarray, sigma: np.ndarray, used: np.ndarray) -> np.ndarray:
    """Per-channel standard deviation sqrt(S_ii) of the steady-state innovation of one
    gain set (NaN for the channels it does not use)."""
    idx = np.flatnonzero(used)
    S = np.linalg.solve(np.eye(len(idx)) - C[idx] @ F[:, idx], np.diag(sigma[idx] ** 2))
    sd = np.full(len(sigma), math.nan)
    sd[idx] = np.sqrt(np.diag(S))
    return sd


class InnovationGate:
    """The gate of one filter. `screen` is called by the filter with its innovations
    and the mask of the channels it would use; it returns the mask of the accepted
    ones. `report(t, values)` turns what happened into warnings (the first rejection of
    each channel, and every re-acceptance after a run of rejections)."""

    def __init__(self, axis: str, meas, channel_inputs: dict, sd_by_set: dict[str, np.ndarray],
                 limit: float = GATE_SIGMA, enabled: bool = True, warmup: int = WARMUP_SAMPLES,
                 max_rejections: int = MAX_CONSECUTIVE_REJECTIONS):
        self.axis = axis
        self.meas = tuple(meas)
        self.inputs = tuple(tuple(channel_inputs[m]) for m in self.meas)
        self.sd = sd_by_set
        self.limit, self.warmup, self.max_rejections = float(limit), int(warmup), int(max_rejections)
        self.enabled = bool(enabled)     # off: statistics only, every sample accepted
        # The per-channel state is kept in Python lists and screened in a plain loop: a filter
        # has 6 to 10 channels, where a numpy operation (or a numpy scalar read) costs more
        # than the arithmetic. The float operations are those of the numpy form, so the
        # results are the same bits; the statistics read as arrays (properties below).
        self._sd = {name: [float(v) for v in sd] for name, sd in sd_by_set.items()}
        n = len(self.meas)
        self._in_use = [0] * n            # samples in use in a row
        self._streak = [0] * n            # rejections in a row
        self._reopened = [False] * n      # re-accepting until back inside the gate
        self._rejected = [0] * n          # rejections since the start
        self._z = [math.nan] * n          # |nu_i| / sqrt(S_ii) of the last sample
        self._mean_z = [_MEAN_ABS_NORMAL] * n  # running mean of the accepted min(z, SCALE_CLIP)
        self.width = [math.nan] * n       # the gate of the last sample, in sigma
        # statistics past the warm-up: samples tested, largest z and z / scale
        self._tested = [0] * n
        self._z_max = [0.0] * n
        self._z_scaled_max = [0.0] * n
        #: the last screen's (kind, channel, z) of each rejection and re-acceptance, which
        #: `report` turns into warnings (and empties)
        self.events: list[tuple[str, int, float]] = []
        self._logged: set[int] = set()
        #: (mask, its channels) if the next `screen` with that very mask object may take the
        #: steady case (set by the full loop), else None
        self._steady: tuple | None = None
        #: steady screens since the last full loop: each adds 1 to in_use and tested of the
        #: steady channels, added to the lists only when the full loop runs (_settle)
        self._pending = 0

    # the statistics as numpy arrays, for tools and tests (copies: the gate's own are lists)
    in_use = property(lambda self: np.array(self._with_pending(self._in_use), dtype=int))
    streak = property(lambda self: np.array(self._streak, dtype=int))
    reopened = property(lambda self: np.array(self._reopened, dtype=bool))
    rejected = property(lambda self: np.array(self._rejected, dtype=int))
    z = property(lambda self: np.array(self._z))
    mean_z = property(lambda self: np.array(self._mean_z))
    tested = property(lambda self: np.array(self._with_pending(self._tested), dtype=int))
    z_max = property(lambda self: np.array(self._z_max))
    z_scaled_max = property(lambda self: np.array(self._z_scaled_max))

    def _with_pending(self, counts: list) -> list:
        """in_use or tested with the pending counts of the steady screens (see _settle)."""
        out = list(counts)
        if self._pending:
            for i in self._steady[1]:
                out[i] += self._pending
        return out

    def _settle(self, done=()) -> None:
        """Adds the steady screens' pending counts to in_use and tested, and 1 for the
        channels `done` of a steady screen handed over to the full loop."""
        in_use, tested, k = self._in_use, self._tested, self._pending
        for i in self._steady[1]:
            in_use[i] += k
            tested[i] += k
        for i in done:
            in_use[i] += 1
            tested[i] += 1
        self._pending = 0

    def screen(self, nu, mask, gain_set: str) -> list:
        """The accepted channels (a list of bools) among those of `mask` (a sequence of
        bools), given the innovations nu (a sequence of floats, one per channel)."""
        sd = self._sd[gain_set]
        n = len(mask)
        z_all = [math.nan] * n
        width_all = [math.nan] * n
        self._z = z_all
        self.width = width_all
        steady = self._steady
        if steady is None or mask is not steady[0]:
            if self._pending:
                self._settle()
            return self._screen_from(0, nu, mask, sd, z_all, width_all)
        # The steady case (the same mask object as the last screen, every channel of it past
        # its warm-up, none in a rejection run or re-opened; those outside it were reset by
        # that screen): only what changes when a channel is accepted. The first channel
        # outside its gate hands over to the full loop, nothing of it changed yet.
        z_max, z_scaled_max, mean_z = self._z_max, self._z_scaled_max, self._mean_z
        limit, mean_normal, weight, clip = self.limit, _MEAN_ABS_NORMAL, SCALE_WEIGHT, SCALE_CLIP
        channels = steady[1]
        for i in channels:
            z_all[i] = zi = abs(nu[i]) / sd[i]
            mz = mean_z[i]
            m = mz / mean_normal
            if m > 1.0:
                width, zs = limit * m, zi / m
            else:       # (scale 1: limit * 1.0 and zi / 1.0 are limit and zi, bit for bit)
                width, zs = limit, zi
            width_all[i] = width
            if zi > width:
                self._settle(channels[:channels.index(i)])
                return self._screen_from(i, nu, mask, sd, z_all, width_all)
            if zi > z_max[i]:
                z_max[i] = zi
            if zs > z_scaled_max[i]:
                z_scaled_max[i] = zs
            mean_z[i] = mz + weight * ((zi if zi < clip else clip) - mz)
        self._pending += 1
        return mask

    def _screen_from(self, start: int, nu, mask, sd: list, z_all: list, width_all: list) -> list:
        """`screen`'s full loop from channel `start` on (the channels before it are done):
        the mask's copy, cleared where a channel is rejected. Records whether the next
        screen with this very mask may take the steady case."""
        keep = list(mask)
        in_use, streak, reopened, mean_z = self._in_use, self._streak, self._reopened, self._mean_z
        tested, z_max, z_scaled_max = self._tested, self._z_max, self._z_scaled_max
        limit, warmup, enabled, max_rejections = self.limit, self.warmup, self.enabled, self.max_rejections
        mean_normal, widening, weight, clip = _MEAN_ABS_NORMAL, WARMUP_WIDENING, SCALE_WEIGHT, SCALE_CLIP
        steady = True
        for i in range(start, len(keep)):
            if not keep[i]:
                in_use[i] = 0
                mean_z[i] = mean_normal
                streak[i] = 0
                reopened[i] = False
                continue
            z_all[i] = zi = abs(nu[i]) / sd[i]
            in_use[i] = used = in_use[i] + 1
            mz = mean_z[i]
            m = mz / mean_normal
            scale = m if m > 1.0 else 1.0
            if used <= warmup:
                scale *= widening                 # (past the warm-up the factor was 1.0: x * 1.0 = x)
                width_all[i] = width = limit * scale
                if used < warmup:
                    steady = False
            else:
                width_all[i] = width = limit * scale
                tested[i] += 1
                if zi > z_max[i]:
                    z_max[i] = zi
                zs = zi / scale
                if zs > z_scaled_max[i]:
                    z_scaled_max[i] = zs
            if not enabled or zi <= width:
                if streak[i]:
                    streak[i] = 0
                if reopened[i]:
                    reopened[i] = False
            elif reopened[i]:
                steady = False
            elif streak[i] >= max_rejections:
                streak[i] = 0
                reopened[i] = True
                steady = False
                self.events.append(("reaccepted", i, zi))
            else:
                streak[i] += 1
                self._rejected[i] += 1
                keep[i] = False
                steady = False
                self.events.append(("rejected", i, zi))
                continue
            mean_z[i] = mz + weight * ((zi if zi < clip else clip) - mz)
        # (a hand-over from the steady case continues it: its first channels were steady)
        self._steady = (mask, tuple(i for i, k in enumerate(keep) if k)) if steady else None
        return keep

    def report(self, t: float, values: dict) -> list[str]:
        """Warnings for the events of the last `screen`: the first rejection of each
        channel (later ones are only counted, in `rejected`) and each re-acceptance."""
        out = []
        for kind, i, z in self.events:
            ins = ", ".join(f"{n} = {values[n]!r}" for n in self.inputs[i])
            ch = f"{self.axis} filter channel {self.meas[i]}"
            if kind == "rejected" and i not in self._logged:
                self._logged.add(i)
                out.append(f"t = {t:.2f} s: measurement {ins} rejected by the innovation gate: {ch} "
                           f"innovation {z:.3g} sigma (gate {self.width[i]:.3g}); the filter coasts on its "
                           f"prediction for it (further rejections of this channel are counted, "
                           f"not logged)")
            elif kind == "reaccepted":
                out.append(f"t = {t:.2f} s: measurement {ins} re-accepted after {self.max_rejections} "
                           f"rejections in a row ({ch} innovation {z:.3g} sigma): taken as a real "
                           f"change, used until its innovation is back inside the gate")
        self.events = []
        return out
