"""The autopilot: filters, mode logic, desired paths, bad measurements, the FMU, and the
closed loop (aircraft + wind + sensors + autopilot in-process, steepland/cosim/closed_loop.py)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

from steepland.cosim.closed_loop import Scenario, fly
from steepland.runtime.mls import MlsGeometry, mls_position_runway
from steepland_autopilot import guidance as gd
from steepland_autopilot.autopilot import Autopilot, load_gains
from steepland_autopilot.interface import MEAS_NAMES

sys.path.insert(0, str(Path(__file__).parent))
from fmi_host import Host  # noqa: E402

DEG = math.pi / 180.0
CLEAN = dict(noise_enabled=False, bias_enabled=False, jitter_enabled=False,
             misalignment_enabled=False, scale_enabled=False)


@pytest.fixture(scope="module")
def run():
    """The paper's default scenario: 30 deg intercept, 5.14 m/s crosswind, average turbulence."""
    return fly(Scenario())


def replay(run, gains=None, inject=None, params=None):
    """The filters alone along a flown trajectory: a fresh Autopilot fed the recorded
    sensor outputs, its commands forced to the ones the flight used. `inject(k, t, m)`
    may edit the measurements. Returns (autopilot, [(t, X-lat, X-lon, outputs)])."""
    ap = Autopilot(gains, params)
    out = []
    cmds = run.ap
    for k, (t, m) in enumerate(run.ap_inputs):
        m = dict(m)
        if inject is not None:
            inject(k, t, m)
        i = int(round(t / 0.05)) + 1
        c = ((cmds["aileron_cmd"][i], cmds["rudder_rate_cmd"][i]),
             (cmds["elevator_cmd"][i], cmds["stabilizer_rate_cmd"][i], cmds["throttle_rate_cmd"][i]))
        o = ap.step(t, m, commands=c)
        out.append((t, ap.lat.Xbar.copy(), ap.lon.Xbar.copy(), dict(o), list(ap.warnings), list(ap.notes)))
    return ap, out


# ---------------------------------------------------------------------------- the FMU

def test_fmu_validates_and_declares_its_interface(built_fmu):
    fmu = built_fmu("autopilot")
    assert validate_fmu(fmu) == []
    md = read_model_description(fmu)
    assert float(md.defaultExperiment.stepSize) == 0.1
    v = {x.name: x for x in md.modelVariables}
    for n in ("aileron_cmd", "elevator_cmd", "rudder_rate_cmd", "stabilizer_rate_cmd", "throttle_rate_cmd"):
        assert v[n].causality == "output" and v[n].unit in ("rad", "rad/s")
    for n in MEAS_NAMES:                      # NaN allowed: no bounds, handled by the model
        assert v[n].causality == "input" and v[n].min is None and v[n].max is None
    assert v["lateral_mode"].type == "Integer" and v["vertical_mode"].type == "Integer"
    assert v["decrab_active"].type == "Boolean" and v["mls_elevation_valid"].type == "Boolean"
    for n in ("glideslope_angle", "decrab_height", "flare_height", "touchdown_sink_rate",
              "el_antenna_y", "runway_length", "gpip_from_threshold", "az_antenna_beyond_stop_end"):
        assert v[n].causality == "parameter"
    assert float(v["decrab_height"].start) == 76.2 and float(v["flare_height"].start) == 45.0
    assert float(v["touchdown_sink_rate"].start) == 0.64
    assert abs(float(v["glideslope_angle"].start) - 6 * DEG) < 1e-15
    # geometry parameters: the sensor FMU's names and defaults
    sens = {x.name: x for x in read_model_description(built_fmu("mls_sensors")).modelVariables}
    for n in ("runway_length", "gpip_from_threshold", "az_antenna_beyond_stop_end", "az_antenna_height",
              "el_antenna_x", "el_antenna_y", "el_antenna_height", "dme_offset_x", "dme_offset_y",
              "dme_offset_z"):
        assert float(v[n].start) == float(sens[n].start), n


