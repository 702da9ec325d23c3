"""Optimal sampled-data tracking law of eq 109.

Discrete problem (eqs 94-95, 103): minimise sum e_k' Q^ e_k + u_k' R^ u_k
+ 2 (e_k' N^ d_k + e_k' M^ u_k + d_k' S^ u_k) subject to

    e_k+1 = Phi e_k + Gamma u_k + Gamma_d d_k,      d_k+1 = Phi_d d_k,

d = (W, z, zeta - eta) the disturbances (wind generator, desired path, its driving
term). With the value function e'P e + 2 e'P_ed d + d'(.)d:

* P: the discrete Riccati equation with the cross term M^ (scipy's solve_discrete_are
  with s = M^); H_e = (R^ + Gamma'P Gamma)^-1 (Gamma'P Phi + M^');
* P_ed: the Stein equation P_ed = N^ - H_e'S^' + A_c'P Gamma_d + A_c'P_ed Phi_d,
  A_c = Phi - Gamma H_e (solvable because |eig(A_c)| < 1 and |eig(Phi_d)| <= 1; the
  H_d-terms cancel by the optimality condition);
* H_d = (R^ + Gamma'P Gamma)^-1 (Gamma'P Gamma_d + Gamma'P_ed Phi_d + S^'),

so u_k = -H_e e_k - H_d d_k, which split into the columns of W, z and zeta - eta is
eq 109: u_k = -H_e (x_k - z_k) - H_w W_k - H_z z_k - H_zeta (zeta_k - eta_k).
The random-walk and integrator parts of Phi_d make the feed-forward the one that is
optimal against persistent disturbances (steady wind, a constant desired path).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg


class DesignError(ValueError):
    """The design cannot be made: no stabilizing control or filter gain (the message says
    which axis and why)."""


@dataclass
class TrackingGains:
    He: np.ndarray
    Hd: np.ndarray
    P: np.ndarray
    P_ed: np.ndarray
    closed_loop: np.ndarray     # Phi - Gamma He


def tracking_gains(Phi, Gamma, Gamma_d, Phi_d, Qh, Rh, Mh, Nh, Sh, name: str = "law") -> TrackingGains:
    """Raises DesignError naming `name` if there is no stabilizing gain (the Riccati
    equation has no stabilizing solution, or its gain leaves an eigenvalue on or outside
    the unit circle)."""
    Phi, Gamma, Gamma_d, Phi_d = (np.asarray(a, float) for a in (Phi, Gamma, Gamma_d, Phi_d))
    try:
        P = scipy.linalg.solve_discrete_are(Phi, Gamma, Qh, Rh, s=Mh)
    except (np.linalg.LinAlgError, ValueError) as exc:
        raise DesignError(f"{name}: no stabilizing LQR gain (the discrete Riccati equation has no "
                          f"stabilizing solution: {exc}); an unstable mode may be uncontrollable with "
                          f"these inputs, or a weight or control weight is zero where it must not be") from None
    P = 0.5 * (P + P.T)
    K = Rh + Gamma.T @ P @ Gamma
    He = np.linalg.solve(K, Gamma.T @ P @ Phi + Mh.T)
    Ac = Phi - Gamma @ He
    worst = float(np.max(np.abs(np.linalg.eigvals(Ac))))
    if not worst < 1.0:
        raise DesignError(f"{name}: no stabilizing LQR gain: the closed loop keeps an eigenvalue of "
                          f"modulus {worst:.6g} >= 1 (a mode the weights do not reach is unstable)")
    n, nd = Gamma_d.shape
    rhs = Nh - He.T @ Sh.T + Ac.T @ P @ Gamma_d
    # X - Ac' X Phi_d = rhs  <=>  (I - Phi_d' (x) Ac') vec X = vec rhs  (column-major vec)
    L = np.eye(n * nd) - np.kron(Phi_d.T, Ac.T)
    X = np.linalg.solve(L, rhs.reshape(-1, order="F")).reshape(n, nd, order="F")
    Hd = np.linalg.solve(K, Gamma.T @ P @ Gamma_d + Gamma.T @ X @ Phi_d + Sh.T)
    return TrackingGains(He, Hd, P, X, Ac)
