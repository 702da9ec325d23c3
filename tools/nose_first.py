"""Replay robustness-campaign runs in process and report the first contact (main gear, nose
gear, airframe), pitch, sink rate and touchdown point, with design parameters overridden:
the measurement of docs/autopilot.md sec. 8.13 (nose-first touchdowns).

    python tools/nose_first.py --runs 42 109 --set flare_long_protect_x=0 --csv out.csv
    python tools/nose_first.py --report touchdowns.csv --nose-first --long --random 60 --levels 4 5
    python tools/nose_first.py --draw 100 --levels 1 2 3 --seed 26    # no report: from the campaign file
    python tools/nose_first.py --aircraft md11 --campaign campaigns/robustness_md11.toml \\
        --ssp build/md11/steepland.ssp --runs 83 142     # the MD-11: its data set and build's gains

With --aircraft the plant is that data set (steepland.runtime.aircraft_data.resolve) and the gains
are the build's next to --ssp (autopilot_gains.json), as the campaign flies them.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from final_segment_sink import _value
from replay_runs import (
    BOX,
    THRESHOLD,
    add_campaign_args,
    draw,
    fly_campaign_run,
    guidance_gains,
    read_report,
    report_level,
    write_rows,
)

from steepland.campaign.spec import ResolvedCampaign, load
from steepland.runtime import aircraft_data
from steepland_autopilot.autopilot import load_gains

LONG_M, HARD = BOX["long_m"], BOX["sink_rate_max"]   # m past the threshold, m/s


def pick(report: str, nose_first: bool, n_random: int, levels: set[int], seed: int, long: bool = False) -> list[int]:
    """The runs of the campaign report: its nose- or airframe-first ones, its long ones (the
    gear's td_x_rwy, m past the GPIP, beyond the long limit), and n_random level-`levels`
    main-gear ones drawn with random.Random(seed); each run once, in that order."""
    rows = read_report(report)
    nose = [int(r["run"]) for r in rows if r["td_contact"] in ("2", "3")]
    out = nose if nose_first else []
    if long:
        out = out + [int(r["run"]) for r in rows if r["status"] == "ok" and r["landed"] == "true"
                     and float(r["td_x_rwy"]) + THRESHOLD > LONG_M and int(r["run"]) not in out]
    if n_random:
        pool = [int(r["run"]) for r in rows if r["status"] == "ok" and r["td_contact"] == "1"
                and report_level(r) in levels]
        out = out + [run for run in draw(pool, n_random, seed) if run not in out]
    return out


def campaign_draw(camp: ResolvedCampaign, n: int, levels: set[int], seed: int) -> list[int]:
    """n runs of the campaign file at these turbulence levels (replay_runs.draw over its run
    indices: a run's draws are a function of the file and its index, so no report is needed and
    a sample can be replayed while the campaign is still flying)."""
    pool = [k for k in range(camp.spec.runs) if int(float(camp.parameters(k)["wind.turbulence_level"])) in levels]
    return draw(pool, n, seed)


def replay(camp: ResolvedCampaign, run: int, gains: dict, aircraft_file: str | None = None) -> dict:
    params, r = fly_campaign_run(camp, run, gains, aircraft_file=aircraft_file)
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


def _refuse(key: str, value: float) -> None:
    raise SystemExit(f"--set {key}={value}: no guidance key {key} in the design gains")


def main() -> None:
    p = argparse.ArgumentParser()
    add_campaign_args(p)
    p.add_argument("--runs", type=int, nargs="*", default=[])
    p.add_argument("--report")
    p.add_argument("--nose-first", action="store_true")
    p.add_argument("--long", action="store_true", help="the report's long landings too")
    p.add_argument("--random", type=int, default=0)
    p.add_argument("--draw", type=int, default=0, help="runs drawn from the campaign file at --levels (no report)")
    p.add_argument("--levels", type=int, nargs="*", default=[4, 5])
    p.add_argument("--seed", type=int, default=24)
    p.add_argument("--set", nargs="*", default=[], type=_value, metavar="KEY=VALUE")
    p.add_argument("--csv")
    p.add_argument("--aircraft", help="a data set's name (md11) or file: the plant, and the gains of --ssp's build")
    a = p.parse_args()
    runs = list(a.runs) + (pick(a.report, a.nose_first, a.random, set(a.levels), a.seed, a.long) if a.report else [])
    base = data = None
    if a.aircraft:
        data = str(aircraft_data.resolve(a.aircraft))   # the plant the campaign's aircraft FMU flies
        base = load_gains(str(Path(a.ssp).parent / "autopilot_gains.json"))
    gains = guidance_gains(a.set, lambda key: key.startswith(("flare_pitch_floor_", "flare_pitch_ceiling_")), _refuse,
                           base)
    camp = ResolvedCampaign(load(a.campaign), a.ssp)
    if a.draw:
        runs += [k for k in campaign_draw(camp, a.draw, set(a.levels), a.seed) if k not in runs]
    rows = []
    for run in runs:
        row = replay(camp, run, gains, data)
        rows.append(row)
        print(row, flush=True)
    if a.csv:
        keys = sorted({k for r in rows for k in r}, key=lambda k: list(rows[0]).index(k) if k in rows[0] else 99)
        write_rows(a.csv, rows, keys)
    landed = [r for r in rows if r["landed"]]
    print(f"runs {len(rows)}: nose/airframe first {sum(r['contact'] != 1 for r in landed)}, "
          f"negative pitch {sum(r['pitch_deg'] < 0 for r in landed)}, hard {sum(r['sink'] > HARD for r in landed)}, "
          f"long {sum(r['x_thr'] > LONG_M for r in landed)}, not landed {len(rows) - len(landed)}, "
          f"pitch median {np.median([r['pitch_deg'] for r in landed]):.2f} deg")


if __name__ == "__main__":
    main()
