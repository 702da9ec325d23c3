"""Touchdown figures of chosen Table 2 rows through the FMI master (issue 11, items 1-3).

    python tools/flare_rows.py [--rows 1,4,7,10,13,16,19,20] [--seeds 5]
                               [--set aircraft.ground_effect=0 --set sensors.bias_enabled=0 ...]
                               [--mass 48000] [--ssp build/md11/steepland.ssp]

Flies each row with seeds 1..N exactly as `steepland table2` does (steepland.fly on the
row's parameters, the seed deriving every component's seed) and prints per row the
touchdown point (mean, seed-to-seed sd), sink rate and pitch, and, per landing, what the
touchdown point is made of: where the final constant-sink segment began and the
estimated minus true CG height there (a metre of it moves the touchdown about 96 m on the
0.64 m/s final sink). The 8 default rows are Table 2's rows without turbulence; their
pooled within-row sd is the issue's seed-to-seed spread. A row `default` is the default
scenario. `--mass` flies that gross weight as a campaign does (docs/campaigns.md): the
aircraft's mass, the autopilot's gross_weight and the initial airspeed the approach-speed
schedule gives (fmus/autopilot/approach_speed.py).
"""

from __future__ import annotations

import argparse
import math
import statistics

import numpy as np
from flare_sink_estimate import NO_TURBULENCE

import steepland
from steepland.ssp.scenarios import TABLE2
from steepland_autopilot.approach_speed import approach_speed
from steepland_autopilot.autopilot import load_gains
from steepland_autopilot.guidance import VERT_FINAL

SSP = None                   # the default system archive unless --ssp


def _value(text: str):
    try:
        return float(text)
    except ValueError:
        raise SystemExit(f"--set: {text!r} is not a number") from None


def _scenario(row):
    return "default" if row == "default" else TABLE2[row - 1].parameters()


def _condition(row) -> str:
    return "default scenario" if row == "default" else TABLE2[row - 1].description.split(": ", 1)[1]


def landing(row, seed: int, overrides: dict) -> dict:
    f = steepland.fly(_scenario(row), seed=seed, overrides=overrides, ssp=SSP, stop_time=400.0)
    r, td = f.result, f.touchdown
    mode = r["autopilot.vertical_mode"]
    i = np.flatnonzero(mode >= VERT_FINAL)
    k = int(i[0]) if i.size else len(mode) - 1
    err = r["autopilot.height_est"] - r["aircraft.height_cg"]
    return {"x": td["x_rwy"], "sink": td["sink_rate"], "theta": math.degrees(td["theta"]),
            "x_final": float(r["aircraft.x_rwy"][k]), "gear_final": float(r["aircraft.height_main_gear"][k]),
            "h_err_final": float(err[k]), "h_err_td": float(err[-1])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", default=",".join(map(str, NO_TURBULENCE)))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="an FMU parameter for every landing (e.g. aircraft.ground_effect=1.5)")
    ap.add_argument("--ssp", help="system archive (default: the one steepland.fly uses)")
    ap.add_argument("--mass", type=float, help="gross weight, kg (aircraft, autopilot and initial airspeed)")
    ap.add_argument("--design-speed", type=float, default=61.73,
                    help="the aircraft's design airspeed, m/s, for --mass (MD-11: 65.70)")
    ap.add_argument("--design-mass", type=float, default=40823.31,
                    help="the aircraft's design mass, kg, for --mass (MD-11: 185202)")
    ap.add_argument("--verbose", action="store_true", help="one line per landing")
    args = ap.parse_args(argv)
    global SSP
    SSP = args.ssp
    overrides = {}
    for s in args.set:
        name, _, value = s.partition("=")
        overrides[name] = _value(value)
    if args.mass is not None:
        # the schedule's range and cap from the built gains file, its design mass from the option
        design = {**load_gains()["design"], "mass": args.design_mass}
        overrides.update({"aircraft.mass": args.mass, "autopilot.gross_weight": args.mass,
                          "aircraft.airspeed0": approach_speed(args.mass, args.design_speed, design)})
    rows = [r if r == "default" else int(r) for r in args.rows.split(",")]
    print(f"{'row':>3} {'condition':<40}{'x m':>8}{'sd m':>7}{'sink':>6}{'sd':>6}{'pitch':>6}"
          f"{'dh_final':>9}{'sd':>6}")
    within, everything = [], []
    for row in rows:
        ls = [landing(row, seed, overrides) for seed in range(1, args.seeds + 1)]
        xs = [d["x"] for d in ls]
        everything += ls
        m = statistics.fmean(xs)
        sd = statistics.stdev(xs) if len(xs) > 1 else math.nan
        within += [x - m for x in xs]
        e = [d["h_err_final"] for d in ls]
        print(f"{str(row)[:3]:>3} {_condition(row):<40}{m:>8.1f}{sd:>7.1f}"
              f"{statistics.fmean(d['sink'] for d in ls):>6.2f}{statistics.stdev(d['sink'] for d in ls):>6.2f}"
              f"{statistics.fmean(d['theta'] for d in ls):>6.1f}{statistics.fmean(e):>9.3f}{statistics.stdev(e):>6.3f}")
        if args.verbose:
            for s, d in enumerate(ls, 1):
                print("      seed {}: ".format(s) + ", ".join(f"{k} {v:.3f}" for k, v in d.items()))
    n = len(rows)
    pooled = math.sqrt(sum(w * w for w in within) / max(len(within) - n, 1))
    xs = [d["x"] for d in everything]
    sinks = [d["sink"] for d in everything]
    print(f"all: touchdown {statistics.fmean(xs):.1f} +- {statistics.stdev(xs):.1f} m "
          f"({min(xs):.0f}-{max(xs):.0f}), sink {statistics.fmean(sinks):.3f} +- {statistics.stdev(sinks):.3f} m/s, "
          f"pooled within-row sd {pooled:.1f} m")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