@pytest.fixture
def host(built_fmu):
    """A bare host of the autopilot FMU, freed after the test."""
    made = []

    def make():
        h = Host(built_fmu("autopilot"), "ap")
        made.append(h)
        return h

    yield make
    for h in made:
        h.fmu.freeInstance()


def _host_step(h, kinds, t, m):
    reals = [n for n in m if kinds[n] == "Real"]
    bools = [n for n in m if kinds[n] == "Boolean"]
    h.fmu.setReal([h.vr[n] for n in reals], [float(m[n]) for n in reals])
    h.fmu.setBoolean([h.vr[n] for n in bools], [bool(m[n]) for n in bools])
    return h.fmu.doStep(t, 0.1)


def test_fmu_coasts_on_a_nan_measurement_and_logs_a_warning(host, run):
    h = host()
    kinds = {x.name: x.type for x in h.md.modelVariables}
    h.start()
    for k, (t, m) in enumerate(run.ap_inputs[:120]):
        m = dict(m)
        if 50 <= k < 60:
            m["mls_azimuth"] = math.nan
            m["airspeed_meas"] = math.inf
        if 70 <= k < 75:
            m["mls_elevation_valid"] = False
        _host_step(h, kinds, t, m)              # fmpy raises on fmi2Error: none here
        y = h.get("y_est")[0]
        assert math.isfinite(y)
    msgs = [msg for status, msg in h.messages if status == 1]
    assert any("mls_azimuth = nan" in s and "coasts" in s for s in msgs), msgs
    assert any("airspeed_meas = inf" in s for s in msgs), msgs
    assert any("mls_elevation = flagged invalid" in s for s in msgs), msgs
    # once per onset, not every step
    assert sum("mls_azimuth = nan" in s for s in msgs) == 1


def test_fmu_refuses_a_bad_parameter(host):
    h = host()
    h.fmu.setupExperiment(startTime=0.0)
    h.fmu.enterInitializationMode()
    h.fmu.setReal([h.vr["el_antenna_x"]], [4000.0])    # beyond the azimuth antenna
    with pytest.raises(FMICallException):
        h.fmu.exitInitializationMode()
    assert any("el_antenna_x" in msg for _, msg in h.messages)


def test_fmu_refuses_a_gross_weight_outside_the_designs_mass_range(host):
    """Inside the declared 1-1,000 t (any airframe's) but beyond the B-737 design's 51.7 t:
    refused at initialization, naming the variable, the value and the design's range."""
    h = host()
    start = {v.name: v.start for v in h.md.modelVariables}["gross_weight"]
    assert float(start) == 40823.31                      # the design mass of the shipped gains
    h.fmu.setupExperiment(startTime=0.0)
    h.fmu.enterInitializationMode()
    h.fmu.setReal([h.vr["gross_weight"]], [60000.0])
    with pytest.raises(FMICallException):
        h.fmu.exitInitializationMode()
    assert any("gross_weight = 60000.0" in msg and "mass range [37648.166710000005, 51709.53018] kg" in msg
               for _, msg in h.messages), h.messages


def test_fmu_state_save_restore(host, run):
    h = host()
    kinds = {x.name: x.type for x in h.md.modelVariables}
    h.start()
    inputs = run.ap_inputs[:260]
    for t, m in inputs[:200]:
        _host_step(h, kinds, t, m)
    state = h.fmu.getFMUstate()
    names = ("aileron_cmd", "elevator_cmd", "throttle_rate_cmd", "y_est", "wind_y_est")
    first = []
    for t, m in inputs[200:]:
        _host_step(h, kinds, t, m)
        first.append(h.get(*names))
    h.fmu.setFMUstate(state)
    second = []
    for t, m in inputs[200:]:
        _host_step(h, kinds, t, m)
        second.append(h.get(*names))
    assert first == second and first[0] != first[-1]


# ------------------------------------------------------------------- bad measurements

