"""The shim's direct calls (steepland/fmi/shim.c, "direct calls"): while an instance steps,
its doStep, get and set go to the layer's own callables, not through pythonfmu's binary.
They must give what pythonfmu's path gives, value for value, and keep its errors."""

from __future__ import annotations

import sys

import pytest

OK, ERROR = 0, 3


def _outputs(h, kind: str) -> list[int]:
    return [v.valueReference for v in h.md.modelVariables if v.type == kind and v.causality == "output"]


def _read(h, kind: str, vrs: list[int]) -> list:
    fmu = h.fmu
    return {"Real": fmu.getReal, "Integer": fmu.getInteger, "Boolean": fmu.getBoolean}[kind](vrs)


@pytest.mark.parametrize("name", ["aircraft", "wind", "mls_sensors", "autopilot"])
def test_stepping_gets_equal_pythonfmus_path(hosts, name):
    """Every output, read while stepping (direct) and after fmi2Terminate (pythonfmu's
    get_real, get_integer, get_boolean on the same model object), bit for bit; and one
    block read as single values gives the same as read whole."""
    h = hosts(name)
    step = float(h.md.defaultExperiment.stepSize)
    for k in range(4):
        assert h.status("fmi2DoStep", k * step, step, 1) in (0, 1), h.messages
    direct = {kind: _read(h, kind, _outputs(h, kind)) for kind in ("Real", "Integer", "Boolean")}
    singles = [_read(h, "Real", [vr])[0] for vr in _outputs(h, "Real")]
    h.fmu.terminate()
    for kind, values in direct.items():
        via_pythonfmu = _read(h, kind, _outputs(h, kind))
        assert [repr(v) for v in values] == [repr(v) for v in via_pythonfmu], kind
    assert [repr(v) for v in singles] == [repr(v) for v in direct["Real"]]


def test_stepping_calls_do_not_go_through_pythonfmu(hosts, monkeypatch):
    """While stepping, the layer's get_real and set_values (what pythonfmu's binary calls)
    are not used: breaking them leaves doStep, get and set working; in initialization mode
    (pythonfmu's path) the broken get_real is what answers."""
    h = hosts("wind")
    cls = sys.modules["steepland_wind_fmu.fmu"].WindFMU
    out = _outputs(h, "Real")
    before = h.fmu.getReal(out)
    monkeypatch.setattr(cls, "get_real", lambda self, vrs: [0.0] * len(vrs))
    monkeypatch.setattr(cls, "set_values", lambda self, vrs, values: None)
    airspeed = h.vr["airspeed_true"]
    h.fmu.setReal([airspeed], [70.0])
    assert h.status("fmi2DoStep", 0.0, 0.05, 1) == OK
    after = h.fmu.getReal(out)
    assert after != [0.0] * len(out) and after != before
    h.fmu.terminate()
    assert h.fmu.getReal(out) == [0.0] * len(out)  # pythonfmu's path: the patched method


def test_a_refused_input_while_stepping_is_an_error_naming_it(hosts):
    """A NaN input set through the direct path is refused by the next doStep with the
    layer's message (its log queue drained by the shim), fmi2Error, then only free."""
    h = hosts("wind")
    assert h.status("fmi2SetReal", [h.vr["height_cg"]], 1, [float("nan")]) == OK
    assert h.status("fmi2DoStep", 0.0, 0.05, 1) == ERROR
    assert "input height_cg = nan m refused: not a finite number" in h.last()
    assert h.status("fmi2GetReal", _outputs(h, "Real")[:1], 1, [0.0]) == ERROR
    assert "failed earlier" in h.last()




def _fly_three_steps(h) -> list:
    """Three doSteps at a set airspeed; the wind's outputs after them."""
    for k in range(3):
        h.fmu.setReal([h.vr["airspeed_true"]], [70.0])
        assert h.status("fmi2DoStep", k * 0.05, 0.05, 1) == OK, h.messages
    return h.fmu.getReal(_outputs(h, "Real"))


def test_a_layer_without_direct_calls_is_said_once_and_steps_through_pythonfmu(hosts, monkeypatch):
    """A layer that refuses the direct calls' String (as another build's modules, loaded first
    in the same process, do): the instance steps through pythonfmu's path with the same
    values, and says so once, as a warning quoting the refusal; not again after fmi2Reset."""
    from steepland.runtime.slave import DIRECT_VR

    fast = hosts("wind")
    direct = _fly_three_steps(fast)
    assert not any("direct calls" in m for _, m in fast.messages), fast.messages

    cls = sys.modules["steepland_wind_fmu.fmu"].WindFMU
    own = cls.set_string

    def without_direct(self, vrs, values):  # the layer before the direct calls: no DIRECT_VR
        if len(vrs) == 1 and vrs[0] == DIRECT_VR:
            return self.set_values(vrs, values)
        return own(self, vrs, values)

    monkeypatch.setattr(cls, "set_string", without_direct)
    h = hosts("wind")
    assert _fly_three_steps(h) == direct
    said = [(st, m) for st, m in h.messages if "direct calls are not available" in m]
    assert len(said) == 1 and said[0][0] == 1, h.messages          # fmi2Warning
    assert "refused to hand them" in said[0][1] and "another build's modules" in said[0][1]
    assert "them: steepland_wind (wind1): fmi2Set*: " in said[0][1], said   # the layer's refusal, quoted
    h.fmu.reset()
    h.start()
    assert _fly_three_steps(h) == direct
    assert sum("direct calls are not available" in m for _, m in h.messages) == 1, h.messages
