"""`steepland aircraft` and `steepland build --aircraft NAME|FILE [DEST]`: one data file in,
the four FMUs and the system out. The B-737 built this way equals the plain build (gains
byte for byte, model descriptions but the GUID); a bad data file is refused by file and
field before any FMU is written."""

from __future__ import annotations

import re
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

from steepland import aircraft_data
from steepland.aircraft_build import aircraft_lines, build_aircraft
from steepland.cli import main
from steepland.design.pipeline import GAINS_PATH

FMUS = ("steepland_aircraft", "steepland_wind", "steepland_mls_sensors", "steepland_autopilot")


def _model_description(fmu: Path) -> bytes:
    with zipfile.ZipFile(fmu) as z:
        xml = z.read("modelDescription.xml")
    return re.sub(rb'guid="[^"]*"', b"", xml)


def test_aircraft_lists_every_data_set_name_first():
    r = subprocess.run([sys.executable, "-m", "steepland", "aircraft"], capture_output=True, text=True, check=True)
    lines = r.stdout.splitlines()
    assert lines == aircraft_lines()
    assert [line.split()[0] for line in lines] == list(aircraft_data.known())
    assert lines[0].startswith("b737  B-737: 40823 kg, 61.73 m/s, -6.0 deg")


@pytest.fixture(scope="module")
def b737_by_name(tmp_path_factory):
    dest = tmp_path_factory.mktemp("b737")
    return dest, build_aircraft("b737", dest)


def test_the_b737_by_name_equals_the_plain_build(b737_by_name, built_fmu):
    dest, written = b737_by_name
    assert written[0] == dest / "autopilot_gains.json"
    assert written[0].read_bytes() == GAINS_PATH.read_bytes()
    for name in FMUS:
        plain = Path(built_fmu(name.removeprefix("steepland_")))
        assert _model_description(dest / f"{name}.fmu") == _model_description(plain), name
        with zipfile.ZipFile(dest / f"{name}.fmu") as a, zipfile.ZipFile(plain) as b:
            data = sorted(n for n in a.namelist() if n.startswith("resources/data/"))
            assert data == sorted(n for n in b.namelist() if n.startswith("resources/data/"))
            assert all(a.read(n) == b.read(n) for n in data)
    assert (dest / "steepland.ssp").is_file()


def test_a_bad_data_file_is_refused_before_anything_is_built(tmp_path, capsys):
    text = aircraft_data.DEFAULT_PATH.read_text().replace("[Cl_p]\nvalue = -0.4", "[Cl_p]\nvalue = 0.4")
    bad = tmp_path / "bad_landing.toml"
    bad.write_text(text)
    dest = tmp_path / "out"
    assert main(["build", "--aircraft", str(bad), str(dest)]) == 2
    err = capsys.readouterr().err
    assert f"{bad}: key 'Cl_p': value 0.4" in err
    assert not dest.exists()
    assert main(["build", "--aircraft", "a380", str(dest)]) == 2
    assert "'a380': neither a known data set" in capsys.readouterr().err
