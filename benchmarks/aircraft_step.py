"""Per-call cost of the aircraft FMU's hot path, from the equations up to fmpy.

    .venv/bin/python benchmarks/aircraft_step.py [--quick] [--baseline REV] [--clock cpu]
                                                 [--calls N] [--repeat N]

Prints one table with the time per call of

* ``Aircraft.derivatives`` (as RK4 calls it, and with the ``out`` dict outputs() needs),
* ``Aircraft.rk4`` (one 25 ms sub-step),
* ``Vehicle.step`` (one 0.05 s communication step, 2 RK4 sub-steps) and ``Vehicle.outputs``,
* the FMU class in-process: ``do_step``, ``get_real`` of every output, ``set_real`` of every input,
* the built FMU through fmpy's ``FMU2Slave``: setReal(inputs) + doStep + getReal(outputs),
  both through the fmpy methods and through the raw fmi2 functions with preallocated ctypes
  arrays, as steepland.cosim.master does.

The air and the commands change at every step (the wind FMU's gusts do), so no result
can come from a cache that holds only for unchanged inputs; one extra row steps in
steady air, where Vehicle.step reuses the outputs' evaluation as its first RK4 stage, and one
steps 8 m above the runway, in ground effect. The aircraft runs as the FMU does by default
(ground effect on). Each figure is the best of several repeats of many calls (the least
disturbed run on a shared machine), with the median beside it.

``--baseline REV`` also measures the aircraft package as it was at git revision REV
(fmus/aircraft extracted into a temporary package, with today's data file and steepland
runtime; for the fmpy rows built into an FMU as today's is), interleaved with today's in the
same run, and prints both side by side with their ratio. ``--clock cpu`` times with this
thread's CPU time instead of the wall clock: on a loaded machine the waits for a core then
stay out of the figures (cache and frequency effects do not). This is a measurement, not a
test: nothing is asserted.
"""

from __future__ import annotations

import argparse
import ctypes
import importlib
import inspect
import math
import statistics
import tempfile
import time
from pathlib import Path

from revision import package_at

from steepland.runtime.aircraft_data import load, load_tables
from steepland_aircraft.interface import INPUTS
from steepland_aircraft.model import Air, Commands
from steepland_aircraft.trim import trim

# the design point (airspeed, glideslope) of the data file both the in-process rows and the
# built FMU use: the default one, the B-737's (61.73 m/s on -6 deg)
_DESIGN = load()
V0, GAMMA0 = _DESIGN["design_airspeed_mps"], _DESIGN["design_gamma_rad"]
START = {"x0_rwy": -3000.0, "height0": 300.0, "airspeed0": V0, "gamma0": GAMMA0}
# in ground effect (AERORP below 31.75 m); the rows that start here put the state back every
# 10 steps (3 m of descent), so that the aircraft neither lands nor leaves ground effect
START_LOW = {**START, "x0_rwy": -240.0, "height0": 25.0}
N_PLAN = 400  # distinct (commands, air) pairs, cycled
# the clock of every figure: wall time, or with --clock cpu this thread's CPU time (on a
# loaded machine the time the process waits for a core then stays out of the figures)
_now = time.perf_counter


def plan():
    """Commands and air that change every step, within the FMU's input ranges."""
    out = []
    for k in range(N_PLAN):
        t = 0.05 * k
        cmd = Commands(aileron=0.03 * math.sin(0.9 * t), elevator=-0.01 * math.sin(0.4 * t),
                       rudder_rate=0.01 * math.cos(0.6 * t), stabilizer_rate=0.0005 * math.sin(0.2 * t),
                       throttle_rate=0.01 * math.sin(0.3 * t))
        air = Air(wx=-5.0 + math.sin(0.3 * t), wy=3.0 + 0.5 * math.cos(0.7 * t), wz=0.2 * math.sin(0.2 * t),
                  ug=math.sin(1.1 * t), vg=2.0 * math.cos(0.9 * t), wg=0.8 * math.sin(1.7 * t),
                  pg=0.01 * math.sin(2.1 * t), qg=0.005 * math.cos(1.3 * t), rg=0.008 * math.sin(0.5 * t))
        out.append((cmd, air))
    return out


def best(fn, calls: int, repeat: int, setup=None) -> tuple[float, float]:
    """Seconds per call, (min, median) of `repeat` runs of fn(setup()) making `calls` calls;
    the setup (a fresh trimmed instance, say) is not timed."""
    times = []
    for _ in range(repeat):
        arg = setup() if setup is not None else None
        t0 = _now()
        fn(arg)
        elapsed = _now() - t0
        # a case that times only part of each call (do_step without set_real) says so
        times.append(getattr(arg, "bench_seconds", elapsed))
    return min(times) / calls, statistics.median(times) / calls


