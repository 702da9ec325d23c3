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


def test_the_partner_example_lands_the_b737_with_fmpy(kit, built_fmu):
    r = subprocess.run([sys.executable, str(kit / "partner_example.py"), built_fmu("aircraft")],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-2000:]
    m = re.search(r"touchdown at t = [\d.]+ s, ([-\d.]+) m past the GPIP, ([-+\d.]+) m from the centerline, "
                  r"sink rate ([\d.]+) m/s", r.stdout)
    assert m, r.stdout[-2000:]
    x, y, sink = (float(g) for g in m.groups())
    assert 0.0 < x < 518.2 and abs(y) < 10.0 and sink < 3.05
    assert "lateral mode 1" in r.stdout
