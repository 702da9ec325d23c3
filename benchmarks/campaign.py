"""Campaign throughput: landings per minute with 1 and with 2 Dask workers, and the scaling.

    .venv/bin/python benchmarks/campaign.py [--runs 60] [--height 100] [--ssp build/steepland.ssp]
                                            [--campaign FILE] [--workers 1 2] [--no-reuse-check]
                                            [--baseline DIR] [--chunk 1 0 | --before-after [--before-ssp S]]
                                            [--repeat 3]

Each setting gets its own LocalCluster (one thread per worker process), is warmed up
with one run per worker (imports, the .ssp extracted and the Master opened on every
worker), and then flies `--runs` landings of the same campaign; landings per minute are
landings / wall time of that second part. Scaling efficiency = (rate with n workers) /
(n x rate with 1 worker). By default the landings are hands-off descents from
`--height` metres on the glideslope and at the airspeed of the archive's aircraft data (the
B-737's: 6 deg, 61.73 m/s) in dispersed wind and turbulence, through every component the archive
has (the autopilot too, if it is there); `--campaign` measures a campaign file instead
(e.g. campaigns/paper.toml: full approaches from the 30 deg intercept). The same
efficiency of bare Python processes (no Dask, no FMUs) is printed as the machine's own
limit at that moment. A 1-worker run without reuse (the archive re-extracted, the FMUs'
model descriptions re-read and the FMUs instantiated afresh for every run) shows what the
worker-local cache saves. `Campaign()` is the time the constructor takes (it resolves
the campaign against the system). On a shared machine the wall-clock rates measure
mostly the other jobs; the CPU time the workers and the client spent per landing does
not count the time they waited for a core, and gives the rate the same number of free
cores would allow (the `CPU-bound/min` column: an estimate, not a measurement).

With `--baseline DIR` (a folder holding an older checkout's steepland package, e.g.
`git archive main steepland | tar -x -C DIR`) every setting runs twice, in child
processes that import the baseline's package or this checkout's, alternately, so that
both meet the same machine load; the Dask workers inherit the child's package.

`--chunk N ...` measures each setting with N runs per Dask task (0: the runner's own
choice, `chunk_size`); `--before-after` compares one run per task on a cluster with
distributed's own diagnostics (flying `--before-ssp`, e.g. an older build) with the
runner's chunks and QUIET_DIAGNOSTICS (flying `--ssp`). Every
setting has its own cluster, all up at once, and the settings take turns `--repeat`
times, so that they meet the same machine load; printed: the min and median of
landings/min and CPU s per landing of each, the share of the workers' wall time spent inside
runs (the records' wall_s summed per worker) and how many seconds apart the workers' totals
are: the idle tail of a campaign whose last chunk one worker flies alone.
This is a measurement, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time
import warnings
from pathlib import Path

from steepland.campaign.runner import CLUSTER_CONFIG, QUIET_DIAGNOSTICS, Campaign, chunk_size
from steepland.campaign.spec import from_dict, load
from steepland.campaign.store import read_runs
from steepland.glideslope import design_point


def descent_spec(runs: int, height: float, ssp: Path):
    """Hands-off descents on the glideslope of the archive's aircraft data, at its design airspeed."""
    airspeed, gamma = design_point(ssp)
    sink = airspeed * math.sin(-gamma)
    return from_dict({
        "campaign": {"name": "bench", "seed": 3, "runs": runs, "stop_time": 4.0 * height / sink + 20.0},
        "parameters": {"aircraft.height0": height, "aircraft.x0_rwy": -height / math.tan(-gamma),
                       "aircraft.y0_rwy": 0.0, "aircraft.psi0": 0.0, "aircraft.gamma0": gamma,
                       "aircraft.airspeed0": airspeed, "wind.shear_profile": 0},
        "dispersions": {"wind.turbulence_level": {"dist": "choice", "values": [1, 2]},
                        "steady_wind.head": {"dist": "normal", "sigma": 5.0, "unit": "kt"},
                        "steady_wind.cross": {"dist": "normal", "sigma": 5.0, "unit": "kt"}}})