def package(name: str):
    """The aircraft package `name` as (Aircraft, Airframe, Vehicle, AircraftFMU, airframe
    arguments): today's runs with the FMU's default ground effect, an old one as it was."""
    model = importlib.import_module(f"{name}.model")
    vehicle = importlib.import_module(f"{name}.vehicle")
    fmu = importlib.import_module(f"{name}.fmu")
    extra = ()
    if "ground_effect" in inspect.signature(model.Airframe).parameters:
        extra = (1.225, load_tables(), 1.0)
    return model.Aircraft, model.Airframe, vehicle.Vehicle, fmu.AircraftFMU, extra


def baseline_package(rev: str) -> str:
    """fmus/aircraft at git revision `rev`, importable as steepland_aircraft_baseline."""
    return package_at(rev, "fmus/aircraft", "steepland_aircraft_baseline")


def in_process_cases(calls: int, pkg: str = "steepland_aircraft"):
    """(name, fn, calls per run, setup) of every in-process row, for package `pkg`."""
    Aircraft, Airframe, Vehicle, AircraftFMU, extra = package(pkg)
    data = load()
    pl = plan()
    ac = Aircraft(Airframe(data, *extra))
    # both packages start from the same states: today's free-air trims at 300 m and at 8 m
    # (as Python floats, as Vehicle keeps them: numpy scalars would double the cost)
    s0 = [float(x) for x in trim(Aircraft(Airframe(data)), V0, GAMMA0, 0.0, (-3000.0, 0.0, -300.0)).state]
    s_low = [float(x) for x in trim(Aircraft(Airframe(data)), V0, GAMMA0, 0.0, (-80.0, 0.0, -8.0)).state]
    cases = []

    def derivs(_):
        f = ac.derivatives
        for i in range(calls):
            c, a = pl[i % N_PLAN]
            f(s0, c, a, None, False)

    def derivs_out(_):
        f = ac.derivatives
        for i in range(calls):
            c, a = pl[i % N_PLAN]
            f(s0, c, a, {})

    def rk4(_):
        f = ac.rk4
        for i in range(calls):
            c, a = pl[i % N_PLAN]
            f(s0, c, a, 0.025)

    cases.append(("Aircraft.derivatives (rk4 stage)", derivs, calls, None))
    cases.append(("Aircraft.derivatives(out={})", derivs_out, calls, None))
    cases.append(("Aircraft.rk4 (one 25 ms sub-step)", rk4, calls, None))

    n_steps = min(calls, N_PLAN)

    def fresh(state=s0):
        return Vehicle(Aircraft(Airframe(data, *extra)), list(state), 0.0)  # its default sub-steps, as the FMU

    def step(v):
        for i in range(n_steps):
            c, a = pl[i]
            v.step(0.05, c, a)

    def outputs(v):
        for i in range(n_steps):
            c, a = pl[i]
            v.outputs(a, c)

    def step_outputs(v):
        for i in range(n_steps):
            c, a = pl[i]
            v.step(0.05, c, a)
            v.outputs(a, c)

    cases.append(("Vehicle.step (0.05 s, default sub-steps)", step, n_steps, fresh))
    cases.append(("Vehicle.outputs", outputs, n_steps, fresh))
    cases.append(("Vehicle.step + outputs", step_outputs, n_steps, fresh))

    steady_cmd, steady_air = Commands(aileron=0.02), Air(wx=-5.0, wy=3.0)

    def step_outputs_steady(v):
        for _ in range(n_steps):
            v.step(0.05, steady_cmd, steady_air)
            v.outputs(steady_air, steady_cmd)

    # calm or steady air: the only case where a step may reuse the outputs' evaluation
    cases.append(("  the same in steady air", step_outputs_steady, n_steps, fresh))

    # 8 m above the runway, in ground effect (today's package); the vehicle is put back every
    # 10 steps (3 m of descent) so that it never lands
    def step_outputs_low(v):
        for i in range(n_steps):
            if i % 10 == 0:
                v.state = list(s_low)
                v._last_eval = None
            c, a = pl[i]
            v.step(0.05, c, a)
            v.outputs(a, c)

    cases.append(("  the same 8 m up (ground effect)", step_outputs_low, n_steps, lambda: fresh(s_low)))

    # the FMU class without FMI: the calls pythonfmu's binary makes
    def fresh_fmu(start=START):
        fm = AircraftFMU(instance_name="bench", resources=None)
        fm.enter_initialization_mode()
        vr = {v.name: v.vr for v in fm.variables}
        for name, value in start.items():
            fm.set_real([vr[name]], [value])
        fm.exit_initialization_mode()
        fm.bench_low, fm.bench_start = start is START_LOW, list(fm.vehicle.state)
        return fm

    f = fresh_fmu()
    vr = {v.name: v.vr for v in f.variables}
    in_vrs = [vr[name] for name, *_ in INPUTS]
    out_vrs = [v.vr for v in f.variables if v.causality == "output" and v.kind == "Real"]
    in_values = [[c.aileron, c.elevator, c.rudder_rate, c.stabilizer_rate, c.throttle_rate,
                  a.wx, a.wy, a.wz, a.ug, a.vg, a.wg, a.pg, a.qg, a.rg] for c, a in pl]

    def put_back(fm, i):
        if i % 10 == 0 and fm.bench_low:
            fm.vehicle.state = list(fm.bench_start)
            fm.vehicle._last_eval = None

    def fmu_cycle(fm):
        t = 0.0
        for i in range(n_steps):
            put_back(fm, i)
            fm.set_real(in_vrs, in_values[i])
            fm.do_step(t, 0.05)
            fm.get_real(out_vrs)
            t += 0.05

    def fmu_do_step(fm):
        # what the master sees of a doStep: the layer's checks, the model step, the publishing
        t = 0.0
        for i in range(n_steps):
            put_back(fm, i)
            fm.set_real(in_vrs, in_values[i])
            t0 = _now()
            fm.do_step(t, 0.05)
            fm.bench_seconds += _now() - t0
            t += 0.05

    def fresh_fmu_timed(start=START):
        fm = fresh_fmu(start)
        fm.bench_seconds = 0.0
        return fm

    def fmu_get(fm):
        for _ in range(calls):
            fm.get_real(out_vrs)

    def fmu_set(fm):
        for i in range(calls):
            fm.set_real(in_vrs, in_values[i % N_PLAN])

    cases.append(("AircraftFMU set_real+do_step+get_real", fmu_cycle, n_steps, fresh_fmu))
    cases.append(("  the same from 25 m (ground effect)", fmu_cycle, n_steps, lambda: fresh_fmu(START_LOW)))
    cases.append(("AircraftFMU.do_step alone", fmu_do_step, n_steps, fresh_fmu_timed))
    cases.append(("  the same from 25 m (ground effect)", fmu_do_step, n_steps,
                  lambda: fresh_fmu_timed(START_LOW)))
    cases.append((f"AircraftFMU.get_real ({len(out_vrs)} outputs)", fmu_get, calls, lambda: f))
    cases.append((f"AircraftFMU.set_real ({len(in_vrs)} inputs)", fmu_set, calls, lambda: f))
    return cases, in_values