def test_nan_and_invalid_measurements_coast_the_filter(run):
    _, ref = replay(run)

    def inject(k, t, m):
        if 400 <= k < 420:                      # 2 s without azimuth on the glideslope
            m["mls_azimuth"] = math.nan
        if 450 <= k < 470:                      # elevation flagged invalid (values look fine)
            m["mls_elevation_valid"] = False
        if 500 <= k < 505:
            m["fy_accel_meas"] = math.nan

    ap, out = replay(run, inject=inject)
    U0 = ap.U0
    warn = [w for o in out for w in o[4]]
    notes = [w for o in out for w in o[5]]
    assert sum("mls_azimuth" in w for w in warn) == 1
    assert sum("mls_elevation" in w for w in warn) == 1
    assert sum("fy_accel_meas" in w for w in warn) == 1
    assert any("mls_azimuth valid again" in s for s in notes)
    # coasting: the y estimate drifts only a little during the 2 s without azimuth, and
    # its innovation is not used
    dy = [abs(o[1][5] - r[1][5]) * U0 for o, r in zip(out[400:420], ref[400:420])]
    assert max(dy) < 1.0
    dz = [abs(o[2][5] - r[2][5]) * U0 for o, r in zip(out[450:470], ref[450:470])]
    assert max(dz) < 1.0
    # and it recovers
    assert abs(out[440][1][5] - ref[440][1][5]) * U0 < 0.5
    # the last valid value is held for the preprocessing
    assert ap.last_valid["mls_azimuth"] == run.ap_inputs[-1][1]["mls_azimuth"]


def test_filters_wait_for_a_valid_first_sample(run):
    ap = Autopilot()
    t0, m0 = run.ap_inputs[0]
    bad = dict(m0, mls_range=math.nan)
    o = ap.step(0.0, bad)
    assert not o["filter_initialized"] and o["aileron_cmd"] == 0.0 and o["throttle_rate_cmd"] == 0.0
    assert any("not initialised" in w for w in ap.warnings)
    o = ap.step(0.1, dict(m0))
    assert o["filter_initialized"]


# ------------------------------------------------------------------------------ filters

def test_filter_alone_estimates_the_crosswind():
    """Fed by the sensor model along a flown trajectory (5.14 m/s crosswind, average
    turbulence), started with a zero wind estimate: from 30 s on, the estimate (5 s
    averages: the slow part of the 0.6 m/s Dryden gust cannot be told from a steady
    wind) is within 0.5 m/s of the true steady crosswind 90 % of the time, 95 % without
    turbulence, and its mean error is below 0.35 m/s. The yaw-gyro bias (Table 1: 0.229
    deg, not observable, docs/autopilot.md) alone is worth U0 x 0.229 deg = 0.25 m/s."""
    for kw, frac in ((dict(turbulence_level=0), 0.95), (dict(), 0.9), (dict(seed=2, sensor_seed=2), 0.9)):
        r = fly(Scenario(**kw))
        ap, out = replay(r)
        t = np.array([o[0] for o in out])
        wy = np.array([o[1][ap.lat.index["w_y"]] for o in out])
        err = wy - r.wind["wind_y_rwy"][0]
        assert abs(err[0]) > 5.0                        # started 5.14 m/s off
        after = err[t >= 30.0]
        avg = np.convolve(after, np.ones(50) / 50, mode="valid")
        assert np.mean(np.abs(avg) < 0.5) >= frac, (kw, np.abs(avg).max())
        assert abs(after.mean()) < 0.35, kw


