"""The final segment's sink rate in Table 2's rows, by default those without turbulence (issue 11, items 2-3).

    python tools/final_segment_sink.py [--rows 1,4,7,10,13,16,19,20] [--seeds 5]
                                       [--set flare_retard_rate_dps=0 ...] [--no-ground-effect] [--by-row]

Flies each row in process (steepland/cosim/closed_loop.py, the row's start and wind, every
sensor error on, sensor seed 1000 + seed) with the gains file's [guidance] constants changed by
--set, and prints the touchdown point and sink rate (mean +- sd over all landings) and, at the
hand-over from the flare path to the final constant-sink segment: the true sink rate and gear
height, the segment's length, the airspeed's fall through it, the filter's sink-rate error and
the pitch rate at the last sample before touchdown (docs/autopilot.md sec. 8.11).
`--no-ground-effect` flies the aircraft without ground effect and the filter without its model.
`--by-row` adds a line per row: the touchdown sink rate's mean, sd and share of the sum of
squares about the mean of all landings (which rows carry the mean and the sd), the touchdown
point, the estimated height above the flare path over its last 2 s, the integral's command
shift at the hand-over, the true sink rate 1 s before touchdown, and how many landings the
long-landing protection latched in (docs/autopilot.md sec. 8.11).
"""

from __future__ import annotations

import argparse
import math
import statistics

import numpy as np
from flare_sink_estimate import NO_TURBULENCE, _row_scenario
from replay_runs import guidance_gains

from steepland.cosim.closed_loop import fly
from steepland.design.pipeline import TURBULENCE_MARGIN_KEYS
from steepland_autopilot.flare_control import GROUND_EFFECT_LAG_KEY, GROUND_EFFECT_LAG_RUNWAY_KEY
from steepland_autopilot.guidance import VERT_FINAL


def refuse_key(key: str, value: float) -> None:
    """guidance_gains' refusal of a --set key that is no [guidance] constant."""
    raise SystemExit(f"--set: {key!r} is not a [guidance] constant of the gains file")


def _value(text: str) -> tuple[str, float]:
    key, _, value = text.partition("=")
    try:
        return key, float(value)
    except ValueError:
        raise SystemExit(f"--set: {text!r} is not KEY=NUMBER") from None


def landing(row: int, seed: int, gains: dict, ground_effect: float) -> dict:
    scn = _row_scenario(row, ground_effect, {})
    scn.seed, scn.sensor_seed = seed, seed + 1000
    r = fly(scn, gains=gains)
    t, a, tr, td = r.t, r.ap, r.truth, r.touchdown
    i = np.flatnonzero(a["vertical_mode"] >= VERT_FINAL)
    if not td["happened"]:
        raise RuntimeError(f"row {row} seed {seed}: no touchdown")
    j = len(t) - 1
    k = int(i[0]) if i.size else j - 1   # touched down on the flare path: its last sample as the hand-over
    ap = r.autopilot
    last = np.flatnonzero((t >= t[k] - 2.0) & (np.arange(len(t)) < k))   # the flare path's last 2 s
    path = np.array([ap.flare.height(v - ap.flare_shift) for v in a["x_est"][last]])
    return {"row": row, "above_path": float(np.mean(a["height_est"][last] - path)),
            "shift": float(a["height_cmd"][last[-1]] - path[-1]),
            "sink_1s": float(np.interp(td["time"] - 1.0, t, tr["vz_rwy"])),
            "protect": float(ap.flare_ctl.long_protect),
            "x": td["x"], "sink": td["sink_rate"], "sink_handover": float(tr["vz_rwy"][k]),
            "gear_handover": float(tr["height_main_gear"][k]), "final_s": td["time"] - float(t[k]),
            # (handed over on the touchdown's own sample: no segment, no fall)
            "decel": float(tr["airspeed_true"][k] - tr["airspeed_true"][j]) / (float(t[j] - t[k]) or math.inf),
            "sink_error": float(a["vz_est"][j] - tr["vz_rwy"][j]), "q_deg_s": math.degrees(tr["q_body"][j])}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", default=",".join(map(str, NO_TURBULENCE)))
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--set", action="append", default=[], type=_value, metavar="KEY=VALUE")
    ap.add_argument("--no-ground-effect", action="store_true")
    ap.add_argument("--by-row", action="store_true")
    args = ap.parse_args(argv)
    gains = guidance_gains(args.set, lambda key: key in (*TURBULENCE_MARGIN_KEYS, GROUND_EFFECT_LAG_KEY,
                                                         GROUND_EFFECT_LAG_RUNWAY_KEY), refuse_key)
    ge = 1.0
    if args.no_ground_effect:
        gains.pop("ground_effect", None)
        ge = 0.0
    runs = [landing(int(row), seed, gains, ge) for row in args.rows.split(",")
            for seed in range(1, args.seeds + 1)]
    col = {k: [r[k] for r in runs] for k in runs[0]}
    sd = (lambda v: statistics.stdev(v) if len(v) > 1 else 0.0)
    print(f"{len(runs)} landings: touchdown {statistics.mean(col['x']):.1f} +- {sd(col['x']):.2f} m, "
          f"sink {statistics.mean(col['sink']):.3f} +- {sd(col['sink']):.3f} m/s")
    for k, label in (("sink_handover", "sink rate at the hand-over, m/s"), ("gear_handover", "gear height there, m"),
                     ("final_s", "final segment, s"), ("decel", "airspeed fall through it, m/s^2"),
                     ("sink_error", "estimated - true sink rate before touchdown, m/s"),
                     ("q_deg_s", "pitch rate before touchdown, deg/s")):
        v = col[k]
        print(f"  {label:50s} {statistics.mean(v):+.3f} ({min(v):+.2f} .. {max(v):+.2f})")
    if len(runs) > 2:
        r = np.corrcoef(col["sink_handover"], col["sink"])[0, 1]
        print(f"  correlation of the hand-over and touchdown sink rates {r:.2f}")
    if args.by_row:
        _by_row(runs)
    return 0


def _by_row(runs: list[dict]) -> None:
    mean = statistics.mean(r["sink"] for r in runs)
    total = sum((r["sink"] - mean) ** 2 for r in runs)
    sd = (lambda v: statistics.stdev(v) if len(v) > 1 else 0.0)
    print("row  sink mean  sd     share | touchdown mean  sd | above path  shift  sink 1 s before  protected")
    for row in sorted({r["row"] for r in runs}):
        g = [r for r in runs if r["row"] == row]
        s, x = [r["sink"] for r in g], [r["x"] for r in g]
        m = {k: statistics.mean(r[k] for r in g) for k in ("above_path", "shift", "sink_1s")}
        share = sum((v - mean) ** 2 for v in s) / total if total > 0.0 else 0.0
        print(f"{row:3d}  {statistics.mean(s):.3f}  {sd(s):.3f}  {share:5.2f} | {statistics.mean(x):6.1f}  {sd(x):5.1f} | "
              f"{m['above_path']:+.2f}  {m['shift']:+.2f}  {m['sink_1s']:.2f}  {sum(r['protect'] for r in g):.0f}/{len(g)}")


if __name__ == "__main__":
    raise SystemExit(main())
