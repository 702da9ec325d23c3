"""The sensors FMU through FMI (fmpy): validation, model structure, bad input,
reproducibility, FMU state, and the README's I/O table."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from fmi_host import recording_callbacks
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.validation import validate_fmu

from steepland_mls_sensors.interface import INPUT_NAMES, INPUTS, OUTPUT_NAMES
from steepland_mls_sensors.sensors import SensorModel

README = Path(__file__).resolve().parents[1] / "fmus" / "mls_sensors" / "README.md"
CONTRACT_INPUTS = ["x_rwy", "y_rwy", "z_rwy", "vx_rwy", "vy_rwy", "vz_rwy", "phi", "theta", "psi",
                   "p_body", "q_body", "r_body", "fx_accel_body", "fy_accel_body", "fz_accel_body",
                   "airspeed_true", "height_cg", "height_main_gear", "sink_rate"]
CONTRACT_OUTPUTS = ["mls_range", "mls_azimuth", "mls_elevation", "mls_range_valid",
                    "mls_azimuth_valid", "mls_elevation_valid", "phi_meas", "theta_meas", "psi_meas",
                    "p_meas", "q_meas", "r_meas", "fx_accel_meas", "fy_accel_meas", "fz_accel_meas",
                    "baro_altitude", "baro_sink_rate", "airspeed_meas", "radar_altitude",
                    "radar_altitude_valid"]


@pytest.fixture(scope="module")
def fmu(built_fmu):
    return built_fmu("mls_sensors")


@pytest.fixture(scope="module")
def unzipped(fmu, tmp_path_factory):
    return extract(fmu, str(tmp_path_factory.mktemp("mls_sensors_unzipped")))


@pytest.fixture(scope="module")
def md(fmu):
    return read_model_description(fmu)


class Instance:
    """An FMU2Slave with a logger that keeps every message."""

    def __init__(self, md, unzipped, name="sensors", params=None):
        self.messages: list[tuple[int, str]] = []

        self._cb, self._closure = recording_callbacks(self.messages)
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.types = {v.name: v.type for v in md.modelVariables}
        self.s = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                           modelIdentifier=md.coSimulation.modelIdentifier, instanceName=name)
        self.s.instantiate(callbacks=self._cb)
        self.s.setupExperiment(startTime=0.0)
        self.s.enterInitializationMode()
        for k, v in (params or {}).items():
            self.set(k, v)

    def set(self, name, value):
        t = self.types[name]
        if t == "Real":
            self.s.setReal([self.vr[name]], [float(value)])
        elif t == "Integer":
            self.s.setInteger([self.vr[name]], [int(value)])
        else:
            self.s.setBoolean([self.vr[name]], [bool(value)])

    def reals(self, names):
        return self.s.getReal([self.vr[n] for n in names])

    def free(self):
        self.s.freeInstance()


def test_validate_fmu(fmu):
    assert validate_fmu(fmu) == []


def test_interface_contract_and_model_structure(md):
    by = {v.name: v for v in md.modelVariables}
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert inputs == CONTRACT_INPUTS
    assert outputs[:len(CONTRACT_OUTPUTS)] == CONTRACT_OUTPUTS and outputs[-1] == "sample_new"
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False
    assert float(md.defaultExperiment.stepSize) == 0.05
    for o in md.outputs:   # sampled and held: no direct feedthrough
        assert o.dependencies == [], o.variable.name
        assert o.variable.variability == "discrete"
    for u in md.initialUnknowns:   # the initial sample depends on all knowns
        assert u.dependencies is None
    units = {v.name: v.unit for v in md.modelVariables}
    assert units["mls_azimuth"] == units["phi_meas"] == "rad" and units["p_meas"] == "rad/s"
    assert units["fx_accel_meas"] == "m/s2" and units["mls_range"] == "m"
    assert by["seed"].type == "Integer" and by["sample_hold_10hz"].type == "Boolean"


def _readme_rows():
    rows = {}
    for line in README.read_text().splitlines():
        m = re.match(r"^\|\s*`([A-Za-z_][A-Za-z0-9_]*)`\s*\|([^|]*)\|([^|]*)\|([^|]*)\|([^|]*)\|"
                     r"([^|]*)\|([^|]*)\|", line)
        if m:
            assert line.count("|") == 9, f"a table row with a stray '|': {line}"
            rows[m.group(1)] = tuple(c.strip() for c in m.groups()[1:])
    return rows


def test_readme_io_table_matches_model_description(md):
    rows = _readme_rows()
    names = [v.name for v in md.modelVariables]
    assert list(rows) == names
    for v in md.modelVariables:
        causality, typ, unit, start, lo, hi = rows[v.name]
        assert (causality, typ, unit) == (v.causality, v.type, v.unit or ""), v.name
        for cell, bound in ((lo, v.min), (hi, v.max)):
            assert (cell == "") if bound is None else float(cell) == float(bound), v.name
        if v.start is None:
            assert start == "", v.name
        elif v.type == "Real":
            assert float(start) == pytest.approx(float(v.start), rel=1e-9, abs=1e-15), v.name
        else:
            assert start == str(v.start), v.name


def test_every_input_declares_a_physical_range(md):
    """Each true-state input has a min and a max (docs/sensors.md, "Input ranges")."""
    for name, _, _, start, lo, hi in INPUTS:
        v = next(x for x in md.modelVariables if x.name == name)
        assert lo is not None and hi is not None and lo < start < hi, name
        assert (float(v.min), float(v.max)) == (lo, hi), name


def _refusal(md, unzipped, name: str, bad: float) -> str:
    """The fmi2Error message of a doStep with input `name` set to `bad`."""
    inst = Instance(md, unzipped)
    try:
        inst.s.exitInitializationMode()
        inst.s.doStep(0.0, 0.05)
        inst.set(name, bad)
        with pytest.raises(FMICallException) as exc:
            inst.s.doStep(0.05, 0.05)
        assert exc.value.status == 3, name
        errors = [m for st, m in inst.messages if st == 3]
        assert errors, inst.messages
        return errors[-1]
    finally:
        inst.free()


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf], ids=["nan", "+inf", "-inf"])
@pytest.mark.parametrize("name", ["x_rwy", "phi", "fz_accel_body", "sink_rate"])
def test_bad_input_gives_fmi2error_naming_variable_and_value(md, unzipped, name, bad):
    msg = _refusal(md, unzipped, name, bad)
    assert name in msg and repr(bad) in msg, msg


@pytest.mark.parametrize("bad", [1e30, -1e30, 1e6, -1e6])
def test_every_input_refuses_values_outside_its_range_by_name(md, unzipped, bad):
    """+-1e30 and +-1e6 (outside every input's range) on every input give fmi2Error
    naming the variable and the value: nothing passes through."""
    for name, _, _, _, lo, hi in INPUTS:
        assert not lo <= bad <= hi, name
        msg = _refusal(md, unzipped, name, bad)
        assert name in msg and repr(bad) in msg and "physical range" in msg, msg


def test_refused_parameter_gives_fmi2error(md, unzipped):
    inst = Instance(md, unzipped, params={"el_antenna_x": 2900.0})
    try:
        with pytest.raises(FMICallException) as exc:
            inst.s.exitInitializationMode()
        assert exc.value.status == 3
        assert any("el_antenna_x" in m for st, m in inst.messages if st == 3), inst.messages
    finally:
        inst.free()


def _trajectory(k):
    """A moving input state at step k (varied so every channel changes)."""
    d = {i[0]: i[3] for i in INPUTS}
    d.update(x_rwy=-2000.0 + 61.4 * 0.05 * k, y_rwy=5.0 * math.sin(0.05 * k), vy_rwy=0.25 * math.cos(0.05 * k),
             phi=0.02 * math.sin(0.1 * k), fz_accel_body=-9.81 + 0.1 * math.sin(0.2 * k))
    return d


def _run_fmi(md, unzipped, params, n=60):
    inst = Instance(md, unzipped, params=params)
    try:
        inst.s.exitInitializationMode()
        out = [inst.reals([o for o in OUTPUT_NAMES if inst.types[o] == "Real"])]
        for k in range(n):
            for name, v in _trajectory(k).items():
                inst.set(name, v)
            inst.s.doStep(0.05 * k, 0.05)
            out.append(inst.reals([o for o in OUTPUT_NAMES if inst.types[o] == "Real"]))
        return np.array(out)
    finally:
        inst.free()


def test_same_seed_bit_identical_and_equal_to_the_in_process_model(md, unzipped):
    a = _run_fmi(md, unzipped, {"seed": 123})
    b = _run_fmi(md, unzipped, {"seed": 123})
    c = _run_fmi(md, unzipped, {"seed": 124})
    assert a.tobytes() == b.tobytes()
    assert not np.array_equal(a, c)
    m = SensorModel(seed=123)
    real = [i for i, o in enumerate(OUTPUT_NAMES) if isinstance(m.outputs[i], float)]
    ref = [m.initial(tuple(i[3] for i in INPUTS))]    # no input set before initialization
    for k in range(60):
        ref.append(m.update(tuple(_trajectory(k)[n] for n in INPUT_NAMES)))
    ref = np.array([[r[i] for i in real] for r in ref])
    assert a.tobytes() == ref.tobytes()


def test_fmu_state_rollback_replays_the_noise(md, unzipped):
    inst = Instance(md, unzipped, params={"seed": 5})
    try:
        inst.s.exitInitializationMode()
        for k in range(5):
            inst.s.doStep(0.05 * k, 0.05)
        state = inst.s.getFMUstate()
        first = []
        for k in range(5, 10):
            inst.s.doStep(0.05 * k, 0.05)
            first.append(inst.reals(["mls_range", "phi_meas", "fz_accel_meas"]))
        inst.s.setFMUstate(state)
        again = []
        for k in range(5, 10):
            inst.s.doStep(0.05 * k, 0.05)
            again.append(inst.reals(["mls_range", "phi_meas", "fz_accel_meas"]))
        inst.s.freeFMUstate(state)
        assert first == again
    finally:
        inst.free()


def test_boolean_parameters_through_fmi_sample_and_hold(md, unzipped):
    inst = Instance(md, unzipped, params={"sample_hold_10hz": True, "noise_enabled": False,
                                          "jitter_enabled": False})
    try:
        inst.s.exitInitializationMode()
        new, rng = [], []
        for k in range(8):
            inst.set("x_rwy", -2000.0 + 3.0 * k)
            inst.s.doStep(0.05 * k, 0.05)
            new.append(inst.s.getBoolean([inst.vr["sample_new"]])[0])
            rng.append(inst.reals(["mls_range"])[0])
        assert [bool(v) for v in new] == [True, False] * 4
        assert all(rng[k] == rng[k - 1] for k in range(1, 8, 2))
        assert all(rng[k] != rng[k - 1] for k in range(2, 8, 2))
    finally:
        inst.free()