def test_position_estimates_beat_the_raw_mls(run):
    """Estimated CG position errors (filtered, at the sample instants) below the errors of
    the raw preprocessed MLS position (eqs 76-79), in every axis, on the approach."""
    ap, out = replay(run)
    g = MlsGeometry.from_runway()
    est, raw = [], []
    for (t, m), o in zip(run.ap_inputs, out):
        if not (30.0 <= t <= 85.0):
            continue
        i = int(round((t - 0.05) / 0.05))        # the sample describes t - 0.05 s
        true = np.array([run.truth["x_rwy"][i], run.truth["y_rwy"][i], run.truth["z_rwy"][i]])
        raw.append(np.array(mls_position_runway(m["mls_range"], m["mls_azimuth"], m["mls_elevation"], g)) - true)
        est.append(np.array([o[2][4], o[1][5], o[2][5]]) * ap.U0 - true)
    est, raw = np.array(est), np.array(raw)
    rms_e = np.sqrt(np.mean(est ** 2, axis=0))
    rms_r = np.sqrt(np.mean(raw ** 2, axis=0))
    assert np.all(rms_e < rms_r), (rms_e, rms_r)
    # the noise, not the biases (which the MLS alone cannot reveal), is what goes down
    assert np.all(est.std(axis=0) < 0.5 * raw.std(axis=0)), (est.std(axis=0), raw.std(axis=0))


# --------------------------------------------------------------------- modes and paths

def _set_state(ap, y=0.0, psi=0.0, x=-3000.0, h=300.0, phi=0.0, theta=None, wy=0.0):
    Xl = np.zeros(len(ap.lat.states))
    Xo = np.zeros(len(ap.lon.states))
    Xl[0], Xl[1], Xl[5] = phi, psi, y / ap.U0
    Xl[ap.lat.index["w_y"]] = wy
    Xo[4], Xo[5] = x / ap.U0, -h / ap.U0
    if theta is not None:
        Xo[0] = theta - ap.theta0
    ap.lat.Xbar, ap.lon.Xbar = Xl, Xo
    ap.lat.X, ap.lon.X = Xl.copy(), Xo.copy()
    ap.eta_pred = ap._eta(Xl, Xo)
    ap.initialized = True
    return Xl, Xo


def test_eq111_engages_at_the_distance_it_predicts():
    ap = Autopilot()
    ratio = load_gains()["guidance"]["eq111_ratio"]
    psi = 30.0 * DEG
    d = gd.localizer_capture_distance(psi, ap.U0, ratio)
    assert d == pytest.approx(ap.U0 * abs(ratio) * psi)
    for y, engaged in ((-d - 0.5, False), (-d + 0.5, True), (d - 0.5, False)):  # last: diverging
        ap.reset()
        Xl, Xo = _set_state(ap, y=y, psi=psi, h=500.0, x=-5000.0)
        ap._modes(Xl, Xo)
        assert (ap.lat_mode == gd.LAT_CAPTURE) == engaged, y
    # in a crosswind the yaw error is measured from the crab heading
    ap.reset()
    Xl, Xo = _set_state(ap, y=-d + 0.5, psi=psi, h=500.0, x=-5000.0, wy=-5.14)
    e = ap._estimates(Xl, Xo)
    crab, _ = ap._crab(e, 0.0, -5.14)
    assert crab > 4.0 * DEG
    ap._modes(Xl, Xo)
    assert ap.lat_mode == gd.LAT_ARMED
    d_c = gd.localizer_capture_distance(psi - crab, ap.U0, ratio)
    ap.reset()
    Xl, Xo = _set_state(ap, y=-d_c + 0.5, psi=psi, h=500.0, x=-5000.0, wy=-5.14)
    ap._modes(Xl, Xo)
    assert ap.lat_mode == gd.LAT_CAPTURE


def test_eq111_in_the_closed_loop():
    """The flight engages where eq 111 says, and near the paper's 361 m for 30 deg. Flown
    with the paper's capture (no capture path: localizer_capture_bank 0), whose psi_cmd at
    the engagement is the crab heading eq 111 measures from; the path starts only after
    the engagement, which is the same in both."""
    run = fly(Scenario(autopilot_params={"localizer_capture_bank": 0.0}))
    lat = np.asarray(run.ap["lateral_mode"])
    k = int(np.argmax(lat > 0))
    y_eng = run.ap["y_est"][k]                   # the prediction output one step after
    ratio = load_gains()["guidance"]["eq111_ratio"]
    psi_rel = run.ap["psi_est"][k] - run.ap["psi_cmd"][k]
    assert abs(abs(y_eng) - run.scenario.airspeed * abs(ratio) * abs(psi_rel)) < 8.0
    assert 280.0 < abs(y_eng) < 400.0


