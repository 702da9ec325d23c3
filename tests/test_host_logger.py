"""Test hosts must not take over fmpy's process-wide logger (session 26).

fmpy's `addLoggerProxy` keeps one native target for every callbacks struct it has proxied,
fmpy's own `defaultCallbacks` included. test_wind_fmu.py's and test_sensors_fmu.py's
Instance once put a per-instance closure there; after such an Instance was collected, the
next message of any FMU instantiated with fmpy's default callbacks (the autopilot's
innovation-gate warning on its first fmi2DoStep in test_build.py's side-by-side test) called
freed memory and killed pytest with a segmentation fault (tests/test_wind_fmu.py followed by
test_every_fmu_loads_side_by_side_in_one_process, on d1363b6). The FMU was innocent: the
shim called the logger the host gave it, and the crash was inside fmpy's proxy.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

TESTS = Path(__file__).resolve().parent

# A recording instance made, stepped, freed and collected; then a default-callback instance
# of another FMU that logs a warning on its first step, as the side-by-side test does.
SEQUENCE = """
import gc, sys
sys.path.insert(0, {tests!r})
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave
from test_wind_fmu import Instance

inst = Instance({wind!r}, str(extract({wind!r})))
inst.init()
inst.step()
inst.free()
del inst
gc.collect()

d = extract({autopilot!r})
md = read_model_description(d)
fmu = FMU2Slave(guid=md.guid, unzipDirectory=d, modelIdentifier=md.coSimulation.modelIdentifier,
                instanceName="autopilot")
fmu.instantiate(loggingOn=False)
fmu.setupExperiment(startTime=0.0)
fmu.enterInitializationMode()
fmu.exitInitializationMode()
fmu.doStep(0.0, float(md.defaultExperiment.stepSize))
fmu.terminate()
fmu.freeInstance()
print("survived")
"""


def test_a_collected_recording_instance_leaves_the_default_logger_working(built_fmu):
    script = SEQUENCE.format(
        tests=str(TESTS), wind=built_fmu("wind"), autopilot=built_fmu("autopilot")
    )
    r = subprocess.run(
        [sys.executable, "-X", "faulthandler", "-c", script],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0 and "survived" in r.stdout, (
        r.returncode,
        r.stdout[-2000:],
        r.stderr[-4000:],
    )
    # the autopilot's warning went to fmpy's default printer, not to the freed test logger
    assert (
        "[WARNING] steepland_autopilot (autopilot)" in r.stdout and "innovation gate" in r.stdout
    ), r.stdout[-2000:]


def test_no_python_host_in_the_repository_proxies_its_logger():
    repo = TESTS.parent
    callers = [
        str(p.relative_to(repo))
        for d in ("tests", "tools", "benchmarks", "steepland")
        for p in (repo / d).rglob("*.py")
        if p != Path(__file__).resolve() and "addLoggerProxy(" in p.read_text()
    ]
    assert callers == [], f"{callers}: use fmi_host.recording_callbacks (see its docstring)"
