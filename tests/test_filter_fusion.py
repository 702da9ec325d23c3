"""The filters' fused products (fmus/autopilot/filters.py: [Phi | Gamma | Psi] [X; u; eta] as one
matrix product, [C | D_u] [X; u] for the predicted measurement) and the law's
(fmus/autopilot/autopilot.py: Autopilot._feedback, -[He | Hw | Hz | Hzeta] [x - z; W; z;
zeta - eta] for eq 109 with zeta = zdot - A z folded in (Autopilot._fused_law, since issue 15's
session 22), and Autopilot._equilibrium's one product) against the same equations
written as the paper's separate products. The usual measurement update too (filters.py: nu and
X- = X + F nu out of one product, since issue 15's session 22). One product rounds its sum
differently from four products and three additions, so the two differ in the last bits; these tests bound that
difference, per call and over a whole closed-loop landing. The landing test also bounds the
desired lateral path's 2x2 rate product (Autopilot._moving_path), a Python sum instead of
numpy's product since issue 15's session 20, and (since session 23) the wind states' products
on Python floats (autopilot._dot6: Cw9's u and alpha rows, and eq 116's z2dot = -Cw9[0] Aw W
as one precomputed row, Autopilot._z2dot) instead of numpy's."""

from __future__ import annotations

import math

import numpy as np
import pytest

import steepland_autopilot.autopilot as autopilot_module
from steepland.cosim.closed_loop import Scenario, fly
from steepland_autopilot.autopilot import Autopilot
from steepland_autopilot.filters import AxisFilter


def _separate_predict(f, u, eta, u_early=None):
    if u_early is None:
        f.X = f.Phi @ f.Xbar + f.Gamma @ u + f.Psi @ eta
    else:
        f.X = f.Phi @ f.Xbar + f.Gamma_early @ u_early + f.Gamma_h @ u + f.Psi @ eta
    return f.X


def _separate_half(f, X, u, eta):
    return f.Phi_h @ X + f.Gamma_h @ u + f.Psi_h @ eta


def _separate_update(f, y, valid, u_prev, gain_set):
    nu = y - (f.C @ f.X + f.Du @ u_prev)
    mask = np.asarray(valid, bool) & f.used[gain_set]
    if f.gate is not None:
        mask = f.gate.screen(nu.tolist(), mask.tolist(), gain_set)
    f.nu = np.where(mask, nu, 0.0)
    f.Xbar = f.X + f.gains[gain_set] @ f.nu
    return f.Xbar


def _separate_feedback(ap, axis, x, W, z, zdot, eta):
    """Eq 109 as the paper writes it: zeta = zdot - A z, then -He (x - z) - Hw W - Hz z -
    Hzeta (zeta - eta), the longitudinal state and path less the trim (sec. 8.6), the heading
    hold's zeta rows 2 and 5 equal to eta's."""
    lat = axis.startswith("lat")
    L = {"lat_decrab": ap.law_l_decrab, "lat_track": ap.law_l_track, "lon_track": ap.law_g_track}.get(axis) or (
        ap.law_l if lat else ap.law_g
    )
    x, W, z, zdot, eta = (np.asarray(v, float) for v in (x, W, z, zdot, eta))
    zeta = zdot - (L["A"] if lat else L["Az"]) @ z
    if axis == "lat_hold":
        zeta[2], zeta[5] = eta[2], eta[5]
    xt = np.zeros(7) if lat else ap.x_trim3
    return -L["He"] @ ((x - xt) - (z - xt)) - L["Hw"] @ W - L["Hz"] @ (z - xt) - L["Hzeta"] @ (zeta - eta)


def _numpy_moving_path(ap, z, z1):
    """Autopilot._moving_path with its 2x2 rate product as numpy's (fused multiply-add)."""
    zdot = [(b - a) / ap.T for a, b in zip(z, z1)]
    p, r = (ap.K_rates @ np.array(zdot[:2])).tolist()
    zdot[3] = zdot[4] = 0.0
    return [z[0], z[1], z[2], p, r, z[5], z[6]], zdot


def _numpy_dot6(c, w):
    """autopilot._dot6 as numpy's product (the rows were numpy arrays of the same floats)."""
    return float(np.array(c).dot(np.array(w)))


def _separate_z2dot(ap, W):
    """Eq 116 as two products, -Cw9[0] (Aw W)."""
    return -float(ap._cw9_u.dot(ap.Aw_lon.dot(np.array(W))))


