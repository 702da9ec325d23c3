"""`steepland handover DEST`: the autopilot FMU with self-contained hand-over notes, the sensor
FMU, the cross-check files and a partner example (fmpy only) that lands the B-737 FMU."""

from __future__ import annotations

import re
import subprocess
import sys
import zipfile

import pytest
from fmpy.validation import validate_fmu

from steepland.commands.handover import CROSS_CHECK, handover


@pytest.fixture(scope="module")
def kit(tmp_path_factory):
    dest = tmp_path_factory.mktemp("kit")
    handover(dest)
    return dest


def test_the_kit_has_the_fmus_the_notes_and_the_cross_check_files(kit):
    for f in ("steepland_autopilot.fmu", "steepland_mls_sensors.fmu", "start.json", "partner_example.py",
              *CROSS_CHECK):
        assert (kit / f).is_file(), f
    assert validate_fmu(str(kit / "steepland_autopilot.fmu")) == []
    with zipfile.ZipFile(kit / "steepland_autopilot.fmu") as z:
        notes = z.read("documentation/handover.md").decode()
    for heading in ("## Interface", "## Design point and trim", "## Limits", "## Engagement", "## Timing",
                    "## Host", "## Parameters a partner may change"):
        assert heading in notes
    assert "| `elevator_cmd` | output | Real | rad | position |" in notes
    assert "| `throttle_rate_cmd` | output | Real | rad/s | rate |" in notes
    assert "| true airspeed U0 | 61.73 m/s |" in notes
    assert "Parallel offset approach" in notes
    assert not re.search(r"\]\((?!#)", notes), "a link out of the documentation folder"
    with zipfile.ZipFile(kit / "steepland_autopilot.fmu") as z:
        readme = z.read("documentation/README.md").decode()
    assert not re.search(r"\]\((?!#)", readme), "a link out of the documentation folder"
    assert "This FMU carries the" not in readme     # the B-737's: the package README as it is


def _partner_landing(kit, aircraft_fmu) -> tuple[float, float, float, str]:
    """The kit's partner example flown against aircraft_fmu: x past the GPIP, y, sink rate
    at its touchdown, and what it printed."""
    r = subprocess.run([sys.executable, str(kit / "partner_example.py"), str(aircraft_fmu)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    m = re.search(r"touchdown at t = [\d.]+ s, ([-\d.]+) m past the GPIP, ([-+\d.]+) m from the centerline, "
                  r"sink rate ([\d.]+) m/s", r.stdout)
    assert m, r.stdout[-2000:]
    x, y, sink = (float(g) for g in m.groups())
    return x, y, sink, r.stdout


def test_the_partner_example_lands_the_b737_with_fmpy(kit, built_fmu):
    x, y, sink, out = _partner_landing(kit, built_fmu("aircraft"))
    assert 0.0 < x < 518.2 and abs(y) < 10.0 and sink < 3.05
    assert "lateral mode 1" in out


def test_the_md11_kit_states_its_design_and_lands_the_md11_with_fmpy(tmp_path_factory):
    """The MD-11's kit: its notes give its glideslope and design point, self-contained, and
    the partner example lands the MD-11's aircraft FMU on its 5.3 deg glideslope."""
    import json

    from steepland.fmi.builder import FMUS, build_fmu
    from steepland.runtime import aircraft_data
    dest = tmp_path_factory.mktemp("kit_md11")
    handover(dest, "md11")
    path = aircraft_data.resolve("md11")
    aircraft = build_fmu(FMUS["aircraft"], tmp_path_factory.mktemp("md11_aircraft"),
                         data={path.name: path.read_bytes()})
    gs = -aircraft_data.load(path)["design_gamma_rad"]
    with zipfile.ZipFile(dest / "steepland_autopilot.fmu") as z:
        notes = z.read("documentation/handover.md").decode()
        readme = z.read("documentation/README.md").decode()
    assert "# steepland autopilot FMU: hand-over notes (MD-11)" in notes
    assert "| true airspeed U0 | 65.70 m/s |" in notes
    assert "| flight path gamma0 | -5.300 deg |" in notes
    assert f"Set `glideslope_angle` = {gs!r} rad (5.3 deg)" in notes
    assert "This FMU carries the MD-11 design**: gains for 65.70 m/s on a 5.3 deg glideslope" in readme
    for doc in (notes, readme):
        assert not re.search(r"\]\((?!#)", doc), "a link out of the documentation folder"
    assert json.loads((dest / "start.json").read_text())["autopilot"]["glideslope_angle"] == gs
    x, y, sink, out = _partner_landing(dest, aircraft)
    # measured 452.2 m, -0.06 m, 0.85 m/s (fmpy 0.3.32)
    assert 0.0 < x < 518.2 and abs(y) < 10.0 and sink < 3.05
    assert "vertical mode 5" in out
