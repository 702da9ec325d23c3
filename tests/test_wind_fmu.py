"""The wind FMU through FMI (fmpy): validation, seeds, shear, bad input, FMU state,
the Reference-FMUs cross-check files and the README's I/O table.

Regenerate the cross-check reference and the README table (after a deliberate model
change) with:  .venv/bin/python tests/test_wind_fmu.py --regenerate
"""

from __future__ import annotations

import re
import sys
import tomllib
from pathlib import Path

import numpy as np
import pytest
from cross_machine import assert_series_close
from fmi_host import recording_callbacks
from fmpy import extract, read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave
from fmpy.util import read_csv, read_ref_opt_file, write_csv
from fmpy.validation import validate_fmu

from steepland_wind import dryden, shear

PKG = Path(dryden.__file__).resolve().parent      # fmus/wind
IN_CSV = PKG / "steepland_wind_in.csv"
REF_CSV = PKG / "steepland_wind_ref.csv"
REF_OPT = PKG / "steepland_wind_ref.opt"
README = PKG / "README.md"
DT = 0.05
KT = shear.KT
GUSTS = ["u_gust_body", "v_gust_body", "w_gust_body", "p_gust_body", "q_gust_body", "r_gust_body"]


@pytest.fixture(scope="module")
def wind_fmu(built_fmu):
    return built_fmu("wind")


@pytest.fixture(scope="module")
def unzipped(wind_fmu, tmp_path_factory):
    return str(extract(wind_fmu, tmp_path_factory.mktemp("wind_unzipped")))


def outputs(md):
    return [v.name for v in md.modelVariables if v.causality == "output"]


