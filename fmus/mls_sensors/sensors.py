"""MLS and on-board sensor error models (paper Section III.A, Table 1, Section V).

numpy-only, usable in-process without FMI. ``SensorModel.update(u)`` is one
communication step: ``u`` is the true state (interface.INPUT_NAMES order), the result the
measurements (interface.OUTPUT_NAMES order). The FMU class in fmu.py is a thin wrapper.

Per sample (docs/sensors.md has the derivations):

* MLS: R, Az, El from eqs 69-71 (steepland.runtime.mls) at the CG; Az and El get the jitter
  error -tau * d(angle)/dt (tau ~ U[0, T], a random data age), then bias and noise;
  R gets bias and noise. Outside coverage the flag is False and the output holds
  the last valid measurement (0 before the first one).
* attitude gyros: angle + bias + noise; rate gyros: rate + noise;
* accelerometers (eqs 72-73): F_i = (1 + s_i) (L_AB f)_i + b_i + n_i;
* barometric altitude: height_cg + bias + noise; baro sink rate and airspeed (eq 75):
  (1 + e) * true (+ a sink-rate bias, sigma 0 by default);
* radar altimeter: height_main_gear + bias + noise, valid at or below
  radar_altitude_max, held outside.
"""

from __future__ import annotations

from steepland.runtime.errors import ModelInputError
from steepland.runtime.mls import MlsGeometry, mls_coverage, mls_signal_rates, mls_signals
from steepland_mls_sensors.error_model import (
    BIAS_CHANNELS,
    JITTER_CHANNELS,
    NOISE_CHANNELS,
    BlockDraws,
    draw_biases,
    error_streams,
    misalignment_matrix,
    scale_factors,
)
from steepland_mls_sensors.interface import PARAMETER_DEFAULTS
from steepland_mls_sensors.outliers import GROUPS as OUTLIER_GROUPS
from steepland_mls_sensors.outliers import OutlierInjector

# which sigma and which explicit value make each bias (BIAS_CHANNELS order)
_BIAS_PARAMS = (
    ("phi_bias_value", "attitude_bias_sigma"), ("theta_bias_value", "attitude_bias_sigma"),
    ("psi_bias_value", "attitude_bias_sigma"),
    ("fx_bias_value", "accel_bias_sigma"), ("fy_bias_value", "accel_bias_sigma"),
    ("fz_bias_value", "accel_bias_sigma"),
    ("mls_az_bias_value", "mls_az_bias_sigma"), ("mls_el_bias_value", "mls_el_bias_sigma"),
    ("dme_bias_value", "dme_bias_sigma"),
    ("radar_bias_value", "radar_bias_sigma"), ("baro_bias_value", "baro_bias_sigma"),
    ("baro_sink_rate_bias_value", "baro_sink_rate_bias_sigma"),
)
# the noise sigma of each channel (NOISE_CHANNELS order)
_NOISE_PARAMS = ("attitude_noise_sigma",) * 3 + ("rate_gyro_noise_sigma",) * 3 + \
    ("accel_noise_sigma",) * 3 + ("mls_az_noise_sigma", "mls_el_noise_sigma", "dme_noise_sigma",
                                  "radar_noise_sigma", "baro_noise_sigma",
                                  "baro_sink_rate_noise_rel", "airspeed_noise_rel")
assert len(_BIAS_PARAMS) == len(BIAS_CHANNELS) and len(_NOISE_PARAMS) == len(NOISE_CHANNELS)

_IDENTITY = ((1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0))
_ZEROS16 = (0.0,) * len(NOISE_CHANNELS)