#: the runner's cluster settings with distributed's own diagnostics (before issue 15's item 4)
STOCK_CONFIG = {k: v for k, v in CLUSTER_CONFIG.items() if k not in QUIET_DIAGNOSTICS}


def _cluster(workers: int, config: dict = CLUSTER_CONFIG):
    import dask
    from distributed import Client, LocalCluster
    with dask.config.set(config), warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                               dashboard_address=None, silence_logs=40)
    return cluster, Client(cluster)


def measure(spec_factory, ssp: Path, workers: int, runs: int, reuse: bool = True, client=None,
            chunk: int | None = None, warm_up: bool = True) -> dict:
    """One timed campaign of `runs` landings on `client` (None: a LocalCluster of its own)."""
    cluster = None
    if client is None:
        cluster, client = _cluster(workers)
    try:
        with tempfile.TemporaryDirectory() as tmp:
            if warm_up:
                warm = spec_factory(workers)
                warm.seed += 1000
                Campaign(warm, ssp, Path(tmp) / "warm").run(client=client, progress=False, reuse=reuse)
            cpu0, here0 = client.run(time.process_time), time.process_time()
            t0 = time.perf_counter()
            campaign = Campaign(spec_factory(runs), ssp, Path(tmp) / "main")
            constructor = time.perf_counter() - t0
            kw = {} if chunk is None else {"chunk": chunk or None}
            stats = campaign.run(client=client, progress=False, reuse=reuse, **kw)
            wall = time.perf_counter() - t0
            cpu1, here1 = client.run(time.process_time), time.process_time()
            busy = flying_time(Path(tmp) / "main")
    finally:
        if cluster is not None:
            client.close()
            cluster.close()
    landed = max(stats["landed"], 1)
    worker_cpu = sum(cpu1[w] - cpu0[w] for w in cpu1 if w in cpu0) / landed
    client_cpu = (here1 - here0) / landed   # the client, and the LocalCluster's scheduler in its threads
    return {"workers": workers, "landed": stats["landed"], "failed": stats["failed"], "wall": wall,
            "per_min": 60.0 * stats["landed"] / wall, "constructor": constructor,
            "worker_cpu": worker_cpu, "client_cpu": client_cpu,
            # what `workers` free cores would give if the landings were bound by this CPU time alone
            "cpu_bound": 60.0 * workers / (worker_cpu + client_cpu),
            # the share of the workers' wall time inside a run, and how far apart the workers'
            # totals are (the tail: one worker flies while the other has nothing left to fly)
            "flying": sum(busy.values()) / (workers * stats["wall_s"]),
            "imbalance": (max(busy.values()) - min(busy.values())) if len(busy) == workers else math.nan}


def flying_time(out: Path) -> dict[str, float]:
    """Seconds each worker spent inside its runs: the records' wall_s, summed per worker."""
    t = read_runs(out, ["run", "worker", "wall_s"])
    busy: dict[str, float] = {}
    for w, s in zip(t.column("worker").to_pylist(), t.column("wall_s").to_pylist()):
        if w is not None and s == s:
            busy[w] = busy.get(w, 0.0) + s
    return busy


