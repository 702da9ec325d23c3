"""The digital LQR guidance and control law of eq 109 for both axes.

Lateral (eq 20, 7 states): desired-path model A_z = A (eq 112), so the desired path z
does not enter the error dynamics and H_z = 0; d = (W, zeta - eta).

Longitudinal (eqs 118-120, 8 states, x' removed, h_gs = z' + tan(g0) x'): the desired
path model A_zl is the kinematic one ("the model given in [11]" with the change of
eq 120): z1' = z4 (theta-dot = q), z6' = -sec(g0) z1 + sec(g0) z3 + zeta6 (eq 120), the
other rows zeta_i = z_i' (so that zeta_l2 = z_l2' as eq 116 has it). Then (A - A_z) z
enters the error dynamics and H_z is the feed-forward of the desired path's trim:
d = (W, z, zeta - eta). Between samples z_k+1 = Phi_z z_k + Psi_z (zeta_k - eta_k)
(eq 113 with the design's disturbance model); within a sample z is held (eq 93).

Weights: Bryson's rule from steepland/data/autopilot_design.toml, plus the paper's
"non-zero weight on the cross-runway velocity" (the y' row of A) and, in the same
spirit, a weight on the rate of the glideslope error (the h_gs row of A).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .cost import SampledCost, sampled_cost
from .lqr import TrackingGains, tracking_gains
from .models import Axis, DesignPoint

DEG = math.pi / 180.0


@dataclass
class AxisLaw:
    name: str
    axis: Axis
    Q: np.ndarray
    R: np.ndarray
    Az: np.ndarray
    cost: SampledCost
    gains: TrackingGains
    He: np.ndarray
    Hw: np.ndarray
    Hz: np.ndarray
    Hzeta: np.ndarray
    Phi_z: np.ndarray
    Psi_z: np.ndarray
    Hw_optimal: np.ndarray | None = None   # the optimal wind feed-forward before gust_feedforward

    @property
    def closed_loop_eigenvalues(self) -> np.ndarray:
        return np.linalg.eigvals(self.gains.closed_loop)


def _bryson(value: float, scale: float = 1.0) -> float:
    """1/(max deviation)^2 in model units; 0 means no weight."""
    v = float(value) * scale
    return 0.0 if v == 0.0 else 1.0 / (v * v)


def lateral_weights(dp: DesignPoint, cfg: dict, overrides: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Q, R of the lateral law from [lateral.weights] and [lateral.control]; overrides: weights
    that replace some of [lateral.weights] (the phase laws' [lateral.decrab_weights],
    [lateral.track_weights])."""
    w = {**cfg["lateral"]["weights"], **(overrides or {})}
    c = cfg["lateral"]["control"]
    U0 = dp.U0
    ax = dp.lat
    q = [_bryson(w["phi_deg"], DEG), _bryson(w["psi_deg"], DEG), _bryson(w["beta_deg"], DEG),
         _bryson(w["p_dps"], DEG), _bryson(w["r_dps"], DEG), _bryson(w["y_m"], 1.0 / U0),
         _bryson(w["delta_R_deg"], DEG)]
    Q = np.diag(q)
    cy = ax.A[ax.index("y'"), :]           # y'-dot = beta + cos(g0) psi - sin(a0) phi (eq 13)
    Q = Q + _bryson(w["ydot_mps"], 1.0 / U0) * np.outer(cy, cy)
    R = np.diag([_bryson(c["delta_A_deg"], DEG), _bryson(c["delta_R_dot_dps"], DEG)])
    return Q, R


