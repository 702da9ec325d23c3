"""Where one 0.05 s step of the four-FMU system goes: each FMU's doStep, the get/set transfer, the master.

    .venv/bin/python benchmarks/step_costs.py [--stop 60] [--repeat 5] [--scenario default]
                                              [--record all|campaign] [--baseline DIR]
                                              [--baseline-ssp FILE]

For each master (this checkout's, and with ``--baseline DIR`` the ``steepland`` package
found in DIR, e.g. ``git archive main steepland | tar -x -C DIR``, loaded under another
name so that both run in the same process, interleaved, on the same FMUs; with
``--baseline-ssp FILE`` the baseline column flies that system instead, e.g. one built from an
older checkout, flown by this checkout's master in child processes, interleaved, so that the
FMUs' own costs before and after are measured in one run too) it prints, in microseconds per
20 Hz base step:

* ``doStep <component>``: the median duration of its fmi2DoStep calls times the calls per
  base step (the autopilot steps every other base step: its figure is per base step,
  twice that per 10 Hz step);
* ``get/set <component>``: the same for its fmi2Get*/fmi2Set* calls, per call kind;
* ``master loop + recording``: the master alone, in a run whose FMI calls after
  initialization are replaced by no-op functions (the scheduling, the value copies
  between components, the recording, the stop test, the Python side of every call);
* ``master + FMI transfer``: get/set of all four FMUs plus the master alone;
* ``whole step``: the CPU time per step of an uninstrumented run from its first doStep on,
  and ``setup`` the CPU time before it (instantiation of FMUs extracted afresh, parameters,
  initialization), in ms per run.

The machine is shared (other jobs take the cores: +-30 % and worse between runs), so the
figures are chosen to survive that: a call's median duration is not moved by the few calls
the scheduler preempts, and the thread's CPU time does not count the time it waited for a
core. Every figure is min and median over ``--repeat`` runs, the runs of both masters
interleaved. This is a measurement, not a test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

from steepland.commands.bench import cosim_module, load_package


class Probe:
    """Durations (ns) of one component's FMI calls by kind, from its first doStep on
    (instantiation and initialization are not part of a step)."""

    def __init__(self):
        self.durations: dict[str, list[int]] = {}
        self.stepping = False

    def timed(self, fn, kind: str):
        clock = time.perf_counter_ns
        out = self.durations.setdefault(kind, [])

        def call(*args):
            t0 = clock()
            st = fn(*args)
            t1 = clock()
            if self.stepping or kind == "doStep":
                self.stepping = True
                out.append(t1 - t0)
            return st
        return call

    def per_step(self, kinds, n_steps: int) -> float:
        """us per base step: median call duration x calls per step, summed over the kinds."""
        return sum(statistics.median(d) * len(d) / n_steps / 1e3
                   for k, d in self.durations.items() if k in kinds and d)


def _backend(instances_module, wrap):
    """A subclass of the package's FMI backend whose C calls go through wrap(fn, kind, instance),
    wrapped once per run, so that the wrapping costs the master nothing per call."""
    base = instances_module.FmiInstance

    class Wrapped(base):
        if hasattr(base, "calls"):  # the issue-15 master takes bound C calls once per run
            def calls(self, gets, sets):
                c = super().calls(gets, sets)
                return type(c)(wrap(c.step, "doStep", self),
                               [wrap(g, f"get{b[0]}", self) for g, b in zip(c.gets, gets)],
                               [wrap(s, f"set{b[0]}", self) for s, b in zip(c.sets, sets)])
        else:  # before: the master calls get/set/do_step, which call these ctypes functions
            def instantiate(self):
                status = super().instantiate()
                self._get = {t: wrap(f, f"get{t}", self) for t, f in self._get.items()}
                self._set = {t: wrap(f, f"set{t}", self) for t, f in self._set.items()}
                self._step = wrap(self._step, "doStep", self)
                return status

    return Wrapped


def _timed(instances_module, probes: dict):
    def wrap(fn, kind, inst):
        return probes.setdefault(inst.comp.name, Probe()).timed(fn, kind)
    return _backend(instances_module, wrap)


def _null(instances_module, clock: dict):
    """FMI calls after initialization replaced by a no-op (the first doStep starts the clock)."""
    def wrap(fn, kind, inst):
        def call(*args):
            if kind == "doStep" and "first" not in clock:
                clock["first"] = time.thread_time()
            return 0 if "first" in clock else fn(*args)
        return call
    return _backend(instances_module, wrap)


def _clocked(instances_module, clock: dict):
    """The FMI calls as they are, the first doStep starting the clock (only doStep is wrapped)."""
    def wrap(fn, kind, inst):
        if kind != "doStep":
            return fn

        def call(*args):
            if "first" not in clock:
                clock["first"] = time.thread_time()
            return fn(*args)
        return call
    return _backend(instances_module, wrap)


def run_once(pkg, ssp: Path, values: dict, stop: float, backend=None, record=None) -> tuple[float, int, float]:
    """CPU seconds of the run (after the master is open), its number of base steps, and the
    thread's CPU clock when it ended."""
    master_mod = cosim_module(pkg, "master")
    inst = cosim_module(pkg, "instances")
    name = "fmi"
    if backend is not None:
        inst.BACKENDS["bench"] = backend(inst)
        name = "bench"
    with master_mod.Master(ssp, values, backend=name) as m:
        t0 = time.thread_time()
        res = m.run(stop, stop_on=None, record=record)
        t1 = time.thread_time()
        return t1 - t0, len(res.time) - 1, t1