def test_modes_switch_at_the_paper_thresholds():
    ap = Autopilot()
    gs = ap.gs
    for h, want in ((76.3, gd.LAT_TRACK), (76.1, gd.LAT_DECRAB)):
        ap.reset()
        Xl, Xo = _set_state(ap, h=h, x=-h / math.tan(gs))
        ap.lat_mode, ap.vert_mode = gd.LAT_TRACK, gd.VERT_GS_TRACK
        ap._modes(Xl, Xo)
        assert ap.lat_mode == want, h
    for h, want in ((45.1, gd.VERT_GS_TRACK), (44.9, gd.VERT_FLARE)):
        ap.reset()
        Xl, Xo = _set_state(ap, h=h, x=-h / math.tan(gs))
        ap.lat_mode, ap.vert_mode = gd.LAT_DECRAB, gd.VERT_GS_TRACK
        ap._modes(Xl, Xo)
        assert ap.vert_mode == want, h
    # radar altimeter: blended below 150 m, replaces the elevation below 10 m (latched)
    ap.reset()
    assert ap._select_gain_set(151.0, True, True) == "approach"
    assert ap._select_gain_set(149.0, True, True) == "blend"
    assert ap._select_gain_set(149.0, False, True) == "approach"
    assert ap._select_gain_set(10.1, True, True) == "blend"
    assert ap._select_gain_set(9.9, True, True) == "flare" and ap.radar_mode
    assert ap._select_gain_set(80.0, True, True) == "flare"
    # end of the flare path -> constant sink rate; gear on the runway -> touchdown
    ap.reset()
    x1 = ap.flare.x_1
    Xl, Xo = _set_state(ap, h=ap.flare.height(x1 + 1.0), x=x1 + 1.0)
    ap.lat_mode, ap.vert_mode = gd.LAT_DECRAB, gd.VERT_FLARE
    ap._modes(Xl, Xo)
    assert ap.vert_mode == gd.VERT_FINAL
    Xl, Xo = _set_state(ap, h=ap.kin.gear_offset(0.0, 0.09) - 0.01, x=x1 + 50.0, theta=0.09)
    ap._modes(Xl, Xo)
    assert ap.vert_mode == gd.VERT_TOUCHDOWN


def test_glideslope_capture_criterion():
    ap = Autopilot()
    ratio = load_gains()["guidance"]["gs_capture_ratio"]
    lead = ap.U0 * abs(ratio) * ap.gs            # level flight below a 6 deg glideslope
    assert 10.0 < lead < 60.0
    x = -4000.0
    for below, want in ((lead + 0.5, False), (lead - 0.5, True), (-5.0, True)):
        ap.reset()
        Xl, Xo = _set_state(ap, y=-300.0, psi=0.5, x=x, h=-x * math.tan(ap.gs) - below,
                            theta=ap.alpha0)             # level: theta = alpha0, gamma = 0
        ap.lat_mode, ap.vert_mode = gd.LAT_CAPTURE, gd.VERT_ALT_HOLD
        ap._modes(Xl, Xo)
        assert (ap.vert_mode == gd.VERT_GS_CAPTURE) == want, below


