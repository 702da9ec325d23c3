"""Sensor error models of Table 1, on the in-process model (no FMI): statistics,
biases, misalignment and scale, jitter, sampling, validity, reproducibility."""

from __future__ import annotations

import math

import numpy as np
import pytest

from steepland.runtime.mls import (
    mls_signal_rates,
    mls_signals,
    runway_to_mls,
    velocity_runway_to_mls,
)
from steepland_mls_sensors import table1 as T
from steepland_mls_sensors.error_model import BIAS_CHANNELS, BlockDraws, error_streams
from steepland_mls_sensors.interface import INPUT_NAMES, INPUTS, OUTPUT_NAMES, PARAMETER_DEFAULTS
from steepland_mls_sensors.sensors import SensorModel

N = 20000     # samples per statistic (>= 10,000; the std of a std estimate is 0.5 %)
OFF = dict(noise_enabled=False, bias_enabled=False, jitter_enabled=False,
           misalignment_enabled=False, scale_enabled=False)
ONLY_NOISE = {**OFF, "noise_enabled": True}
DEFAULT_IN = {i[0]: i[3] for i in INPUTS}
IDX = {n: i for i, n in enumerate(OUTPUT_NAMES)}


def state(**kw) -> tuple:
    d = dict(DEFAULT_IN)
    d.update(kw)
    return tuple(d[n] for n in INPUT_NAMES)


def run(model: SensorModel, u, n=N) -> np.ndarray:
    return np.array([model.update(u) for _ in range(n)], dtype=float)


def truth(model: SensorModel, u) -> dict:
    d = dict(zip(INPUT_NAMES, u))
    rng, az, el = mls_signals(*runway_to_mls(d["x_rwy"], d["y_rwy"], d["z_rwy"], model.geometry),
                              model.geometry)
    return {"mls_range": rng, "mls_azimuth": az, "mls_elevation": el,
            "phi_meas": d["phi"], "theta_meas": d["theta"], "psi_meas": d["psi"],
            "p_meas": d["p_body"], "q_meas": d["q_body"], "r_meas": d["r_body"],
            "fx_accel_meas": d["fx_accel_body"], "fy_accel_meas": d["fy_accel_body"],
            "fz_accel_meas": d["fz_accel_body"], "baro_altitude": d["height_cg"],
            "baro_sink_rate": d["sink_rate"], "airspeed_meas": d["airspeed_true"],
            "radar_altitude": d["height_main_gear"]}


# Table 1 as read in docs/sensors.md, in SI: (output, noise std, bias std)
TABLE1 = {
    "phi_meas": (0.229 * T.DEG, 0.229 * T.DEG), "theta_meas": (0.229 * T.DEG, 0.229 * T.DEG),
    "psi_meas": (0.229 * T.DEG, 0.229 * T.DEG),
    "p_meas": (0.02 * T.DEG, 0.0), "q_meas": (0.02 * T.DEG, 0.0), "r_meas": (0.02 * T.DEG, 0.0),
    "fx_accel_meas": (0.0981, 0.0981), "fy_accel_meas": (0.0981, 0.0981),
    "fz_accel_meas": (0.0981, 0.0981),
    "mls_azimuth": (0.01 * T.DEG, 0.0125 * T.DEG), "mls_elevation": (0.01 * T.DEG, 0.0125 * T.DEG),
    "mls_range": (2.29, 2.29),
    "radar_altitude": (0.305, 1.52),
    "baro_altitude": (0.305, 0.305),
    "baro_sink_rate": (0.305, 0.0),    # at the nominal 6.45 m/s sink rate (multiplicative)
    "airspeed_meas": (0.61, None),     # at the nominal 61.73 m/s (multiplicative)
}


