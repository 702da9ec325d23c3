"""The autopilot design (steepland/design): exact discretisation, sampled-data cost,
optimal tracking gains, steady-state Kalman gains, determinism and the report."""

from __future__ import annotations

import copy
import json
import math

import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
from cross_machine import assert_gains_text_close

from steepland.design import gains_dict, load_config, run_design
from steepland.design.cost import sampled_cost
from steepland.design.discretize import discretize, process_noise, quadratic_integral
from steepland.design.kalman import LAT_MEAS, lateral_filter_model, steady_state_gain
from steepland.design.lqr import tracking_gains
from steepland.design.pipeline import dumps
from steepland.design.report import implemented_eigenvalues, loop_margins, report_lines

T = 0.1


@pytest.fixture(scope="module")
def design():
    return run_design()


def test_discrete_model_is_exact(design):
    """Phi, Gamma, Gamma_w, Psi of eqs 96-98 against their defining integrals."""
    ax = design.dp.lat
    d = discretize(ax.A, ax.B, ax.DCw, ax.Aw, T)
    assert np.allclose(d.Phi, scipy.linalg.expm(ax.A * T), rtol=0, atol=1e-14)
    Psi = scipy.integrate.quad_vec(lambda s: scipy.linalg.expm(ax.A * s), 0.0, T, epsabs=1e-14)[0]
    assert np.allclose(d.Psi, Psi, atol=1e-13)
    assert np.allclose(d.Gamma, Psi @ ax.B, atol=1e-13)                 # eq 97
    Gw = scipy.integrate.quad_vec(lambda s: scipy.linalg.expm(ax.A * (T - s)) @ ax.DCw
                                  @ scipy.linalg.expm(ax.Aw * s), 0.0, T, epsabs=1e-14)[0]
    assert np.allclose(d.Gamma_w, Gw, atol=1e-13)                       # eq 98
    assert np.allclose(d.Phi_w, scipy.linalg.expm(ax.Aw * T), atol=1e-14)
    assert np.allclose(ax.A @ d.Psi, d.Phi - np.eye(len(ax.states)), atol=1e-13)


def test_sampled_cost_weights_are_the_integrals_of_eqs_104_108(design):
    """Q^, R^, M^, N^, S^ (Van Loan) against a fine quadrature of the continuous cost
    along the free response of the augmented system."""
    law = design.laws["longitudinal"]
    c = law.cost
    ax = law.axis
    n, m = len(ax.states), ax.B.shape[1]
    nd = c.Gamma_d.shape[1]
    nw = len(ax.wind_states)
    F = np.zeros((n + m + nd, n + m + nd))
    F[:n, :n] = ax.A
    F[:n, n:n + m] = ax.B
    F[:n, n + m:] = np.hstack([ax.DCw, ax.A - law.Az, -np.eye(n)])
    F[n + m:n + m + nw, n + m:n + m + nw] = ax.Aw
    Qbar = np.zeros_like(F)
    Qbar[:n, :n] = law.Q
    W = scipy.integrate.quad_vec(lambda s: scipy.linalg.expm(F.T * s) @ Qbar @ scipy.linalg.expm(F * s),
                                 0.0, T, epsabs=1e-13, epsrel=1e-12)[0]
    e, u, d = slice(0, n), slice(n, n + m), slice(n + m, None)
    assert np.allclose(c.Q, W[e, e], rtol=1e-9, atol=1e-12)
    assert np.allclose(c.M, W[e, u], rtol=1e-9, atol=1e-12)
    assert np.allclose(c.N, W[e, d], rtol=1e-9, atol=1e-12)
    assert np.allclose(c.S, W[d, u], rtol=1e-9, atol=1e-12)
    assert np.allclose(c.R, W[u, u] + law.R * T, rtol=1e-9, atol=1e-12)
    # Euler would be Q T: the exact weights differ from it by more than rounding
    assert np.abs(c.Q - law.Q * T).max() > 1e-6 * np.abs(law.Q).max()