def chunk_comparison(factory, ssp: Path, args) -> None:
    """Every setting (runs per task, cluster settings), --repeat times interleaved, each time
    on a cluster of its own (one at a time: the client process's CPU is the scheduler's too)."""
    settings = [(str(c) if c else "auto", c, CLUSTER_CONFIG, ssp) for c in args.chunk or []]
    if args.before_after:
        settings = [("1, stock", 1, STOCK_CONFIG, Path(args.before_ssp or ssp)), ("auto, quiet", 0, CLUSTER_CONFIG, ssp)]
    rows = []
    for n in args.workers:
        for rep in range(args.repeat):
            for label, chunk, config, system in settings:
                cluster, client = _cluster(n, config)
                try:
                    measure(factory, system, n, n, client=client, chunk=1, warm_up=False)  # every master open
                    r = measure(factory, system, n, args.runs, client=client, chunk=chunk, warm_up=False)
                finally:
                    client.close()
                    cluster.close()
                rows.append(dict(r, setting=label, rep=rep))
                print(f"  {n} worker(s), {label}, repeat {rep + 1}: {r['per_min']:.1f} landings/min, "
                      f"CPU {r['worker_cpu']:.3f} + {r['client_cpu']:.3f} s/landing, workers in a run "
                      f"{100 * r['flying']:.0f} % of the wall time, their totals {r['imbalance']:.2f} s "
                      f"apart, load {os.getloadavg()[0]:.1f}", flush=True)
    print(f"{'workers':>8} {'runs/task':>14} {'landings/min min':>17} {'median':>7} "
          f"{'CPU s/landing min':>18} {'median':>7} {'(workers + client, medians)':>28} {'CPU-bound/min median':>21}"
          f" {'in a run':>9} {'apart s':>8}")
    for n in args.workers:
        for label, *_ in settings:
            sel = [r for r in rows if r["workers"] == n and r["setting"] == label]
            rate = [r["per_min"] for r in sel]
            cpu = [r["worker_cpu"] + r["client_cpu"] for r in sel]
            label = label.replace("auto", f"auto {chunk_size(args.runs, n)}")
            print(f"{n:>8} {label:>14} {min(rate):>17.1f} {statistics.median(rate):>7.1f} {min(cpu):>18.3f} "
                  f"{statistics.median(cpu):>7.3f} {statistics.median(r['worker_cpu'] for r in sel):>19.3f} + "
                  f"{statistics.median(r['client_cpu'] for r in sel):.3f} "
                  f"{statistics.median(r['cpu_bound'] for r in sel):>21.1f}"
                  f" {100 * statistics.median(r['flying'] for r in sel):>8.0f}% "
                  f"{statistics.median(r['imbalance'] for r in sel):>8.2f}")
    print("runs/task: runs per Dask task (auto: the runner's chunk_size for these runs and workers), "
          "stock: distributed's own diagnostics (tick 20 ms, system monitor 0.5 s, profiler on), quiet: "
          "the runner's QUIET_DIAGNOSTICS; "
          "CPU s/landing: the workers' + the client's (with the scheduler) CPU time per landing; "
          "CPU-bound/min: 60 x workers / that, the rate if every process had a free core; in a run: the "
          "share of the workers' wall time spent inside runs (the records' wall_s, summed), medians; "
          "apart s: how far apart the workers' totals are (the tail of the last chunks), median")


def _burn(n: int) -> float:
    t = time.perf_counter()
    s = 0
    for i in range(n):
        s += i * i
    return time.perf_counter() - t


def machine_parallelism(workers: int, n: int = 4_000_000) -> float:
    """Efficiency of `workers` processes on a pure-Python loop right now: what the machine
    itself allows (other jobs on the cores lower it), to read the campaign's scaling against."""
    import multiprocessing as mp
    one = min(_burn(n) for _ in range(2))
    with mp.get_context("spawn").Pool(workers) as pool:
        pool.map(_burn, [1000] * (4 * workers))  # processes started and their imports done
        t = time.perf_counter()
        pool.map(_burn, [n] * workers)
        many = time.perf_counter() - t
    return one / many


