"""Design-time constants of the guidance (desired-path models, eqs 112-121), so that the
runtime needs only numpy matrix-vector products.

* steady-sideslip map (decrab): with p = r = 0 and beta-dot = p-dot = r-dot = 0, the
  aerodynamic sideslip beta_a = beta + beta_w fixes bank, aileron and rudder linearly:
  (phi, delta_A, delta_R) = K_slip beta_a (rows 3-5 of eq 20; beta and beta_w enter them
  only through beta_a, because D = the aerodynamic columns of A);
* rate kinematics: (p, r) = K_rates (phi-dot, psi-dot) (eqs 4-5 inverted);
* longitudinal equilibrium: the steady flight on a path of a given h_gs rate with the
  desired u': unknowns v = (theta_p, alpha, delta_T, delta_s) with q = 0, delta_e = 0
  (the stabilizer is the trim surface) and delta_th = delta_T a/k (engine at rest):
      M v = (0, 0, 0, h_gs_rate_d) - a_u u'_d - (D C_w)_rows W - eta_rows
  for the u'-dot, alpha-dot, q-dot and h_gs-dot rows of the 3D model.
"""

from __future__ import annotations

import numpy as np

from .models import DesignPoint


def sideslip_map(dp: DesignPoint) -> np.ndarray:
    ax = dp.lat
    A, B = ax.A, ax.B
    ib, ip, ir, iphi, idr = (ax.index(k) for k in ("beta", "p", "r", "phi", "delta_R"))
    rows = [ib, ip, ir]
    M = np.column_stack([A[rows, iphi], B[rows, 0], A[rows, idr]])
    rhs = -A[rows, ib]
    return np.linalg.solve(M, rhs)          # (phi, delta_A, delta_R) per rad of beta_a


def rate_map(dp: DesignPoint) -> np.ndarray:
    ax = dp.lat
    A = ax.A
    iphi, ipsi, ip, ir = (ax.index(k) for k in ("phi", "psi", "p", "r"))
    K = np.array([[A[iphi, ip], A[iphi, ir]], [A[ipsi, ip], A[ipsi, ir]]])
    return np.linalg.inv(K)


def longitudinal_equilibrium(dp: DesignPoint) -> dict:
    ax = dp.lon3d
    A, DCw = ax.A, ax.DCw
    idx = {k: ax.index(k) for k in ax.states}
    rows = [idx["u'"], idx["alpha"], idx["q"], idx["h_gs"]]
    a_eng = -A[idx["delta_T"], idx["delta_T"]]
    k_eng = A[idx["delta_T"], idx["delta_th"]]
    S = np.zeros((len(ax.states), 4))
    S[idx["theta_p"], 0] = 1.0
    S[idx["alpha"], 1] = 1.0
    S[idx["delta_T"], 2] = 1.0
    S[idx["delta_th"], 2] = a_eng / k_eng
    S[idx["delta_s"], 3] = 1.0
    M = A[rows, :] @ S
    return {
        "rows": rows,
        "M_inv": np.linalg.inv(M),
        "S": S,                                 # x = S v + e_u' u'_d
        "a_u": A[rows, idx["u'"]],
        "DCw": DCw[rows, :],
    }
