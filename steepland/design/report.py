"""`steepland design --report`: eigenvalues and stability margins of the design.

* closed-loop eigenvalues of each axis's control law, Phi - Gamma H_e (z-plane, with
  the s-plane equivalent ln(z)/T, natural frequency and damping);
* eigenvalues of each filter gain set, Phi (I - F C);
* eigenvalues of the whole implemented loop (aircraft model + filter + one-sample
  prediction delay + gains): the plant in the filter's model, the controller exactly as
  the runtime runs it;
* loop-break stability margins at the plant input, one control channel at a time with
  the others closed (python-control's stability_margins on the discrete loop transfer):
  for the state-feedback law (no filter, no delay) and for the implemented loop.
"""

from __future__ import annotations

import math

import control
import numpy as np

from .pipeline import Design


def _s_plane(z: np.ndarray, T: float) -> np.ndarray:
    return np.log(np.asarray(z, dtype=complex)) / T


def implemented_loop(design: Design, axis: str):
    """Matrices of the implemented loop for `axis`: returns (plant, controller) pieces
    needed to close or break the loop: Phi, Gamma, C, Du (plant, aircraft states only),
    Phif, Gammaf, Cf, Duf, F (filter), H (gain on the filter state)."""
    plant = axis.split("_")[0]             # lateral_decrab: the lateral filter
    fm = design.filters[plant]
    F = design.gain_sets[plant]["approach"].F
    law = design.laws[axis]
    nx = fm.n_x
    Phi = fm.Phi[:nx, :nx]
    Gamma = fm.Gamma[:nx]
    C = fm.C[:, :nx]
    H = np.zeros((law.He.shape[0], len(fm.states)))
    if plant == "lateral":
        H[:, :nx] = law.He
    else:
        # control model states from the filter's: h_gs = z' + tan(g0) x', x' dropped
        dp = design.dp
        T3 = np.zeros((len(dp.lon3d.states), nx))
        src = list(dp.lon.states)
        for i, s in enumerate(dp.lon3d.states):
            if s == "h_gs":
                T3[i, src.index("z'")] = 1.0
                T3[i, src.index("x'")] = math.tan(dp.gamma0)
            else:
                T3[i, src.index(s)] = 1.0
        H[:, :nx] = law.He @ T3
    H[:, nx:nx + fm.n_w] = law.Hw
    return dict(Phi=Phi, Gamma=Gamma, C=C, Du=fm.Du, Phif=fm.Phi, Gammaf=fm.Gamma, Cf=fm.C,
                F=F, H=H, nx=nx, N=len(fm.states), m=Gamma.shape[1], T=fm.T)


def _loop_matrices(L: dict, broken: int | None, gain: tuple[int, float] | None = None):
    """Closed (broken is None) or broken-at-channel loop of the implemented law;
    gain = (channel, k) multiplies that channel between the law and the plant (the
    filter still uses the command the law computed).

    State (x, up, X^, c, cp): x aircraft, up the command the plant last applied (its
    accelerometers see it), X^ the filter's prediction, c the command applied during this
    sample, cp the previous one (what the filter's pseudo-measurement subtracts)."""
    Phi, Gamma, C, Du = L["Phi"], L["Gamma"], L["C"], L["Du"]
    Phif, Gammaf, Cf, F, H = L["Phif"], L["Gammaf"], L["Cf"], L["F"], L["H"]
    nx, N, m = L["nx"], L["N"], L["m"]
    Sel = np.eye(m)
    e = np.zeros((m, 1))
    if broken is not None:
        Sel[broken, broken] = 0.0
        e[broken, 0] = 1.0
    if gain is not None:
        Sel[gain[0], gain[0]] = gain[1]
    n = nx + m + N + m + m
    ix, iu, iX, ic, icp = (slice(0, nx), slice(nx, nx + m), slice(nx + m, nx + m + N),
                           slice(nx + m + N, nx + 2 * m + N), slice(nx + 2 * m + N, n))
    Acl = np.zeros((n, n))
    Bcl = np.zeros((n, 1))
    Acl[ix, ix] = Phi
    Acl[ix, ic] = Gamma @ Sel
    Bcl[ix] = Gamma @ e
    Acl[iu, ic] = Sel
    Bcl[iu] = e
    # X^+ = Phif (X^ + F (C x + Du up - Cf X^ - Du cp)) + Gammaf c
    K = Phif @ F
    Acl[iX, ix] = K @ C
    Acl[iX, iu] = K @ Du
    Acl[iX, iX] = Phif - K @ Cf
    Acl[iX, icp] = -K @ Du
    Acl[iX, ic] = Gammaf
    # c+ = -H X^+
    Acl[ic, :] = -H @ Acl[iX, :]
    Bcl[ic] = -H @ Bcl[iX]
    Acl[icp, ic] = np.eye(m)
    Ccl = np.zeros((1, n))
    if broken is not None:
        Ccl[0, nx + m + N + broken] = 1.0
    return Acl, Bcl, Ccl


