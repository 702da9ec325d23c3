"""Outliers never kill the filters (docs/autopilot.md, "Outliers"): the plausibility
check and the innovation gate of the autopilot, the outlier matrix through FMI, the
sensor FMU's seeded outlier injection, and a landing with 1 % of the MLS and radar
samples replaced by outliers."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from steepland.cosim.closed_loop import Scenario, fly
from steepland.design import run_design
from steepland_autopilot.autopilot import Autopilot
from steepland_autopilot.innovation_gate import (
    GATE_SIGMA,
    MAX_CONSECUTIVE_REJECTIONS,
    MEAS_LIMITS,
)
from steepland_autopilot.interface import MEAS_NAMES
from steepland_mls_sensors.interface import INPUTS as SENSOR_INPUTS
from steepland_mls_sensors.interface import OUTPUT_NAMES
from steepland_mls_sensors.outliers import CHANNELS
from steepland_mls_sensors.sensors import SensorModel

sys.path.insert(0, str(Path(__file__).parent))
import outlier_matrix  # noqa: E402

GPIP_FROM_THRESHOLD = 304.8
#: the touchdown box of steepland/campaign/report.py's defaults: 60 m past the threshold
#: to 823 m past it (518 m past the GPIP), a main gear within 21.3 m of the centerline,
#: sink rate at most 3.05 m/s
BOX = dict(x_min=60.0 - GPIP_FROM_THRESHOLD, x_max=823.0 - GPIP_FROM_THRESHOLD, lateral=21.3, sink=3.05)
OUTLIERS_1PCT = dict(outlier_probability_mls=0.01, outlier_probability_radar=0.01, outlier_seed=7)


@pytest.fixture(scope="module")
def run():
    return fly(Scenario())


def test_innovation_sd_is_the_designs_c_p_ct_plus_r():
    """S = (I - C F)^-1 R from the gains file (R the configured measurement noise) equals
    C P C' + R of the design for every gain set designed with that R. The longitudinal flare
    set is designed with the baro sink rate's noise at the flare's sink rate (0.030 instead of
    0.305 m/s, steepland/design/kalman.py flare_sigma_factors); the gate computes its S with
    the configured R, so on that channel it is wider than the set's innovation (sd 1.42 x),
    never narrower, and equal on every other channel."""
    design = run_design()
    ap = Autopilot()
    for axis, filt in (("lateral", ap.lat), ("longitudinal", ap.lon)):
        fm = design.filters[axis]
        sd = filt.innovation_sd()
        for name, gs in design.gain_sets[axis].items():
            used = np.array([m in gs.meas_used for m in fm.meas])
            S = fm.C @ gs.P @ fm.C.T + np.diag(gs.sigma ** 2)
            want = np.sqrt(np.diag(S))
            same = used & (gs.sigma == fm.sigma)
            assert np.allclose(sd[name][same], want[same], rtol=1e-7, atol=0.0), (axis, name)
            scaled = used & (gs.sigma != fm.sigma)
            assert (sd[name][scaled] >= want[scaled]).all(), (axis, name)
            assert np.isnan(sd[name][~used]).all()
    lon = design.gain_sets["longitudinal"]["flare"]
    assert (lon.sigma != design.filters["longitudinal"].sigma).sum() == 1      # the baro sink rate only


def test_the_outlier_matrix_through_fmi(built_fmu, run):
    """Every measurement input at +-1e6, +-1e30 and NaN for 1 and 10 samples, then 20
    steps: every status OK, every output finite, a warning naming the input, and the
    estimates back near the undisturbed ones."""
    rows = outlier_matrix.matrix(built_fmu("autopilot"), run, MEAS_NAMES)
    assert len(rows) == len(MEAS_NAMES) * 5 * 2
    for r in rows:
        key = (r["name"], r["value"], r["n_bad"])
        assert r["ok"], (key, r["case"]["statuses"][-1])
        assert r["case"]["finite"], key
        assert r["named"], (key, r["case"]["warnings"])
        assert any(repr(r["value"]) in w for w in r["named"]), (key, r["named"])
        assert len(r["named"]) == 1, (key, r["named"])       # once per episode
        d = r["dev"]
        assert max(d["height_est"], d["y_est"], d["x_est"]) < 1.0, (key, d)
        assert max(d["theta_est"], d["phi_est"]) < 0.03, (key, d)


def _inject(run, name, at, values):
    """Feed the recorded landing to a fresh autopilot with `values` added to `name` from
    sample `at` on; returns the autopilot and its warnings."""
    ap = Autopilot()
    warnings = []
    outs = []
    for k, (t, m) in enumerate(run.ap_inputs[:at + 200]):
        m = dict(m)
        if at <= k < at + len(values):
            m[name] = m[name] + values[k - at]
        outs.append(dict(ap.step(t, m)))
        warnings += ap.warnings
    return ap, warnings, outs


def test_an_in_range_outlier_is_rejected_once_logged_and_the_filter_recovers(run):
    at = 400                                           # past the warm-up: the gate is closed
    ref, _, ref_out = _inject(run, "q_meas", at, [])
    ap, warnings, outs = _inject(run, "q_meas", at, [0.2])    # 11.5 deg/s in one sample
    assert ap.lon.gate.rejected[ap.lon.meas.index("q")] == 1
    msg = [w for w in warnings if "innovation gate" in w]
    assert len(msg) == 1 and "q_meas = " in msg[0] and f"t = {run.ap_inputs[at][0]:.2f} s" in msg[0]
    # the sample coasted: the estimates are those of a NaN in its place, to rounding. The two
    # reach nu by different products (filters.py: a rejected channel's nu comes out of the
    # fused update product [-C | -D_u | I] [X; u; y], a NaN's out of y - [C | D_u] [X; u]),
    # equal only where the BLAS kernel sums the columns in order; on an AVX2 OpenBLAS kernel
    # two other channels' nu differ by an ulp and q_est by 2.2e-18 of 3.0e-3 (session 26).
    # Taking the sample (the gate off, below) moves it by 4.2e-3.
    nan_ap, _, nan_out = _inject(run, "q_meas", at, [math.nan])
    assert math.isclose(outs[at + 1]["q_est"], nan_out[at + 1]["q_est"], rel_tol=1e-12, abs_tol=1e-15)
    assert abs(outs[-1]["theta_est"] - ref_out[-1]["theta_est"]) < 1e-3
    # without the gate the same sample throws the pitch estimate off
    off = Autopilot(None, {"innovation_gate_sigma": 0.0})
    for k, (t, m) in enumerate(run.ap_inputs[:at + 1]):
        m = dict(m)
        if k == at:
            m["q_meas"] += 0.2
        o = off.step(t, m)
    assert abs(o["q_est"] - ref_out[at]["q_est"]) > 10 * abs(outs[at]["q_est"] - ref_out[at]["q_est"])


# the held pitch-gyro fault below diverges the filters to inf/NaN on purpose, and numpy says so
@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")
def test_a_step_is_not_rejected_for_ever(run):
    """A real step in a measurement is taken after at most MAX_CONSECUTIVE_REJECTIONS
    rejections: an 8 deg jump of the roll gyro is taken and moves the roll-bias estimate
    toward it; a 0.5 rad/s jump of the pitch-rate gyro is rejected that many times,
    then re-accepted with a warning (and, as the attitude gyro contradicts it, it goes on
    alternating between runs of rejections and re-acceptance)."""
    at = 400
    jump = 8.0 * math.pi / 180.0
    ap, warnings, outs = _inject(run, "phi_meas", at, [jump] * 200)
    _, _, ref_out = _inject(run, "phi_meas", at, [])
    assert ap.lat.gate.rejected[ap.lat.meas.index("phi")] == MAX_CONSECUTIVE_REJECTIONS
    assert outs[-1]["phi_bias_est"] - ref_out[-1]["phi_bias_est"] > 0.5 * jump
    ap, warnings, outs = _inject(run, "q_meas", at, [0.5] * 200)
    assert ap.lon.gate.rejected[ap.lon.meas.index("q")] >= MAX_CONSECUTIVE_REJECTIONS
    msg = [w for w in warnings if "re-accepted" in w]
    assert msg and "q_meas" in msg[0], warnings
    t_at = run.ap_inputs[at + MAX_CONSECUTIVE_REJECTIONS][0]
    assert msg[0].startswith(f"t = {t_at:.2f} s")
    # a held 0.5 rad/s gyro fault is not a state the filters can follow: their estimates
    # diverge (on 5b03f3a too: y_est 852 m, airspeed_est 867 m/s 20 s after the fault), so
    # what is required of the core is that every step returns; a non-finite estimate is the
    # FMU layer's to publish as 0 (tests/test_fmu_lifecycle.py)
    assert len(outs) == at + 200


def test_normal_landings_reject_nothing_and_are_bit_identical(run):
    """The default landing with the gate (the module's fixture) and without: not one
    sample rejected, and every recorded signal bit for bit the same."""
    gates = (run.autopilot.lat.gate, run.autopilot.lon.gate)
    assert sum(int(g.rejected.sum()) for g in gates) == 0
    assert all(g.tested.sum() > 5000 for g in gates)
    assert max(float(g.z_scaled_max.max()) for g in gates) < GATE_SIGMA / 2
    off = fly(Scenario(autopilot_params={"innovation_gate_sigma": 0.0}))
    assert off.touchdown == run.touchdown
    for group in ("truth", "ap"):
        for k, v in getattr(run, group).items():
            assert np.array_equal(v, getattr(off, group)[k]), (group, k)


def test_sensor_outlier_injection_is_seeded_and_off_by_default():
    u = [-3000.0, 10.0, -315.0, 61.4, 0.0, 6.45, 0.01, 0.1, 0.02, 0.0, 0.0, 0.0, 1.0, 0.0, -9.7,
         61.73, 315.0, 312.5, 6.45]
    clean = SensorModel(seed=3)
    rows = [clean.update(u) for _ in range(200)]
    assert clean.outliers is None
    a = SensorModel(seed=3, outlier_probability_mls=0.05, outlier_probability_radar=0.05,
                    outlier_magnitude=100.0, outlier_seed=11)
    b = SensorModel(seed=3, outlier_probability_mls=0.05, outlier_probability_radar=0.05,
                    outlier_magnitude=100.0, outlier_seed=11)
    ra = [a.update(u) for _ in range(200)]
    assert ra == [b.update(u) for _ in range(200)]
    diff = np.array(ra, dtype=float) - np.array(rows, dtype=float)
    hit = diff != 0.0
    groups = {OUTPUT_NAMES[i] for i, g, _ in CHANNELS if g in ("mls", "radar")}
    assert {OUTPUT_NAMES[j] for j in np.flatnonzero(hit.any(axis=0))} == groups
    assert 0.02 < hit.sum() / (200 * len(groups)) < 0.09
    for i, g, sigma in CHANNELS:
        if g in ("mls", "radar"):
            assert np.allclose(np.abs(diff[hit[:, i], i]), 100.0 * sigma, rtol=1e-9)
    assert a.outliers.count == hit.sum()


def test_limits_admit_a_landing(run):
    """The sensor FMU's input ranges hold the aircraft's state and the autopilot's
    plausibility limits the sensor outputs of a real landing, with room to spare."""
    checks = [(n, lo, hi, run.truth[n]) for n, _, _, _, lo, hi in SENSOR_INPUTS]
    checks += [(n, *MEAS_LIMITS[n], np.array([m[n] for _, m in run.ap_inputs])) for n in MEAS_NAMES]
    for n, lo, hi, v in checks:
        assert 0.5 * lo < v.min() and v.max() < 0.5 * hi, n


@pytest.mark.parametrize("gate", [True, False], ids=["gate", "no gate"])
def test_a_landing_with_1_percent_outliers_stays_in_the_box(gate):
    """1 % of the MLS (range, azimuth, elevation) and radar-altimeter samples are
    outliers of 1000 noise sigmas (2.3 km of range, 10 deg of angle, 305 m of radar
    height): with the gate the landing stays in the touchdown box and close to the
    clean one. Without it the filter swallows them (recorded, not required)."""
    params = {} if gate else {"innovation_gate_sigma": 0.0}
    r = fly(Scenario(sensor_params=OUTLIERS_1PCT, autopilot_params=params))
    td = r.touchdown
    if not gate:
        assert not td["happened"] or not (BOX["x_min"] <= td["x"] <= BOX["x_max"]) or \
            td["sink_rate"] > BOX["sink"] or abs(td["y"]) > 5.0
        return
    assert td["happened"]
    assert BOX["x_min"] <= td["x"] <= BOX["x_max"], td
    assert abs(td["y"]) <= BOX["lateral"] and td["sink_rate"] <= BOX["sink"], td
    gates = (r.autopilot.lat.gate, r.autopilot.lon.gate)
    assert sum(int(g.rejected.sum()) for g in gates) > 20
    assert any("innovation gate" in w for w in r.warnings)


def test_the_gates_steady_case_is_its_full_loop():
    """screen's short loop for the usual step (same mask object, no channel warming up,
    rejected in a row or re-opened) against a gate that always runs the full loop: the same
    accepted channels, events and statistics at every sample, through spikes, a run that
    re-opens a channel, a channel switched off and on, and a second mask."""
    from steepland_autopilot.innovation_gate import InnovationGate
    meas = ("a", "b", "c", "d")
    sd = {"s": np.array([1.0, 2.0, math.nan, 0.5]), "t": np.array([1.5, 0.7, 3.0, 0.9])}
    gates = [InnovationGate("test", meas, {m: (m,) for m in meas}, sd, warmup=20) for _ in range(2)]
    used_s, used_t = [True, True, False, True], [True, True, True, True]
    rng = np.random.default_rng(7)
    steady_screens = 0
    for k in range(600):
        nu = (rng.standard_normal(4) * [1.0, 2.0, 1.0, 0.5] * (3.0 if 300 <= k < 350 else 1.0)).tolist()
        if k % 41 == 17:
            nu[k % 4] += 80.0                    # a spike the gate rejects
        if 200 <= k < 215:
            nu[1] += 100.0                       # a run: rejected 10 times, then re-opened
        mask, name = (used_t, "t") if 400 <= k < 450 else (used_s, "s")
        if 500 <= k < 505:
            mask = [True, False, False, True]    # a channel off for a while (a new list each time)
        steady_screens += gates[0]._steady is not None and mask is gates[0]._steady[0]
        gates[1]._steady = None                  # (the reference: the full loop every time)
        kept = [g.screen(nu, mask, name) for g in gates]
        assert kept[0] == kept[1], k
        for attr in ("events", "_z", "width"):
            assert repr(getattr(gates[0], attr)) == repr(getattr(gates[1], attr)), (k, attr)
        for attr in ("in_use", "streak", "reopened", "rejected", "mean_z", "tested", "z_max", "z_scaled_max"):
            assert getattr(gates[0], attr).tolist() == getattr(gates[1], attr).tolist(), (k, attr)
        for g in gates:
            g.events = []
    assert steady_screens > 400
    assert gates[0].rejected.tolist() == gates[1].rejected.tolist() and gates[0].rejected[1] >= 10