def test_defaults_are_table_1():
    p = PARAMETER_DEFAULTS
    assert p["attitude_noise_sigma"] == TABLE1["phi_meas"][0] and p["attitude_bias_sigma"] == TABLE1["phi_meas"][1]
    assert p["rate_gyro_noise_sigma"] == TABLE1["p_meas"][0]
    assert p["accel_noise_sigma"] == pytest.approx(0.01 * 9.81) == p["accel_bias_sigma"]
    assert p["accel_misalignment"] == pytest.approx(0.229 * T.DEG) and p["accel_scale_sigma"] == 0.0025
    assert (p["mls_az_noise_sigma"], p["mls_az_bias_sigma"]) == TABLE1["mls_azimuth"]
    assert (p["mls_el_noise_sigma"], p["mls_el_bias_sigma"]) == TABLE1["mls_elevation"]
    assert (p["dme_noise_sigma"], p["dme_bias_sigma"]) == (2.29, 2.29)
    assert (p["radar_noise_sigma"], p["radar_bias_sigma"]) == (0.305, 1.52)
    assert (p["baro_noise_sigma"], p["baro_bias_sigma"]) == (0.305, 0.305)
    assert p["baro_sink_rate_noise_rel"] * T.SINK_NOMINAL == pytest.approx(0.305)
    assert p["airspeed_noise_rel"] * 61.73 == pytest.approx(0.61)


def test_noise_std_within_3_percent_of_table_1():
    # the nominal approach: on the -6 deg path, 61.73 m/s, 6.45 m/s sink
    u = state(airspeed_true=T.V_NOMINAL, sink_rate=T.SINK_NOMINAL, vz_rwy=T.SINK_NOMINAL)
    m = SensorModel(seed=11, **ONLY_NOISE)
    y = run(m, u)
    tr = truth(m, u)
    report = []
    for name, (sigma, _) in TABLE1.items():
        err = y[:, IDX[name]] - tr[name]
        std = err.std(ddof=1)
        report.append(f"{name}: std {std:.6g} vs {sigma:.6g} ({100 * (std / sigma - 1):+.2f} %), "
                      f"mean {err.mean():+.3g}")
        assert abs(std / sigma - 1.0) < 0.03, report[-1]
        assert abs(err.mean()) < 4 * sigma / math.sqrt(N), report[-1]
    print("\n" + "\n".join(report))


def test_noise_is_white_and_channels_independent():
    u = state()
    m = SensorModel(seed=5, **ONLY_NOISE)
    y = run(m, u, 10000)
    tr = truth(m, u)
    names = list(TABLE1)
    e = np.stack([(y[:, IDX[n]] - tr[n]) / TABLE1[n][0] for n in names])
    e = (e - e.mean(axis=1, keepdims=True)) / e.std(axis=1, keepdims=True)
    c = np.corrcoef(e)
    assert np.max(np.abs(c - np.eye(len(names)))) < 0.05          # 5 sigma for n = 10,000
    lag1 = np.mean(e[:, 1:] * e[:, :-1], axis=1)
    assert np.max(np.abs(lag1)) < 0.05


def test_explicit_biases_are_applied_as_set():
    values = dict(phi_bias_value=0.01, theta_bias_value=-0.02, psi_bias_value=0.005,
                  fx_bias_value=0.3, fy_bias_value=-0.2, fz_bias_value=0.1,
                  mls_az_bias_value=2e-4, mls_el_bias_value=-3e-4, dme_bias_value=7.0,
                  radar_bias_value=-1.0, baro_bias_value=4.0, baro_sink_rate_bias_value=0.2)
    sig0 = dict(attitude_bias_sigma=0.0, accel_bias_sigma=0.0, mls_az_bias_sigma=0.0,
                mls_el_bias_sigma=0.0, dme_bias_sigma=0.0, radar_bias_sigma=0.0, baro_bias_sigma=0.0)
    u = state()
    out = {"phi_meas": 0.01, "theta_meas": -0.02, "psi_meas": 0.005, "fx_accel_meas": 0.3,
           "fy_accel_meas": -0.2, "fz_accel_meas": 0.1, "mls_azimuth": 2e-4, "mls_elevation": -3e-4,
           "mls_range": 7.0, "radar_altitude": -1.0, "baro_altitude": 4.0, "baro_sink_rate": 0.2}
    # noise-free: exactly the bias
    m = SensorModel(**values, **sig0, **{**OFF, "bias_enabled": True})
    y = np.array(m.update(u), dtype=float)
    tr = truth(m, u)
    for name, b in out.items():
        assert y[IDX[name]] - tr[name] == pytest.approx(b, abs=1e-12), name
    # with Table 1 noise: the mean error is the bias within 4 standard errors
    m = SensorModel(seed=3, **values, **sig0, **{**OFF, "bias_enabled": True, "noise_enabled": True})
    y = run(m, u)
    for name, b in out.items():
        err = y[:, IDX[name]] - tr[name]
        assert abs(err.mean() - b) < 4 * err.std() / math.sqrt(N), name


