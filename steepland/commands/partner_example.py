"""Fly the steepland autopilot FMU against an aircraft FMU, with fmpy only (a partner's example).

    python partner_example.py AIRCRAFT.fmu [STOP_S]

Beside this file: steepland_autopilot.fmu, steepland_mls_sensors.fmu and start.json (the start
point and parameters of a calm 30 deg localizer intercept). The aircraft FMU needs steepland's
aircraft interface: the inputs aileron_cmd, elevator_cmd (positions, rad), rudder_rate_cmd,
stabilizer_rate_cmd, throttle_rate_cmd (rad/s), and the outputs the sensor FMU reads (x_rwy,
y_rwy, ..., the same names). Still air: the aircraft's wind inputs, if any, stay 0.

Scheme: a fixed 0.05 s step; at every point each FMU's inputs are set from the others'
outputs of that point, then each steps (the autopilot every second point, 0.1 s; its outputs
are passed on when its step ends, as its parameter outputs_at_step_end = true says).
Prints the modes and the touchdown; exit status 0 if the aircraft touched down.
"""

from __future__ import annotations

import json
import shutil
import sys
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

DT = 0.05
HERE = Path(__file__).resolve().parent


class Unit:
    """One FMU instance: set/get by variable name."""

    def __init__(self, path: Path, name: str, parameters: dict, upstream: dict | None = None):
        """upstream: the outputs feeding this FMU's inputs, set before it initializes (so its
        initial outputs are those of the connected system, as an SSP master does)."""
        self.md = read_model_description(str(path))
        self.dir = extract(str(path))
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.fmu.instantiate()
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.outputs = [v.name for v in self.md.modelVariables if v.causality == "output"]
        self.inputs = [v.name for v in self.md.modelVariables if v.causality == "input"]
        self.set(parameters)
        self.feed(upstream or {})
        self.fmu.exitInitializationMode()

    def feed(self, outputs: dict) -> None:
        """Set every input of this FMU that `outputs` has (connection by name)."""
        self.set({k: outputs[k] for k in self.inputs if k in outputs})

    def set(self, values: dict) -> None:
        for k, x in values.items():
            v = self.vars[k]
            if v.type == "Real":
                self.fmu.setReal([v.valueReference], [float(x)])
            elif v.type == "Boolean":
                self.fmu.setBoolean([v.valueReference], [bool(x)])
            else:
                self.fmu.setInteger([v.valueReference], [int(x)])

    def get(self) -> dict:
        out = {}
        for k in self.outputs:
            v = self.vars[k]
            get = {"Real": self.fmu.getReal, "Boolean": self.fmu.getBoolean}.get(v.type, self.fmu.getInteger)
            out[k] = get([v.valueReference])[0]
        return out

    def close(self) -> None:
        self.fmu.terminate()
        self.fmu.freeInstance()
        shutil.rmtree(self.dir, ignore_errors=True)


def fly(aircraft_fmu: Path, stop: float = 200.0) -> dict:
    start = json.loads((HERE / "start.json").read_text())
    ac = Unit(aircraft_fmu, "aircraft", start["aircraft"])
    a = ac.get()
    se = Unit(HERE / "steepland_mls_sensors.fmu", "sensors", start.get("sensors", {}), a)
    s = se.get()
    ap = Unit(HERE / "steepland_autopilot.fmu", "autopilot", start.get("autopilot", {}), s)
    p = ap.get()
    pending = None
    modes = None
    try:
        for n in range(int(round(stop / DT))):
            t = n * DT
            if n % 2 == 0 and pending is not None:
                p = pending                        # the autopilot step that ended at t
            ac.feed(p)
            se.feed(a)
            ac.fmu.doStep(t, DT)
            se.fmu.doStep(t, DT)
            if n % 2 == 0:
                ap.feed(s)
                ap.fmu.doStep(t, 2 * DT)
                pending = ap.get()
                if (pending["lateral_mode"], pending["vertical_mode"]) != modes:
                    modes = (pending["lateral_mode"], pending["vertical_mode"])
                    print(f"t = {t + 2 * DT:6.1f} s: lateral mode {modes[0]}, vertical mode {modes[1]}")
            a, s = ac.get(), se.get()
            if a.get("touchdown"):
                break
    finally:
        for u in (ap, se, ac):
            u.close()
    return a


def main(argv=None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        print(__doc__)
        return 2
    a = fly(Path(argv[0]), float(argv[1]) if len(argv) > 1 else 200.0)
    if not a.get("touchdown"):
        print("no touchdown")
        return 1
    print(f"touchdown at t = {a['td_time']:.2f} s, {a['td_x_rwy']:.1f} m past the GPIP, "
          f"{a['td_y_rwy']:+.2f} m from the centerline, sink rate {a['td_sink_rate']:.2f} m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
