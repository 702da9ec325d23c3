"""How close any estimator of the steady crosswind can come to it in turbulence (issue 11,
item 6; docs/autopilot.md 7.10).

    python tools/crosswind_bound.py [--seeds 40]

The aircraft feels the steady wind and the Dryden side gust only as their sum; only the
gust's spectrum tells them apart. Whatever the sensors, an estimator cannot beat an
oracle that measures the total lateral air velocity exactly. This prints, per scenario
(the paper's average and high turbulence, flown in process with the law as designed,
which sets the heights and speeds the wind model's scale lengths follow):
- the analytic bound: the variance of the best estimate of a constant in stationary
  noise of two-sided psd S(0) over T seconds, S(0)/T, with S(0) = sigma_v^2 L_v / V for
  the Dryden side gust (its autocorrelation sigma^2 (1 - d/2L) exp(-d/L) integrates to
  sigma^2 L), at T = 30 s, L_v at the mean height of the first 30 s (MIL-F-8785C low-
  altitude scale length, the wind FMU's);
- the oracle: the running mean, from the filter's start, of the flown total lateral air
  velocity along the runway y axis (steady + gust resolved by the true attitude), its
  error against the steady wind, and the seeds whose error stays within 0.5 m/s from
  30 s to 90 s; then the same with the yaw-gyro bias that the crab hides (a heading
  bias b shifts the crab the filter infers by b, i.e. the wind by V b; sigma 0.229 deg,
  Table 1), drawn per seed from its own stream.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from fmus.mls_sensors.table1 import ATTITUDE_BIAS  # noqa: E402
from fmus.wind.dryden import PAPER_SIGMA, mil_scale_lengths  # noqa: E402
from steepland.cosim.closed_loop import Scenario, fly  # noqa: E402
from steepland.runtime.frames import euler_to_dcm  # noqa: E402
from steepland.ssp.scenarios import WIND, WIND_FROM  # noqa: E402

BAND, GOAL, STOP = 0.5, 30.0, 90.0
CASES = (("fig13_crosswind (average)", "cross+", 1), ("fig15_quartering (average)", "quartering", 1),
         ("fig16_quartering_high (high)", "quartering", 2))


def lateral_air_velocity(run) -> np.ndarray:
    """Total air velocity along runway y (steady + gust), m/s, from the flown signals."""
    tr, w = run.truth, run.wind
    out = np.empty(len(run.t))
    for i in range(len(run.t)):
        l1, l2, l3 = euler_to_dcm(tr["phi"][i], tr["theta"][i], tr["psi"][i])
        g = (w["u_gust_body"][i], w["v_gust_body"][i], w["w_gust_body"][i])
        out[i] = l1[1] * g[0] + l2[1] * g[1] + l3[1] * g[2]      # body -> runway y
    return out + np.asarray(w["wind_y_rwy"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=40)
    a = ap.parse_args()
    rng = np.random.default_rng(20261216)
    bias = rng.standard_normal(a.seeds) * ATTITUDE_BIAS
    print("| scenario | sigma_v | L_v (first 30 s) | bound sd at 30 s | oracle sd at 30 s / 60 s | "
          "oracle within 0.5 m/s from 30 s | with the yaw-gyro bias |")
    print("|---|---|---|---|---|---|---|")
    for name, wind, level in CASES:
        k = 1.0 if level == 1 else 2.0
        sv = k * PAPER_SIGMA[1]
        e30, e60, ok, ok_b, Ls = [], [], 0, 0, []
        for s in range(1, a.seeds + 1):
            run = fly(Scenario(seed=s, sensor_seed=s, wind_from=WIND_FROM[wind], wind_speed=WIND,
                               turbulence_level=level, t_max=STOP + 1.0))
            t = run.t
            m = t <= STOP
            t, vy = t[m], lateral_air_velocity(run)[m]
            steady = np.asarray(run.wind["wind_y_rwy"])[m]
            err = np.cumsum(vy) / np.arange(1, len(vy) + 1) - steady
            h = np.asarray(run.truth["height_cg"])[m]
            Ls.append(mil_scale_lengths(float(np.mean(h[t <= GOAL])))[1])
            e30.append(err[np.searchsorted(t, GOAL)])
            e60.append(err[np.searchsorted(t, 60.0)])
            late = t >= GOAL
            ok += bool(np.all(np.abs(err[late]) < BAND))
            V = float(np.mean(np.asarray(run.truth["airspeed_true"])[m]))
            ok_b += bool(np.all(np.abs(err[late] + V * bias[s - 1]) < BAND))
        L = float(np.mean(Ls))
        sd = math.sqrt(sv * sv * (L / 61.73) / GOAL)
        print(f"| {name} | {sv:.2f} m/s | {L:.0f} m | {sd:.2f} m/s | {np.std(e30):.2f} / {np.std(e60):.2f} m/s | "
              f"{ok} of {a.seeds} | {ok_b} of {a.seeds} |", flush=True)
    print(f"\nyaw-gyro bias: {math.degrees(ATTITUDE_BIAS):.3f} deg sigma = {61.73 * ATTITUDE_BIAS:.3f} m/s of "
          f"crosswind per sigma at 61.73 m/s")


if __name__ == "__main__":
    main()