def test_drawn_biases_come_from_their_sigma_and_stream():
    m = SensorModel(seed=42)
    z = error_streams(42)["bias"].standard_normal(len(BIAS_CHANNELS))
    sig = [TABLE1["phi_meas"][1]] * 3 + [0.0981] * 3 + [0.0125 * T.DEG] * 2 + [2.29, 1.52, 0.305, 0.0]
    for ch, zi, s in zip(BIAS_CHANNELS, z, sig):
        assert m.biases[ch] == pytest.approx(s * zi, rel=1e-12, abs=1e-300), ch
    # across seeds the normalised bias draws are N(0, 1): 1,000 seeds x 12 channels
    zs = np.array([[SensorModel(seed=s).biases[c] / sg for c, sg in zip(BIAS_CHANNELS, sig) if sg]
                   for s in range(1000)])
    assert abs(zs.std() - 1.0) < 0.03 and abs(zs.mean()) < 0.04
    # bias_enabled False: all zero
    assert set(SensorModel(seed=42, bias_enabled=False).biases.values()) == {0.0}


def _accel_matrix(m: SensorModel, g=9.81) -> np.ndarray:
    """Columns: the readings for a known specific force g along each body axis."""
    cols = []
    for axis in range(3):
        f = [0.0, 0.0, 0.0]
        f[axis] = g
        u = state(fx_accel_body=f[0], fy_accel_body=f[1], fz_accel_body=f[2])
        y = m.update(u)
        cols.append([y[IDX["fx_accel_meas"]], y[IDX["fy_accel_meas"]], y[IDX["fz_accel_meas"]]])
    return np.array(cols).T / g


@pytest.mark.parametrize("seed", [1, 2, 1234])
def test_misalignment_and_scale_recovered_from_known_specific_force(seed):
    m = SensorModel(seed=seed, **{**OFF, "misalignment_enabled": True, "scale_enabled": True})
    M = _accel_matrix(m)          # = diag(1 + s) L_AB
    row_norm = np.linalg.norm(M, axis=1)
    s = row_norm - 1.0
    a = M / row_norm[:, None]     # the sensitive axes (unit rows of L_AB)
    tilt = np.arccos(np.clip(np.diag(a), -1, 1))
    print(f"\nseed {seed}: scale errors {s}, tilts {np.degrees(tilt)} deg")
    assert np.allclose(s, m.scale_errors, atol=1e-12)
    assert np.allclose(tilt, 0.229 * T.DEG, rtol=1e-6)
    assert np.all(np.abs(s) < 5 * 0.0025)
    # explicit values
    m = SensorModel(accel_scale_sigma=0.0, accel_scale_x_value=0.0025, accel_scale_y_value=-0.0025,
                    accel_scale_z_value=0.001, **{**OFF, "scale_enabled": True})
    assert np.allclose(np.diag(_accel_matrix(m)), [1.0025, 0.9975, 1.001], atol=1e-14)
    assert np.allclose(_accel_matrix(m) - np.diag(np.diag(_accel_matrix(m))), 0.0)


def test_misalignment_alone_is_a_pure_tilt_and_scale_statistics():
    m = SensorModel(seed=9, **{**OFF, "misalignment_enabled": True})
    M = _accel_matrix(m)
    assert np.allclose(np.linalg.norm(M, axis=1), 1.0, atol=1e-14)
    assert np.allclose(np.degrees(np.arccos(np.diag(M))), 0.229, rtol=1e-9)
    # rotation first, then scale, then bias and noise (eq 72 and Section V's order)
    m = SensorModel(seed=9, fx_bias_value=0.5, accel_bias_sigma=0.0,
                    **{**OFF, "misalignment_enabled": True, "scale_enabled": True, "bias_enabled": True})
    f = np.array([1.0, -2.0, -9.5])
    y = m.update(state(fx_accel_body=f[0], fy_accel_body=f[1], fz_accel_body=f[2]))
    L, s = np.array(m.misalignment_matrix), np.array(m.scale_errors)
    want = (1 + s) * (L @ f) + np.array([0.5, 0.0, 0.0])
    assert np.allclose([y[IDX["fx_accel_meas"]], y[IDX["fy_accel_meas"]], y[IDX["fz_accel_meas"]]], want,
                       atol=1e-13)
    # scale-factor errors across seeds: std 0.25 % (Table 1), 4,000 seeds x 3 axes
    s = np.array([SensorModel(seed=k).scale_errors for k in range(4000)]).ravel()
    assert abs(s.std() / 0.0025 - 1) < 0.03