def test_wind_state_products_on_floats_equal_numpys_to_rounding():
    ap = Autopilot()
    rng = np.random.default_rng(116)
    worst = {"u": 0.0, "alpha": 0.0, "z2dot": 0.0}
    for _ in range(500):
        W = rng.normal(size=6).tolist()
        for key, got, ref in (("u", autopilot_module._dot6(ap._cw9_u_row, W), _numpy_dot6(ap._cw9_u_row, W)),
                              ("alpha", autopilot_module._dot6(ap._cw9_a_row, W), _numpy_dot6(ap._cw9_a_row, W)),
                              ("z2dot", ap._z2dot(W), _separate_z2dot(ap, W))):
            worst[key] = max(worst[key], abs(got - ref))
    # unit-sized wind states: ulps of the rows' size
    size = max(max(map(abs, ap._cw9_u_row)), max(map(abs, ap._cw9_a_row)), max(map(abs, ap._z2dot_row)))
    assert 0.0 < max(worst.values()) < 1e-13 * size, (worst, size)


def _separate_equilibrium(ap, u_d, hdot6, W, eta3):
    rhs = np.array([0.0, 0.0, 0.0, hdot6]) - ap.eq_a_u * u_d - ap.eq_DCw @ W \
        - np.array([eta3[i] for i in ap.eq_rows])
    return ap.eq_M_inv @ rhs


@pytest.mark.parametrize("axis", ["lat", "lon"])
def test_fused_products_equal_the_separate_ones_to_rounding(axis):
    f = getattr(Autopilot(), axis)
    rng = np.random.default_rng(15)
    n, m, k = len(f.states), f.Gamma.shape[1], f.Psi.shape[1]
    worst = 0.0
    for _ in range(200):
        f.Xbar = rng.normal(size=n)
        X, u, ue, eta = rng.normal(size=n), rng.normal(size=m), rng.normal(size=m), rng.normal(size=k)
        for got, ref in ((f.predict(u, eta), _separate_predict(f, u, eta)),
                         (f.predict(u, eta, ue), _separate_predict(f, u, eta, ue)),
                         (f.advance_half(X, u, eta), _separate_half(f, X, u, eta))):
            worst = max(worst, float(np.max(np.abs(got - ref))))
    # O(1) states and inputs: the two roundings of 40-term sums differ by a few ulps
    assert 0.0 < worst < 1e-13, worst


@pytest.mark.parametrize("axis", ["lat", "lon"])
def test_fused_update_equals_the_separate_one_to_rounding(axis):
    """The usual update (every channel valid) as one product for nu and X-, against nu first
    and X + F nu after, in every gain set: the same to ulps, nu 0 on the channels a set leaves
    out; and with a channel the gate rejects, that channel's nu 0 and X- = X + F nu."""
    f = getattr(Autopilot(), axis)
    rng = np.random.default_rng(87)
    n, m, k = len(f.states), len(f.meas), f.Gamma.shape[1]
    worst = 0.0
    for gs in f.gains:
        f.gate = None
        for _ in range(100):
            X, y, u = rng.normal(size=n), rng.normal(size=m), rng.normal(size=k)
            f.X = X
            got, nu = f.update(y, [True] * m, u, gs).copy(), f.nu.copy()
            f.X = X
            ref = _separate_update(f, y, [True] * m, u, gs)
            worst = max(worst, float(np.max(np.abs(got - ref))), float(np.max(np.abs(nu - f.nu))))
            assert all(nu[i] == 0.0 for i in range(m) if not f.used[gs][i])

        class Rejecting:                        # a gate that rejects the first used channel
            def screen(self, nu, mask, gain_set):
                out = list(mask)
                out[out.index(True)] = False
                return out
        f.gate = Rejecting()
        f.X = X
        got = f.update(y, [True] * m, u, gs)
        i = f.used[gs].tolist().index(True)
        assert f.nu[i] == 0.0
        assert np.allclose(got, X + f.gains[gs] @ f.nu, rtol=0.0, atol=1e-13)
    # unit-sized states and measurements: ulps of the largest entry (52 to 95 here)
    size = max(float(np.max(np.abs(M))) for M in f._update_matrix.values())
    assert 0.0 < worst < 1e-13 * size, (worst, size)


