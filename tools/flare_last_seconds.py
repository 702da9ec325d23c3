"""What the touchdown sink rate of Table 2's turbulent rows is made of in the last seconds (issue 11, item 2).

    python tools/flare_last_seconds.py [--rows 3,6,9,12,15,18] [--seeds 5] [--set KEY=VALUE ...]

Flies each row in process (steepland/cosim/closed_loop.py, as tools/final_segment_sink.py:
the row's start and wind, every sensor error on, sensor seed 1000 + seed; --set changes a
[guidance] constant of the gains file) and measures, per landing, from the time histories
before the touchdown time t_td:
* the true airspeed's fall over [t_td - 2 s, t_td] and the longitudinal gust's rise there
  (wind FMU u_gust_body, + from behind), the vertical gust's mean over the last 1.5 s
  (w_gust_body, + down);
* the true sink rate 1.5 s before, the height command minus the estimated height 2 s before
  (- : the command below the aircraft), the elevator command 1.5 s before (+ : nose down);
* the estimated minus true sink rate at the touchdown, and the lag (s, 0-1) at which the
  autopilot's airspeed estimate best matches the true airspeed over the last 4 s (the rms of
  est(t) - true(t - lag), least over lags in 0.05 s steps).

Prints each quantity's mean, sd and correlation with the touchdown sink rate over all the
landings, the landings hardest first, and a least-squares fit of the touchdown sink rate on
the airspeed fall, the vertical gust and the sink rate 1.5 s before (docs/autopilot.md 8.15).
Then, from the B-737 data set's derivatives at its design point (steepland/data/b737_landing.toml),
how fast the flight path answers the elevator at all: the climb rate a 10 deg nose-up elevator
step gains 0.5-2 s after it, on the short-period model (alpha, q; the lift of alpha and of the
elevator, the pitch moment of alpha, q and the elevator; the speed held, no servo lag, no
ground effect): an upper bound of what a law's elevator adds in the last second.
"""

from __future__ import annotations

import argparse
import math

import numpy as np
from final_segment_sink import _value, refuse_key
from flare_sink_estimate import _row_scenario
from replay_runs import guidance_gains

from steepland.cosim.closed_loop import fly
from steepland.runtime import aircraft_data

HIGH_TURBULENCE = (3, 6, 9, 12, 15, 18)
LAGS = np.arange(0.0, 1.0001, 0.05)


def _estimate_lag(t: np.ndarray, est: np.ndarray, true: np.ndarray, t_td: float) -> float:
    """The lag (s) of est behind true over [t_td - 4 s, t_td] (least rms of the difference)."""
    m = (t >= t_td - 4.0) & (t <= t_td)
    rms = [float(np.sqrt(np.mean((est[m] - np.interp(t[m] - lag, t, true)) ** 2))) for lag in LAGS]
    return float(LAGS[int(np.argmin(rms))])


def short_period(name: str = "b737") -> tuple[float, ...]:
    """The data set's short-period derivatives at its design airspeed V and density: (V,
    Z_alpha / V, Z_de / V (1/s), M_alpha, M_q, M_de (1/s^2, 1/s, 1/s^2)), alpha_dot = Z_alpha/V
    alpha + q + Z_de/V de and q_dot = M_alpha alpha + M_q q + M_de de."""
    d = aircraft_data.load(aircraft_data.resolve(name))
    V = d["design_airspeed_mps"]
    qS = 0.5 * d["design_rho_kgm3"] * V * V * d["S"]
    k = qS * d["cbar"] / d["Iyy"]
    return (V, -qS * d["CL_alpha"] / (d["mass"] * V), -qS * d["CL_de"] / (d["mass"] * V),
            k * d["Cm_alpha"], k * d["Cm_q"] * d["cbar"] / (2.0 * V), k * d["Cm_de"])


def elevator_step(de_deg: float = -10.0, times=(0.5, 1.0, 1.5, 2.0), dt: float = 1.0e-3) -> list[tuple]:
    """(t, alpha change deg, climb rate change m/s) after an elevator step of de_deg (- : nose
    up) on the B-737 data set's short-period model (short_period; Euler steps of dt)."""
    V, za, zd, ma, mq, md = short_period()
    de = math.radians(de_deg)
    alpha = q = gamma = 0.0
    out, marks = [], list(times)
    for i in range(1, int(round(max(times) / dt)) + 1):
        alpha_dot = za * alpha + q + zd * de
        q_dot = ma * alpha + mq * q + md * de
        alpha, q, gamma = alpha + alpha_dot * dt, q + q_dot * dt, gamma + (q - alpha_dot) * dt
        if marks and i * dt >= marks[0] - 0.5 * dt:
            out.append((marks.pop(0), math.degrees(alpha), V * gamma))
    return out


