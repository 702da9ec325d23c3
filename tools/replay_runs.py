"""Replay campaign runs in-process (steepland.cosim.closed_loop, no FMI) with each run's
parameters, to see their time histories and to try a change of the law on them.

Also the parts the other replay tools (tools/nose_first.py, tools/touchdown_replay.py) share:
a run flown again (fly_campaign_run), the design gains with [guidance] constants overridden
(guidance_gains), runs picked from a report (read_report, report_level, draw,
longest_and_random) and the rows written (write_rows).

A run's parameter set is a function of the campaign file and the run index only
(steepland.campaign.spec), so it is rebuilt here from the campaign file and mapped onto the
in-process closed loop by steepland.campaign.replay.loop_scenario (the one mapping).

    python tools/replay_runs.py --runs 1 41 214                      # these runs
    python tools/replay_runs.py --report touchdowns.csv --levels 1 2 3 --lost   # the lost ones
    python tools/replay_runs.py --runs 41 --set capture_delay=15 --plot /tmp/replay

Prints one row per run: landed, in the touchdown box, sink rate and bank at touchdown, the
capture times and the largest bank before touchdown; pitch at touchdown. --csv writes the rows.
"""

from __future__ import annotations

import argparse
import copy
import csv
import math
import random
import sys
from collections.abc import Callable, Iterable
from dataclasses import replace
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from steepland.campaign.replay import loop_scenario  # noqa: E402
from steepland.campaign.spec import ResolvedCampaign, load  # noqa: E402
from steepland.cosim.closed_loop import Run, Scenario, fly  # noqa: E402
from steepland_autopilot.autopilot import load_gains  # noqa: E402

#: the touchdown box of campaigns/robustness.toml's [report] (threshold 304.8 m before the GPIP)
THRESHOLD = 304.8
BOX = dict(long_m=823.0, short_m=60.0, lateral_m=21.3, sink_rate_max=3.05, bank_deg=11.3)
#: loss of control as the issue counts it: no touchdown, sink > 3.05 m/s or |bank| > 30 deg
LOSS_BANK_DEG = 30.0


def scenario_for(params: dict, t_max: float = 400.0, record_every: int = 1,
                 autopilot_overrides: dict | None = None) -> Scenario:
    """The in-process scenario of a campaign run's full parameter set (component.variable):
    steepland.campaign.replay.loop_scenario's mapping, with autopilot parameters overridden
    (--set) and the recording interval."""
    scn = loop_scenario(params, t_max)
    return replace(scn, autopilot_params={**scn.autopilot_params, **(autopilot_overrides or {})},
                   record_every=record_every)


def figures(run) -> dict:
    """Touchdown, box and loss figures of one replayed flight."""
    f = run.figures()
    td = run.touchdown
    phi = np.asarray(run.truth["phi"])
    t = run.t
    out = {"landed": bool(td["happened"]), "t_end": float(t[-1]),
           "max_bank_deg": float(np.degrees(np.max(np.abs(phi)))),
           "t_max_bank": float(t[int(np.argmax(np.abs(phi)))]),
           "capture_time": f.get("capture_time", math.nan),
           "gs_capture_time": f.get("glideslope_capture_time", math.nan)}
    if td["happened"]:
        x_thr = td["x"] + THRESHOLD
        sink, bank = float(td["sink_rate"]), float(math.degrees(td["phi"]))
        out.update(x_thr=x_thr, y=float(td["y"]), sink=sink, bank_deg=bank,
                   pitch_deg=float(math.degrees(td["theta"])),
                   in_box=bool(BOX["short_m"] <= x_thr <= BOX["long_m"] and abs(td["y"]) <= BOX["lateral_m"]
                               and sink <= BOX["sink_rate_max"] and abs(bank) <= BOX["bank_deg"]),
                   lost=bool(sink > BOX["sink_rate_max"] or abs(bank) > LOSS_BANK_DEG))
    else:
        out.update(x_thr=math.nan, y=math.nan, sink=math.nan, bank_deg=math.nan, pitch_deg=math.nan,
                   in_box=False, lost=True)
    return out


