"""What the lateral filter's design says about the steady crosswind against the rudder state
(issue 11, item 6; docs/autopilot.md 7.9).

    python tools/crosswind_observability.py

Re-designs the lateral filter with the loop-transfer-recovery input noise on the rudder
rate scaled (1, 0.3, 0.05, 0 deg/s per sqrt(Hz); the design file has 1), and with the
steady-wind rate psd raised (0.03, 0.1 m2/s3; the design file has 0.01), and prints, per
variant, from the steady-state (a priori) Riccati solution P and the gain F:
- the 1-sigma of the steady crosswind (m/s) and of the rudder state (deg), and their
  correlation;
- the time constant of the slowest error mode and its share in w_y and delta_R;
- the time the noise-free error of the design model takes from a 5.14 m/s crosswind error
  (all else right) to stay within 0.5 m/s;
- the steady errors of w_y (m/s) and delta_R (deg) a constant unmodelled acceleration of
  1e-4 /s (normalised: 1e-4 rad/s of sideslip rate, 1e-4 rad/s2 of roll or yaw
  acceleration) leaves: the DC gain of the error dynamics, i.e. how the filter explains a
  steady model error it has no state for;
- the steady crosswind error a constant model error leaves per 0.01 m/s2 of side force
  the fy row does not predict (the DC gain of the error dynamics).
Last it prints the design model's steady crosswind: the constant solution of x' = A x that
carries w_y (per 1 m/s), i.e. the crab the linear model holds in a steady crosswind.
Design-model figures only: nothing is flown.
"""

from __future__ import annotations

import copy

import numpy as np
import scipy.linalg

from steepland.design.kalman import LAT_GAIN_SETS, filter_gains, lateral_filter_model
from steepland.design.pipeline import load_config, run_design

DEG = np.pi / 180.0
WIND0, BAND = 5.14, 0.5
#: (rudder-rate input noise deg/s per sqrt(Hz), steady-wind rate psd m2/s3 or None for the design file's)
VARIANTS = ((1.0, None), (0.3, None), (0.05, None), (0.0, None), (1.0, 0.03), (1.0, 0.1))


def analyse(fm, U0: float) -> dict:
    gs = filter_gains(fm, LAT_GAIN_SETS)["approach"]
    P, F = gs.P, gs.F
    iw, ir = fm.index("w_y"), fm.index("delta_R")
    n = len(fm.states)
    Acl = fm.Phi @ (np.eye(n) - F @ fm.C)          # a priori error: e+ = Phi (I - F C) e
    sw, sr = np.sqrt(P[iw, iw]), np.sqrt(P[ir, ir]) / DEG     # w_y is in m/s, delta_R in rad
    rho = P[iw, ir] / np.sqrt(P[iw, iw] * P[ir, ir])
    lam, V = np.linalg.eig(Acl)
    k = int(np.argmax(np.abs(lam)))
    tau = -fm.T / np.log(abs(lam[k]))
    v = V[:, k] / np.linalg.norm(V[:, k])
    e = np.zeros(n)
    e[iw] = WIND0
    last_out = 0.0
    for step in range(1, int(600 / fm.T)):
        e = Acl @ e
        if abs(e[iw]) > BAND:
            last_out = step * fm.T
    # steady error left by a constant innovation offset d in one channel: e = (I - Acl)^-1 (-Phi F d)
    dc = np.linalg.solve(np.eye(n) - Acl, -fm.Phi @ F)
    ify = fm.meas.index("fy")
    wind_per_fy = dc[iw, ify] * 0.01 / U0      # the fy channel is normalised by U0
    # steady errors left by a constant unmodelled acceleration of 1e-4 (normalised units /s)
    # on the sideslip, roll and yaw rows: e = (I - Acl)^-1 T d
    acc = {}
    for row in ("beta", "p", "r"):
        d = np.zeros(n)
        d[fm.index(row)] = 1e-4 * fm.T
        ed = np.linalg.solve(np.eye(n) - Acl, d)
        acc[row] = (ed[iw], ed[ir] / DEG)
    return {"sw": sw, "sr": sr, "rho": rho, "tau": tau, "mode": ", ".join(f"{fm.states[j]} {abs(v[j]):.2f}" for j in np.argsort(-np.abs(v))[:3]),
            "vw": abs(v[iw]), "vr": abs(v[ir]) / DEG,
            "t05": last_out, "fy": wind_per_fy, "acc": acc}


def main() -> None:
    cfg, _ = load_config()
    dp = run_design().dp
    U0 = dp.U0
    print("| rudder input noise | sigma w_y | sigma delta_R | corr(w_y, delta_R) | slowest error mode (largest parts of its unit eigenvector) "
          "| steady (w_y, delta_R) error per 1e-4 of unmodelled beta' / p' / r' "
          "| 5.14 m/s error within 0.5 m/s after | w_y error per 0.01 m/s2 unmodelled fy |")
    print("|---|---|---|---|---|---|---|---|")
    for s, psd in VARIANTS:
        c = copy.deepcopy(cfg)
        c["lateral"]["filter"]["process"]["input_dps"][1] = s
        d = dp
        if psd is not None:     # the wind generator's noise input is built with the design point
            c["lateral"]["filter"]["process"]["steady_wind_rate_psd"] = psd
            d = run_design(c).dp
        r = analyse(lateral_filter_model(d, c), U0)
        acc = " / ".join(f"{a:+.2f}, {b:+.3f}" for a, b in r["acc"].values())
        label = f"{s:g} deg/s" + ("" if psd is None else f", wind rate psd {psd:g} m2/s3")
        print(f"| {label} | {r['sw']:.3f} m/s | {r['sr']:.3f} deg | {r['rho']:+.3f} | tau {r['tau']:.1f} s "
              f"({r['mode']}) | {acc} | {r['t05']:.1f} s | {r['fy']:+.3f} m/s |", flush=True)

    fm = lateral_filter_model(dp, cfg)
    null = scipy.linalg.null_space(fm.A)
    iw = fm.index("w_y")
    k = int(np.argmax(np.abs(null[iw])))
    v = null[:, k] / null[iw, k]
    parts = ", ".join(f"{n} {v[j] if n in ('w_y', 'b_fy') else v[j] / DEG:+.4f}{' m/s' if n == 'w_y' else ' deg'}"
                      for j, n in enumerate(fm.states) if n != "y'" and abs(v[j]) > 1e-9)
    print(f"\nsteady crosswind of the design model, per 1 m/s of w_y: {parts} (all other states 0)")


if __name__ == "__main__":
    main()