def test_jitter_is_a_random_data_age():
    """Az and El read the angle tau ~ U[0, T] old: error -tau * rate, mean -T/2 rate,
    std T/sqrt(12) |rate|, never beyond [-T rate, 0]."""
    u = state(x_rwy=-1500.0, y_rwy=30.0, z_rwy=-160.0, vx_rwy=61.0, vy_rwy=4.0, vz_rwy=3.0)
    m = SensorModel(seed=21, **{**OFF, "jitter_enabled": True})
    y = run(m, u)
    g = m.geometry
    d = dict(zip(INPUT_NAMES, u))
    p = runway_to_mls(d["x_rwy"], d["y_rwy"], d["z_rwy"], g)
    _, azdot, eldot = mls_signal_rates(*p, *velocity_runway_to_mls(d["vx_rwy"], d["vy_rwy"], d["vz_rwy"]), g)
    tr = truth(m, u)
    for name, rate, tmax in (("mls_azimuth", azdot, 1 / 13), ("mls_elevation", eldot, 1 / 39)):
        e = y[:, IDX[name]] - tr[name]
        assert abs(rate) > 1e-4
        assert e.mean() == pytest.approx(-rate * tmax / 2, rel=0.03)
        assert e.std() == pytest.approx(abs(rate) * tmax / math.sqrt(12), rel=0.03)
        assert np.all(e * np.sign(rate) <= 1e-15) and np.all(np.abs(e) <= abs(rate) * tmax + 1e-15)
        print(f"\n{name}: rate {rate:.3e} rad/s, jitter mean {e.mean():.3e} std {e.std():.3e} rad")
    # range has no jitter
    assert np.all(y[:, IDX["mls_range"]] == tr["mls_range"])


def test_switching_one_source_leaves_the_others_unchanged():
    u = state(y_rwy=20.0, vy_rwy=3.0)
    a = run(SensorModel(seed=8), u, 50)
    b = run(SensorModel(seed=8, jitter_enabled=False), u, 50)
    c = run(SensorModel(seed=8, attitude_noise_sigma=0.0), u, 50)
    jit = [IDX["mls_azimuth"], IDX["mls_elevation"]]
    others = [i for i in range(len(OUTPUT_NAMES)) if i not in jit]
    assert np.array_equal(a[:, others], b[:, others]) and not np.array_equal(a[:, jit], b[:, jit])
    att = [IDX["phi_meas"], IDX["theta_meas"], IDX["psi_meas"]]
    rest = [i for i in range(len(OUTPUT_NAMES)) if i not in att]
    assert np.array_equal(a[:, rest], c[:, rest])


def test_same_seed_bit_identical_different_seed_not():
    u = state(y_rwy=20.0, vy_rwy=3.0)
    a = run(SensorModel(seed=77), u, 200)
    b = run(SensorModel(seed=77), u, 200)
    c = run(SensorModel(seed=78), u, 200)
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a, c)


def test_noise_free_outputs_are_the_truth():
    u = state(x_rwy=-900.0, y_rwy=-12.0, z_rwy=-95.0, phi=0.03, theta=0.02, psi=-0.01,
              p_body=0.01, q_body=-0.02, r_body=0.005, fx_accel_body=0.4, fy_accel_body=-0.3,
              fz_accel_body=-9.6, airspeed_true=63.0, height_cg=95.0, height_main_gear=92.6,
              sink_rate=5.9)
    m = SensorModel(**OFF)
    y = m.update(u)
    for name, v in truth(m, u).items():
        assert y[IDX[name]] == v, name
    assert y[IDX["mls_range_valid"]] and y[IDX["mls_azimuth_valid"]] and y[IDX["mls_elevation_valid"]]
    assert y[IDX["radar_altitude_valid"]] and y[IDX["sample_new"]]