def test_van_loan_helpers():
    rng = np.random.default_rng(3)
    A = rng.normal(size=(4, 4)) - 2 * np.eye(4)
    G = rng.normal(size=(4, 2))
    Qd = process_noise(A, G, np.eye(2), 0.3)
    ref = scipy.integrate.quad_vec(lambda s: scipy.linalg.expm(A * s) @ G @ G.T @ scipy.linalg.expm(A.T * s),
                                   0.0, 0.3, epsabs=1e-14)[0]
    assert np.allclose(Qd, ref, atol=1e-12)
    Q = np.diag([1.0, 2.0, 0.0, 3.0])
    ref2 = scipy.integrate.quad_vec(lambda s: scipy.linalg.expm(A.T * s) @ Q @ scipy.linalg.expm(A * s),
                                    0.0, 0.3, epsabs=1e-14)[0]
    assert np.allclose(quadratic_integral(A, Q, 0.3), ref2, atol=1e-12)


@pytest.mark.parametrize("axis", ["lateral", "longitudinal"])
def test_closed_loop_eigenvalues_inside_the_unit_circle(design, axis):
    law = design.laws[axis]
    z = law.closed_loop_eigenvalues
    assert np.max(np.abs(z)) < 1.0
    # the implemented loop (aircraft + filter + one-sample prediction + gains) too, apart
    # from the along-track position x', which the 3D law does not control, and the bias
    # estimates the gain set holds (z = 1)
    zall = implemented_eigenvalues(design, axis)
    zi = zall[np.abs(zall - 1.0) > 1e-7]
    assert np.max(np.abs(zi)) < 1.0
    frozen = len(design.gain_sets[axis]["approach"].frozen)
    assert len(zall) - len(zi) == (1 if axis == "longitudinal" else 0) + frozen


@pytest.mark.parametrize("axis", ["lateral", "longitudinal"])
def test_gains_solve_the_riccati_and_stein_equations(design, axis):
    c = design.laws[axis].cost
    g = design.laws[axis].gains
    P, Phi, Gam = g.P, c.Phi, c.Gamma
    K = c.R + Gam.T @ P @ Gam
    res = Phi.T @ P @ Phi + c.Q - (Phi.T @ P @ Gam + c.M) @ np.linalg.solve(K, Gam.T @ P @ Phi + c.M.T) - P
    assert np.abs(res).max() <= 1e-8 * np.abs(P).max()
    assert np.allclose(g.He, np.linalg.solve(K, Gam.T @ P @ Phi + c.M.T))


def test_feedforward_is_optimal_for_a_persistent_disturbance():
    """With a constant disturbance that a zero-cost steady state can absorb, the law's
    steady state has zero error: here a scalar plant with an actuator integrator."""
    A = np.array([[-0.5, 1.0], [0.0, 0.0]])     # x' = -0.5 x + a, a' = u (rate command)
    B = np.array([[0.0], [1.0]])
    G = np.array([[1.0], [0.0]])                # d pushes x
    Q = np.diag([1.0, 0.0])
    R = np.array([[0.1]])
    c = sampled_cost(A, B, G, np.zeros((1, 1)), Q, R, T)
    g = tracking_gains(c.Phi, c.Gamma, c.Gamma_d, np.eye(1), c.Q, c.R, c.M, c.N, c.S)
    e, d = np.zeros(2), np.array([0.3])
    for _ in range(3000):
        u = -g.He @ e - g.Hd @ d
        e = c.Phi @ e + c.Gamma @ u + c.Gamma_d @ d
    assert abs(e[0]) < 1e-9 and abs(u[0]) < 1e-9
    assert abs(e[1] + 0.3) < 1e-9                # the actuator took the disturbance


def test_same_configuration_gives_the_same_gains():
    a = dumps(gains_dict(run_design()))
    b = dumps(gains_dict(run_design()))
    assert a == b
    cfg, _ = load_config()
    cfg2 = copy.deepcopy(cfg)
    cfg2["lateral"]["weights"]["y_m"] = 13.0
    c = json.loads(dumps(gains_dict(run_design(cfg2))))
    assert c["lateral"]["law"]["He"] != json.loads(a)["lateral"]["law"]["He"]
    assert c["config_sha256"] != json.loads(a)["config_sha256"]


