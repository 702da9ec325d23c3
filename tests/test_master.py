"""The master: parameter bindings, time stamps, recording, stopping, and refusing bad archives."""

from __future__ import annotations

import math
import zipfile
from pathlib import Path

import numpy as np
import pytest

from steepland.cosim.master import Master, MasterError, read_scenario
from steepland.ssp.archive import ArchiveError
from steepland.ssp.pack import pack, system_files
from steepland.ssp.system import COMPONENTS, ssv_text

OPEN_LOOP = COMPONENTS[:3]  # aircraft, wind, sensors: a real system without the autopilot
SCENARIO = {"aircraft.height0": 400.0, "aircraft.x0_rwy": -3800.0, "aircraft.gamma0": math.radians(-6.0),
            "wind.turbulence_level": 1, "wind.wind_speed": 5.14, "wind.wind_from": math.pi / 2,
            "sensors.seed": 7}


def _types(values):
    return {k: "Integer" if isinstance(v, int) else "Real" for k, v in values.items()}


@pytest.fixture(scope="module")
def open_loop_ssp(built_fmu, tmp_path_factory):
    for spec in OPEN_LOOP:
        built_fmu({"steepland_aircraft": "aircraft", "steepland_wind": "wind",
                   "steepland_mls_sensors": "mls_sensors"}[spec.fmu])
    build = Path(built_fmu("aircraft")).parent
    d = tmp_path_factory.mktemp("ssp")
    (d / "scenarios").mkdir()
    (d / "SystemStructure.ssd").write_text(system_files(build, OPEN_LOOP))
    (d / "scenarios" / "default.ssv").write_text(ssv_text("default", SCENARIO, _types(SCENARIO),
                                                          {k: None for k in SCENARIO}))
    return pack(build, d, d / "open_loop.ssp", OPEN_LOOP), d, build


def test_binding_time_stamps_and_recording(open_loop_ssp, tmp_path):
    ssp, _, _ = open_loop_ssp
    with Master(ssp) as m:
        res = m.run(5.0, stop_on=None)
    k = np.arange(101)
    assert np.array_equal(res.time, k * 50_000_000 / 1e9)  # integer step counter, no drift
    assert res["aircraft.height_cg"][0] == 400.0           # the system's binding was applied
    assert res["aircraft.x_rwy"][0] == -3800.0
    assert res["wind.wind_y_rwy"][0] == pytest.approx(-5.14)  # wind from the right moves the air to -y
    # the sensors see the aircraft one step late (sampled at the step start, held)
    assert res["sensors.baro_altitude"][1] == pytest.approx(res["aircraft.height_cg"][0], abs=3.0)
    # every output of every component is recorded
    assert {"aircraft.td_time", "wind.dryden_state_v1", "sensors.mls_elevation_valid"} <= set(res.keys())
    out = res.write_csv(tmp_path / "r.csv")
    header = out.read_text().splitlines()[0]
    assert header.startswith('"time","aircraft.')


def test_scenario_file_replaces_the_binding(open_loop_ssp, tmp_path):
    ssp, _, _ = open_loop_ssp
    toml = tmp_path / "mine.toml"
    toml.write_text('description = "a test"\n[aircraft]\nheight0 = 250.0\n[wind]\nturbulence_level = 0\n')
    assert read_scenario(toml) == {"aircraft.height0": 250.0, "wind.turbulence_level": 0}
    with Master(ssp, toml) as m:
        res = m.run(1.0, stop_on=None)
    assert res["aircraft.height_cg"][0] == 250.0
    assert np.all(res["wind.v_gust_body"] == 0.0)


def test_stops_at_touchdown(open_loop_ssp):
    ssp, _, _ = open_loop_ssp
    # ground effect off: it would change the sink rate over the last 20 m (test_ground_effect.py)
    scenario = dict(SCENARIO, **{"aircraft.height0": 20.0, "wind.turbulence_level": 0,
                                 "aircraft.ground_effect": 0.0})
    with Master(ssp, scenario) as m:
        res = m.run(30.0)
    assert res["aircraft.touchdown"][-1] == 1.0 and res["aircraft.touchdown"][-2] == 0.0
    td = res["aircraft.td_time"][-1]
    assert res.time[-2] < td <= res.time[-1]
    # the gear falls at the trimmed sink rate (the 6 degree path)
    expected = res["aircraft.height_main_gear"][0] / res["aircraft.sink_rate"][0]
    assert td == pytest.approx(expected, rel=0.01)


def _rezip(src: Path, dst: Path, edit):
    with zipfile.ZipFile(src) as z:
        files = {n: z.read(n) for n in z.namelist()}
    files = edit(files)
    with zipfile.ZipFile(dst, "w") as z:
        for n, b in files.items():
            z.writestr(n, b)
    return dst