class SensorModel:
    """All sensors of the aircraft and the MLS, one sample per call."""

    def __init__(self, params: dict | None = None, **overrides):
        p = dict(PARAMETER_DEFAULTS)
        unknown = set(params or {}) | set(overrides)
        unknown -= set(p)
        if unknown:
            raise KeyError(f"unknown sensor parameters {sorted(unknown)}")
        p.update(params or {})
        p.update(overrides)
        self.params = p
        self.geometry = MlsGeometry.from_runway(
            p["runway_length"], p["gpip_from_threshold"], p["az_antenna_beyond_stop_end"],
            p["az_antenna_height"], p["el_antenna_x"], p["el_antenna_y"], p["el_antenna_height"],
            p["dme_offset_x"], p["dme_offset_y"], p["dme_offset_z"])
        if not self.geometry.xe > 0.0:
            raise ModelInputError("el_antenna_x", p["el_antenna_x"],
                                  f"the elevation antenna must lie before the azimuth antenna "
                                  f"(runway x {self.geometry.x_az:.6g} m)")
        if p["mls_el_min"] > p["mls_el_max"]:
            raise ModelInputError("mls_el_min", p["mls_el_min"], "above mls_el_max")
        self._coverage = (p["mls_az_limit"], p["mls_el_min"], p["mls_el_max"], p["mls_range_max"])
        self._radar_max = p["radar_altitude_max"]

        streams = error_streams(p["seed"])
        self._noise = BlockDraws(streams["noise"], "standard_normal", len(NOISE_CHANNELS))
        self._jitter = BlockDraws(streams["jitter"], "random", len(JITTER_CHANNELS))
        # constant errors, drawn now from their own streams (always drawn, then switched)
        biases = draw_biases(streams["bias"], [p[v] for v, _ in _BIAS_PARAMS],
                             [p[s] for _, s in _BIAS_PARAMS])
        mis = misalignment_matrix(streams["misalignment"], p["accel_misalignment"])
        scale = scale_factors(streams["scale"], [p["accel_scale_x_value"], p["accel_scale_y_value"],
                                                 p["accel_scale_z_value"]], p["accel_scale_sigma"])
        self.biases = dict(zip(BIAS_CHANNELS, biases if p["bias_enabled"] else (0.0,) * len(biases)))
        self._bias_values = tuple(self.biases.values())  # BIAS_CHANNELS order, for measure()
        self.misalignment_matrix = mis if p["misalignment_enabled"] else _IDENTITY
        self.scale_errors = scale if p["scale_enabled"] else (0.0, 0.0, 0.0)
        self._noise_on = bool(p["noise_enabled"])
        self._jitter_on = bool(p["jitter_enabled"])
        self._sigmas = tuple(float(p[n]) for n in _NOISE_PARAMS)
        self._jitter_max = (float(p["mls_az_jitter_max"]), float(p["mls_el_jitter_max"]))
        self._hold_every = 2 if p["sample_hold_10hz"] else 1
        self._steps = 0
        prob = {g: float(p[f"outlier_probability_{g}"]) for g in OUTLIER_GROUPS}
        self.outliers = (OutlierInjector(prob, p["outlier_magnitude"], p["outlier_seed"])
                         if any(v > 0.0 for v in prob.values()) else None)
        # held outputs; flagged signals hold their last valid value (0 before the first),
        # the value without an injected outlier
        self.outputs = (0.0, 0.0, 0.0, False, False, False) + (0.0,) * 12 + (0.0, False, False)
        self._clean = self.outputs

    # -- one sample ---------------------------------------------------------------

    def measure(self, u) -> tuple:
        """A new sample of every sensor from the true state u (INPUT_NAMES order)."""
        (x, y, z, vx, vy, vz, phi, theta, psi, pb, qb, rb, fx, fy, fz,
         vtas, hcg, hmg, hdot) = u
        g = self.geometry
        x0, y0, z0 = g.x_az - x, y, -z - g.h_az
        signals = rng, az, el = mls_signals(x0, y0, z0, g)
        az_limit, el_min, el_max, range_max = self._coverage
        r_ok, az_ok, el_ok = mls_coverage(x0, y0, z0, g, signals=signals, az_limit=az_limit,
                                          el_min=el_min, el_max=el_max, range_max=range_max)

        n = self._noise.take() if self._noise_on else _ZEROS16
        s = self._sigmas
        (b_phi, b_theta, b_psi, b_fx, b_fy, b_fz, b_az, b_el, b_rng, b_radar, b_baro,
         b_sink) = self._bias_values
        if self._jitter_on:
            ja, je = self._jitter.take()
            _, azdot, eldot = mls_signal_rates(x0, y0, z0, -vx, vy, -vz, g)
            az -= ja * self._jitter_max[0] * azdot
            el -= je * self._jitter_max[1] * eldot

        prev = self._clean
        rng_m = rng + b_rng + s[11] * n[11] if r_ok else prev[0]
        az_m = az + b_az + s[9] * n[9] if az_ok else prev[1]
        el_m = el + b_el + s[10] * n[10] if el_ok else prev[2]

        (l11, l12, l13), (l21, l22, l23), (l31, l32, l33) = self.misalignment_matrix
        sx, sy, sz = self.scale_errors
        fxm = (1.0 + sx) * (l11 * fx + l12 * fy + l13 * fz) + b_fx + s[6] * n[6]
        fym = (1.0 + sy) * (l21 * fx + l22 * fy + l23 * fz) + b_fy + s[7] * n[7]
        fzm = (1.0 + sz) * (l31 * fx + l32 * fy + l33 * fz) + b_fz + s[8] * n[8]

        ra_ok = hmg <= self._radar_max
        ra_m = hmg + b_radar + s[12] * n[12] if ra_ok else prev[18]
        return (rng_m, az_m, el_m, r_ok, az_ok, el_ok,
                phi + b_phi + s[0] * n[0], theta + b_theta + s[1] * n[1],
                psi + b_psi + s[2] * n[2],
                pb + s[3] * n[3], qb + s[4] * n[4], rb + s[5] * n[5],
                fxm, fym, fzm,
                hcg + b_baro + s[13] * n[13],
                (1.0 + s[14] * n[14]) * hdot + b_sink,
                (1.0 + s[15] * n[15]) * vtas,
                ra_m, ra_ok, True)

    def _sample(self, u) -> tuple:
        self._clean = self.measure(u)
        self.outputs = self._clean if self.outliers is None else self.outliers.apply(self._clean)
        return self.outputs

    def initial(self, u) -> tuple:
        """The outputs at the end of initialization: a sample of the initial inputs."""
        return self._sample(u)

    def update(self, u) -> tuple:
        """One communication step from the inputs at its start: a new sample, or the
        held one (sample_new False) between 10 Hz samples."""
        k = self._steps
        self._steps = k + 1
        if k % self._hold_every == 0:
            self._sample(u)
        elif self.outputs[-1]:
            self.outputs = self.outputs[:-1] + (False,)
        return self.outputs
