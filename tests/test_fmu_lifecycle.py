"""The shim in front of every FMU: host mistakes give fmi2Error naming the call, never
fmi2Fatal or a crash; after an error only fmi2FreeInstance is allowed; freed instances
are recognised. Each check runs on a fresh instance of the real FMU."""

from __future__ import annotations

import ctypes

import pytest
from fmi_host import Host
from fmpy.fmi2 import fmi2CallbackFunctions

OK, WARNING, ERROR = 0, 1, 3


@pytest.fixture
def wind(hosts):
    return lambda start=True: hosts("wind", start)


def _vr_of_kind(h: Host, kind: str, causality: str) -> int:
    return next(v.valueReference for v in h.md.modelVariables if v.type == kind and v.causality == causality)


@pytest.mark.parametrize("vr", [99999, 4294967295, 2147483647])
def test_unknown_value_reference(wind, vr):
    h = wind()
    assert h.status("fmi2GetReal", [vr], 1, [0.0]) == ERROR
    assert "fmi2GetReal" in h.last() and str(vr) in h.last() and "not a variable" in h.last()
    assert all(s < 4 for s, _ in h.messages)


def test_setter_of_another_type(wind):
    h = wind()
    seed = _vr_of_kind(h, "Integer", "parameter")
    assert h.status("fmi2SetReal", [seed], 1, [3.0]) == ERROR
    assert "fmi2SetReal" in h.last() and "Integer variable, not a Real" in h.last()


def test_setting_an_output_or_a_fixed_parameter(wind):
    h = wind()
    out = _vr_of_kind(h, "Real", "output")
    assert h.status("fmi2SetReal", [out], 1, [1.0]) == ERROR
    assert "fmi2SetReal" in h.last() and "is an output and cannot be set" in h.last()
    h = wind()
    param = _vr_of_kind(h, "Real", "parameter")
    assert h.status("fmi2SetReal", [param], 1, [1.0]) == ERROR      # fixed, after initialization
    assert "fixed parameter" in h.last() and "stepping" in h.last()


def test_calls_in_the_wrong_state(wind):
    h = wind(start=False)
    assert h.status("fmi2DoStep", 0.0, 0.05, 1) == ERROR
    assert "fmi2DoStep is not allowed in state instantiated" in h.last()
    h = wind()
    assert h.status("fmi2EnterInitializationMode") == ERROR
    assert "fmi2EnterInitializationMode is not allowed in state stepping" in h.last()
    h = wind()
    assert h.status("fmi2Terminate") == OK
    assert h.status("fmi2DoStep", 0.0, 0.05, 1) == ERROR
    assert "not allowed in state terminated" in h.last()


@pytest.mark.parametrize("t,h_step,why", [
    (0.0, 0.05, "time goes backwards"), (0.2, 0.05, "a step was skipped"),
    (0.05, 0.1, "communication step 0.10000000000000001 s refused"),
    (0.05, 0.0500001, "communication step"), (0.05, 0.0, "communication step")])
def test_time_and_step_are_checked(wind, t, h_step, why):
    h = wind()
    assert h.status("fmi2DoStep", 0.0, 0.05, 1) == OK
    assert h.status("fmi2DoStep", t, h_step, 1) == ERROR
    assert "fmi2DoStep" in h.last() and why in h.last()


def test_last_digit_wobble_of_c_hosts_and_nanosecond_grids_is_accepted(wind):
    h = wind()
    t = 0.0
    for k, step in enumerate([0.05, 0.04999999999999999, 0.05000000000000001, 0.05 + 1e-15]):
        assert h.status("fmi2DoStep", t, step, 1) == OK, h.messages
        t = (k + 1) * 50_000_000 / 1e9  # the next start on libcosim's nanosecond grid
    assert not [m for s, m in h.messages if s >= 2]


def test_after_an_error_only_free_is_allowed(wind):
    h = wind()
    assert h.status("fmi2GetReal", [99999], 1, [0.0]) == ERROR
    first = h.last()
    out = _vr_of_kind(h, "Real", "output")
    for call, args in (("fmi2GetReal", ([out], 1, [0.0])), ("fmi2DoStep", (0.0, 0.05, 1)),
                       ("fmi2SetReal", ([0], 1, [1.0])), ("fmi2Terminate", ()), ("fmi2Reset", ()),
                       ("fmi2GetFMUstate", (ctypes.byref(ctypes.c_void_p()),))):
        assert h.status(call, *args) == ERROR, call
        assert f"{call} refused" in h.last() and "failed earlier" in h.last() and "99999" in h.last()
    assert all(s < 4 for s, _ in h.messages), first