def timed(cases, repeat: int) -> list[tuple[str, tuple[float, float]]]:
    return [(name, best(fn, n, repeat, setup)) for name, fn, n, setup in cases]


def timed_pairs(base, now, repeat: int):
    """Both packages' rows, their repeats interleaved (base, now, base, ...) so that the
    machine's load falls on both alike: (name, (min, median) base, (min, median) now)."""
    out = []
    for (name, f0, n0, s0), (_, f1, n1, s1) in zip(base, now):
        t0, t1 = [], []
        for _ in range(repeat):
            t0.append(best(f0, n0, 1, s0)[0])
            t1.append(best(f1, n1, 1, s1)[0])
        out.append((name, (min(t0), statistics.median(t0)), (min(t1), statistics.median(t1))))
    return out


def fmpy_cases(in_values, n_steps: int, pkg: str = "steepland_aircraft"):
    """(name, fn, calls per run, setup) of the rows through fmpy, for the FMU built from
    package `pkg` (an old revision's package builds as today's does)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    from steepland.fmi.builder import build_fmu

    tmp = Path(tempfile.mkdtemp(prefix="steepland-bench-"))
    unzip = extract(str(build_fmu(f"{pkg}.fmu:AircraftFMU", tmp)))
    md = read_model_description(unzip)
    vr = {v.name: v.valueReference for v in md.modelVariables}
    in_vrs = [vr[name] for name, *_ in INPUTS]
    out_vrs = [v.valueReference for v in md.modelVariables if v.causality == "output" and v.type == "Real"]
    slaves = []

    def fresh(start=START):
        if slaves:  # one instance at a time: free the last run's
            old = slaves.pop()
            old.terminate()
            old.freeInstance()
        s = FMU2Slave(guid=md.guid, unzipDirectory=unzip,
                      modelIdentifier=md.coSimulation.modelIdentifier, instanceName="bench")
        s.instantiate(loggingOn=False)
        s.setupExperiment(startTime=0.0)
        s.enterInitializationMode()
        for name, value in start.items():
            s.setReal([vr[name]], [value])
        s.exitInitializationMode()
        # in ground effect the state is put back every 10 steps (outside the timing)
        s.bench_start = s.getFMUstate() if start is START_LOW else None
        s.bench_seconds = 0.0
        slaves.append(s)
        return s

    def api_cycle(s):
        t = 0.0
        t0 = _now()
        for i in range(n_steps):
            s.setReal(in_vrs, in_values[i])
            s.doStep(t, 0.05)
            s.getReal(out_vrs)
            t += 0.05
        s.bench_seconds = _now() - t0

    def api_do_step(s):
        t = 0.0
        for i in range(n_steps):
            if i % 10 == 0 and s.bench_start is not None:
                s.setFMUstate(s.bench_start)
                t = 0.0  # the saved state's time: the FMU refuses a step that skips time
            s.setReal(in_vrs, in_values[i])
            t0 = _now()
            s.doStep(t, 0.05)
            s.bench_seconds += _now() - t0
            t += 0.05

    # as steepland.cosim.master does: raw fmi2 functions, preallocated ctypes arrays
    c_in_vrs = (ctypes.c_uint * len(in_vrs))(*in_vrs)
    c_out_vrs = (ctypes.c_uint * len(out_vrs))(*out_vrs)
    c_out = (ctypes.c_double * len(out_vrs))()
    c_ins = [(ctypes.c_double * len(in_vrs))(*v) for v in in_values]

    def raw_cycle(s):
        fn = s._functions
        set_real, do_step, get_real = fn["fmi2SetReal"], fn["fmi2DoStep"], fn["fmi2GetReal"]
        comp, n_in, n_out = s.component, len(in_vrs), len(out_vrs)
        t = 0.0
        t0 = _now()
        for i in range(n_steps):
            set_real(comp, c_in_vrs, n_in, c_ins[i])
            do_step(comp, t, 0.05, 1)
            get_real(comp, c_out_vrs, n_out, c_out)
            t += 0.05
        s.bench_seconds = _now() - t0

    return [("fmpy FMU2Slave setReal+doStep+getReal", api_cycle, n_steps, fresh),
            ("fmpy FMU2Slave.doStep alone", api_do_step, n_steps, fresh),
            ("  the same from 25 m (ground effect)", api_do_step, n_steps, lambda: fresh(START_LOW)),
            ("fmpy raw fmi2 set+doStep+get (master)", raw_cycle, n_steps, fresh)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="fewer calls and repeats")
    ap.add_argument("--baseline", metavar="REV", help="also measure fmus/aircraft at git revision REV")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="wall time (perf_counter) or this thread's CPU time (thread_time)")
    ap.add_argument("--calls", type=int, help=f"calls per repeat (default {N_PLAN}, --quick 200)")
    ap.add_argument("--repeat", type=int, help="repeats (default 7, --quick 3; x3 with --baseline)")
    args = ap.parse_args()
    calls, repeat = (200, 3) if args.quick else (N_PLAN, 7)
    calls, repeat = args.calls or calls, args.repeat or repeat
    global _now
    _now = time.thread_time if args.clock == "cpu" else time.perf_counter
    if args.baseline:
        old = baseline_package(args.baseline)
        base, in_values = in_process_cases(calls, old)
        now, _ = in_process_cases(calls)
        n_steps = min(calls, N_PLAN)
        base += fmpy_cases(in_values, n_steps, old)
        now += fmpy_cases(in_values, n_steps)
        rows = timed_pairs(base, now, 3 * repeat)
        width = max(len(name) for name, *_ in rows)
        print(f"{'aircraft FMU hot path, us/call':{width}}  {args.baseline[:10]:>18}  {'this tree':>18}  ratio")
        print(f"{'':{width}}  {'min / median':>18}  {'min / median':>18}  (min, median)")
        for name, (om, od), (nm, nd) in rows:
            print(f"{name:{width}}  {om * 1e6:8.1f} / {od * 1e6:7.1f}  {nm * 1e6:8.1f} / {nd * 1e6:7.1f}  "
                  f"{nm / om:.3f}, {nd / od:.3f}")
        return
    cases, in_values = in_process_cases(calls)
    rows = timed(cases + fmpy_cases(in_values, min(calls, N_PLAN)), repeat)
    width = max(len(name) for name, _ in rows)
    print(f"{'aircraft FMU hot path':{width}}  us/call (min / median)")
    for name, (sec, med) in rows:
        print(f"{name:{width}}  {sec * 1e6:8.1f} / {med * 1e6:7.1f}")


if __name__ == "__main__":
    main()
