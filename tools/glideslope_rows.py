"""The glideslope settling over many seeds of chosen Table 2 rows, in process (issue 11, item 5;
docs/autopilot.md 7.14, 7.16): each landing designed afresh from the design file, with the
glideslope track law's weight and start overridden, and its settling time and touchdown.

    python tools/glideslope_rows.py --csv on.csv                      # rows 2, 5, 8 x seeds 1-30
    python tools/glideslope_rows.py --no-track-law --csv off.csv
    python tools/glideslope_rows.py --track-h 1.0 --csv h1.csv
    python tools/glideslope_rows.py --compare off.csv on.csv

The seeds are Table 2's (steepland.cosim.flight.SEEDED: the wind's seed is the seed, the sensors'
1,000,001 more), so seeds 1-5 are Table 2's landings."""

from __future__ import annotations

import argparse
import copy
import csv
import json
import math
import statistics as st
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from steepland.analysis.metrics import GLIDESLOPE_BAND, landing_metrics  # noqa: E402
from steepland.campaign.replay import table2_scenario  # noqa: E402
from steepland.cosim.closed_loop import fly  # noqa: E402
from steepland.design import gains_dict, load_config, run_design  # noqa: E402
from steepland.ssp.scenarios import TABLE2  # noqa: E402

COLUMNS = ("row", "seed", "gs_settle", "td_x", "td_sink")
LIMIT = 20.0  # s: issue 11's settling goal


def gains(track_h: float | None, start: float | None, no_track: bool) -> dict:
    cfg = copy.deepcopy(load_config()[0])
    if no_track:
        cfg["longitudinal"].pop("track_weights", None)
        cfg["guidance"].pop("gs_track_law_time", None)
    if track_h is not None:
        cfg["longitudinal"]["track_weights"] = {"h_m": track_h}
    if start is not None:
        cfg["guidance"]["gs_track_law_time"] = start
    return json.loads(json.dumps(gains_dict(run_design(cfg))))


def fly_one(row: int, seed: int, g: dict) -> dict:
    r = fly(table2_scenario(row, seed), gains=copy.deepcopy(g))
    td = r.touchdown
    return {
        "row": row,
        "seed": seed,
        "gs_settle": landing_metrics(r.flight)["glideslope_settling"],
        "td_x": td["x"] if td["happened"] else math.nan,
        "td_sink": td["sink_rate"] if td["happened"] else math.nan,
    }


def _load(path: str) -> dict:
    with open(path, newline="") as f:
        return {
            (int(r["row"]), int(r["seed"])): {k: float(v) for k, v in r.items()}
            for r in csv.DictReader(f)
        }


def compare(before: str, after: str) -> list[str]:
    a, b = _load(before), _load(after)
    keys = sorted(set(a) & set(b))
    out = []
    for row in sorted({k[0] for k in keys}):
        ks = [k for k in keys if k[0] == row]
        n_a = sum(a[k]["gs_settle"] <= LIMIT for k in ks)
        n_b = sum(b[k]["gs_settle"] <= LIMIT for k in ks)
        dx = [b[k]["td_x"] - a[k]["td_x"] for k in ks]
        out.append(
            f"row {row}: within {LIMIT:.0f} s {n_a} -> {n_b} of {len(ks)}; touchdown moved median "
            f"{st.median(dx):+.2f} m, {min(dx):+.2f} to {max(dx):+.2f} m"
        )
    for k in keys:
        if (a[k]["gs_settle"] <= LIMIT) != (b[k]["gs_settle"] <= LIMIT):
            out.append(
                f"  row {k[0]} seed {k[1]}: {a[k]['gs_settle']:.2f} -> {b[k]['gs_settle']:.2f} s"
            )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", default="2,5,8", help="Table 2 rows, 1-20 (default 2,5,8)")
    ap.add_argument("--seeds", default="1-30", help="first-last (default 1-30)")
    ap.add_argument("--track-h", type=float, help="[longitudinal.track_weights] h_m, m")
    ap.add_argument(
        "--start", type=float, help="[guidance] gs_track_law_time, capture time constants"
    )
    ap.add_argument("--no-track-law", action="store_true", help="the approach law to the flare")
    ap.add_argument("--csv", help="write the landings here")
    ap.add_argument("--compare", nargs=2, metavar=("BEFORE", "AFTER"))
    a = ap.parse_args(argv)
    if a.compare:
        print("\n".join(compare(*a.compare)))
        return 0
    if not a.csv:
        ap.error("--csv is required unless --compare")
    lo, _, hi = a.seeds.partition("-")
    try:
        rows = [int(r) for r in a.rows.split(",")]
        seeds = range(int(lo), int(hi or lo) + 1)
    except ValueError:
        ap.error(f"--rows {a.rows!r} / --seeds {a.seeds!r}: not 'N,N' / 'FIRST-LAST'")
    bad = [r for r in rows if not 1 <= r <= len(TABLE2)]
    if bad:
        ap.error(f"--rows: {bad} not in 1-{len(TABLE2)}")
    g = gains(a.track_h, a.start, a.no_track_law)
    with open(a.csv, "w", newline="") as f:
        w = csv.DictWriter(f, COLUMNS)
        w.writeheader()
        for row in rows:
            for seed in seeds:
                r = fly_one(row, seed, g)
                w.writerow(r)
                f.flush()
                flag = (
                    ""
                    if r["gs_settle"] <= LIMIT
                    else f"  (outside {GLIDESLOPE_BAND} m after {LIMIT:.0f} s)"
                )
                print(
                    f"row {row} seed {seed}: glideslope {r['gs_settle']:.2f} s, touchdown {r['td_x']:.1f} m{flag}"
                )
    return 0


if __name__ == "__main__":
    sys.exit(main())
