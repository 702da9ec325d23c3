"""The MLS elevation-bias estimate over Table 2 rows (issue 11, item 5; docs/autopilot.md 7.8).

    python tools/elevation_bias_rows.py [--rows 2] [--seeds 5] [--ssp build/steepland.ssp]

Flies each row with seeds 1..N exactly as `steepland table2` does (steepland.fly on the
row's parameters), with the estimate (the default) and without it (`elevation_bias_estimate`
false), and prints per landing: the drawn elevation bias (the sensor FMU's draw for that
seed), the estimate 20 s and 40 s after the start, the mean height-estimate error (estimate
minus the true CG height) from 15 to 35 s after the glideslope capture, and the glideslope
settling time of steepland.analysis.metrics.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

import steepland
from steepland.analysis.metrics import landing_metrics
from steepland.cosim.flight import SEEDED
from steepland.ssp.scenarios import TABLE2
from steepland_mls_sensors.sensors import SensorModel


def landing(row: int, seed: int, on: bool, ssp: str | None) -> tuple[float, float, float, float]:
    f = steepland.fly(TABLE2[row - 1].parameters(), seed=seed, ssp=ssp,
                      overrides={"autopilot.elevation_bias_estimate": on})
    ap, ac, t = f.component("autopilot"), f.component("aircraft"), f.time
    i20, i40 = np.searchsorted(t, 20.0), np.searchsorted(t, 40.0)
    i0 = int(np.argmax(ap["glideslope_engaged"] > 0))
    dt = t[1] - t[0]
    w = slice(i0 + int(round(15.0 / dt)), i0 + int(round(35.0 / dt)))
    herr = float(np.mean(ap["height_est"][w] - ac["height_cg"][w]))
    e = ap["elevation_bias_est"]
    return float(e[i20]), float(e[i40]), herr, landing_metrics(f)["glideslope_settling"]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", default="2", help="comma-separated Table 2 rows (default 2)")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--ssp", default=None)
    args = ap.parse_args(argv)
    d = math.degrees
    print(f"{'row':>3}{'seed':>5}{'bias deg':>10}{'est 20 s':>10}{'est 40 s':>10}"
          f"{'h err m':>9}{'g/s s':>8}{'h err off':>11}{'g/s s off':>11}")
    for row in (int(r) for r in args.rows.split(",")):
        for seed in range(1, args.seeds + 1):
            b = SensorModel({"seed": seed + SEEDED["sensors"]}).biases["mls_elevation"]
            e20, e40, h_on, gs_on = landing(row, seed, True, args.ssp)
            _, _, h_off, gs_off = landing(row, seed, False, args.ssp)
            print(f"{row:>3}{seed:>5}{d(b):>10.4f}{d(e20):>10.4f}{d(e40):>10.4f}"
                  f"{h_on:>9.2f}{gs_on:>8.2f}{h_off:>11.2f}{gs_off:>11.2f}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
