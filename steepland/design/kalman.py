"""The two constant-gain Kalman filters (paper Section III.B, eqs 80-92).

Filter state X = (x, W, b): the aircraft model's state (eq 20 or 37, the full 9-state
longitudinal model with x' and z'), the wind generator's state and the sensor biases.

    X' = A_f X + B_f u + E eta + G n,     A_f = [[A, D C_w, 0], [0, A_w, 0], [0, 0, 0]]

Measurements, linear in X after the preprocessing the runtime does (eqs 76-86), all
normalised by U0 like the states (y_k = C X_k + D_u u + v_k):

lateral (paper: "roll and yaw angles, the yaw rate and roll rate, the processed MLS y'
measurement and the processed body-mounted accelerometer F_y measurement"):
    phi_m            = phi + b_phi
    psi_m            = psi                                  (no yaw bias state: unobservable)
    p_m, r_m         = body rates = (c p - s r, s p + c r), c, s = cos, sin alpha0
    y_MLS / U0       = y'                                                   (eq 81)
    F_y / U0         = aerodynamic side force / (m U0) + b_fy/U0            (eq 84)
                     = (A_3. - A_31 e_phi + e_r) x + B_3. u + (D C_w)_3. W + b_fy/U0
longitudinal:
    theta_m - th0    = theta_p + b_theta
    q_m              = q
    x_MLS / U0       = x'          (eq 80, MLS x0 turned into runway x)
    z_MLS / U0       = z'          (eq 82)
    (f_xs - g sin g0)/U0 = (A_2. - a_21 e_th) x + B_2. u + (D C_w)_2. W + b_fx/U0   (eq 83)
    (f_zs + g cos g0)/U0 = (A_3. - e_q + g sin(g0)/U0 e_th) x + B_3. u + (D C_w)_3. W + b_fz/U0  (eq 85)
    airspeed (eq 86) = u' + (C_w)_1. W
    -h_baro / U0     = z' - b_baro/U0
    sink_baro/U0 - eta_z = A_z'. x                                          (eq 31)
    -(h_radar + d_gear)/U0 = z' - b_radar/U0

f_s are the body-axis accelerometer readings turned into stability axes (alpha0) and
less the trim specific force (g sin g0, 0, -g cos g0). Eqs 83-85 add the gravity the
body axes feel on the left-hand side and carry it (and the kinematic -r, -q terms) on
the right; the forms above cancel the same terms on both sides, so they need neither
the attitude estimates nor the eta_la, eta_3 terms (docs/autopilot.md).

Steady-state gains: the a-priori covariance P of the discrete Riccati equation,
F = P C' (C P C' + R)^-1, split into F_x, F_w, F_b of eqs 90-92. The filter's error
dynamics are X~_k+1 = Phi (I - F C) X~_k (eigenvalues reported).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import scipy.linalg

from ..analysis.linear_models import G0
from .discretize import discretize, process_noise
from .lqr import DesignError
from .models import THRUST_UNIT, DesignPoint

DEG = math.pi / 180.0

LAT_BIASES = ("b_phi", "b_fy")
LAT_MEAS = ("phi", "psi", "p_b", "r_b", "y", "fy")
LON_BIASES = ("b_theta", "b_fx", "b_fz", "b_baro", "b_radar")
LON_MEAS = ("theta", "q", "x", "z", "fx", "fz", "airspeed", "baro_h", "baro_sink", "radar")

#: measurement sets of the longitudinal filter: (used channels, bias states frozen)
LON_GAIN_SETS = {
    # MLS elevation and barometric altitude; the radar bias is not observable: frozen
    "approach": (("theta", "q", "x", "z", "fx", "fz", "airspeed", "baro_h", "baro_sink"), ("b_radar",)),
    # radar blended in below radar_blend_height: its bias is calibrated against the MLS
    "blend": (LON_MEAS, ()),
    # MLS elevation no longer used (before the flare): height from radar and baro, whose
    # biases keep their calibrated values (with no absolute height they are unobservable)
    "flare": (("theta", "q", "x", "fx", "fz", "airspeed", "baro_h", "baro_sink", "radar"),
              ("b_baro", "b_radar")),
}
LAT_GAIN_SETS = {"approach": (LAT_MEAS, ())}


@dataclass
class FilterModel:
    name: str
    states: tuple[str, ...]
    n_x: int                  # aircraft states
    n_w: int                  # wind states
    A: np.ndarray             # continuous A_f
    B: np.ndarray             # B_f (controls)
    E: np.ndarray             # eta input (aircraft rows)
    G: np.ndarray             # noise input (unit intensity)
    C: np.ndarray
    Du: np.ndarray
    meas: tuple[str, ...]
    sigma: np.ndarray         # measurement 1-sigma (normalised units)
    T: float
    Phi: np.ndarray = None
    Gamma: np.ndarray = None
    Psi: np.ndarray = None
    Qd: np.ndarray = None
    Phi_half: np.ndarray = None   # the same over T/2 (the commands change mid-sample when the
    Gamma_half: np.ndarray = None  # master passes the autopilot's outputs on at its step end)
    Psi_half: np.ndarray = None
    extra: dict = field(default_factory=dict)

    def index(self, name: str) -> int:
        return self.states.index(name)


@dataclass
class GainSet:
    name: str
    meas_used: tuple[str, ...]
    frozen: tuple[str, ...]
    F: np.ndarray             # (n_states, n_meas) over ALL channels, zero columns when unused
    P: np.ndarray             # a-priori covariance (frozen rows/columns zero)
    eig: np.ndarray           # eigenvalues of Phi (I - F C) on the estimated states
    Qd: np.ndarray | None = None  # the process noise this set was designed with (q_factor applied)
    sigma: np.ndarray | None = None  # the measurement 1-sigma this set was designed with (sigma_factor applied)


def _discretise(fm: FilterModel) -> FilterModel:
    n = fm.A.shape[0]
    d = discretize(fm.A, fm.B, np.zeros((n, 0)), np.zeros((0, 0)), fm.T)
    fm.Phi, fm.Gamma = d.Phi, d.Gamma
    fm.Psi = d.Psi @ fm.E
    h = discretize(fm.A, fm.B, np.zeros((n, 0)), np.zeros((0, 0)), fm.T / 2.0)
    fm.Phi_half, fm.Gamma_half, fm.Psi_half = h.Phi, h.Gamma, h.Psi @ fm.E
    fm.Qd = process_noise(fm.A, fm.G, np.eye(fm.G.shape[1]), fm.T)
    return fm


def _with_input_noise(G: np.ndarray, B: np.ndarray, sigmas) -> np.ndarray:
    """Add white noise at the control inputs (psd per control, given as deg/s per sqrt(Hz)
    in the configuration, i.e. deg^2/s of position): the actuators' unmodelled lags and
    limits, and the classical loop-transfer-recovery device that brings the filtered
    loop's margins at the plant input toward the state-feedback law's."""
    if not sigmas:
        return G
    q = np.array([float(v) * DEG for v in sigmas])
    return np.hstack([G, B * q[None, :]])


def _with_rudder_moment_noise(G: np.ndarray, A: np.ndarray, i_rudder: int, sigma_deg) -> np.ndarray:
    """Add a white noise on the rudder's effect rows (the column of A that the rudder
    position drives: side force, roll and yaw moments), as if the rudder position carried
    a white error of sigma_deg deg per sqrt(Hz) that does not integrate into the rudder
    state. The loop-transfer-recovery noise on the rudder-rate input (input_dps) also
    reaches those rows, but through the rudder state, which then may leave the integral of
    the commands and hide a steady sideslip (docs/autopilot.md 7.9, 7.10)."""
    if sigma_deg is None or float(sigma_deg) == 0.0:
        return G
    col = A[:, i_rudder].copy()
    col[i_rudder] = 0.0
    return np.hstack([G, col[:, None] * float(sigma_deg) * DEG])


def _bias_states(f: dict, allowed: tuple[str, ...]) -> tuple[str, ...]:
    names = tuple(f.get("bias_states", allowed))
    bad = [b for b in names if b not in allowed]
    if bad:
        raise ValueError(f"unknown bias states {bad}; known: {allowed}")
    return tuple(b for b in allowed if b in names)      # in the canonical order


def _augmented(ax, nb: int):
    """The filter's model matrices over (aircraft states, wind states, nb bias states):
    the wind drives the aircraft through D C_w, the biases are constants here (their
    drift enters through the process noise)."""
    nx, nw = len(ax.states), len(ax.wind_states)
    N = nx + nw + nb
    A = np.zeros((N, N))
    A[:nx, :nx] = ax.A
    A[:nx, nx:nx + nw] = ax.DCw
    A[nx:nx + nw, nx:nx + nw] = ax.Aw
    B = np.zeros((N, ax.B.shape[1]))
    B[:nx] = ax.B
    E = np.zeros((N, nx))
    E[:nx] = np.eye(nx)
    return A, B, E


def lateral_filter_model(dp: DesignPoint, cfg: dict) -> FilterModel:
    ax = dp.lat
    f = cfg["lateral"]["filter"]
    U0 = dp.U0
    biases = _bias_states(f, LAT_BIASES)
    nx, nw, nb = len(ax.states), len(ax.wind_states), len(biases)
    N = nx + nw + nb
    A, B, E = _augmented(ax, nb)
    pr = f["process"]
    q_x = [pr["phi"], pr["psi"], pr["beta"], pr["p"], pr["r"], pr["y"], pr["delta_R"]]
    tau_b = pr["bias_time_scale_s"]
    sig = {"b_phi": pr["bias_phi_deg"] * DEG, "b_fy": pr["bias_fy_mps2"]}
    nnw = ax.Bw.shape[1]
    G = np.zeros((N, nx + nnw + nb))
    G[:nx, :nx] = np.diag(np.sqrt(q_x))
    G[nx:nx + nw, nx:nx + nnw] = ax.Bw
    ib = {name: nx + nw + i for i, name in enumerate(biases)}
    for i, name in enumerate(biases):
        G[ib[name], nx + nnw + i] = sig[name] / math.sqrt(tau_b)
    iphi, ipsi, ibeta, ip, ir, iy = (ax.index(k) for k in ("phi", "psi", "beta", "p", "r", "y'"))
    a0 = dp.alpha0
    c, s = math.cos(a0), math.sin(a0)
    C = np.zeros((len(LAT_MEAS), N))
    Du = np.zeros((len(LAT_MEAS), ax.B.shape[1]))
    C[0, iphi] = 1.0
    if "b_phi" in ib:
        C[0, ib["b_phi"]] = 1.0
    C[1, ipsi] = 1.0
    C[2, ip], C[2, ir] = c, -s
    C[3, ip], C[3, ir] = s, c
    C[4, iy] = 1.0
    C[5, :nx] = ax.A[ibeta, :]
    C[5, iphi] -= ax.A[ibeta, iphi]        # gravity
    C[5, ir] += 1.0                         # kinematic -r of the beta-dot row
    C[5, nx:nx + nw] = ax.DCw[ibeta, :]
    if "b_fy" in ib:
        C[5, ib["b_fy"]] = 1.0 / U0
    Du[5, :] = ax.B[ibeta, :]
    m = f["measurement"]
    sigma = np.array([m["phi_deg"] * DEG, m["psi_deg"] * DEG, m["p_dps"] * DEG, m["r_dps"] * DEG,
                      m["y_m"] / U0, m["fy_mps2"] / U0])
    states = ax.states + ax.wind_states + biases
    G = _with_input_noise(G, B, f["process"].get("input_dps", None))
    G = _with_rudder_moment_noise(G, A, ax.index("delta_R"), f["process"].get("rudder_moment_noise_deg", None))
    fm = FilterModel("lateral", states, nx, nw, A, B, E, G, C, Du, LAT_MEAS, sigma,
                     float(cfg["design"]["sample_time"]))
    return _discretise(fm)


def longitudinal_filter_model(dp: DesignPoint, cfg: dict) -> FilterModel:
    ax = dp.lon
    f = cfg["longitudinal"]["filter"]
    U0, g0 = dp.U0, dp.gamma0
    biases = _bias_states(f, LON_BIASES)
    nx, nw, nb = len(ax.states), len(ax.wind_states), len(biases)
    N = nx + nw + nb
    A, B, E = _augmented(ax, nb)
    pr = f["process"]
    q_x = [pr["theta"], pr["u"], pr["alpha"], pr["q"], pr["x"], pr["z"], pr["delta_T"],
           pr["delta_th"], pr["delta_s"]]
    tau_b = pr["bias_time_scale_s"]
    sig = {"b_theta": pr["bias_theta_deg"] * DEG, "b_fx": pr["bias_fx_mps2"], "b_fz": pr["bias_fz_mps2"],
           "b_baro": pr["bias_baro_m"], "b_radar": pr["bias_radar_m"]}
    nnw = ax.Bw.shape[1]
    G = np.zeros((N, nx + nnw + nb))
    G[:nx, :nx] = np.diag(np.sqrt(q_x))
    G[nx:nx + nw, nx:nx + nnw] = ax.Bw
    for i, name in enumerate(biases):
        G[nx + nw + i, nx + nnw + i] = sig[name] / math.sqrt(tau_b)
    ith, iu, ial, iq, ixp, izp = (ax.index(k) for k in ("theta_p", "u'", "alpha", "q", "x'", "z'"))
    ib = {name: nx + nw + i for i, name in enumerate(biases)}
    C = np.zeros((len(LON_MEAS), N))
    Du = np.zeros((len(LON_MEAS), ax.B.shape[1]))
    C[0, ith] = 1.0
    if "b_theta" in ib:
        C[0, ib["b_theta"]] = 1.0
    C[1, iq] = 1.0
    C[2, ixp] = 1.0
    C[3, izp] = 1.0
    C[4, :nx] = ax.A[iu, :]
    C[4, ith] -= ax.A[iu, ith]                 # gravity along x_s (a_l21 theta_p)
    C[4, nx:nx + nw] = ax.DCw[iu, :]
    if "b_fx" in ib:
        C[4, ib["b_fx"]] = 1.0 / U0
    Du[4, :] = ax.B[iu, :]
    C[5, :nx] = ax.A[ial, :]
    C[5, iq] -= 1.0                            # kinematic q of the alpha-dot row
    C[5, ith] += G0 * math.sin(g0) / U0        # gravity along z_s: -g sin(g0) theta_p
    C[5, nx:nx + nw] = ax.DCw[ial, :]
    if "b_fz" in ib:
        C[5, ib["b_fz"]] = 1.0 / U0
    Du[5, :] = ax.B[ial, :]
    C[6, iu] = 1.0
    C[6, nx:nx + nw] = ax.Cw[0, :]
    C[7, izp] = 1.0
    if "b_baro" in ib:
        C[7, ib["b_baro"]] = -1.0 / U0
    C[8, :nx] = ax.A[izp, :]
    C[9, izp] = 1.0
    if "b_radar" in ib:
        C[9, ib["b_radar"]] = -1.0 / U0
    m = f["measurement"]
    sigma = np.array([m["theta_deg"] * DEG, m["q_dps"] * DEG, m["x_m"] / U0, m["z_m"] / U0,
                      m["fx_mps2"] / U0, m["fz_mps2"] / U0, m["airspeed_mps"] / U0, m["baro_h_m"] / U0,
                      m["baro_sink_mps"] / U0, m["radar_m"] / U0])
    states = ax.states + ax.wind_states + biases
    G = _with_input_noise(G, B, f["process"].get("input_dps", None))
    fm = FilterModel("longitudinal", states, nx, nw, A, B, E, G, C, Du, LON_MEAS, sigma,
                     float(cfg["design"]["sample_time"]), extra={"thrust_unit": THRUST_UNIT})
    return _discretise(fm)


def steady_state_gain(fm: FilterModel, name: str, meas_used, frozen=(), q_factor=None,
                      sigma_factor=None) -> GainSet:
    """Steady-state Kalman gain for a subset of the channels; frozen states (biases that
    this set cannot observe) get zero gain and keep their estimates. q_factor {state:
    factor} scales the process noise of those (random-walk bias) states for this set
    only: a bias believed to change faster is re-calibrated against the latest data.
    sigma_factor {channel: factor} scales a channel's measurement noise for this set only
    (a noise proportional to the measured value, in a flight phase where that value is
    small)."""
    frozen = tuple(b for b in frozen if b in fm.states)
    sel = [fm.meas.index(m) for m in meas_used]
    keep = [i for i, s in enumerate(fm.states) if s not in frozen]
    Qfull = fm.Qd.copy()
    for state, factor in (q_factor or {}).items():
        if state in fm.states:
            i = fm.states.index(state)
            Qfull[i, i] *= float(factor)
    Phi = fm.Phi[np.ix_(keep, keep)]
    C = fm.C[np.ix_(sel, keep)]
    Qd = Qfull[np.ix_(keep, keep)]
    sigma = fm.sigma.copy()
    for channel, factor in (sigma_factor or {}).items():
        sigma[fm.meas.index(channel)] *= float(factor)
    R = np.diag(sigma[sel] ** 2)
    try:
        P = scipy.linalg.solve_discrete_are(Phi.T, C.T, Qd, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise DesignError(f"{fm.name} filter, gain set {name!r}: no stabilizing filter gain (the discrete Riccati "
                          f"equation has no stabilizing solution: {exc}); a state may be unobservable "
                          f"from {', '.join(meas_used)} with no process noise on it") from None
    P = 0.5 * (P + P.T)
    Fr = P @ C.T @ np.linalg.inv(C @ P @ C.T + R)
    N = len(fm.states)
    F = np.zeros((N, len(fm.meas)))
    F[np.ix_(keep, sel)] = Fr
    Pf = np.zeros((N, N))
    Pf[np.ix_(keep, keep)] = P
    eig = np.linalg.eigvals(Phi @ (np.eye(len(keep)) - Fr @ C))
    if not float(np.max(np.abs(eig))) < 1.0:
        raise DesignError(f"{fm.name} filter, gain set {name!r}: no stabilizing filter gain: the error dynamics keep "
                          f"an eigenvalue of modulus {float(np.max(np.abs(eig))):.6g} >= 1")
    return GainSet(name, tuple(meas_used), tuple(frozen), F, Pf, eig, Qfull, sigma)


def filter_gains(fm: FilterModel, sets: dict, q_factors: dict | None = None,
                 sigma_factors: dict | None = None) -> dict[str, GainSet]:
    q_factors, sigma_factors = q_factors or {}, sigma_factors or {}
    return {name: steady_state_gain(fm, name, used, frozen, q_factors.get(name), sigma_factors.get(name))
            for name, (used, frozen) in sets.items()}


def flare_sigma_factors(cfg: dict, dp: DesignPoint) -> dict[str, dict[str, float]]:
    """Measurement-noise factors of the longitudinal flare set: the baro sink rate's noise is
    multiplicative (eq 75, (1 + e) x the true sink rate, the sensor FMU's model), its
    configured sigma holds at the design point's sink rate U0 sin(-gamma0), and with
    longitudinal.filter.measurement.baro_sink_flare_sink_rate_mps the flare set weights it
    at that sink rate instead (the design file: 0.64 m/s). Measured (docs/autopilot.md sec.
    8.2): the flare's sink-estimate bias (+0.056 m/s in calm air, the ground-effect lift the
    filter's model lacks) falls to +0.0035 m/s; with the flare's gust feed-forward low-passed
    over 1 s the no-turbulence spread of Table 2 falls from 16.3 to 7.8 m. Without the key
    the flare set keeps the approach's sigma."""
    m = cfg["longitudinal"]["filter"]["measurement"]
    sink = m.get("baro_sink_flare_sink_rate_mps")
    if sink is None:
        return {}
    nominal = dp.U0 * math.sin(-dp.gamma0)
    if not 0.0 < float(sink) <= nominal:
        raise ValueError(f"longitudinal.filter.measurement.baro_sink_flare_sink_rate_mps = {sink!r}: "
                         f"outside (0, {nominal:.3f}] m/s (the design point's sink rate)")
    return {"flare": {"baro_sink": float(sink) / nominal}}


def blend_bias_factors(cfg: dict) -> dict[str, dict[str, float]]:
    """Process-noise factors of the longitudinal blend set: the radar and baro biases are
    random walks on bias_time_scale_s in the approach, on blend_bias_time_scale_s while
    the radar is blended in, so that their calibration rests on the MLS height of the
    last seconds before the switch, where the MLS elevation bias (a height error
    proportional to the distance to the elevation antenna) is smallest."""
    pr = cfg["longitudinal"]["filter"]["process"]
    tau = pr.get("blend_bias_time_scale_s")
    if tau is None:
        return {}
    f = float(pr["bias_time_scale_s"]) / float(tau)
    return {"blend": {"b_radar": f, "b_baro": f}}