def test_refuses_entries_outside_the_extraction_folder(open_loop_ssp, tmp_path):
    ssp, _, _ = open_loop_ssp
    for evil in ("../escape.txt", "/abs/escape.txt", "a/../../escape.txt"):
        bad = _rezip(ssp, tmp_path / "bad.ssp", lambda f, evil=evil: {**f, evil: b"x"})
        with pytest.raises(ArchiveError, match="outside"):
            Master(bad)
    assert not (tmp_path / "escape.txt").exists()


def test_refuses_xml_entities(open_loop_ssp, tmp_path):
    ssp, _, _ = open_loop_ssp
    secret = tmp_path / "secret.txt"
    secret.write_text("do not read")

    def xxe(files):
        ssd = files["SystemStructure.ssd"].decode()
        ssd = ssd.replace('<?xml version="1.0" encoding="UTF-8"?>',
                          f'<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE x [<!ENTITY s SYSTEM "file://{secret}">]>')
        ssd = ssd.replace('description="TCV', 'description="&s; TCV')
        return {**files, "SystemStructure.ssd": ssd.encode()}

    with pytest.raises(ArchiveError, match="SystemStructure.ssd.*(entity|DOCTYPE)"):
        Master(_rezip(ssp, tmp_path / "xxe.ssp", xxe))

    def doctype_only(files):
        ssd = files["SystemStructure.ssd"].decode().replace(
            '<?xml version="1.0" encoding="UTF-8"?>', '<?xml version="1.0" encoding="UTF-8"?>\n<!DOCTYPE x>')
        return {**files, "SystemStructure.ssd": ssd.encode()}

    with pytest.raises(ArchiveError, match="DOCTYPE"):
        Master(_rezip(ssp, tmp_path / "doctype.ssp", doctype_only))


def _edit_ssd(ssp, tmp_path, old, new):
    def edit(files):
        ssd = files["SystemStructure.ssd"].decode()
        assert old in ssd
        return {**files, "SystemStructure.ssd": ssd.replace(old, new, 1).encode()}
    return _rezip(ssp, tmp_path / "edited.ssp", edit)


def test_malformed_ssd_names_the_file(open_loop_ssp, tmp_path):
    ssp, _, _ = open_loop_ssp
    bad = _edit_ssd(ssp, tmp_path, "</ssd:Elements>", "</ssd:Elemnts>")
    with pytest.raises(ArchiveError, match="SystemStructure.ssd"):
        Master(bad)


def test_missing_fmu_names_the_component(open_loop_ssp, tmp_path):
    ssp, _, _ = open_loop_ssp
    bad = _rezip(ssp, tmp_path / "nofmu.ssp",
                 lambda f: {n: b for n, b in f.items() if n != "resources/steepland_wind.fmu"})
    with pytest.raises(MasterError, match="component wind: FMU resources/steepland_wind.fmu is missing"):
        Master(bad)


def test_unknown_connector_names_the_element(open_loop_ssp, tmp_path):
    ssp, _, _ = open_loop_ssp
    bad = _edit_ssd(ssp, tmp_path, 'name="height_cg" kind="input"', 'name="height_cgx" kind="input"')
    with pytest.raises(MasterError, match="component wind: connector height_cgx"):
        Master(bad)


def test_unit_mismatch_is_refused(open_loop_ssp, tmp_path):
    ssp, _, _ = open_loop_ssp
    bad = _edit_ssd(ssp, tmp_path, '<ssd:Connector name="airspeed_true" kind="input"><ssc:Real unit="m/s"/>',
                    '<ssd:Connector name="airspeed_true" kind="input"><ssc:Real unit="m"/>')
    with pytest.raises(MasterError, match="airspeed_true has unit m"):
        Master(bad)


def test_fmu_error_names_fmu_variable_and_time(open_loop_ssp, tmp_path):
    """A LinearTransformation (applied by the master) that blows the side wind up to
    an impossible 5000 m/s: the aircraft refuses it at its first step."""
    ssp, _, _ = open_loop_ssp
    conn = ('startElement="wind" startConnector="wind_y_rwy" endElement="aircraft" '
            'endConnector="wind_y_rwy"/>')
    bad = _edit_ssd(ssp, tmp_path, conn, conn[:-2] + '><ssc:LinearTransformation factor="1000"/>'
                    '</ssd:Connection>')
    with Master(bad) as m:
        with pytest.raises(MasterError) as err:
            m.run(1.0)
    msg = str(err.value)
    assert "aircraft (steepland_aircraft.fmu)" in msg and "t = 0 s" in msg
    assert "wind_y_rwy = -5140" in msg and "status 3" in msg


def test_parquet_round_trip(open_loop_ssp, tmp_path):
    pq = pytest.importorskip("pyarrow.parquet")
    ssp, _, _ = open_loop_ssp
    with Master(ssp) as m:
        res = m.run(1.0, stop_on=None)
    table = pq.read_table(res.write_parquet(tmp_path / "r.parquet"))
    assert table.column("time").to_pylist() == list(res.time)
    assert np.array_equal(table.column("aircraft.x_rwy").to_numpy(), res["aircraft.x_rwy"])
