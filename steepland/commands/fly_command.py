"""`steepland fly [SCENARIO]` and `steepland table2`."""

from __future__ import annotations

import csv
import math
import statistics
import sys
import time
from pathlib import Path

from tqdm import tqdm

from ..analysis.metrics import landing_metrics
from ..analysis.plots import plot_flight
from ..cosim.flight import DEFAULT_SSP, fly, scenario_names
from ..cosim.master import MasterError
from ..fmi.builder import build_all
from ..ssp.scenarios import TABLE2, TABLE2_PAPER, TABLE2_PAPER_SUMMARY
from ..units import csv_metadata_path, write_csv_metadata


def _ensure_built(ssp: Path) -> None:
    """Build the default archive if it is missing; any other missing archive is an error
    (building would write a differently named file beside it)."""
    if ssp.exists():
        return
    if ssp != DEFAULT_SSP:
        raise MasterError(f"{ssp}: no such system archive (`steepland build DEST` writes DEST/steepland.ssp)")
    from ..ssp.system_build import build_system
    print(f"{ssp} missing: building the FMUs and the system ...")
    build_all(ssp.parent)
    build_system(ssp.parent)


def scenarios_main(args) -> int:
    """Print each scenario of the archive, one a line: its name and description."""
    from ..cosim.master import Master
    from ..ssp.scenarios import ALL
    ssp = Path(args.ssp)
    _ensure_built(ssp)
    with Master(ssp) as m:
        names = scenario_names(m)
    width = max(map(len, names), default=0)
    for name in names:  # the descriptions are the catalogue's (steepland/ssp/scenarios.py) that wrote the .ssv
        description = ALL[name].description if name in ALL else ""
        print(f"{name:<{width}}  {description}".rstrip())
    return 0


def _progress(desc: str, total_s: float):
    bar = tqdm(total=round(total_s / 0.05), desc=desc, unit="step", leave=False, mininterval=0.5,
               disable=None)  # no bar when the output is not a terminal

    def update(k, n):
        bar.n = k
        if k % 50 == 0:
            bar.refresh()
    return bar, update


def fly_main(args) -> int:
    ssp = Path(args.ssp)
    _ensure_built(ssp)
    name = Path(args.scenario).stem if args.scenario.endswith((".ssv", ".toml")) else args.scenario
    bar, update = _progress(f"flying {name}", args.stop)
    try:
        flight = fly(args.scenario, seed=args.seed, ssp=ssp, stop_time=args.stop, progress=update)
    finally:
        bar.close()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    csv = flight.write_csv(out / f"{name}.csv")
    png = plot_flight(flight, out / f"{name}.png", f"steepland: {name} (seed {args.seed})")
    td = flight.touchdown
    print(f"steepland fly {name}: {flight.time[-1]:.2f} s simulated")
    if not flight.landed:
        print(f"  no touchdown within {args.stop:.0f} s")
    else:
        print(f"  touchdown at t = {td['time']:.2f} s, {td['x_rwy']:.1f} m past the GPIP, "
              f"{td['y_rwy']:+.2f} m from the centerline")
        print(f"  sink rate {td['sink_rate']:.2f} m/s (paper: 0.64 commanded, 0.665 mean), "
              f"pitch {math.degrees(td['theta']):.2f} deg, roll {math.degrees(td['phi']):+.2f} deg, "
              f"yaw {math.degrees(td['psi']):+.2f} deg")
    m = landing_metrics(flight)
    if not math.isnan(m["localizer_engage_offset"]):
        print(f"  localizer capture engaged {m['localizer_engage_offset']:.0f} m from the centerline; "
              f"lateral overshoot {m['lateral_overshoot']:.1f} m; settled in {m['localizer_settling']:.1f} s "
              f"(|y| < 3 m)")
    if not math.isnan(m["glideslope_settling"]):
        print(f"  glideslope settled in {m['glideslope_settling']:.1f} s (|error| < 1.5 m)")
    print(f"  wrote {png} and {csv}")
    if args.parquet:
        print(f"  wrote {flight.write_parquet(out / f'{name}.parquet')}")
    return 0 if flight.landed else 1


#: the per-landing columns of table2.csv, and their units
TABLE2_COLUMNS = {"row": "1", "seed": "1", "landed": "1", "td_time": "s", "td_x_rwy": "m", "td_y_rwy": "m",
                  "td_sink_rate": "m/s", "td_theta": "rad", "td_phi": "rad", "lateral_overshoot": "m",
                  "localizer_settling": "s", "glideslope_settling": "s", "paper_sink_rate": "m/s",
                  "paper_deviation": "m"}


def table2_rows(ssp: Path, seeds: int, stop: float = 400.0, progress: bool = True):
    """Fly every Table 2 condition with seeds 1..seeds; with `progress`, a bar on a terminal
    and one line per landing on stderr (so a log shows how far it is)."""
    runs = [(s, seed) for s in TABLE2 for seed in range(1, seeds + 1)]
    rows = []
    bar = tqdm(total=len(runs), desc="Table 2", unit="landing", disable=None if progress else True,
               file=sys.stderr)
    t0 = time.perf_counter()
    for k, (scenario, seed) in enumerate(runs, 1):
        # the archive's own parameter set: another aircraft's system flies the paper's
        # conditions at its approach speed, start point and glideslope (steepland build --aircraft)
        f = fly(scenario.name, seed=seed, ssp=ssp, stop_time=stop)
        td = f.touchdown
        rows.append((scenario, seed, td, landing_metrics(f)))
        bar.update(1)
        if progress:
            where = (f"{td['x_rwy']:.1f} m past the GPIP, sink {td['sink_rate']:.2f} m/s" if f.landed
                     else f"no touchdown within {stop:g} s")
            tqdm.write(f"table2 {k}/{len(runs)} {scenario.name} seed {seed}: {where} "
                       f"({time.perf_counter() - t0:.0f} s so far)", file=sys.stderr)
    bar.close()
    return rows