def measure(masters: dict, values: dict, stop: float, repeat: int, record) -> tuple[list, dict, int]:
    """(rows: [(label, {column: [figure per repeat]})], FMI calls per base step, base steps)
    for the columns `masters` = {column: (steepland package, system)}, repeats interleaved."""
    whole = {name: [] for name in masters}   # per repeat: CPU us per base step
    setup = {name: [] for name in masters}   # per repeat: CPU ms per run before the first step
    calls = {name: [] for name in masters}   # per repeat: {component: Probe}
    alone = {name: [] for name in masters}   # per repeat: the master alone, CPU us per base step
    n_steps = 0
    for _ in range(repeat):
        for name, (pkg, path) in masters.items():
            clock: dict[str, float] = {}
            cpu, n_steps, end = run_once(pkg, path, values[name], stop, lambda inst, clock=clock: _clocked(inst, clock), record)
            whole[name].append((end - clock["first"]) / n_steps * 1e6)
            setup[name].append((cpu - (end - clock["first"])) * 1e3)
            probes: dict[str, Probe] = {}
            run_once(pkg, path, values[name], stop, lambda inst, probes=probes: _timed(inst, probes), record)
            calls[name].append(probes)
            clock: dict[str, float] = {}
            _, _, end = run_once(pkg, path, values[name], stop, lambda inst, clock=clock: _null(inst, clock), record)
            alone[name].append((end - clock["first"]) / n_steps * 1e6)  # from the first (no-op) doStep on
    comps = list(calls[next(iter(masters))][0])
    io_kinds = {f"{d}{t}" for d in ("get", "set") for t in ("Real", "Integer", "Boolean")}
    rows = [(f"doStep {c}", {n: [r[c].per_step({"doStep"}, n_steps) for r in calls[n]] for n in masters})
            for c in comps]
    rows += [(f"get/set {c}", {n: [r[c].per_step(io_kinds, n_steps) for r in calls[n]] for n in masters})
             for c in comps]
    io = {n: [sum(r[c].per_step(io_kinds, n_steps) for c in comps) for r in calls[n]] for n in masters}
    rows += [("get/set, all four FMUs", io), ("master loop + recording", alone),
             ("master + FMI transfer", {n: [a + b for a, b in zip(io[n], alone[n])] for n in masters}),
             ("whole step (CPU)", whole), ("setup per run, CPU ms", setup)]
    counts = {c: {k: len(d) / n_steps for k, d in calls[next(iter(masters))][0][c].durations.items()}
              for c in comps}
    return rows, counts, n_steps