def implemented_eigenvalues(design: Design, axis: str) -> np.ndarray:
    Acl, _, _ = _loop_matrices(implemented_loop(design, axis), None)
    return np.linalg.eigvals(Acl)


def _stable(A: np.ndarray) -> bool:
    ev = np.linalg.eigvals(A)
    ev = ev[np.abs(ev - 1.0) > 1e-7]        # the along-track position integrator x' (not controlled)
    return bool(np.all(np.abs(ev) < 1.0))


def _gain_interval(stable_at) -> tuple[float, float]:
    """(lower, upper) gain margins in dB from a stability test of the loop gain k
    (bisection on log k between 1e-3 and 1e3; +-inf if stable at the end)."""
    out = []
    for lo, hi in ((1.0, 1e-3), (1.0, 1e3)):
        if stable_at(hi):
            out.append(math.copysign(math.inf, math.log(hi)))
            continue
        a, b = math.log(lo), math.log(hi)
        for _ in range(50):
            mid = 0.5 * (a + b)
            if stable_at(math.exp(mid)):
                a = mid
            else:
                b = mid
        out.append(20.0 * a / math.log(10.0))
    return out[0], out[1]


def _phase_margin(sys, T: float) -> tuple[float, float]:
    """Smallest phase margin over the gain crossovers |L| = 1 of the discrete loop
    transfer (python-control frequency response up to the Nyquist frequency)."""
    w = np.geomspace(1e-3, math.pi / T * 0.999, 4000)
    mag, phase, _ = control.frequency_response(sys, w)
    mag, phase = np.squeeze(mag), np.unwrap(np.squeeze(phase))
    pm, wc = math.inf, math.nan
    for k in np.flatnonzero(np.diff(np.sign(np.log(mag)))):
        f = -math.log(mag[k]) / (math.log(mag[k + 1]) - math.log(mag[k]))
        ph = math.degrees(phase[k] + f * (phase[k + 1] - phase[k]))
        m = 180.0 - abs((ph + 180.0) % 360.0 - 180.0)
        if m < pm:
            pm, wc = m, w[k] * (w[k + 1] / w[k]) ** f
    return pm, wc


def loop_margins(design: Design, axis: str) -> list[dict]:
    """Loop-break margins at each plant input (the other channels closed): the gain
    interval that keeps the loop stable (lower/upper gain margin, by eigenvalues) and the
    phase margin at the gain crossover (frequency response), for the state-feedback law
    (no filter, no delay) and for the implemented loop (filter, one-sample prediction)."""
    law = design.laws[axis]
    Phi, Gamma, He = law.cost.Phi, law.cost.Gamma, law.He
    T = law.cost.T
    L = implemented_loop(design, axis)
    out = []
    for i, name in enumerate(law.axis.inputs):
        others = [j for j in range(Gamma.shape[1]) if j != i]
        Acl = Phi - Gamma[:, others] @ He[others, :]
        sf = control.ss(Acl, Gamma[:, [i]], He[[i], :], 0.0, T)

        def sf_stable(k, i=i):
            Hk = He.copy()
            Hk[i] *= k
            return _stable(Phi - Gamma @ Hk)

        def im_stable(k, i=i):
            return _stable(_loop_matrices(L, None, (i, k))[0])

        Ab, Bb, Cb = _loop_matrices(L, i)
        impl = control.ss(Ab, Bb, -Cb, 0.0, T)
        sf_lo, sf_hi = _gain_interval(sf_stable)
        im_lo, im_hi = _gain_interval(im_stable)
        sf_pm, sf_wc = _phase_margin(sf, T)
        im_pm, im_wc = _phase_margin(impl, T)
        out.append(dict(input=name, sf_gm_low_db=sf_lo, sf_gm_db=sf_hi, sf_pm_deg=sf_pm, sf_wc=sf_wc,
                        gm_low_db=im_lo, gm_db=im_hi, pm_deg=im_pm, wc=im_wc))
    return out