def test_flare_path():
    ap = Autopilot()
    f = ap.flare
    gs = 6.0 * DEG
    h_f = ap.params["flare_height"]
    assert f.x_f == pytest.approx(-h_f / math.tan(gs))
    assert f.height(f.x_f) == pytest.approx(h_f)
    assert f.slope(f.x_f) == pytest.approx(-math.tan(gs))
    assert f.slope(f.x_1) == pytest.approx(-0.64 / ap.U0)
    assert f.curvature(f.x_f + 1e-9) == pytest.approx(0.0, abs=1e-9)
    assert f.curvature(f.x_1 - 1e-9) == pytest.approx(0.0, abs=1e-9)
    assert f.monotonic()
    # continuous height and slope at both ends; the gear reaches the runway at the aim point
    for x in (f.x_f, f.x_1):
        assert f.height(x - 1e-6) == pytest.approx(f.height(x + 1e-6), abs=1e-5)
        assert f.slope(x - 1e-6) == pytest.approx(f.slope(x + 1e-6), abs=1e-6)
    aim = load_gains()["guidance"]["flare_aim_x"]
    assert f.height(aim) - f.gear_offset == pytest.approx(0.0, abs=1e-9)
    # the independent variable is the distance to the GPIP: the path does not move with time
    assert gd.FlarePath(h_f, gs, 0.64, aim, f.gear_offset, ap.U0).height(0.0) == f.height(0.0)


def test_glideslope_capture_path():
    """The capture path starts at the aircraft's height and flight path (no step) and
    converges to the glideslope; from below at the criterion its time constant is
    CAPTURE_TAU_RATIO of the exponential the aircraft is already on, and its initial
    flight-path rate e0dot (r - 2 tau)/tau^2 (r = e0/(-e0dot)): less than the
    exponential's, without overshoot, and 1.5 m reached sooner."""
    for e0, e0dot in ((32.0, -6.45), (-28.0, -7.0), (10.0, 2.0)):
        tau = gd.capture_time_constant(e0, e0dot)
        assert gd.CAPTURE_TAU_MIN <= tau <= gd.CAPTURE_TAU_MAX
        e, ed = gd.capture_offset(0.0, e0, e0dot, tau)
        assert (e, ed) == (e0, e0dot)
        e1, ed1 = gd.capture_offset(1e-6, e0, e0dot, tau)
        assert abs(e1 - e0) < 1e-4 and abs(ed1 - e0dot) < 1e-4
        h = 1e-5
        for t in (1.0, 5.0, 12.0):
            num = (gd.capture_offset(t + h, e0, e0dot, tau)[0] - gd.capture_offset(t - h, e0, e0dot, tau)[0]) / (2 * h)
            assert abs(num - gd.capture_offset(t, e0, e0dot, tau)[1]) < 1e-6
        assert abs(gd.capture_offset(10 * tau, e0, e0dot, tau)[0]) < 0.02 * abs(e0) + 0.05
    r = 40.0 / 6.45
    tau = gd.capture_time_constant(40.0, -6.45)
    assert tau == pytest.approx(gd.CAPTURE_TAU_RATIO * r)
    h = 1e-4
    acc0 = (gd.capture_offset(h, 40.0, -6.45, tau)[1] - gd.capture_offset(0.0, 40.0, -6.45, tau)[1]) / h
    assert acc0 == pytest.approx(-6.45 * (r - 2.0 * tau) / tau ** 2, rel=1e-3)
    assert 0.0 < acc0 < 6.45 / r                  # less than the exponential's 6.45 / r
    ts = np.arange(0.0, 60.0, 0.05)
    path = [gd.capture_offset(t, 40.0, -6.45, tau)[0] for t in ts]
    assert min(path) >= 0.0                       # no overshoot
    first = lambda p: next(t for t, e in zip(ts, p) if abs(e) < 1.5)
    assert first(path) < first([40.0 * math.exp(-t / r) for t in ts]) - 2.0


def test_decrab_schedule():
    s = [gd.decrab_fraction(t, 2.5, 1.0) for t in np.arange(0.0, 20.0, 0.1)]
    assert s[0] == 0.0 and all(b >= a for a, b in zip(s, s[1:])) and s[-1] > 0.99
    ds = np.diff(s) / 0.1
    assert ds[0] < 0.05 < max(ds)                # easy-on: starts with zero rate


# ----------------------------------------------------------------------- closed loop

