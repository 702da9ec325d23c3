"""Cost of the wind's and the sensors' 20 Hz model steps, replayed on the inputs of one landing.

    .venv/bin/python benchmarks/wind_sensors_step.py [--baseline REV] [--repeat N] [--clock cpu]
                                                     [--scenario-seed N]

Flies the in-process closed loop (steepland.cosim.closed_loop.fly, the paper's default scenario,
turbulence and sensor noise seeded) once to touchdown and keeps, for the turbulence
(`DrydenTurbulence`, fmus/wind) and the sensors (`SensorModel`, fmus/mls_sensors), the
arguments they were made with and the inputs of every step (the start's and each step's).
Those are replayed into fresh models: this tree's and, with ``--baseline REV``, the FMU's
package as it was at git revision REV (extracted into a temporary package whose imports
name it instead of today's; the sensors' with the MLS geometry module they bundle,
steepland/runtime/mls.py, at REV too), the repeats of the two interleaved so that the
machine's load falls on both alike.

It prints min and median over the repeats of the time per step (wall, or with ``--clock cpu``
this thread's CPU time), and with a baseline the ratio and the number of output values
(every output of every step) that differ between the two (0 means bit for bit identical).
This is a measurement, not a test: nothing is asserted.
"""

from __future__ import annotations

import importlib
import os
import statistics
import subprocess
import sys
from pathlib import Path

from autopilot_step import differing, replay_arguments
from revision import REPO, package_at

# what the turbulence publishes besides its state (whose elements are the six gusts)
PARAMETER_OUTPUTS = ("sigma_u", "sigma_v", "sigma_w", "L_u", "L_v", "L_w")


class Model:
    """One FMU's model: how it is recorded in the closed loop and replayed."""

    def __init__(self, label: str, package: str, folder: str, module: str, cls: str, start: str, step: str):
        self.label, self.package, self.folder = label, package, folder
        self.module, self.cls, self.start, self.step = module, cls, start, step
        self.args: tuple = ()
        self.inputs: list[tuple] = []

    def today(self):
        return getattr(importlib.import_module(f"{self.package}.{self.module}"), self.cls)

    def at(self, rev: str):
        """The model's class at git revision `rev`, its package's imports naming the copy."""
        name = package_at(rev, self.folder, f"{self.package}_baseline", (".py",))
        folder = Path(sys.path[0]) / name
        if self.package == "steepland_mls_sensors":
            mls = subprocess.run(["git", "show", f"{rev}:steepland/runtime/mls.py"], cwd=REPO, check=True,
                                 capture_output=True, text=True).stdout
            (folder / "mls.py").write_text(mls)
        for path in folder.glob("*.py"):
            text = path.read_text().replace(f"{self.package}.", f"{name}.")
            path.write_text(text.replace("steepland.runtime.mls", f"{name}.mls"))
        return getattr(importlib.import_module(f"{name}.{self.module}"), self.cls)

    def recording(self, cls):
        """A subclass of cls that keeps its constructor's arguments and every input."""
        model = self

        def start(obj, *u):
            model.inputs.append(u)
            return getattr(cls, model.start)(obj, *u)

        def step(obj, *u):
            model.inputs.append(u)
            return getattr(cls, model.step)(obj, *u)

        def init(obj, *args):
            model.args = args
            cls.__init__(obj, *args)
        return type(f"Recording{cls.__name__}", (cls,), {"__init__": init, self.start: start, self.step: step})

    def replay(self, cls, clock) -> tuple[float, list]:
        """Seconds per step over the recorded steps, and the outputs of the start and every step."""
        m = cls(*self.args)
        first, *steps = self.inputs
        if self.package == "steepland_mls_sensors":
            from steepland_mls_sensors.interface import OUTPUT_NAMES
            outs = [m.initial(*first)]
            update = m.update
            t0 = clock()
            for u in steps:
                outs.append(update(*u))
            sec = (clock() - t0) / len(steps)
            return sec, [dict(zip(OUTPUT_NAMES, o)) for o in outs]
        m.start(*first)
        step = m.step
        states = []  # the state after every step (its list is new each step) and the design's parameters
        keep = states.append
        t0 = clock()
        for u in steps:
            step(*u)
            keep((m.x, m.params))
        sec = (clock() - t0) / len(steps)
        names = tuple(f"x_{n}" for n in cls.STATE_NAMES) + PARAMETER_OUTPUTS
        return sec, [dict(zip(names, (*x, *params))) for x, params in states]


MODELS = (Model("wind (DrydenTurbulence.step)", "steepland_wind", "fmus/wind", "dryden", "DrydenTurbulence",
                "start", "step"),
          Model("sensors (SensorModel.update)", "steepland_mls_sensors", "fmus/mls_sensors", "sensors",
                "SensorModel", "initial", "update"))


def record_landing(seed: int) -> dict:
    """Fly one landing with both models recording; its touchdown."""
    from steepland.cosim import closed_loop
    from steepland.cosim.closed_loop import Scenario, fly

    names = {m: m.cls for m in MODELS}
    saved = {m: getattr(closed_loop, n) for m, n in names.items()}
    for m, n in names.items():
        setattr(closed_loop, n, m.recording(saved[m]))
    try:
        return fly(Scenario(seed=seed, sensor_seed=seed)).touchdown
    finally:
        for m, n in names.items():
            setattr(closed_loop, n, saved[m])


def main() -> None:
    args, clock = replay_arguments(__doc__, "the models")
    touchdown = record_landing(args.scenario_seed)
    columns = ([args.baseline[:10]] if args.baseline else []) + ["this tree"]
    classes = {m: dict(zip(columns, ([m.at(args.baseline)] if args.baseline else []) + [m.today()]))
               for m in MODELS}
    times = {m: {c: [] for c in columns} for m in MODELS}
    outs: dict = {m: {} for m in MODELS}
    # one untimed pass first: the turbulence caches its designs per module, and the recording
    # flight has filled this tree's cache only
    for _ in range(args.repeat + 1):
        for m in MODELS:
            for c in columns:
                sec, outs[m][c] = m.replay(classes[m][c], clock)
                times[m][c].append(sec)
    times = {m: {c: ts[1:] for c, ts in per.items()} for m, per in times.items()}
    print(f"model steps replayed on {len(MODELS[0].inputs) - 1} steps of one landing (seed {args.scenario_seed}, "
          f"touchdown {touchdown['happened']}), {args.repeat} repeats interleaved, "
          f"{'thread CPU' if args.clock == 'cpu' else 'wall'} time; load average "
          + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
    print(f"{'us per 20 Hz step':<30}" + "".join(f"{c:>20}" for c in columns))
    print(f"{'':<30}" + "".join(f"{'min':>10}{'median':>10}" for _ in columns))
    for m in MODELS:
        print(f"{m.label:<30}" + "".join(f"{min(ts) * 1e6:10.2f}{statistics.median(ts) * 1e6:10.2f}"
                                         for ts in times[m].values()))
    if args.baseline:
        n0, n1 = columns
        for m in MODELS:
            t0, t1 = times[m][n0], times[m][n1]
            bad, n, worst, name = differing(outs[m][n0], outs[m][n1])
            print(f"{m.label}: ratio (this tree / {n0}) min {min(t1) / min(t0):.3f}, median "
                  f"{statistics.median(t1) / statistics.median(t0):.3f}; outputs differing from {n0}: "
                  f"{bad} of {n} values; largest difference {worst:.2g} of a signal's range over the landing"
                  + (f" ({name})" if name else ""))


if __name__ == "__main__":
    main()