def child(args, workers: int, reuse: bool, package: str | None) -> dict:
    """One setting measured in a child process importing `package`'s steepland (None: this checkout's)."""
    cmd = [sys.executable, __file__, "--child", str(workers), "--runs", str(args.runs), "--height", str(args.height),
           "--ssp", args.ssp] + (["--campaign", args.campaign] if args.campaign else []) + (
           [] if reuse else ["--child-no-reuse"])
    env = dict(os.environ)
    if package:
        env["PYTHONPATH"] = os.pathsep.join([str(Path(package).resolve())] + [p for p in [env.get("PYTHONPATH")] if p])
    out = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ssp", default="build/steepland.ssp")
    ap.add_argument("--runs", type=int, default=60, help="timed landings per setting")
    ap.add_argument("--height", type=float, default=100.0, help="start height of the hands-off descent, m")
    ap.add_argument("--campaign", help="a campaign file to measure instead of the descent")
    ap.add_argument("--workers", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--no-reuse-check", action="store_true", help="skip the 1-worker run without reuse")
    ap.add_argument("--baseline", help="a folder holding an older steepland package to compare, setting by setting")
    ap.add_argument("--chunk", type=int, nargs="+",
                    help="compare these runs per Dask task (0: the runner's choice), interleaved")
    ap.add_argument("--before-after", action="store_true",
                    help="compare one run per task on distributed's stock diagnostics with the runner's "
                         "settings (chunks, QUIET_DIAGNOSTICS), interleaved")
    ap.add_argument("--before-ssp", help="with --before-after: the system the 'before' setting flies "
                                         "(default --ssp), e.g. a build of an older commit")
    ap.add_argument("--repeat", type=int, default=3, help="repeats of each --chunk/--before-after setting")
    ap.add_argument("--child", type=int, help=argparse.SUPPRESS)
    ap.add_argument("--child-no-reuse", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    ssp = Path(args.ssp)

    def factory(runs):
        spec = load(args.campaign) if args.campaign else descent_spec(runs, args.height, ssp)
        spec.runs = runs
        return spec

    if args.child is not None:
        import steepland
        r = measure(factory, ssp, args.child, args.runs, reuse=not args.child_no_reuse)
        print(json.dumps(dict(r, package=str(Path(steepland.__file__).parents[1]))))
        return

    airspeed, gamma = design_point(ssp)
    what = args.campaign or (f"hands-off descents from {args.height:g} m, {airspeed:.2f} m/s on "
                             f"{math.degrees(-gamma):.3g} deg (the aircraft data's design point)")
    print(f"campaign throughput on {os.cpu_count()} cores: {what}, {args.runs} timed runs per setting, {ssp}")
    print("load average before (other processes compete for the cores): "
          + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
    if args.chunk or args.before_after:
        chunk_comparison(factory, ssp, args)
        print("load average after: " + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
        return
    packages = {"this checkout": None} if not args.baseline else {"baseline": args.baseline, "this checkout": None}
    rows = []
    for n in args.workers:
        bare = machine_parallelism(n) if n > 1 else 1.0   # measured just before, as the load drifts
        for label, package in packages.items():
            r = child(args, n, True, package) if args.baseline else measure(factory, ssp, n, args.runs)
            rows.append(dict(r, bare=bare, label=label))
    base = {r["label"]: r["per_min"] for r in rows if r["workers"] == args.workers[0]}
    print(f"{'master':>14} {'workers':>8} {'landed':>7} {'failed':>7} {'wall s':>8} {'landings/min':>13} "
          f"{'efficiency':>11} {'bare machine':>13} {'Campaign()':>11} {'CPU s/landing':>14} {'CPU-bound/min':>14}")
    for r in rows:
        eff = r["per_min"] / (r["workers"] / args.workers[0] * base[r["label"]])
        print(f"{r['label']:>14} {r['workers']:>8} {r['landed']:>7} {r['failed']:>7} {r['wall']:>8.2f} "
              f"{r['per_min']:>13.1f} {100 * eff:>10.0f}% {100 * r['bare']:>12.0f}% {r['constructor']:>10.2f}s "
              f"{r['worker_cpu']:>8.3f}+{r['client_cpu']:.3f} {r['cpu_bound']:>14.1f}")
    print("efficiency: landings/min over (workers x the 1-worker rate); bare machine: the same for "
          "plain Python processes, measured just before (the cores' share left by other jobs); "
          "Campaign(): the constructor's wall time; CPU s/landing: the workers' CPU time + the client's "
          "(with the scheduler) per landing; CPU-bound/min: 60 x workers / that sum, the rate if every "
          "process had a free core and nothing else limited it")
    if args.baseline:
        print("steepland imported by the children: " + ", ".join(
            f"{label} {path}" for label, path in {r["label"]: r["package"] for r in rows}.items()))
    if not args.no_reuse_check:
        for label, package in packages.items():
            r = child(args, 1, False, package) if args.baseline else measure(factory, ssp, 1, args.runs, reuse=False)
            with_reuse = base[label]
            print(f"{label}: 1 worker, master re-opened (archive re-extracted, FMUs instantiated) for every run: "
                  f"{r['per_min']:.1f} landings/min ({100 * (with_reuse / r['per_min'] - 1):+.0f} % with reuse)")
    print("load average after: " + ", ".join(f"{v:.2f}" for v in os.getloadavg()))


if __name__ == "__main__":
    main()
