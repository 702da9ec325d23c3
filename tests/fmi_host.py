"""A bare FMI host for tests: its own logger records every message, debug logging off."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, defaultCallbacks, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE

_REPO = str(Path(__file__).resolve().parents[1])

#: Prelude of a script run with `python -I`: every steepland package is made
#: unimportable, as in a partner's Python that has only numpy, scipy and fmpy. The
#: installed packages stay on the path even when the virtual environment lives inside
#: the checkout (as .ci/run's does); the editable install's finder goes.
HIDE_STEEPLAND = f"""
import importlib.abc, sys
BLOCKED = {{"steepland", "steepland_aircraft", "steepland_wind", "steepland_mls_sensors",
            "steepland_autopilot"}}
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ImportError("steepland hidden for this test: " + name)
sys.meta_path = [Block()] + [f for f in sys.meta_path if "editable" not in repr(f)]
sys.path = [p for p in sys.path if "site-packages" in p or
            ("steepland" not in p and not p.startswith({_REPO!r}))]
"""


def recording_callbacks(messages: list) -> tuple[fmi2CallbackFunctions, object]:
    """Callbacks whose logger appends (status, message) to `messages`, and the ctypes
    closure to keep alive as long as the instance lives.

    Never hand such a logger to fmpy's `fmpy.logging.addLoggerProxy`: its native proxy keeps
    ONE process-wide target (a static `s_logger`, set by every call), which fmpy's own
    `defaultCallbacks` also log through. A per-instance closure put there takes over every
    later default-callback instance's messages, and once it is garbage collected the next
    message any FMU logs calls freed memory (session 26: test_wind_fmu.py's Instance did
    this; a warning of the autopilot in test_build.py's side-by-side test then crashed
    pytest). Without the proxy the message arrives as the printf format the shim made
    (no arguments, '%' doubled)."""

    def logger(env, instance, status, category, message):
        messages.append((status, message.decode(errors="replace").replace("%%", "%")))

    closure = fmi2CallbackLoggerTYPE(logger)
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = closure
    callbacks.allocateMemory = defaultCallbacks.allocateMemory
    callbacks.freeMemory = defaultCallbacks.freeMemory
    return callbacks, closure


class Host:
    """A bare fmpy host with its own logger that records every message."""

    def __init__(self, fmu_path: str, name: str = "ac"):
        self.dir = extract(fmu_path)
        self.md = read_model_description(self.dir)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.messages: list[tuple[int, str]] = []
        callbacks, self._cb = recording_callbacks(self.messages)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(loggingOn=False, callbacks=callbacks)

    def start(self, **params):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        for k, v in params.items():
            self.fmu.setReal([self.vr[k]], [v])
        self.fmu.exitInitializationMode()

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def status(self, function: str, *args) -> int:
        """The raw status of one FMI call on this instance (fmpy's wrappers raise instead);
        lists become the C arrays the function expects."""
        f = self.fmu._functions[function]
        converted = []
        for arg, ctype in zip(args, f.argtypes[1:]):
            if isinstance(arg, (list, tuple)):
                arg = (ctype._type_ * len(arg))(*arg)
            converted.append(arg)
        return f(self.fmu.component, *converted)

    def free(self) -> None:
        """fmi2FreeInstance, then fmpy unloads the binary: call nothing on it after this."""
        if self.fmu.component is not None:
            self.fmu.freeInstance()
            self.fmu.component = None

    def last(self) -> str:
        return self.messages[-1][1] if self.messages else ""


def write_csv(path: Path, table: np.ndarray) -> None:
    """Cross-check CSV (Reference-FMUs style): time first, names quoted, no units row;
    floats in shortest round-trip repr, Booleans as 0/1."""
    with open(path, "w") as fh:
        fh.write(",".join(f'"{n}"' for n in table.dtype.names) + "\n")
        for row in table.tolist():
            fh.write(",".join(str(int(v)) if isinstance(v, (bool, np.bool_)) else repr(float(v))
                              for v in row) + "\n")