def in_children(args, systems: dict) -> tuple[list, dict, int]:
    """measure() with every column's repeats in child processes of their own, interleaved: two
    builds of the same FMUs cannot share a process (pythonfmu's FMUs share one interpreter,
    and the second build's modules would be the first one's)."""
    per: dict[str, dict[str, list]] = {}
    counts, n_steps = {}, 0
    for _ in range(args.repeat):
        for name, path in systems.items():
            out = subprocess.run([sys.executable, __file__, "--ssp", str(path), "--scenario", args.scenario,
                                  "--stop", repr(args.stop), "--repeat", "1", "--record", args.record, "--json"],
                                 check=True, capture_output=True, text=True).stdout
            res = json.loads(out.splitlines()[-1])
            for label, vals in res["rows"]:
                per.setdefault(label, {n: [] for n in systems})[name] += vals
            counts, n_steps = res["counts"], res["n_steps"]
    return list(per.items()), counts, n_steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ssp", default="build/steepland.ssp")
    ap.add_argument("--scenario", default="default")
    ap.add_argument("--stop", type=float, default=60.0)
    ap.add_argument("--repeat", type=int, default=5)
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--baseline", help="a directory holding an older steepland package to compare")
    group.add_argument("--baseline-ssp", help="a system built from an older checkout, flown by this checkout's "
                                              "master in child processes beside --ssp")
    ap.add_argument("--record", choices=("all", "campaign"), default="all",
                    help="all: every output recorded (steepland bench, steepland fly); campaign: only what a "
                         "campaign run records (the touchdown latch), so only connected outputs are read")
    ap.add_argument("--json", action="store_true", help=argparse.SUPPRESS)  # a child's output
    args = ap.parse_args()
    ssp = Path(args.ssp)

    import steepland
    from steepland.cosim.flight import resolve_scenario, seeded
    from steepland.cosim.master import Master

    record = None
    if args.record == "campaign":
        from steepland.campaign.runner import RECORD as record
    if args.baseline_ssp:
        columns = ["baseline", "this checkout"]
        rows, counts, n_steps = in_children(args, {"baseline": Path(args.baseline_ssp), "this checkout": ssp})
    else:
        masters = {"this checkout": (steepland, ssp)}
        if args.baseline:
            masters = {"baseline": (load_package(Path(args.baseline), "steepland_baseline"), ssp), **masters}
        with Master(ssp, {}) as m:
            values = seeded(resolve_scenario(args.scenario, ssp), 1, m.components)
        columns = list(masters)
        rows, counts, n_steps = measure(masters, {n: values for n in masters}, args.stop, args.repeat, record)
        if args.json:
            print(json.dumps({"rows": [(label, per["this checkout"]) for label, per in rows],
                              "counts": counts, "n_steps": n_steps}))
            return

    def fmt(xs):
        return f"{min(xs):7.1f} {statistics.median(xs):7.1f}"

    systems = f"{args.baseline_ssp} (baseline), {ssp}" if args.baseline_ssp else str(ssp)
    print(f"per-step costs, us per 0.05 s base step: {systems}, scenario {args.scenario} (seed 1), {args.stop:g} s "
          f"simulated ({n_steps} steps), recording {args.record}, {args.repeat} repeats interleaved; load average "
          + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
    print(f"{'':<30}" + "".join(f"{name:>16}" for name in columns))
    print(f"{'':<30}" + "".join(f"{'min':>8}{'median':>8}" for _ in columns))
    for label, per in rows:
        print(f"{label:<30}" + "".join(f" {fmt(per[n])}" for n in columns))
    print("FMI calls per base step: " + "; ".join(
        f"{c} " + ", ".join(f"{k} {v:g}" for k, v in sorted(kinds.items()) if v) for c, kinds in counts.items()))


if __name__ == "__main__":
    main()