def test_default_scenario_lands(run):
    f = run.figures()
    assert f["happened"]
    assert 330.0 < f["x"] < 520.0                # paper: 415.7 +- 34.5 m
    assert 0.2 < f["sink_rate"] < 1.2            # paper: 0.665 +- 0.26 m/s
    assert abs(f["y"]) < 4.0
    assert f["lateral_overshoot"] < 7.6          # paper: rarely above 7.6 m
    assert f["lateral_settling_time"] < 55.0     # paper: about 40 s
    assert f["glideslope_capture_time"] == f["capture_time"]   # simultaneous capture
    assert abs(f["phi"]) < 5.0 * DEG and abs(f["psi"]) < 2.0 * DEG
    assert not run.warnings


def test_crab_then_decrab(run):
    tr, ap = run.truth, run.ap
    lat = np.asarray(ap["lateral_mode"])
    track = (lat == gd.LAT_TRACK) & (run.t > 60.0)
    crab = math.asin(5.144 / 61.73)
    # crabbed into the wind (from the right: nose right), aerodynamic sideslip small
    assert abs(np.mean(tr["psi"][track]) - crab) < 1.2 * DEG
    assert abs(np.mean(tr["beta"][track])) < 1.0 * DEG
    assert abs(np.mean(ap["beta_cmd"][track]) + 5.144 / 61.73) < 0.01
    dec = lat == gd.LAT_DECRAB
    assert dec.any()
    k0 = int(np.argmax(dec))
    assert ap["height_est"][k0] <= 76.2 + 1.0
    # decrab: heading to the runway, roll into the wind (right wing down), bank within 5 deg
    assert abs(run.touchdown["psi"]) < 1.5 * DEG
    assert np.mean(tr["phi"][dec][-40:]) > 0.5 * DEG
    assert np.max(np.abs(ap["phi_cmd"][dec])) <= 5.0 * DEG + 1e-12


def test_flare_and_radar_switch_order(run):
    ap = run.ap
    vert = np.asarray(ap["vertical_mode"])
    radar = np.asarray(ap["radar_altimeter_active"]).astype(bool)
    k_r, k_f = int(np.argmax(radar)), int(np.argmax(vert >= gd.VERT_FLARE))
    # the flare engages at 45 m; the MLS elevation is used (blended with the radar, whose
    # bias it calibrates) down to 10 m, abeam the elevation antenna, inside the flare
    assert 0 < k_f < k_r
    assert ap["height_est"][k_f] <= 45.0 + 1.0
    assert 10.0 - 1.5 <= ap["height_est"][k_r] <= 10.0 + 0.5
    assert (vert == gd.VERT_FINAL).any()
    assert run.touchdown["happened"]


def test_strong_crosswind_decrab_keeps_the_bank_limit():
    r = fly(Scenario(wind_speed=20.0 * 1852 / 3600))
    ap = r.ap
    dec = np.asarray(ap["decrab_active"]).astype(bool)
    assert np.max(np.abs(ap["phi_cmd"][dec])) <= 5.0 * DEG + 1e-12
    assert np.max(np.abs(r.truth["phi"][dec])) < 6.5 * DEG
    assert r.touchdown["happened"] and abs(r.touchdown["y"]) < 5.0


SCENARIOS = {
    "no wind": dict(wind_speed=0.0, turbulence_level=0),
    "head wind": dict(wind_from=0.0),
    "tail wind, shear": dict(wind_from=math.pi, turbulence_level=0, shear_profile=1),
    "head wind, shear": dict(wind_from=0.0, turbulence_level=0, shear_profile=1),
    "cross from the left": dict(wind_from=-math.pi / 2),
    "quartering head, high": dict(wind_from=math.pi / 4, turbulence_level=2),
    "cross, high": dict(turbulence_level=2),
    "10 deg intercept": dict(intercept_deg=10.0),
    "40 deg intercept": dict(intercept_deg=40.0),
    "64.3 m/s": dict(airspeed=64.3),
    "no filter warm-up": dict(warmup=0.1),
    "master holds the outputs 0.1 s": dict(hold_autopilot_outputs=True),
    # capture from 44 m above the glideslope (a start that does not give a simultaneous
    # capture from below): the capture path keeps it smooth
    "glideslope from above": dict(wind_speed=5.14, start=dict(x0=-6069.2, y0=-978.3, height0=525.5,
                                                            psi0=30.0 * DEG)),
}
FAST = ("head wind", "tail wind, shear", "40 deg intercept", "master holds the outputs 0.1 s",
        "glideslope from above", "no filter warm-up")


