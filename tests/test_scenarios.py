"""Issue 6: a landing in every scenario of ssp/scenarios (the paper's Figures 5-20 and the
20 Table 2 conditions), through the FMI master: on the runway, no crash, never outside
the MLS coverage; and the committed ssp/ folder is what `steepland build` writes."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from steepland.cosim.flight import fly
from steepland.ssp.scenarios import ALL
from steepland.ssp.system_build import REPO_SSP, build_system

RUNWAY_HALF_WIDTH = 22.5   # m, a 45 m (150 ft) runway, the usual width for a B-737 runway
THRESHOLD_X = -304.8       # m, the threshold 1000 ft before the GPIP (sensor FMU default)
STOP_END_X = THRESHOLD_X + 2743.2  # m, a 9000 ft runway (sensor FMU default)


@pytest.fixture(scope="module")
def system(built_fmu, tmp_path_factory):
    for name in ("aircraft", "wind", "mls_sensors", "autopilot"):
        built_fmu(name)
    build = Path(built_fmu("aircraft")).parent
    ssp_dir = tmp_path_factory.mktemp("ssp")
    return build_system(build, ssp_dir), ssp_dir


def test_committed_ssp_folder_is_up_to_date(system):
    _, fresh = system
    for path in sorted(fresh.rglob("*.ss[dv]")):
        rel = path.relative_to(fresh)
        committed = REPO_SSP / rel
        assert committed.exists(), f"ssp/{rel} missing: run steepland build --ssp-dir ssp"
        assert committed.read_text() == path.read_text(), f"ssp/{rel} is stale: run steepland build --ssp-dir ssp"
    assert {p.name for p in (REPO_SSP / "scenarios").glob("*.ssv")} == {f"{n}.ssv" for n in ALL}


@pytest.mark.parametrize("name", sorted(ALL))
def test_every_scenario_lands(system, name):
    ssp, _ = system
    f = fly(name, seed=1, ssp=ssp, stop_time=300.0,
            record=["aircraft.touchdown", "aircraft.td_time", "aircraft.td_x_rwy", "aircraft.td_y_rwy",
                    "aircraft.td_sink_rate", "aircraft.td_theta", "aircraft.td_phi", "aircraft.td_psi",
                    "aircraft.x_rwy", "aircraft.height_main_gear", "sensors.mls_range_valid",
                    "sensors.mls_azimuth_valid", "sensors.mls_elevation_valid"])
    assert f.landed, name
    td = f.touchdown
    assert THRESHOLD_X < td["x_rwy"] < STOP_END_X, td
    assert abs(td["y_rwy"]) < RUNWAY_HALF_WIDTH, td
    assert td["sink_rate"] < 3.05, td                      # the certification limit, 10 ft/s
    assert abs(math.degrees(td["phi"])) < 8.0, td         # below the wingtip/nacelle strike angle
    assert 0.0 < math.degrees(td["theta"]) < 11.0, td     # nose up, no tail strike
    # the MLS covered the whole approach: range and azimuth always, the elevation until the
    # aircraft passed its antenna (at the GPIP)
    assert np.all(f["sensors.mls_range_valid"][1:] == 1.0)
    assert np.all(f["sensors.mls_azimuth_valid"][1:] == 1.0)
    before = f["aircraft.x_rwy"][:-1] < -5.0
    assert np.all(f["sensors.mls_elevation_valid"][1:][before[:len(f.time) - 1]] == 1.0)