class Instance:
    """One FMU2Slave instance whose log messages are collected in .messages."""

    def __init__(self, fmu_path, unzipdir, name="wind"):
        self.md = read_model_description(fmu_path)
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.messages: list[tuple[int, str]] = []

        cb, self._callbacks = recording_callbacks(self.messages)   # keep the closure alive
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=unzipdir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=cb)
        self.t = 0.0

    def set(self, **values):
        for k, v in values.items():
            if self.types[k] == "Integer":
                self.fmu.setInteger([self.vr[k]], [int(v)])
            else:
                self.fmu.setReal([self.vr[k]], [float(v)])

    def get(self, *names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def init(self, **values):
        self.fmu.setupExperiment(startTime=0.0)
        self.fmu.enterInitializationMode()
        self.set(**values)
        self.fmu.exitInitializationMode()

    def step(self):
        self.fmu.doStep(currentCommunicationPoint=self.t, communicationStepSize=DT)
        self.t += DT

    def free(self):
        self.fmu.freeInstance()


def simulate(fmu, stop=30.0, **kw):
    return simulate_fmu(fmu, stop_time=stop, output_interval=DT, **kw)


# ---- static checks -----------------------------------------------------------------

def test_validate_fmu(wind_fmu):
    assert validate_fmu(wind_fmu) == []


def test_interface_contract(wind_fmu):
    md = read_model_description(wind_fmu)
    var = {v.name: v for v in md.modelVariables}
    assert var["airspeed_true"].causality == "input" and var["airspeed_true"].unit == "m/s"
    assert var["height_cg"].causality == "input" and var["height_cg"].unit == "m"
    for name in ("wind_x_rwy", "wind_y_rwy", "wind_z_rwy", "u_gust_body", "v_gust_body", "w_gust_body"):
        assert var[name].causality == "output" and var[name].unit == "m/s"
    for name in ("p_gust_body", "q_gust_body", "r_gust_body"):
        assert var[name].causality == "output" and var[name].unit == "rad/s"
    for name in ("seed", "turbulence_level", "shear_profile"):
        assert var[name].causality == "parameter" and var[name].type == "Integer"
    assert [n for n in var if n.startswith("dryden_state_")] == [
        f"dryden_state_{s}" for s in dryden.DrydenTurbulence.STATE_NAMES]
    assert md.coSimulation.canHandleVariableCommunicationStepSize is False
    assert float(md.defaultExperiment.stepSize) == DT
    # no direct feedthrough: outputs change only in doStep
    for u in md.outputs:
        assert u.dependencies == []


def test_wingspan_default_is_the_aircraft_data(wind_fmu, unzipped):
    """The start value of wingspan is b of steepland/data/b737_landing.toml, and the
    FMU reads the same value from its own resources at run time."""
    data = Path(__file__).resolve().parents[1] / "steepland" / "data" / "b737_landing.toml"
    if not data.exists():
        pytest.skip("steepland/data/b737_landing.toml not written yet")
    entry = tomllib.loads(data.read_text())["b"]
    b = float(entry["value"] if isinstance(entry, dict) else entry)
    md = read_model_description(wind_fmu)
    start = {v.name: v.start for v in md.modelVariables}
    assert float(start["wingspan"]) == b
    assert (Path(unzipped) / "resources" / "data" / "b737_landing.toml").read_text() == data.read_text()
    inst = Instance(wind_fmu, unzipped)
    try:
        inst.init()                              # no parameter set: the run-time default
        assert inst.get("wingspan") == [b]
    finally:
        inst.free()


# ---- behaviour through FMI ---------------------------------------------------------

def test_fmu_output_is_the_model_bit_for_bit(wind_fmu):
    """Constant inputs: the FMU's gusts equal the in-process model with the same seed."""
    res = simulate(wind_fmu, stop=20.0, output=GUSTS)
    md = read_model_description(wind_fmu)
    b = float({v.name: v.start for v in md.modelVariables}["wingspan"])
    m = dryden.DrydenTurbulence(DT, dryden.PAPER_AVERAGE, b, 1)
    m.start(61.73, 100.0)
    first = np.array([[m.u, m.v, m.w, m.p, m.q, m.r]])
    y = np.vstack([first, m.run(len(res) - 1, 61.73, 100.0)])
    got = np.column_stack([res[n] for n in GUSTS])
    assert got.tobytes() == y.tobytes()


def test_seed_reproducible_and_recorded(wind_fmu):
    sv = {"seed": 7, "turbulence_level": dryden.MIL_MODERATE}
    names = GUSTS + ["seed", "turbulence_level", "sigma_w_eff"]
    a = simulate(wind_fmu, start_values=sv, output=names)
    b = simulate(wind_fmu, start_values=sv, output=names)
    c = simulate(wind_fmu, start_values={**sv, "seed": 8}, output=names)
    for n in GUSTS:
        assert a[n].tobytes() == b[n].tobytes()
        assert np.abs(a[n] - c[n]).max() > 0
    assert set(a["seed"]) == {7} and set(c["seed"]) == {8}
    assert set(a["turbulence_level"]) == {dryden.MIL_MODERATE}
    assert a["sigma_w_eff"][0] == pytest.approx(0.1 * 30 * KT)


def test_shear_at_paper_heights(wind_fmu, unzipped):
    W0 = 10 * KT
    inst = Instance(wind_fmu, unzipped)
    try:
        inst.init(shear_profile=shear.PAPER, wind_speed=W0, wind_from=0.0, turbulence_level=0,
                  height_cg=60.96)
        got = {60.96: inst.get("wind_x_rwy", "wind_y_rwy", "wind_z_rwy", "steady_wind_speed")}
        for h in (30.48, 0.0):
            inst.set(height_cg=h)
            inst.step()
            got[h] = inst.get("wind_x_rwy", "wind_y_rwy", "wind_z_rwy", "steady_wind_speed")
    finally:
        inst.free()
    expected = {60.96: W0, 30.48: W0 - 4 * KT, 0.0: W0 - 12 * KT}   # 10 kt, 6 kt, -2 kt
    for h, W in expected.items():
        wx, wy, wz, ws = got[h]
        assert ws == pytest.approx(W, abs=1e-12) and wx == pytest.approx(-W, abs=1e-12)   # head wind: -x
        assert wy == 0.0 and wz == 0.0
    assert got[60.96][3] - got[30.48][3] == pytest.approx(2.06, abs=0.005)
    assert got[60.96][3] - got[0.0][3] == pytest.approx(6.17, abs=0.005)


@pytest.mark.parametrize("name,value", [("airspeed_true", float("nan")), ("airspeed_true", -1.0),
                                        ("height_cg", -0.5), ("height_cg", float("nan")),
                                        ("height_cg", float("inf"))])
def test_bad_input_gives_fmi2error(wind_fmu, unzipped, name, value):
    inst = Instance(wind_fmu, unzipped)
    try:
        inst.init()
        for _ in range(3):
            inst.step()
        inst.set(**{name: value})
        with pytest.raises(FMICallException) as exc:
            inst.step()
        assert exc.value.status == 3                           # fmi2Error, not fatal
        errors = [m for s, m in inst.messages if s == 3]
        assert errors and name in errors[-1] and repr(value) in errors[-1], inst.messages
    finally:
        inst.free()
    # the process is fine: a fresh instance runs
    again = Instance(wind_fmu, unzipped)
    again.init()
    again.step()
    again.free()


def test_bad_initial_input_and_parameter(wind_fmu, unzipped):
    for values, name in (({"height_cg": float("nan")}, "height_cg"),
                         ({"shear_h_mid": 70.0}, "shear_h_mid"),
                         ({"turbulence_level": 9}, "turbulence_level")):
        inst = Instance(wind_fmu, unzipped)
        try:
            with pytest.raises(FMICallException) as exc:
                inst.init(**values)
            assert exc.value.status == 3
            assert any(name in m for s, m in inst.messages if s == 3), inst.messages
        finally:
            inst.free()


def test_fmu_state_restores_the_random_streams(wind_fmu, unzipped):
    inst = Instance(wind_fmu, unzipped)
    try:
        inst.init(turbulence_level=dryden.MIL_LIGHT)
        for _ in range(10):
            inst.step()
        state = inst.fmu.getFMUstate()
        t0 = inst.t
        first = []
        for _ in range(30):
            inst.step()
            first.append(inst.get(*GUSTS))
        inst.fmu.setFMUstate(state)
        inst.t = t0
        again = []
        for _ in range(30):
            inst.step()
            again.append(inst.get(*GUSTS))
        inst.fmu.freeFMUstate(state)
    finally:
        inst.free()
    assert first == again


# ---- cross-check files (Reference-FMUs / FMI Cross-Check layout) ---------------------

def test_crosscheck_reference(wind_fmu):
    opt = read_ref_opt_file(str(REF_OPT))
    ref = read_csv(str(REF_CSV))
    md = read_model_description(wind_fmu)
    assert list(ref.dtype.names) == ["time"] + outputs(md)
    res = simulate_fmu(wind_fmu, start_time=opt["StartTime"], stop_time=opt["StopTime"],
                       output_interval=opt["StepSize"], input=read_csv(str(IN_CSV)), output=outputs(md))
    assert len(res) == len(ref)
    np.testing.assert_array_equal(res["time"], ref["time"])
    # the reference was recorded on another CPU: the Dryden discretisation's LAPACK solves
    # round differently here, and the rate gusts (third states, 1e-2 rad/s against gusts of
    # 1 m/s) differ by up to 1e-9 of their largest value (q_gust_body 6.7e-12 rad/s measured
    # in session 26), the velocity gusts by 1e-13: cross_machine.RTOL of each channel's scale
    for n in outputs(md):
        assert_series_close(res[n], ref[n], n)
    # the reference exercises a descent through the shear-free turbulence and head wind
    assert ref["u_gust_body"].std() > 0.1 and np.all(ref["wind_x_rwy"] < 0)


def io_table(md) -> str:
    rows = ["| name | causality | variability | start | unit | description |",
            "|---|---|---|---|---|---|"]
    for v in md.modelVariables:
        start = "" if v.start is None else v.start
        rows.append(f"| `{v.name}` | {v.causality} | {v.variability} | {start} | {v.unit or ''} | "
                    f"{v.description} |")
    return "\n".join(rows)


TABLE_RE = re.compile(r"<!-- io-table -->\n(.*?)\n<!-- /io-table -->", re.S)


def test_readme_io_table_matches_model_description(wind_fmu):
    md = read_model_description(wind_fmu)
    m = TABLE_RE.search(README.read_text())
    assert m, "README.md has no <!-- io-table --> block"
    assert m.group(1) == io_table(md)


# ---- regeneration --------------------------------------------------------------------

def write_input_file(path=IN_CSV):
    """A 30-s descent at 5 m/s from 150 m to the runway, airspeed 61.73 -> 60.23 m/s."""
    t = np.arange(0.0, 31.0, 1.0)
    rows = np.rec.fromarrays([t, np.round(61.73 - 0.05 * t, 6), np.round(150.0 - 5.0 * t, 6)],
                             names=["time", "airspeed_true", "height_cg"])
    write_csv(str(path), rows)


def regenerate(fmu_path: str) -> None:
    md = read_model_description(fmu_path)
    write_input_file()
    REF_OPT.write_text("StartTime, 0.0\nStopTime, 30.0\nStepSize, 0.05\nRelTol, 1e-4\n")
    res = simulate_fmu(fmu_path, start_time=0.0, stop_time=30.0, output_interval=DT,
                       input=read_csv(str(IN_CSV)), output=outputs(md))
    write_csv(str(REF_CSV), res)
    text = README.read_text()
    README.write_text(TABLE_RE.sub(lambda _: f"<!-- io-table -->\n{io_table(md)}\n<!-- /io-table -->", text))


if __name__ == "__main__":
    if "--regenerate" not in sys.argv:
        sys.exit(__doc__)
    import tempfile

    from steepland.fmi.builder import FMUS, build_fmu
    with tempfile.TemporaryDirectory() as tmp:
        regenerate(str(build_fmu(FMUS["wind"], Path(tmp))))
    print(f"wrote {IN_CSV.name}, {REF_CSV.name}, {REF_OPT.name} and the README I/O table")