def landing(row: int, seed: int, gains: dict) -> dict:
    scn = _row_scenario(row, 1.0, {})
    scn.seed, scn.sensor_seed = seed, seed + 1000
    r = fly(scn, gains=gains)
    t, a, tr, w, td = r.t, r.ap, r.truth, r.wind, r.touchdown
    if not td["happened"]:
        raise RuntimeError(f"row {row} seed {seed}: no touchdown")
    t_td = td["time"]

    def at(signal, dt: float) -> float:
        return float(np.interp(t_td + dt, t, signal))

    last = (t >= t_td - 1.5) & (t <= t_td)
    return {"row": row, "seed": seed, "x": td["x"], "sink": td["sink_rate"],
            "airspeed_fall": at(tr["airspeed_true"], -2.0) - at(tr["airspeed_true"], 0.0),
            "u_gust_rise": at(w["u_gust_body"], 0.0) - at(w["u_gust_body"], -2.0),
            "w_gust_mean": float(np.mean(w["w_gust_body"][last])),
            "sink_1_5s": at(tr["vz_rwy"], -1.5),
            "command_depth_2s": at(a["height_cmd"], -2.0) - at(a["height_est"], -2.0),
            "elevator_1_5s_deg": math.degrees(at(a["elevator_cmd"], -1.5)),
            "sink_error": at(a["vz_est"], 0.0) - at(tr["vz_rwy"], 0.0),
            "airspeed_lag_s": _estimate_lag(t, a["airspeed_est"], tr["airspeed_true"], t_td)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", default=",".join(map(str, HIGH_TURBULENCE)))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--set", action="append", default=[], type=_value, metavar="KEY=VALUE")
    args = ap.parse_args(argv)
    gains = guidance_gains(args.set, lambda key: False, refuse_key)
    runs = [landing(int(row), seed, gains) for row in args.rows.split(",") for seed in range(1, args.seeds + 1)]
    sink = np.array([r["sink"] for r in runs])
    x = np.array([r["x"] for r in runs])
    sd = (lambda v: float(np.std(v, ddof=1)) if len(v) > 1 else 0.0)
    print(f"{len(runs)} landings: touchdown {x.mean():.1f} +- {sd(x):.2f} m, sink {sink.mean():.3f} +- {sd(sink):.3f} m/s")
    keys = [k for k in runs[0] if k not in ("row", "seed", "x", "sink")]
    for k in keys:
        v = np.array([r[k] for r in runs])
        c = np.corrcoef(v, sink)[0, 1] if len(runs) > 2 and np.std(v) > 0.0 else math.nan
        print(f"  {k:20s} mean {v.mean():+7.2f}  sd {sd(v):5.2f}  correlation with the sink rate {c:+.2f}")
    if len(runs) > 4:
        cols = ("airspeed_fall", "w_gust_mean", "sink_1_5s")
        X = np.column_stack([[r[k] for r in runs] for k in cols] + [np.ones(len(runs))])
        coef, *_ = np.linalg.lstsq(X, sink, rcond=None)
        fit = ", ".join(f"{c:+.3f} {k}" for c, k in zip(coef, cols))
        print(f"  fit: sink = {coef[-1]:.3f} {fit}; residual sd {sd(sink - X @ coef):.3f} m/s")
    print("row seed      x   sink | " + " ".join(f"{k[:12]:>12s}" for k in keys))
    for r in sorted(runs, key=lambda r: -r["sink"]):
        print(f"{r['row']:3d} {r['seed']:4d} {r['x']:6.1f} {r['sink']:6.3f} | " + " ".join(f"{r[k]:12.2f}" for k in keys))
    print("a 10 deg nose-up elevator step, B-737 short-period model: " +
          ", ".join(f"{t:.1f} s: alpha {a:+.2f} deg, climb rate {v:+.2f} m/s" for t, a, v in elevator_step()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