def add_campaign_args(ap: argparse.ArgumentParser) -> None:
    """--campaign and --ssp: the campaign file whose runs are replayed and the system archive
    its parameters are resolved on."""
    ap.add_argument("--campaign", default=str(ROOT / "campaigns" / "robustness.toml"))
    ap.add_argument("--ssp", default=str(ROOT / "build" / "steepland.ssp"))


def fly_campaign_run(camp: ResolvedCampaign, run: int, gains: dict | None = None,
                     t_max: float = 400.0, aircraft_file: str | None = None) -> tuple[dict, Run]:
    """Campaign run `run` flown again in process with its own draws: its full parameter set
    (component.variable) and the flight (closed_loop.fly with these gains, None: the design's;
    on the plant of this aircraft data file, None: the default data set)."""
    params = camp.parameters(run)
    return params, fly(replace(loop_scenario(params, t_max), aircraft_file=aircraft_file), gains=gains)


def guidance_gains(overrides: Iterable[tuple[str, float]], new_key: Callable[[str], bool],
                   refuse: Callable[[str, float], None], base: dict | None = None) -> dict:
    """A copy of the design gains (load_gains; or `base`, another build's) with these (key, value) [guidance] constants
    set, in order. A key that is not in [guidance] and for which new_key(key) is false (the
    tool's test for a constant a law reads with a default when absent) is handed to
    refuse(key, value), which must raise (a tool's own message)."""
    gains = copy.deepcopy(load_gains() if base is None else base)
    for key, value in overrides:
        if key not in gains["guidance"] and not new_key(key):
            refuse(key, value)
        gains["guidance"][key] = value
    return gains


def read_report(path: str | Path) -> list[dict]:
    """The rows of a campaign report's touchdowns.csv (`steepland campaign report`), as text."""
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def report_level(row: dict) -> int:
    """The turbulence level of a report row (its column holds the level as a float's text)."""
    return int(float(row["p.wind.turbulence_level"]))


def draw(pool: list[int], n: int, seed: int) -> list[int]:
    """n runs of pool drawn with random.Random(seed) (the order of pool matters), in run order."""
    return sorted(random.Random(seed).sample(pool, n))


def longest_and_random(report: str | Path, levels: set[int], n: int, seed: int,
                       longest: int | None = None) -> list[int]:
    """The `longest` (default n) longest landed runs of the report in these levels plus n
    others drawn at random (draw, at most all the others), in run order."""
    rows = [r for r in read_report(report) if r["landed"] == "true" and report_level(r) in levels]
    rows.sort(key=lambda r: -float(r["td_x_rwy"]))
    k = n if longest is None else longest
    rest = [int(r["run"]) for r in rows[k:]]
    return sorted([int(r["run"]) for r in rows[:k]] + draw(rest, min(n, len(rest)), seed))


def lost_runs(report_csv: str | Path, levels: set[int]) -> list[int]:
    """Runs of a campaign report's touchdowns.csv that lost control at these turbulence levels."""
    out = []
    for row in read_report(report_csv):
        if report_level(row) not in levels:
            continue
        failed = row["status"] != "ok" or row["landed"] != "true"
        lost = failed or float(row["td_sink_rate"]) > BOX["sink_rate_max"] or \
            abs(math.degrees(float(row["td_phi"]))) > LOSS_BANK_DEG
        if lost:
            out.append(int(row["run"]))
    return out


def write_rows(path: str | Path, rows: list[dict], fieldnames: Iterable[str]) -> None:
    """The rows as a CSV file with these columns (a row's other keys left out)."""
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(fieldnames), extrasaction="ignore")
        w.writeheader()
        w.writerows(rows)


def _value(text: str):
    low = text.lower()
    if low in ("true", "false"):
        return low == "true"
    return float(text)


