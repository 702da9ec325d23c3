"""The long-landing tail in light turbulence, replayed (issue 11, docs/autopilot.md sec. 8.10):
a chosen set of a campaign report's runs flown again in-process with their own draws, with the
flare's guidance constants overridden, and the touchdown statistics by turbulence level.

The set: of the report's landed runs in the given levels, the N longest plus N others drawn at
random (seeded), so that the long tail is resolved and the rest of the distribution is seen too.

    python tools/touchdown_replay.py --report touchdowns.csv --csv after.csv
    python tools/touchdown_replay.py --report touchdowns.csv --guidance flare_final_steer=0 \\
        --guidance flare_final_follow_down=0 --csv before.csv
    python tools/touchdown_replay.py --compare before.csv after.csv

Touchdown x is metres past the GPIP (long limit 518.2 m: 823 m past the threshold). Each row also
has where the flare path handed over to the final segment (true x and main-gear height; the path
has 0.63 m there), NaN for a run that touched down on the flare path."""

from __future__ import annotations

import argparse
import csv
import math
import statistics as st
import sys
from pathlib import Path

import numpy as np
from replay_runs import (
    BOX,
    THRESHOLD,
    add_campaign_args,
    fly_campaign_run,
    guidance_gains,
    longest_and_random,
    write_rows,
)

from steepland.campaign.spec import ResolvedCampaign, load
from steepland_autopilot.guidance import VERT_FINAL

LONG_X = BOX["long_m"] - THRESHOLD   # m past the GPIP: 518.2 (campaigns/robustness.toml [report])
WATCH_X = 480.0         # m: the long-landing protection's threshold, a tail margin to count
COLUMNS = ("run", "level", "x", "sink", "pitch_deg", "mass", "cg_mac", "ground_effect", "head_wind",
           "handover_x", "handover_gear")


def handover(r) -> tuple[float, float]:
    """Where the flare path hands over to the final segment: the true x (m past the GPIP) and
    main-gear height there (NaN if the aircraft touched down on the flare path itself)."""
    mode = np.asarray(r.ap["vertical_mode"])
    k = np.flatnonzero(mode == VERT_FINAL)
    if k.size == 0:
        return math.nan, math.nan
    return float(r.truth["x_rwy"][k[0]]), float(r.truth["height_main_gear"][k[0]])


def fly_run(rc: ResolvedCampaign, run: int, gains: dict) -> dict:
    p, r = fly_campaign_run(rc, run, gains)
    td = r.touchdown
    hx, hg = handover(r)
    return {"run": run, "level": int(p["wind.turbulence_level"]),
            "x": td["x"] if td["happened"] else math.nan,
            "sink": td["sink_rate"] if td["happened"] else math.nan,
            "pitch_deg": math.degrees(td["theta"]) if td["happened"] else math.nan,
            "mass": p["aircraft.mass"], "cg_mac": p["aircraft.cg_mac"],
            "ground_effect": p["aircraft.ground_effect"],
            "head_wind": p["wind.wind_speed"] * math.cos(p["wind.wind_from"]),
            "handover_x": hx, "handover_gear": hg}


def summary(rows: list[dict]) -> str:
    x = [r["x"] for r in rows if not math.isnan(r["x"])]
    s = [r["sink"] for r in rows if not math.isnan(r["sink"])]
    th = [r["pitch_deg"] for r in rows if not math.isnan(r["pitch_deg"])]
    # (a csv of before the hand-over columns has none)
    hg = [r["handover_gear"] for r in rows if not math.isnan(r.get("handover_gear", math.nan))]
    if len(x) < 2:
        return f"n {len(rows)}, landed {len(x)}"
    ho = f"; hand-over {len(hg)}, gear {st.mean(hg):.2f} +- {st.stdev(hg):.2f} m" if len(hg) > 1 else ""
    return (f"n {len(rows)} landed {len(x)}: x {st.mean(x):.1f} +- {st.stdev(x):.1f} m, max {max(x):.1f}, "
            f"> {WATCH_X:.0f} m {sum(v > WATCH_X for v in x)}, > {LONG_X} m {sum(v > LONG_X for v in x)}; "
            f"sink {st.mean(s):.3f} m/s, max {max(s):.2f}, > 2 m/s {sum(v > 2.0 for v in s)}; "
            f"pitch {min(th):.1f}..{max(th):.1f} deg{ho}")


def by_level(rows: list[dict]) -> list[tuple[str, list[dict]]]:
    levels = sorted({r["level"] for r in rows})
    return [(f"level {lv}", [r for r in rows if r["level"] == lv]) for lv in levels] + [("all", rows)]


def read(path: str) -> list[dict]:
    with open(path, newline="") as f:
        return [{k: (int(v) if k in ("run", "level") else float(v)) for k, v in r.items()} for r in csv.DictReader(f)]


def _value(item: str, ap) -> tuple[str, float]:
    name, sep, value = item.partition("=")
    if not sep:
        ap.error(f"--guidance {item!r}: not NAME=VALUE")
    try:
        return name, float(value)
    except ValueError:
        ap.error(f"--guidance {item!r}: {value!r} is not a number")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--report", help="a campaign report's touchdowns.csv (the runs to replay)")
    add_campaign_args(ap)
    ap.add_argument("--levels", type=int, nargs="*", default=[1, 2, 3])
    ap.add_argument("-n", type=int, default=100, help="longest runs, and as many drawn at random")
    ap.add_argument("--seed", type=int, default=11, help="seed of the random draw of the others")
    ap.add_argument("--longest", type=int, help="longest runs (default n; 0: a random set of n only)")
    ap.add_argument("--guidance", action="append", default=[], metavar="NAME=VALUE",
                    help="a [guidance] constant of the gains for every replay (repeatable)")
    ap.add_argument("--csv", help="write one row per run here")
    ap.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"), help="two --csv files: side by side")
    args = ap.parse_args(argv)
    if args.compare:
        a, b = (read(p) for p in args.compare)
        runs = {r["run"] for r in a} & {r["run"] for r in b}
        a, b = ([r for r in rows if r["run"] in runs] for rows in (a, b))
        for (name, ra), (_, rb) in zip(by_level(a), by_level(b)):
            print(f"{name:8s} before: {summary(ra)}\n{'':8s} after:  {summary(rb)}")
        return 0
    if not args.report:
        ap.error("give --report (or --compare)")
    gains = guidance_gains((_value(item, ap) for item in args.guidance), lambda name: name.startswith("flare_"),
                           lambda name, _: ap.error(f"--guidance {name}: not a flare constant of the gains' [guidance]"))
    rc = ResolvedCampaign(load(Path(args.campaign)), Path(args.ssp))
    rows = []
    for run in longest_and_random(args.report, set(args.levels), args.n, args.seed, args.longest):
        rows.append(fly_run(rc, run, gains))
        print(" ".join(f"{rows[-1][c]:.3f}" if isinstance(rows[-1][c], float) else str(rows[-1][c])
                       for c in COLUMNS), flush=True)
    for name, rs in by_level(rows):
        print(f"{name:8s} {summary(rs)}")
    if args.csv:
        write_rows(args.csv, rows, COLUMNS)
    return 0


if __name__ == "__main__":
    sys.exit(main())
