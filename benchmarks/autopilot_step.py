"""Cost of the autopilot's 10 Hz step, replayed on the inputs of one closed-loop landing.

    .venv/bin/python benchmarks/autopilot_step.py [--baseline REV] [--repeat N] [--clock cpu]
                                                  [--scenario-seed N]

Flies the in-process closed loop (steepland.cosim.closed_loop.fly, the paper's default scenario,
turbulence and sensor noise seeded) once to touchdown and keeps the autopilot's inputs at
every one of its steps. Those inputs are then replayed into fresh `Autopilot` cores: this
tree's and, with ``--baseline REV``, fmus/autopilot as it was at git revision REV (extracted
into a temporary package, with this tree's gains file and steepland package), the repeats
of the two interleaved so that the machine's load falls on both alike.

It prints min and median over the repeats of the time per `Autopilot.step` (wall, or with
``--clock cpu`` this thread's CPU time), and with a baseline the ratio and the number of
output values (every output of every step) that differ between the two (0 means the outputs
are bit for bit identical) and the largest difference relative to its signal's range. This is a measurement, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

from revision import package_at


def replay(Autopilot, gains: dict, params: dict, inputs: list, clock) -> tuple[float, list]:
    """Seconds per step over the recorded inputs, and the outputs of every step."""
    ap = Autopilot(gains, params)
    outs = []
    step = ap.step
    t0 = clock()
    for t, m in inputs:
        outs.append(step(t, m))
    return (clock() - t0) / len(inputs), outs


def differing(a: list, b: list) -> tuple[int, int, float, str]:
    """(values that differ, values compared, the largest |difference| / the signal's range
    over the landing, that signal); NaN equals NaN."""
    n = bad = 0
    worst, worst_name = 0.0, ""
    for k in a[0]:
        va = [o[k] for o in a]
        vb = [o.get(k) for o in b]
        for x, y in zip(va, vb):
            n += 1
            same = x == y or (isinstance(x, float) and isinstance(y, float) and math.isnan(x) and math.isnan(y))
            bad += not same
        if isinstance(va[0], float):
            finite = [x for x in va if math.isfinite(x)]
            span = (max(finite) - min(finite)) if finite else 0.0
            d = max((abs(x - y) for x, y in zip(va, vb) if math.isfinite(x) and math.isfinite(y)), default=0.0)
            if span > 0.0 and d / span > worst:
                worst, worst_name = d / span, k
    return bad, n, worst, worst_name


def replay_arguments(doc: str, replayed: str) -> tuple[argparse.Namespace, object]:
    """The command line of a replay benchmark (this one's and wind_sensors_step.py's) and its clock."""
    ap = argparse.ArgumentParser(description=doc.splitlines()[0])
    ap.add_argument("--baseline", metavar="REV", help=f"also replay {replayed} at git revision REV")
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--clock", choices=("wall", "cpu"), default="cpu",
                    help="wall time (perf_counter) or this thread's CPU time (thread_time, the default)")
    ap.add_argument("--scenario-seed", type=int, default=1, help="turbulence and sensor seed of the landing")
    args = ap.parse_args()
    return args, time.thread_time if args.clock == "cpu" else time.perf_counter


def main() -> None:
    args, clock = replay_arguments(__doc__, "fmus/autopilot")

    from steepland.cosim.closed_loop import Scenario, fly
    from steepland_autopilot.autopilot import Autopilot, load_gains

    scn = Scenario(seed=args.scenario_seed, sensor_seed=args.scenario_seed)
    run = fly(scn)
    gains = load_gains()
    params = {"outputs_at_step_end": scn.hold_autopilot_outputs, **scn.autopilot_params}
    inputs = [(t, dict(m)) for t, m in run.ap_inputs]
    cores = {"this tree": Autopilot}
    if args.baseline:
        import importlib
        name = package_at(args.baseline, "fmus/autopilot", "steepland_autopilot_baseline", (".py", ".json"))
        old = importlib.import_module(f"{name}.autopilot")
        cores = {args.baseline[:10]: old.Autopilot, **cores}
    times = {name: [] for name in cores}
    outs = {}
    for _ in range(args.repeat):
        for name, cls in cores.items():
            sec, outs[name] = replay(cls, gains, params, inputs, clock)
            times[name].append(sec)
    import os
    print(f"Autopilot.step replayed on {len(inputs)} steps of one landing (seed {args.scenario_seed}, "
          f"touchdown {run.touchdown['happened']}), {args.repeat} repeats interleaved, "
          f"{'thread CPU' if args.clock == 'cpu' else 'wall'} time; load average "
          + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
    print(f"{'':<14}{'min':>10}{'median':>10}   us per 10 Hz step")
    for name, ts in times.items():
        print(f"{name:<14}{min(ts) * 1e6:10.1f}{statistics.median(ts) * 1e6:10.1f}")
    if args.baseline:
        (n0, t0), (n1, t1) = times.items()
        print(f"ratio (this tree / {n0}): min {min(t1) / min(t0):.3f}, median "
              f"{statistics.median(t1) / statistics.median(t0):.3f}")
        bad, n, worst, name = differing(outs[n0], outs[n1])
        print(f"outputs differing from {n0}: {bad} of {n} values; largest difference "
              f"{worst:.2g} of a signal's range over the landing" + (f" ({name})" if name else ""))


if __name__ == "__main__":
    main()