def test_sample_and_hold_10hz():
    m20 = SensorModel(seed=4)
    m10 = SensorModel(seed=4, sample_hold_10hz=True)
    us = [state(x_rwy=-2000.0 + 3.0 * k, y_rwy=0.1 * k) for k in range(20)]
    y20 = [m20.update(u) for u in us]
    y10 = [m10.update(u) for u in us]
    for k in range(20):
        assert y10[k][IDX["sample_new"]] is (k % 2 == 0)
        if k % 2:
            assert y10[k][:-1] == y10[k - 1][:-1]       # held
        else:
            assert y10[k][:3] != y10[k - 1][:3] if k else True
    assert all(y[IDX["sample_new"]] for y in y20)
    # the 10 Hz samples are the 20 Hz model's first 10 samples of the even-step states
    m = SensorModel(seed=4)
    assert [m.update(us[k])[:-1] for k in range(0, 20, 2)] == [y10[k][:-1] for k in range(0, 20, 2)]


def test_validity_switches_and_held_values():
    m = SensorModel(seed=6)
    g = m.geometry
    # elevation: valid up to the elevation antenna, lost once past it, value held
    before = m.update(state(x_rwy=g.x_el - 0.01, z_rwy=-8.0, height_cg=8.0, height_main_gear=5.5))
    after = m.update(state(x_rwy=g.x_el + 0.01, z_rwy=-8.0, height_cg=8.0, height_main_gear=5.5))
    assert before[IDX["mls_elevation_valid"]] and not after[IDX["mls_elevation_valid"]]
    assert after[IDX["mls_elevation"]] == before[IDX["mls_elevation"]]
    assert after[IDX["mls_azimuth_valid"]] and after[IDX["mls_range_valid"]]
    assert after[IDX["mls_range"]] != before[IDX["mls_range"]]
    # radar altimeter: valid at or below 762 m (2,500 ft), held above
    lo = m.update(state(height_main_gear=761.99))
    hi = m.update(state(height_main_gear=762.01))
    assert lo[IDX["radar_altitude_valid"]] and not hi[IDX["radar_altitude_valid"]]
    assert hi[IDX["radar_altitude"]] == lo[IDX["radar_altitude"]]
    assert T.RADAR_ALTITUDE_MAX == pytest.approx(762.0)
    # azimuth: past the azimuth antenna
    past = m.update(state(x_rwy=g.x_az + 1.0, z_rwy=-1.0))
    assert not past[IDX["mls_azimuth_valid"]] and not past[IDX["mls_elevation_valid"]]
    # before the first valid value a flagged output is 0
    m2 = SensorModel(seed=6)
    y = m2.update(state(x_rwy=g.x_el + 5.0, z_rwy=-1.0))
    assert not y[IDX["mls_elevation_valid"]] and y[IDX["mls_elevation"]] == 0.0


def test_bad_geometry_is_refused():
    from steepland.runtime.errors import ModelInputError
    with pytest.raises(ModelInputError, match="el_antenna_x"):
        SensorModel(el_antenna_x=3000.0)
    with pytest.raises(KeyError):
        SensorModel(no_such_parameter=1.0)


@pytest.mark.parametrize("draw, per_sample", [("standard_normal", 16), ("random", 2)])
def test_block_draws_give_the_values_of_one_call_per_sample(draw, per_sample):
    """The sensors read their per-sample noise and jitter from blocks; across block
    boundaries they must be the values one call per sample gives, and leave the
    Generator where those calls would have left it at each block's end."""
    samples = 5
    blocks = BlockDraws(np.random.Generator(np.random.PCG64(7)), draw, per_sample, samples=samples)
    ref = np.random.Generator(np.random.PCG64(7))
    for k in range(3 * samples + 2):
        assert blocks.take() == getattr(ref, draw)(per_sample).tolist(), k
    for _ in range(samples - 2):  # to the end of the fourth block: both streams at the same point
        getattr(ref, draw)(per_sample)
    assert blocks.rng.bit_generator.state == ref.bit_generator.state