def test_freed_instance_and_double_free_are_logged_no_ops(wind):
    h = wind()
    fns = h.fmu._functions  # raw calls: fmpy's freeInstance also unloads the binary
    fns["fmi2FreeInstance"](h.fmu.component)
    n = len(h.messages)
    assert h.status("fmi2DoStep", 0.0, 0.05, 1) == ERROR
    assert "fmi2DoStep on an instance already freed" in h.last()
    fns["fmi2FreeInstance"](h.fmu.component)
    assert "fmi2FreeInstance: instance already freed" in h.last() and len(h.messages) == n + 2
    h.fmu.freeLibrary()
    h.fmu.component = None


def _instantiate(h: Host, guid: str, kind: int):
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = h._cb
    f = h.fmu._functions["fmi2Instantiate"]
    f.restype = ctypes.c_void_p
    return f(b"probe", kind, guid.encode(), (f"file://{h.dir}/resources").encode(),
             ctypes.byref(callbacks), 0, 0)


def test_wrong_guid_and_model_exchange_are_refused(wind):
    h = wind(start=False)
    assert not _instantiate(h, "{00000000-0000-4000-8000-000000000000}", 1)
    assert "GUID {00000000" in h.last() and "fmi2Instantiate" in h.last()
    assert not _instantiate(h, h.md.guid, 0)
    assert "Model Exchange" in h.last() and "refused" in h.last()
    probe = _instantiate(h, h.md.guid, 1)  # the same call with the right GUID and type works
    assert probe
    h.fmu._functions["fmi2FreeInstance"](probe)


@pytest.mark.parametrize("name", ["aircraft", "wind", "mls_sensors", "autopilot"])
def test_every_fmu_refuses_host_mistakes_without_fatal(built_fmu, name):
    h = Host(built_fmu(name), name)
    h.start()
    step = h.md.defaultExperiment.stepSize
    # the start values are no consistent flight: the autopilot may warn (its innovation
    # gate rejects them), but a well-formed first step is never an error
    assert h.status("fmi2DoStep", 0.0, float(step), 1) in (OK, WARNING), h.messages
    assert h.status("fmi2GetBoolean", [4294967295], 1, [0]) == ERROR
    assert h.status("fmi2DoStep", float(step), float(step), 1) == ERROR
    assert all(s < 4 for s, _ in h.messages), h.messages
    h.free()


def test_an_unexpected_model_exception_is_an_error_naming_the_call():
    from steepland_wind.fmu import WindFMU

    s = WindFMU(instance_name="x", resources=None)
    s.enter_initialization_mode()
    s.exit_initialization_mode()

    def broken(t, dt):
        raise ZeroDivisionError("float division by zero")

    s.step = broken
    assert s.do_step(0.0, 0.05) is False
    msg = s.log_queue[-1]
    assert msg.status == 3 and "fmi2DoStep at t = 0 s: internal error ZeroDivisionError" in msg.msg


def test_fatal_stays_fatal_and_the_instance_can_still_be_freed(wind, monkeypatch):
    import sys

    h = wind()
    # the FMU's vendored model runs in this very interpreter: make its step report fatal
    cls = sys.modules["steepland_wind_fmu.fmu"].WindFMU
    monkeypatch.setattr(cls, "step", lambda self, t, dt: self.log("interpreter state lost", "fatal"))
    assert h.status("fmi2DoStep", 0.0, 0.05, 1) == 4
    assert h.status("fmi2GetReal", [0], 1, [0.0]) == 4
    assert "refused" in h.last() and "interpreter state lost" in h.last()
    assert h.status("fmi2DoStep", 0.05, 0.05, 1) == 4


def test_the_autopilot_publishes_each_output_of_its_step_and_zero_for_a_non_finite_one():
    """The autopilot FMU's outputs after a step are its core's outputs of that step, each
    cast to its kind; an output that is not finite (an estimate from a diverged filter) is
    published as 0, the others as they are."""
    import math

    from steepland_autopilot.fmu import AutopilotFMU
    from steepland_autopilot.interface import (
        BOOLEAN_OUTPUTS,
        COMMAND_OUTPUTS,
        ESTIMATE_OUTPUTS,
        INTEGER_OUTPUTS,
    )

    s = AutopilotFMU(instance_name="x", resources=None)
    s.enter_initialization_mode()
    s.exit_initialization_mode()
    assert s.do_step(0.0, 0.1) and s.do_step(0.1, 0.1)
    out = s.core.out
    assert out["filter_initialized"]
    for name, _, _ in COMMAND_OUTPUTS + ESTIMATE_OUTPUTS:
        assert getattr(s, name) == out[name] and type(getattr(s, name)) is float, name
    for name, _ in INTEGER_OUTPUTS:
        assert getattr(s, name) == out[name] and type(getattr(s, name)) is int, name
    for name, _ in BOOLEAN_OUTPUTS:
        assert getattr(s, name) is bool(out[name]), name
    bad = dict(out, x_est=math.nan, airspeed_est=math.inf)
    s._publish_outputs(bad)
    assert s.x_est == 0.0 and s.airspeed_est == 0.0 and s.y_est == out["y_est"]