def _table2_csv(rows, path: Path) -> Path:
    index = {id(s): i for i, s in enumerate(TABLE2)}
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["scenario", *TABLE2_COLUMNS])
        for scenario, seed, td, m in rows:
            i = index[id(scenario)]
            p_sink, p_dev = TABLE2_PAPER[i]
            w.writerow([scenario.name, i + 1, seed, int(not math.isnan(td["x_rwy"])),
                        *(repr(td[k]) for k in ("time", "x_rwy", "y_rwy", "sink_rate", "theta", "phi")),
                        *(repr(m[k]) for k in ("lateral_overshoot", "localizer_settling", "glideslope_settling")),
                        p_sink, p_dev])
    write_csv_metadata(path, ["scenario", *TABLE2_COLUMNS], TABLE2_COLUMNS, text=("scenario",))
    return path


def table2_main(args) -> int:
    ssp = Path(args.ssp)
    _ensure_built(ssp)
    rows = table2_rows(ssp, args.seeds, args.stop)
    xs = [td["x_rwy"] for _, _, td, _ in rows if not math.isnan(td["x_rwy"])]
    sinks = [td["sink_rate"] for _, _, td, _ in rows if not math.isnan(td["sink_rate"])]
    x_mean = statistics.fmean(xs) if xs else math.nan
    title = f"Table 2: touchdown per wind condition, {args.seeds} seed(s) each (paper values beside ours)"
    print(title)
    print(f"{'row':>3} {'condition':<44}{'sink m/s':>9}{'paper':>7}{'dev. m':>9}{'paper':>8}"
          f"{'overshoot m':>12}{'loc. s':>8}{'g/s s':>7}")
    md = [f"# {title}", "", f"`steepland table2 --seeds {args.seeds} --stop {args.stop:g}`, {ssp.name}", "",
          "| row | condition | sink m/s | paper | dev. m | paper | overshoot m | loc. s | g/s s |",
          "|---:|---|---:|---:|---:|---:|---:|---:|---:|"]
    for i, s in enumerate(TABLE2):
        mine = [r for r in rows if r[0] is s]
        sink = statistics.fmean(r[2]["sink_rate"] for r in mine)
        dev = statistics.fmean(r[2]["x_rwy"] for r in mine) - x_mean
        ov = statistics.fmean(r[3]["lateral_overshoot"] for r in mine)
        ls = statistics.fmean(r[3]["localizer_settling"] for r in mine)
        gs = statistics.fmean(r[3]["glideslope_settling"] for r in mine)
        p_sink, p_dev = TABLE2_PAPER[i]
        condition = s.description.split(": ", 1)[1]
        print(f"{i + 1:>3} {condition:<44}{sink:>9.2f}{p_sink:>7.2f}{dev:>9.1f}"
              f"{p_dev:>8.1f}{ov:>12.1f}{ls:>8.1f}{gs:>7.1f}")
        md.append(f"| {i + 1} | {condition} | {sink:.2f} | {p_sink:.2f} | {dev:.1f} | {p_dev:.1f} | {ov:.1f} | "
                  f"{ls:.1f} | {gs:.1f} |")
    ps = TABLE2_PAPER_SUMMARY
    sd = statistics.stdev(sinks) if len(sinks) > 1 else math.nan
    xd = statistics.stdev(xs) if len(xs) > 1 else math.nan
    summary = [("average sink rate", f"{statistics.fmean(sinks) if sinks else math.nan:.3f} m/s",
                f"{ps['sink_rate_mean']:.3f}"),
               ("sink rate standard deviation", f"{sd:.3f} m/s", f"{ps['sink_rate_std']:.3f}"),
               ("average touchdown point", f"{x_mean:.1f} m", f"{ps['touchdown_mean']:.1f} (past the GPIP)"),
               ("touchdown standard deviation", f"{xd:.2f} m", f"{ps['touchdown_std']:.2f}")]
    for label, ours, paper in summary:
        print(f"{label:<29}{ours:<10}  paper {paper}")
    print(f"landed: {len(xs)} of {len(rows)}")
    md += ["", "| | ours | paper |", "|---|---:|---:|"] + [f"| {a} | {b} | {c} |" for a, b, c in summary]
    md += ["", f"landed: {len(xs)} of {len(rows)}", "",
           "dev.: the touchdown point minus the average touchdown point (the paper's column); loc. s and "
           "g/s s: localizer and glideslope settling times (steepland/analysis/metrics.py; nan: not settled). "
           "Paper: Table 2 of the reference paper, one landing per condition."]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "table2.md").write_text("\n".join(md) + "\n")
    path = _table2_csv(rows, out / "table2.csv")
    print(f"wrote {out / 'table2.md'}, {path} and {csv_metadata_path(path)}")
    return 0 if len(xs) == len(rows) else 1