def test_shipped_gains_file_is_up_to_date():
    """The committed gains file is what `steepland design` writes, up to the last digits: the
    design's LAPACK solves round differently on another CPU (measured in session 26: within
    1e-11 of each matrix's largest entry, eq111_ratio 10.66926494055276 here against
    10.669264940553278 committed), so the numbers are compared to cross_machine.RTOL and the
    rest of the file exactly."""
    from steepland.design import GAINS_PATH
    assert_gains_text_close(dumps(gains_dict(run_design())), GAINS_PATH.read_text())


def test_filter_gains_are_steady_state_kalman_gains(design):
    for axis, sets in design.gain_sets.items():
        fm = design.filters[axis]
        for name, gs in sets.items():
            assert np.max(np.abs(gs.eig)) < 1.0, (axis, name)
            keep = [i for i, s in enumerate(fm.states) if s not in gs.frozen]
            sel = [fm.meas.index(m) for m in gs.meas_used]
            P = gs.P[np.ix_(keep, keep)]
            C = fm.C[np.ix_(sel, keep)]
            Phi, Qd = fm.Phi[np.ix_(keep, keep)], gs.Qd[np.ix_(keep, keep)]   # the set's own
            R = np.diag(gs.sigma[sel] ** 2)                                   # the set's own
            S = C @ P @ C.T + R
            Pn = Phi @ (P - P @ C.T @ np.linalg.solve(S, C @ P)) @ Phi.T + Qd
            assert np.abs(Pn - P).max() <= 1e-8 * np.abs(P).max(), (axis, name)
            F = gs.F[np.ix_(keep, sel)]
            assert np.allclose(F, P @ C.T @ np.linalg.inv(S), rtol=1e-8, atol=1e-12)
            # unused channels and frozen states get no gain
            unused = [i for i in range(len(fm.meas)) if i not in sel]
            assert not gs.F[:, unused].any()
            frozen = [i for i, s in enumerate(fm.states) if s in gs.frozen]
            assert not gs.F[frozen, :].any()


def test_yaw_gyro_bias_would_be_unobservable():
    """Why the lateral filter has no yaw-gyro bias state: with it, (C, Phi) has an
    unobservable mode at z = 1 (a bias shifts heading, inertial sideslip and crosswind
    together), so no steady-state gain exists for it."""
    cfg, _ = load_config()
    from steepland.design.models import design_point
    dp = design_point(cfg)
    fm = lateral_filter_model(dp, cfg)
    N = len(fm.states)
    Phi = np.zeros((N + 1, N + 1))
    Phi[:N, :N] = fm.Phi
    Phi[N, N] = 1.0
    C = np.zeros((len(LAT_MEAS), N + 1))
    C[:, :N] = fm.C
    C[LAT_MEAS.index("psi"), N] = 1.0
    # the candidate unobservable direction: d psi = delta, d beta = -cos(g0) delta... found by PBH
    M = np.vstack([Phi - np.eye(N + 1), C])
    sv = np.linalg.svd(M, compute_uv=False)
    assert sv[-1] < 1e-9 * sv[0]
    # without it the pair is detectable (the gains exist and the filter is stable)
    g = steady_state_gain(fm, "x", LAT_MEAS)
    assert np.max(np.abs(g.eig)) < 1.0


def test_localizer_capture_ratio_matches_the_paper(design):
    """Eq 111 with the design's gains engages a 30 deg intercept near the paper's 361 m."""
    He = design.laws["lateral"].He
    d = design.dp.U0 * abs(He[0, 1] / He[0, 5]) * math.radians(30.0)
    assert 300.0 < d < 420.0


def test_report_and_margins(design):
    text = "\n".join(report_lines(design))
    assert "all closed-loop eigenvalues inside the unit circle: yes" in text
    for axis in ("lateral", "longitudinal"):
        for m in loop_margins(design, axis):
            assert m["gm_db"] > 6.0 and m["gm_low_db"] < -6.0, (axis, m)
            assert m["pm_deg"] > 25.0, (axis, m)
            assert m["sf_pm_deg"] > 45.0, (axis, m)


def test_design_command(tmp_path, capsys):
    from steepland.commands.cli import main
    out = tmp_path / "g.json"
    assert main(["design", "--output", str(out)]) == 0
    assert json.loads(out.read_text())["format"] == "steepland-autopilot-gains/1"
    assert "gains written" in capsys.readouterr().out