def _fmt_eigs(z: np.ndarray, T: float) -> list[str]:
    lines = []
    for lam in sorted(z, key=lambda v: (abs(v), v.imag)):
        if lam.imag < -1e-12:
            continue
        s = _s_plane(np.array([lam]), T)[0] if abs(lam) > 1e-12 else complex(-math.inf)
        wn = abs(s)
        zeta = -s.real / wn if np.isfinite(wn) and wn > 0 else math.nan
        pair = "+/-" if abs(lam.imag) > 1e-12 else "   "
        lines.append(f"    |z| {abs(lam):.4f}   z = {lam.real:+.4f} {pair} {abs(lam.imag):.4f}j   "
                     f"s = {s.real:+.4f} {pair} {abs(s.imag):.4f}j  wn {wn:.3f} rad/s  zeta {zeta:.3f}")
    return lines


def report_lines(design: Design) -> list[str]:
    dp = design.dp
    T = float(design.config["design"]["sample_time"])
    L = [f"steepland design: U0 {dp.U0} m/s, gamma0 {math.degrees(dp.gamma0):.2f} deg, "
         f"alpha0 {math.degrees(dp.alpha0):.3f} deg, theta0 {math.degrees(dp.theta0):.3f} deg, T {T} s",
         ""]
    ok = True
    for axis in ("lateral", "longitudinal"):
        law = design.laws[axis]
        z = law.closed_loop_eigenvalues
        ok &= bool(np.all(np.abs(z) < 1.0))
        L.append(f"{axis} control law ({len(law.axis.states)} states {', '.join(law.axis.states)}): "
                 f"closed-loop eigenvalues of Phi - Gamma He, max |z| = {np.max(np.abs(z)):.4f}")
        L += _fmt_eigs(z, T)
        He = law.He
        if axis == "lateral":
            r = He[0, 1] / He[0, 5]
            L.append(f"  eq 111: He(1,2)/He(1,6) = {r:.3f} s -> capture engages at |y| = "
                     f"{dp.U0 * abs(r) * math.radians(30):.0f} m for a 30 deg intercept "
                     f"(paper: 361 m)")
        zi = implemented_eigenvalues(design, axis)
        free = np.abs(zi - 1.0) < 1e-7          # x' (along-track position) is not controlled
        zi_r = zi[~free]
        ok &= bool(np.all(np.abs(zi_r) < 1.0))
        L.append(f"  implemented loop (aircraft + filter + one-sample prediction + gains): "
                 f"{len(zi)} eigenvalues, max |z| = {np.max(np.abs(zi_r)):.4f}"
                 + (f" (plus {int(free.sum())} at z = 1: the along-track position x', which the 3D "
                    f"law does not control, and the bias estimates the 'approach' gain set holds)"
                    if free.any() else ""))
        for name, g in design.gain_sets[axis].items():
            L.append(f"  filter gain set '{name}' ({len(g.meas_used)} measurements, frozen "
                     f"{', '.join(g.frozen) or 'none'}): max |eig Phi(I - FC)| = {np.max(np.abs(g.eig)):.5f}, "
                     f"slowest time constant {-T / math.log(np.max(np.abs(g.eig))):.1f} s")
        L.append("  loop-break margins at the plant input (others closed), gain margins down/up and "
                 "phase margin at crossover:")
        L.append("    input          state feedback (no filter, no delay)       | implemented "
                 "(filter + one-sample prediction)")
        for law_name in [axis] + [f"{axis}_{ph}" for ph in ("decrab", "track") if f"{axis}_{ph}" in design.laws]:
            if law_name != axis:
                ph = law_name.split("_")[1]
                L.append(f"    the {ph} law ({law_name}, [{axis}.{ph}_weights]):")
            for r_ in loop_margins(design, law_name):
                L.append(f"    {r_['input']:14s} GM {r_['sf_gm_low_db']:6.1f}/{r_['sf_gm_db']:+5.1f} dB "
                         f"PM {r_['sf_pm_deg']:5.1f} deg at {r_['sf_wc']:5.2f} rad/s | "
                         f"GM {r_['gm_low_db']:6.1f}/{r_['gm_db']:+5.1f} dB PM {r_['pm_deg']:5.1f} deg "
                         f"at {r_['wc']:5.2f} rad/s")
        L.append("")
    L.append("all closed-loop eigenvalues inside the unit circle: " + ("yes" if ok else "NO"))
    return L