def longitudinal_weights(dp: DesignPoint, cfg: dict, overrides: dict | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Q, R of the longitudinal law from [longitudinal.weights] and [longitudinal.control];
    overrides: weights that replace some of [longitudinal.weights] (the glideslope track law's
    [longitudinal.track_weights])."""
    w = {**cfg["longitudinal"]["weights"], **(overrides or {})}
    c = cfg["longitudinal"]["control"]
    U0 = dp.U0
    ax = dp.lon3d
    q = [_bryson(w["theta_deg"], DEG), _bryson(w["u_mps"], 1.0 / U0), _bryson(w["alpha_deg"], DEG),
         _bryson(w["q_dps"], DEG), _bryson(w["h_m"], 1.0 / U0), _bryson(w["delta_T_kN"]),
         _bryson(w["delta_th_deg"], DEG), _bryson(w["delta_s_deg"], DEG)]
    Q = np.diag(q)
    ch = ax.A[ax.index("h_gs"), :]
    Q = Q + _bryson(w["hdot_mps"], 1.0 / U0) * np.outer(ch, ch)
    R = np.diag([_bryson(c["delta_e_deg"], DEG), _bryson(c["delta_s_dot_dps"], DEG),
                 _bryson(c["delta_th_dot_dps"], DEG)])
    return Q, R


def longitudinal_Az(dp: DesignPoint) -> np.ndarray:
    ax = dp.lon3d
    n = len(ax.states)
    Az = np.zeros((n, n))
    Az[ax.index("theta_p"), ax.index("q")] = 1.0
    sec = 1.0 / math.cos(dp.gamma0)
    Az[ax.index("h_gs"), ax.index("theta_p")] = -sec
    Az[ax.index("h_gs"), ax.index("alpha")] = sec
    return Az


def _int_expm(Az: np.ndarray, T: float) -> tuple[np.ndarray, np.ndarray]:
    n = Az.shape[0]
    M = np.zeros((2 * n, 2 * n))
    M[:n, :n] = Az
    M[:n, n:] = np.eye(n)
    E = scipy.linalg.expm(M * T)
    return E[:n, :n], E[:n, n:]


def design_axis(name: str, ax: Axis, Q, R, Az, T: float, with_z: bool) -> AxisLaw:
    n, nw = len(ax.states), len(ax.wind_states)
    blocks = [ax.DCw]
    if with_z:
        blocks.append(ax.A - Az)
    blocks.append(-np.eye(n))
    G = np.hstack(blocks)
    nd = G.shape[1]
    Ad = np.zeros((nd, nd))
    Ad[:nw, :nw] = ax.Aw                     # z, zeta - eta held within the sample
    cost = sampled_cost(ax.A, ax.B, G, Ad, Q, R, T)
    Phi_z, Psi_z = _int_expm(Az, T)
    Phi_d = cost.Phi_d_hold.copy()
    if with_z:
        iz, izeta = slice(nw, nw + n), slice(nw + n, nw + 2 * n)
        Phi_d[iz, iz] = Phi_z
        Phi_d[iz, izeta] = Psi_z            # eq 113
    gains = tracking_gains(cost.Phi, cost.Gamma, cost.Gamma_d, Phi_d, cost.Q, cost.R, cost.M,
                           cost.N, cost.S, name=f"{name} control law")
    Hd = gains.Hd
    m = ax.B.shape[1]
    Hw = Hd[:, :nw]
    if with_z:
        Hz = Hd[:, nw:nw + n]
        Hzeta = Hd[:, nw + n:]
    else:
        Hz = np.zeros((m, n))
        Hzeta = Hd[:, nw:]
    # u = -He e - Hd d with d's last block zeta - eta entering as -I: eq 109 carries
    # "- H_zeta (zeta - eta)", the same sign convention, nothing to flip.
    return AxisLaw(name, ax, Q, R, Az, cost, gains, gains.He, Hw, Hz, Hzeta, Phi_z, Psi_z)


def design_laws(dp: DesignPoint, cfg: dict) -> dict[str, AxisLaw]:
    T = float(cfg["design"]["sample_time"])
    Ql, Rl = lateral_weights(dp, cfg)
    lat = design_axis("lateral", dp.lat, Ql, Rl, dp.lat.A.copy(), T, with_z=False)
    Qg, Rg = longitudinal_weights(dp, cfg)
    lon = design_axis("longitudinal_3d", dp.lon3d, Qg, Rg, longitudinal_Az(dp), T, with_z=True)
    laws = {"lateral": lat, "longitudinal": lon}
    # the phase laws: the same model and paths, some weights replaced. From the decrab on
    # (docs/autopilot.md 7.10) a tighter roll rate against the roll gusts near the ground; in
    # localizer track, once the capture path is flown in (7.13), a tighter offset against the
    # turbulence
    # in glideslope track (7.16) a tighter glideslope error against the slow downdrafts
    phases = (("lateral", "decrab_weights", "lateral_decrab", lateral_weights, dp.lat, dp.lat.A.copy(), False),
              ("lateral", "track_weights", "lateral_track", lateral_weights, dp.lat, dp.lat.A.copy(), False),
              ("longitudinal", "track_weights", "longitudinal_track", longitudinal_weights, dp.lon3d,
               longitudinal_Az(dp), True))
    for key, table, law_name, weights, ax, Az, with_z in phases:
        over = cfg[key].get(table)
        if not over:
            continue
        unknown = sorted(set(over) - set(cfg[key]["weights"]))
        if unknown:
            raise ValueError(f"design configuration: [{key}.{table}] {unknown}: not keys of "
                             f"[{key}.weights] ({', '.join(cfg[key]['weights'])})")
        Qp, Rp = weights(dp, cfg, over)
        laws[law_name] = design_axis(law_name, ax, Qp, Rp, Az, T, with_z=with_z)
    for law, key in ((law, name.split("_")[0]) for name, law in laws.items()):
        k = float(cfg[key].get("gust_feedforward", 1.0))
        law.Hw_optimal = law.Hw.copy()
        if k != 1.0:          # scale the optimal feed-forward of the gust states (not the steady wind)
            gust = [i for i, s in enumerate(law.axis.wind_states) if not s.startswith("w_")]
            law.Hw[:, gust] *= k
    return laws
