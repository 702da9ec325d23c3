"""The autopilot FMU (FMI 2.0 co-simulation, fixed communication step 0.1 s)."""

from __future__ import annotations

import math
import operator
import os

from steepland.runtime.errors import ModelInputError
from steepland.runtime.slave import Fmi2Slave

from .autopilot import GAINS_FILE, Autopilot, load_gains
from .interface import (
    BOOL_PARAMETERS,
    BOOLEAN_OUTPUTS,
    COMMAND_OUTPUTS,
    ESTIMATE_OUTPUTS,
    FLAG_INPUTS,
    INPUT_STARTS,
    INTEGER_OUTPUTS,
    MEAS_INPUTS,
    MEAS_NAMES,
    PARAMETERS,
)

#: the outputs by kind, in the order they are published
_REAL_OUTPUTS = tuple(n for n, _, _ in COMMAND_OUTPUTS + ESTIMATE_OUTPUTS)
_INTEGER_OUTPUTS = tuple(n for n, _ in INTEGER_OUTPUTS)
_BOOLEAN_OUTPUTS = tuple(n for n, _ in BOOLEAN_OUTPUTS)
#: each kind's values out of the core's output dict in one C call (a tuple, in that order)
_real_values = operator.itemgetter(*_REAL_OUTPUTS)
_integer_values = operator.itemgetter(*_INTEGER_OUTPUTS)
_boolean_values = operator.itemgetter(*_BOOLEAN_OUTPUTS)


class AutopilotFMU(Fmi2Slave):
    model_identifier = "steepland_autopilot"
    description = ("Digital guidance and control law of the TCV B-737 6-degree steep-approach MLS "
                   "autoland: constant-gain Kalman filters and sampled-data LQR (paper Sections III.B "
                   "and IV; see documentation/README.md)")
    step_size = 0.1
    stop_time = 30.0                 # the cross-check experiment (steepland_autopilot_ref.opt)
    runtime_packages = ("numpy",)
    resource_files = (("steepland_autopilot", GAINS_FILE),)
    #: Real inputs that may be NaN: a bad or missing measurement makes the filters coast on
    #: their prediction for it (and a warning is logged) instead of refusing the step.
    nan_inputs = frozenset(MEAS_NAMES)

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        # the airspeed input starts at the design airspeed of the gains the FMU ships, and
        # gross_weight at their design mass
        design = self._gains()["design"]
        start = dict(INPUT_STARTS, airspeed_meas=design["U0"])
        for name, unit, desc in MEAS_INPUTS:
            self.real(name, "input", unit, desc + " (NaN allowed: the filter coasts)", start[name])
        for name, desc, start in FLAG_INPUTS:
            self.boolean(name, "input", desc, start)
        for name, unit, desc, default, lo, hi in PARAMETERS:
            default = design["mass"] if name == "gross_weight" else default
            self.real(name, "parameter", unit, desc, default, min=lo, max=hi)
        for name, desc, default in BOOL_PARAMETERS:
            self.boolean(name, "parameter", desc, default)
        # outputs change only in do_step and hold until the next one: no direct feedthrough
        for name, unit, desc in COMMAND_OUTPUTS + ESTIMATE_OUTPUTS:
            self.real(name, "output", unit, desc, variability="discrete", depends_on=(), init_depends_on=())
        for name, desc in INTEGER_OUTPUTS:
            self.integer(name, "output", desc, depends_on=(), init_depends_on=())
        for name, desc in BOOLEAN_OUTPUTS:
            self.boolean(name, "output", desc, depends_on=(), init_depends_on=())
        # the measurement inputs are checked (and NaN handled) by the autopilot itself
        self._inputs[:] = [i for i in self._inputs if i[0] not in self.nan_inputs]
        if hasattr(self, "_input_bounds"):
            self._input_bounds = None
        self.core: Autopilot | None = None
        self._publish_outputs(None)

    def _gains(self) -> dict:
        path = os.path.join(self.resources, "data", GAINS_FILE) if self.resources else None
        return load_gains(path)

    def initialize(self) -> None:
        params = {p[0]: float(getattr(self, p[0])) for p in PARAMETERS}
        params.update({p[0]: bool(getattr(self, p[0])) for p in BOOL_PARAMETERS})
        try:
            self.core = Autopilot(self._gains(), params)
        except ModelInputError:       # names its variable already (gross_weight)
            raise
        except ValueError as exc:     # the geometry or the flare path cannot be built
            msg = str(exc)
            name = ("el_antenna_x" if "el_antenna_x" in msg else
                    "touchdown_sink_rate" if "sink rate" in msg else "flare_height")
            raise ModelInputError(name, params[name], msg) from None
        self._publish_outputs(self.core.outputs())

    def step(self, t: float, dt: float) -> None:
        # the inputs are plain attributes: the core reads its names from the instance's
        # own dict (a mapping of them), not from a copy made every step
        out = self.core.step(t, self.__dict__)
        for w in self.core.warnings:
            self.log(f"{self.model_identifier} ({self.instance_name}): {w}", "warning")
        for n in self.core.notes:
            self.log(f"{self.model_identifier} ({self.instance_name}): {n}", "ok")
        self._publish_outputs(out)

    def _publish_outputs(self, out: dict | None) -> None:
        d = self.__dict__
        if out is None:
            d.update(dict.fromkeys(_REAL_OUTPUTS, 0.0))
            d.update(dict.fromkeys(_INTEGER_OUTPUTS, 0))
            d.update(dict.fromkeys(_BOOLEAN_OUTPUTS, False))
            return
        # one dict update per kind, every step (52 outputs); a value that is not finite is
        # published as 0
        real = _real_values(out)
        if not all(map(math.isfinite, real)):
            real = [v if math.isfinite(v) else 0.0 for v in real]
        d.update(zip(_REAL_OUTPUTS, real))
        d.update(zip(_INTEGER_OUTPUTS, map(int, _integer_values(out))))
        d.update(zip(_BOOLEAN_OUTPUTS, map(bool, _boolean_values(out))))
