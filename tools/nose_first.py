"""Replay robustness-campaign runs in process and report the first contact (main gear, nose
gear, airframe), pitch, sink rate and touchdown point, with design parameters overridden:
the measurement of docs/autopilot.md sec. 8.13 (nose-first touchdowns).

    python tools/nose_first.py --runs 42 109 --set flare_long_protect_x=0 --csv out.csv
    python tools/nose_first.py --report touchdowns.csv --nose-first --long --random 60 --levels 4 5
    python tools/nose_first.py --aircraft md11 --campaign campaigns/robustness_md11.toml \\
        --ssp build/md11/steepland.ssp --runs 83 142     # the MD-11: its data set and build's gains

With --aircraft the plant is that data set (steepland.runtime.aircraft_data.resolve) and the gains
are the build's next to --ssp (autopilot_gains.json), as the campaign flies them.
"""

from __future__ import annotations

import argparse
import csv
import math
import random
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from final_segment_sink import _value  # noqa: E402
from replay_runs import BOX, THRESHOLD  # noqa: E402

from steepland.campaign.replay import loop_scenario  # noqa: E402
from steepland.campaign.spec import ResolvedCampaign, load  # noqa: E402
from steepland.cosim import closed_loop  # noqa: E402
from steepland.cosim.closed_loop import fly  # noqa: E402
from steepland.runtime import aircraft_data  # noqa: E402
from steepland_autopilot.autopilot import load_gains  # noqa: E402

LONG_M, HARD = BOX["long_m"], BOX["sink_rate_max"]   # m past the threshold, m/s


def pick(report: str, nose_first: bool, n_random: int, levels: set[int], seed: int, long: bool = False) -> list[int]:
    """The runs of the campaign report: its nose- or airframe-first ones, its long ones (the
    gear's td_x_rwy, m past the GPIP, beyond the long limit), and n_random level-`levels`
    main-gear ones drawn with random.Random(seed); each run once, in that order."""
    with open(report, newline="") as f:
        rows = list(csv.DictReader(f))
    nose = [int(r["run"]) for r in rows if r["td_contact"] in ("2", "3")]
    out = nose if nose_first else []
    if long:
        out = out + [int(r["run"]) for r in rows if r["status"] == "ok" and r["landed"] == "true"
                     and float(r["td_x_rwy"]) + THRESHOLD > LONG_M and int(r["run"]) not in out]
    if n_random:
        pool = [int(r["run"]) for r in rows if r["status"] == "ok" and r["td_contact"] == "1"
                and int(float(r["p.wind.turbulence_level"])) in levels]
        out = out + [run for run in sorted(random.Random(seed).sample(pool, n_random)) if run not in out]
    return out


def replay(camp: ResolvedCampaign, run: int, gains: dict) -> dict:
    params = camp.parameters(run)
    r = fly(loop_scenario(params, 400.0), gains=gains)
    td = r.touchdown
    row = {"run": run, "level": int(float(params["wind.turbulence_level"])), "landed": bool(td["happened"])}
    if td["happened"]:
        row.update(contact=int(td["contact"]), x_thr=td["x"] + THRESHOLD, sink=td["sink_rate"],
                   pitch_deg=math.degrees(td["theta"]), speed=td["speed"])
    latch = [n for n in r.notes if "long-landing protection" in n]
    row["protect"] = latch[0].split(":")[0] if latch else ""
    th = np.degrees(np.asarray(r.ap["theta_est"])) if "theta_est" in r.ap else None
    row["min_theta_est_last5s"] = float(np.min(th[r.t >= r.t[-1] - 5.0])) if th is not None else math.nan
    return row


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--campaign", default=str(ROOT / "campaigns/robustness.toml"))
    p.add_argument("--ssp", default=str(ROOT / "build/steepland.ssp"))
    p.add_argument("--runs", type=int, nargs="*", default=[])
    p.add_argument("--report")
    p.add_argument("--nose-first", action="store_true")
    p.add_argument("--long", action="store_true", help="the report's long landings too")
    p.add_argument("--random", type=int, default=0)
    p.add_argument("--levels", type=int, nargs="*", default=[4, 5])
    p.add_argument("--seed", type=int, default=24)
    p.add_argument("--set", nargs="*", default=[], type=_value, metavar="KEY=VALUE")
    p.add_argument("--csv")
    p.add_argument("--aircraft", help="a data set's name (md11) or file: the plant, and the gains of --ssp's build")
    a = p.parse_args()
    runs = list(a.runs) + (pick(a.report, a.nose_first, a.random, set(a.levels), a.seed, a.long) if a.report else [])
    if a.aircraft:
        data = aircraft_data.resolve(a.aircraft)
        # closed_loop.fly's plant is the default data set: the campaign's aircraft FMU flies this one
        closed_loop.load_aircraft_data = lambda: aircraft_data.load(data)
        closed_loop.load_aircraft_tables = lambda: aircraft_data.load_tables(data)
        gains = load_gains(str(Path(a.ssp).parent / "autopilot_gains.json"))
    else:
        gains = load_gains()
    guid = dict(gains["guidance"])
    for k, v in a.set:
        if k not in guid and not k.startswith("flare_pitch_floor_"):
            raise SystemExit(f"--set {k}={v}: no guidance key {k} in the design gains")
        guid[k] = v
    gains = {**gains, "guidance": guid}
    camp = ResolvedCampaign(load(a.campaign), a.ssp)
    rows = []
    for run in runs:
        row = replay(camp, run, gains)
        rows.append(row)
        print(row, flush=True)
    if a.csv:
        keys = sorted({k for r in rows for k in r}, key=lambda k: list(rows[0]).index(k) if k in rows[0] else 99)
        with open(a.csv, "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=keys)
            w.writeheader()
            w.writerows(rows)
    landed = [r for r in rows if r["landed"]]
    print(f"runs {len(rows)}: nose/airframe first {sum(r['contact'] != 1 for r in landed)}, "
          f"negative pitch {sum(r['pitch_deg'] < 0 for r in landed)}, hard {sum(r['sink'] > HARD for r in landed)}, "
          f"long {sum(r['x_thr'] > LONG_M for r in landed)}, not landed {len(rows) - len(landed)}, "
          f"pitch median {np.median([r['pitch_deg'] for r in landed]):.2f} deg")


if __name__ == "__main__":
    main()
