"""The glideslope angle is one value of the aircraft data set (meta.design_gamma_rad): a data
set designed for 4 deg is trimmed, started, flown by its autopilot (path reference and flare
path), written into the system's parameter sets and judged on 4 deg; a design flight path the
autopilot cannot fly is refused by name before anything is built."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import numpy as np
import pytest

from steepland.analysis.metrics import GLIDESLOPE, glideslope_error, glideslope_of
from steepland.commands.aircraft_build import build_aircraft
from steepland.cosim.closed_loop import Scenario as LoopScenario
from steepland.cosim.closed_loop import fly, initial_state
from steepland.design.pipeline import dumps, gains_dict, run_design
from steepland.glideslope import autopilot_parameters
from steepland.runtime import aircraft_data
from steepland.ssp.scenarios import ALL, CAPTURE_X, for_aircraft
from steepland_autopilot.autopilot import Autopilot, load_gains

GS4 = math.radians(4.0)
FLARE35 = {"flare_height": 35.0}


def _data_file(tmp_path: Path, gamma: float) -> Path:
    """The B-737 data set with another design flight path (the figures are the 6 deg
    linearisation's; the design re-trims on the new path)."""
    text = aircraft_data.DEFAULT_PATH.read_text()
    text, n = re.subn(r"(?m)^design_gamma_rad = .*$", f"design_gamma_rad = {gamma!r}", text)
    assert n == 1
    path = tmp_path / "steep_landing.toml"
    path.write_text(text)
    return path


@pytest.fixture(scope="module")
def gains4(tmp_path_factory):
    path = _data_file(tmp_path_factory.mktemp("gs4"), -GS4)
    return json.loads(dumps(gains_dict(run_design(aircraft=path))))   # as the build writes it


def test_the_design_is_trimmed_on_the_data_sets_path(gains4):
    d = gains4["design"]
    assert d["gamma0"] == -GS4
    assert d["theta0"] - d["alpha0"] == pytest.approx(-GS4, abs=1e-12)
    b737 = load_gains()["design"]
    assert d["theta0"] > b737["theta0"] + math.radians(1.5)      # 2 deg shallower, nose higher


def test_the_start_and_the_parameter_sets_follow_the_angle(gains4):
    scn = for_aircraft(ALL["fig07_intercept30"], gains4)
    init = initial_state(LoopScenario(airspeed=scn.airspeed, intercept_deg=30.0, x_capture=CAPTURE_X,
                                      wind_speed=0.0), gains4)
    lead = gains4["design"]["U0"] * abs(gains4["guidance"]["gs_capture_ratio"]) * GS4
    assert init["height0"] == pytest.approx(-CAPTURE_X * math.tan(GS4) - lead + 1.0, rel=1e-12)
    assert init["height0"] < -CAPTURE_X * math.tan(math.radians(5.0))   # not a 6 deg start
    p = scn.parameters(gains4)
    assert p["autopilot.glideslope_angle"] == GS4
    assert p["aircraft.height0"] == init["height0"]
    # a 6 deg design sets nothing: the B-737's system is the one it was
    assert autopilot_parameters(load_gains()) == {}
    assert "autopilot.glideslope_angle" not in ALL["default"].parameters(load_gains())


def test_the_autopilot_and_the_metrics_fly_the_angle(gains4):
    """In process (the B-737 airframe, the 4 deg design's autopilot): the autopilot's path
    reference and flare path are 4 deg ones, and the aircraft flies down a 4 deg path. The
    flare begins at 35 m: from the default 45 m (the paper's, on 6 deg) no flare path reaches
    the aim point on 4 deg (test_a_path_too_shallow_for_the_default_flare_is_not_built)."""
    params = {k.split(".", 1)[1]: v for k, v in ALL["fig07_intercept30"].parameters(gains4).items()
              if k.startswith("autopilot.")}
    ap = Autopilot(gains4, {**params, **FLARE35})
    assert ap.gs == GS4 and ap.tan_gs == math.tan(GS4) and ap.flare.tan_gs == math.tan(GS4)
    assert ap.flare.x_f == pytest.approx(-35.0 / math.tan(GS4))
    run = fly(LoopScenario(wind_speed=0.0, turbulence_level=0, t_max=130.0, autopilot_params=FLARE35), gains4)
    f = run.flight
    assert glideslope_of(f) == GS4 and run.autopilot.gs == GS4
    assert run.touchdown["happened"] and 0.0 < run.touchdown["x"] < 900.0
    x, err = f["aircraft.x_rwy"], glideslope_error(f)
    on_path = (x > -2500.0) & (x < -800.0)            # settled, before the decrab and the flare
    assert on_path.sum() > 100 and np.max(np.abs(err[on_path])) < 1.5
    # the same heights are far off a 6 deg path: the error above is not 6 deg's
    six = f["aircraft.height_cg"] + x * math.tan(GLIDESLOPE)
    assert np.min(np.abs(six[on_path])) > 10.0


@pytest.mark.parametrize("gamma", [-0.25, -0.01, float("nan")])
def test_a_path_the_autopilot_cannot_fly_is_refused_by_name(tmp_path, gamma):
    path = _data_file(tmp_path, gamma)
    with pytest.raises(ValueError) as exc:
        run_design(aircraft=path)
    msg = str(exc.value)
    assert str(path) in msg and "meta.design_gamma_rad" in msg
    if math.isfinite(gamma):
        assert repr(gamma) in msg and "glideslope_angle" in msg


def test_a_path_too_shallow_for_the_default_flare_is_not_built(tmp_path):
    path = _data_file(tmp_path, -GS4)
    with pytest.raises(ValueError, match=r"meta.design_gamma_rad.*4 deg glideslope.*flare path") as exc:
        build_aircraft(str(path), tmp_path / "build")
    assert str(path) in str(exc.value)
    assert not (tmp_path / "build").exists()


def test_hands_off_and_the_benchmarks_start_from_the_fmus_own_design_point(tmp_path, built_fmu):
    """steepland hands-off (and benchmarks/campaign.py) take the airspeed and glideslope of
    the aircraft data the FMU or the archive ships: the B-737's 6 deg, the MD-11's 5.3 deg."""
    import zipfile

    from steepland.commands.hands_off import fly_hands_off
    from steepland.fmi.builder import FMUS, build_fmu
    from steepland.glideslope import design_point
    assert design_point(built_fmu("aircraft")) == (61.73, math.radians(-6.0))
    path = aircraft_data.resolve("md11")
    md11 = build_fmu(FMUS["aircraft"], tmp_path, data={path.name: path.read_bytes()})
    d = aircraft_data.load(path)
    assert design_point(md11) == (d["design_airspeed_mps"], d["design_gamma_rad"])
    res = fly_hands_off(str(md11), 20.0)
    assert np.max(np.abs(res["airspeed_true"] - d["design_airspeed_mps"])) < 1e-6
    assert np.max(np.abs(res["flight_path_angle"] - d["design_gamma_rad"])) < 1e-9
    assert res["trim_residual"][0] < 1e-9
    # an archive holding the FMU (as a .ssp does) gives the same; bad files are named
    ssp = tmp_path / "system.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        z.write(md11, "resources/steepland_aircraft.fmu")
    assert design_point(ssp) == design_point(md11)
    with pytest.raises(ValueError, match="not an aircraft FMU or system archive"):
        design_point(tmp_path / "missing.fmu")
    empty = tmp_path / "empty.fmu"
    with zipfile.ZipFile(empty, "w") as z:
        z.writestr("modelDescription.xml", "")
    with pytest.raises(ValueError, match=r"empty\.fmu: expected one aircraft data file in resources/data/"):
        design_point(empty)