def plot(run, path: Path, title: str) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    t, tr, ap = run.t, run.truth, run.ap
    fig, ax = plt.subplots(5, 1, figsize=(9, 12), sharex=True)
    ax[0].plot(t, np.degrees(tr["phi"]), label="phi (truth)")
    ax[0].plot(t, np.degrees(ap["phi_cmd"]), "--", label="phi_cmd")
    ax[0].set_ylabel("deg")
    ax[1].plot(t, np.degrees(tr["psi"]), label="psi (truth)")
    ax[1].plot(t, np.degrees(ap["psi_est"]), "--", label="psi_est")
    ax[1].plot(t, np.degrees(ap["psi_cmd"]), ":", label="psi_cmd")
    ax[1].set_ylabel("deg")
    ax[2].plot(t, tr["y_rwy"], label="y (truth)")
    ax[2].plot(t, ap["y_est"], "--", label="y_est")
    ax[2].set_ylabel("m")
    ax[2].set_ylim(-1000, 200)
    ax[3].plot(t, np.degrees(ap["aileron_cmd"]), label="aileron_cmd")
    ax[3].plot(t, np.degrees(ap["rudder_est"]), label="rudder_est")
    ax[3].plot(t, np.degrees(ap["beta_est"]), label="beta_est")
    ax[3].set_ylabel("deg")
    ax[4].plot(t, run.wind["wind_x"], label="wind_x (truth)")
    ax[4].plot(t, run.wind["wind_y"], label="wind_y (truth)")
    ax[4].plot(t, ap["wind_x_est"], "--", label="wind_x_est")
    ax[4].plot(t, ap["wind_y_est"], "--", label="wind_y_est")
    ax[4].plot(t, ap["lateral_mode"], "k", label="lateral_mode")
    ax[4].set_ylabel("m/s")
    ax[4].set_xlabel("t (s)")
    for a in ax:
        a.grid(True)
        a.legend(loc="best", fontsize=7)
    ax[0].set_title(title)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=80)
    plt.close(fig)


COLUMNS = ("run", "level", "hw", "cw", "landed", "in_box", "lost", "x_thr", "y", "sink", "bank_deg",
           "pitch_deg", "max_bank_deg", "t_max_bank", "capture_time", "gs_capture_time")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    add_campaign_args(ap)
    ap.add_argument("--runs", type=int, nargs="*", default=[])
    ap.add_argument("--report", help="a campaign report's touchdowns.csv: replay its lost runs (--lost)")
    ap.add_argument("--levels", type=int, nargs="*", default=[1, 2, 3])
    ap.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                    help="an autopilot parameter for every replay (repeatable)")
    ap.add_argument("--t-max", type=float, default=400.0)
    ap.add_argument("--plot", help="directory for one figure per run")
    ap.add_argument("--csv", help="write the rows here")
    args = ap.parse_args(argv)
    runs = list(args.runs)
    if args.report:
        runs += lost_runs(args.report, set(args.levels))
    if not runs:
        ap.error("no runs: give --runs or --report")
    overrides = {}
    for item in args.set:
        name, sep, value = item.partition("=")
        if not sep:
            ap.error(f"--set {item!r}: not NAME=VALUE")
        overrides[name] = _value(value)
    rc = ResolvedCampaign(load(args.campaign), args.ssp)
    rows = []
    print(" ".join(f"{c:>9}" for c in COLUMNS))
    for k in runs:
        params = rc.parameters(k)
        scn = scenario_for(params, args.t_max, autopilot_overrides=overrides)
        try:
            run = fly(scn)
            f = figures(run)
        except (ValueError, FloatingPointError, OverflowError) as exc:   # a diverged flight
            run, f = None, {"landed": False, "in_box": False, "lost": True, "error": str(exc)[:80]}
        w, frm = scn.wind_speed, scn.wind_from
        row = {"run": k, "level": scn.turbulence_level, "hw": w * math.cos(frm), "cw": w * math.sin(frm), **f}
        rows.append(row)
        print(" ".join(f"{row.get(c, math.nan):>9.2f}" if isinstance(row.get(c, math.nan), float)
                       else f"{str(row.get(c)):>9}" for c in COLUMNS), flush=True)
        if args.plot and run is not None:
            plot(run, Path(args.plot) / f"run{k:04d}.png",
                 f"run {k}: level {scn.turbulence_level}, head {row['hw']:.1f} m/s, cross {row['cw']:.1f} m/s")
    n = len(rows)
    print(f"{n} runs: landed {sum(r['landed'] for r in rows)}, in box {sum(r['in_box'] for r in rows)}, "
          f"lost {sum(r['lost'] for r in rows)}")
    if args.csv:
        write_rows(args.csv, rows, list(COLUMNS) + ["error"])
    return 0


if __name__ == "__main__":
    sys.exit(main())
