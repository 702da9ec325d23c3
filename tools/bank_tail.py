"""The bank at touchdown in MIL-F-8785C severe turbulence, before and after the decrab law
(issue 11, item 4; docs/autopilot.md 7.10): robustness-campaign runs replayed in process.

    python tools/bank_tail.py --report touchdowns.csv [--random 100] [--seed 11]

Takes from a campaign report's touchdowns.csv the runs that touched down past the 11.3 deg
bank limit, plus --random other runs of turbulence level 5 (MIL severe) drawn with --seed,
rebuilds each run's parameters from campaigns/robustness.toml and flies it twice with the
design's gains: without [lateral.decrab_weights] (the approach law all the way down, as
before) and with them. Prints per law the runs past the limit (of the tail, of the random
ones), the paired changes, and over the random runs the lateral touchdown sd, the bank's
95th percentile and the hard touchdowns (sink > 3.05 m/s).
"""

from __future__ import annotations

import argparse
import copy
import csv
import math
import random
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tools"))

from replay_runs import BOX  # noqa: E402

from steepland.campaign.replay import loop_scenario  # noqa: E402
from steepland.campaign.spec import ResolvedCampaign, load  # noqa: E402
from steepland.cosim.closed_loop import fly  # noqa: E402
from steepland.design.pipeline import gains_dict, load_config, run_design  # noqa: E402

BANK_LIMIT_DEG, SINK_MAX, SEVERE = BOX["bank_deg"], BOX["sink_rate_max"], 5


def pick_runs(report: str, n_random: int, seed: int) -> tuple[list[int], list[int]]:
    with open(report, newline="") as f:
        rows = list(csv.DictReader(f))
    tail = [int(r["run"]) for r in rows
            if r["landed"] == "true" and abs(math.degrees(float(r["td_phi"]))) > BANK_LIMIT_DEG]
    others = [int(r["run"]) for r in rows
              if int(float(r["p.wind.turbulence_level"])) == SEVERE and int(r["run"]) not in tail]
    random.Random(seed).shuffle(others)
    return tail, sorted(others[:n_random])


def touchdowns(gains: dict, rc: ResolvedCampaign, runs: list[int]) -> dict[int, tuple[float, float, float]]:
    """run -> (bank deg, y m, sink m/s) at touchdown (NaN if it did not land)."""
    out = {}
    for k in runs:
        td = fly(loop_scenario(rc.parameters(k)), gains=gains).touchdown
        out[k] = ((math.degrees(td["phi"]), td["y"], td["sink_rate"]) if td["happened"]
                  else (math.nan, math.nan, math.nan))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--report", required=True, help="a robustness campaign report's touchdowns.csv")
    ap.add_argument("--campaign", default=str(ROOT / "campaigns" / "robustness.toml"))
    ap.add_argument("--ssp", default=str(ROOT / "build" / "steepland.ssp"))
    ap.add_argument("--random", type=int, default=100)
    ap.add_argument("--seed", type=int, default=11)
    a = ap.parse_args()
    tail, others = pick_runs(a.report, a.random, a.seed)
    rc = ResolvedCampaign(load(Path(a.campaign)), Path(a.ssp))
    cfg, _ = load_config()
    before = copy.deepcopy(cfg)
    before["lateral"].pop("decrab_weights", None)
    res = {}
    for name, c in (("before (no decrab law)", before), ("after (decrab law)", cfg)):
        res[name] = touchdowns(gains_dict(run_design(c)), rc, tail + others)
    print(f"{len(tail)} runs past {BANK_LIMIT_DEG} deg in the report, {len(others)} other level-{SEVERE} runs")
    print("| law | tail past the limit | others past the limit | others: lateral sd | others: bank p95 | "
          "others: sink > 3.05 m/s |")
    print("|---|---|---|---|---|---|")
    past = {}
    for name, r in res.items():
        past[name] = {k for k, v in r.items() if abs(v[0]) > BANK_LIMIT_DEG}
        y = np.array([r[k][1] for k in others])
        b = np.abs([r[k][0] for k in others])
        s = np.array([r[k][2] for k in others])
        print(f"| {name} | {len(past[name] & set(tail))} of {len(tail)} | {len(past[name] & set(others))} of "
              f"{len(others)} | {np.nanstd(y):.2f} m | {np.nanpercentile(b, 95):.1f} deg | {int(np.sum(s > SINK_MAX))} |")
    b, af = past.values()
    print(f"paired: past the limit before only {sorted(b - af)}; after only {sorted(af - b)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