@pytest.mark.parametrize("axis", ["lat", "lat_hold", "lat_decrab", "lon", "lon_track"])
def test_fused_law_products_equal_the_separate_ones_to_rounding(axis):
    """eq 109's products and the equilibrium's, at random unit-sized states (lists of floats,
    as the law passes them): the fused and the separate products differ, by ulps of the
    gains' size."""
    ap = Autopilot()
    rng = np.random.default_rng(109)
    n = 7 if axis.startswith("lat") else 8
    worst = worst_eq = 0.0
    gain = float(np.max(np.abs(ap._law_fused[axis])))
    for _ in range(200):
        x, z, zdot, eta = (rng.normal(size=n).tolist() for _ in range(4))
        W = rng.normal(size=6)
        got = ap._feedback(axis, x, W.tolist(), z, zdot, eta)
        worst = max(worst, float(np.max(np.abs(got - _separate_feedback(ap, axis, x, W, z, zdot, eta)))))
        u_d, hdot6, e3 = float(rng.normal()), float(rng.normal()), rng.normal(size=8).tolist()
        got = ap._equilibrium(u_d, hdot6, W, e3)
        worst_eq = max(worst_eq, float(np.max(np.abs(got - _separate_equilibrium(ap, u_d, hdot6, W, e3)))))
    assert 0.0 < worst < 1e-13 * gain, (worst, gain)
    eq_size = float(np.max(np.abs(ap._eq_fused)))
    assert 0.0 < worst_eq < 1e-13 * eq_size, (worst_eq, eq_size)


def _aircraft_path(run):
    return {k: np.asarray(v, float) for k, v in run.truth.items()}


def test_a_landing_with_the_fused_products_is_the_separate_products_landing(monkeypatch):
    """The paper's default approach flown twice in-process (closed loop, turbulence and sensor
    noise seeded): with the fused products and with the separate ones (the filters', eq 109's
    and the equilibrium's; and the desired path's rate product and the wind states' products
    as numpy's instead of the Python sums they are). Every aircraft signal agrees to 1e-9 of its range over the
    landing, and the touchdown to far below a mm."""
    fused = fly(Scenario())
    monkeypatch.setattr(AxisFilter, "predict", _separate_predict)
    monkeypatch.setattr(AxisFilter, "advance_half", _separate_half)
    monkeypatch.setattr(AxisFilter, "update", _separate_update)
    monkeypatch.setattr(Autopilot, "_feedback", _separate_feedback)
    monkeypatch.setattr(Autopilot, "_equilibrium", _separate_equilibrium)
    monkeypatch.setattr(Autopilot, "_moving_path", _numpy_moving_path)
    monkeypatch.setattr(autopilot_module, "_dot6", _numpy_dot6)
    monkeypatch.setattr(Autopilot, "_z2dot", _separate_z2dot)
    separate = fly(Scenario())
    a, b = _aircraft_path(fused), _aircraft_path(separate)
    assert len(fused.t) == len(separate.t) > 2000
    worst = 0.0
    for k in a:
        span = float(np.ptp(a[k]))
        if span > 0.0:
            worst = max(worst, float(np.max(np.abs(a[k] - b[k]))) / span)
    assert worst < 1e-9, worst
    ta, tb = fused.touchdown, separate.touchdown
    assert ta["happened"] and tb["happened"]
    assert abs(ta["x"] - tb["x"]) < 1e-3 and abs(ta["y"] - tb["y"]) < 1e-3
    assert math.isclose(ta["sink_rate"], tb["sink_rate"], rel_tol=1e-6)


def test_the_filters_float_lists_are_their_states_along_a_landing(monkeypatch):
    """AxisFilter.floats hands out the float lists it kept of the last prediction and estimate it
    made (the next update, the next product and the autopilot's state memo read them instead of
    a new tolist). That is right only if nothing changes a filter state in place between the
    list's making and its use: along the default landing every list handed out equals its
    state's tolist, and most come from the kept ones."""
    original = AxisFilter.floats
    kept = fresh = 0

    def checked(f, X):
        nonlocal kept, fresh
        xs = original(f, X)
        assert xs == X.tolist()
        if xs is f._x_floats[1] or xs is f._xbar_floats[1]:
            kept += 1
        else:
            fresh += 1
        return xs
    monkeypatch.setattr(AxisFilter, "floats", checked)
    run = fly(Scenario())
    assert run.touchdown["happened"]
    assert kept > 4 * fresh > 0, (kept, fresh)