def _lands(kw, x_max=600.0):
    r = fly(Scenario(**kw))
    f = r.figures()
    assert f["happened"], kw
    assert 250.0 < f["x"] < x_max, (kw, f["x"])
    assert 0.1 < f["sink_rate"] < 1.5, (kw, f["sink_rate"])
    assert abs(f["y"]) < 6.0, (kw, f["y"])
    assert f["lateral_overshoot"] < 10.0, (kw, f["lateral_overshoot"])
    assert abs(f["phi"]) < 6.0 * DEG, kw


@pytest.mark.parametrize("name", FAST)
def test_scenarios_land(name):
    _lands(SCENARIOS[name])


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in SCENARIOS if n not in FAST])
def test_more_scenarios_land(name):
    _lands(SCENARIOS[name])


@pytest.mark.slow
def test_tail_wind_capture_from_above_does_not_crash():
    """A known limitation (docs/autopilot.md sec. 12): 28 m above the glideslope at capture in
    a 10 kt tail wind, the 6 deg path needs less than idle thrust; the law captures too
    slowly and lands long, but it lands, wings level, on the centerline."""
    for turb in (0, 2):
        r = fly(Scenario(wind_from=math.pi, turbulence_level=turb,
                         start=dict(x0=-6069.2, y0=-978.3, height0=525.5, psi0=30.0 * DEG)))
        f = r.figures()
        assert f["happened"] and f["x"] > 0.0 and abs(f["y"]) < 5.0 and abs(f["phi"]) < 6 * DEG
        assert f["sink_rate"] < 5.0


@pytest.mark.slow
def test_touchdown_statistics_over_seeds():
    """The default scenario over 10 seeds (turbulence and sensor errors), against Table 2
    (which spans 20 wind conditions, so only loosely comparable)."""
    xs, vs = [], []
    for s in range(1, 11):
        f = fly(Scenario(seed=s, sensor_seed=s)).figures()
        xs.append(f["x"])
        vs.append(f["sink_rate"])
    assert 370.0 < np.mean(xs) < 470.0 and np.std(xs) < 60.0
    assert 0.4 < np.mean(vs) < 0.9 and np.std(vs) < 0.35


def test_rate_commands_stay_within_the_rate_limits_when_the_estimate_is_beyond_travel():
    """A robustness-campaign run sent rudder_rate_cmd 2.06 rad/s (limit 2.0) when the
    filter's rudder estimate lay beyond the rudder's travel: the travel clamp (room / T)
    was applied after the rate clamp."""
    ap = Autopilot()
    ac = ap.ac
    Xl, Xo = np.zeros(len(ap.lat.states)), np.zeros(len(ap.lon.states))
    Xl[6] = ac["rudder_max"] + 0.05                      # estimate beyond the travel
    Xo[8] = ac["stabilizer_min"] - ac["stabilizer_design"] - 0.05
    ul, uo = ap._limit(np.array([0.0, 5.0]), np.array([0.0, -5.0, 5.0]), Xl, Xo)
    assert abs(ul[1]) <= ac["rudder_rate_max"]
    assert abs(uo[1]) <= ac["stabilizer_rate_max"] and abs(uo[2]) <= ac["throttle_rate_max"]
    # inside the travel the command still stops the actuator at the limit within a sample
    Xl[6] = ac["rudder_max"] - 0.01
    ul, _ = ap._limit(np.array([0.0, 5.0]), np.array([0.0, 0.0, 0.0]), Xl, np.zeros(len(ap.lon.states)))
    assert ul[1] == pytest.approx(0.01 / ap.T)
