"""`steepland aircraft` and `steepland build --aircraft NAME|FILE [DEST]`: one data file in,
the four FMUs and the system out. The B-737 built this way equals the plain build (the
gains up to cross-machine rounding, tests/cross_machine.py: the build designs them on this
machine, the plain build ships the committed ones; model descriptions and data files the
same); a bad data file is refused by file and field before any FMU is written."""

from __future__ import annotations

import math
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from cross_machine import assert_gains_text_close, assert_same_fmu_contents

from steepland.commands.aircraft_build import aircraft_lines, build_aircraft
from steepland.commands.cli import main
from steepland.design.pipeline import GAINS_PATH
from steepland.runtime import aircraft_data

FMUS = ("steepland_aircraft", "steepland_wind", "steepland_mls_sensors", "steepland_autopilot")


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
    assert_gains_text_close(written[0].read_text(), GAINS_PATH.read_text())
    for name in FMUS:
        plain = Path(built_fmu(name.removeprefix("steepland_")))
        with zipfile.ZipFile(dest / f"{name}.fmu") as a, zipfile.ZipFile(plain) as b:
            assert_same_fmu_contents(a, b, name)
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


# ------------------------------------------------------------------ the second airframe

def test_the_md11_data_set_is_derived_complete_and_flies_its_glideslope_above_idle():
    from steepland.analysis.linear_models import G0
    from steepland_aircraft.model import Aircraft, Airframe
    from steepland_aircraft.trim import trim
    d = aircraft_data.load(aircraft_data.resolve("md11"))
    assert aircraft_data.read_meta(aircraft_data.resolve("md11"))["aircraft"] == "MD-11"
    tr = trim(Aircraft(Airframe(d)), d["design_airspeed_mps"], d["design_gamma_rad"])
    assert tr.residual < 1e-8
    # its glideslope: 5.3 deg, the steepest (to 0.1 deg) with the B-737's idle margin over
    # 0-10 m/s above the approach speed (tools/idle_margin_speed.py --glideslope)
    assert d["design_gamma_rad"] == pytest.approx(math.radians(-5.3), abs=1e-15)
    # on that path at its approach speed the thrust is above idle: the path is flyable
    assert d["thrust_idle"] < tr.thrust < d["thrust_max"]
    assert (tr.thrust - d["thrust_idle"]) / (d["mass"] * G0) > 0.015
    assert d["alpha_ref"] < d["alpha_stall"] and tr.alpha < d["alpha_stall"]


def test_the_md11_autopilot_is_designed_by_the_pipeline_and_stable():
    from steepland.design import gains_dict, run_design
    g = gains_dict(run_design(aircraft="md11"))
    assert g["design"]["U0"] == 65.70
    assert g["lateral"]["law"]["closed_loop_max_eig"] < 1.0
    assert g["longitudinal"]["law"]["closed_loop_max_eig"] < 1.0
    for axis in ("lateral", "longitudinal"):
        assert all(s["max_eig"] < 1.0 for s in g[axis]["filter"]["gains"].values())
    # no hand tuning: the default configuration's weights; md11_design.toml beside the data
    # gives only the MD-11's measured touchdown pitch rise and the ground-effect model's
    # feed-forward shares, measured on its campaign (docs/md11-data.md, docs/autopilot.md 8.7),
    # and the B-737's final-segment touchdown-point loop off (docs/md11-data.md, session 22),
    # and its glideslope capture path's acceleration bound (docs/autopilot.md 7.15, session 25)
    import tomllib

    from steepland.design.pipeline import DEFAULT_CONFIG
    with open(DEFAULT_CONFIG, "rb") as f:
        default_aim = tomllib.load(f)["guidance"]["flare_aim_x"]
    assert g["guidance"]["flare_aim_x"] == default_aim
    over = tomllib.loads(aircraft_data.resolve("md11").with_name("md11_design.toml").read_text())
    assert over == {"guidance": {"flare_touchdown_pitch_rise": 0.109,
                                 "flare_ground_effect_feedforward": 2.0,
                                 "flare_gust_turbulence_factor": 0.5,
                                 "flare_final_steer": 0.0, "flare_final_follow_down": 0.0,
                                 "gs_capture_accel_max_g": 0.1, "engage_offset_tau_s": 2.0,
                                 "flare_pitch_ceiling_elevator_deg_per_deg": 0.0,
                                 "flare_pitch_rate_air_path": 0.0, "flare_integral_gust_hold": 0.0},
                    "longitudinal": {"filter": {"ground_effect_scale": 1.0}}}
    assert g["ground_effect"]["scale"] == 1.0
    assert g["guidance"]["flare_touchdown_pitch_rise"] == 0.109
    assert g["guidance"]["flare_final_steer"] == 0.0 and g["guidance"]["flare_final_follow_down"] == 0.0


def test_a_design_file_beside_the_data_overrides_the_default_weights(tmp_path):
    from steepland.design import gains_dict, run_design
    data = tmp_path / "md11_landing.toml"
    data.write_text(aircraft_data.resolve("md11").read_text())
    plain = gains_dict(run_design(aircraft=data))
    (tmp_path / "md11_design.toml").write_text("[longitudinal.control]\ndelta_e_deg = 6.0\n")
    tuned = gains_dict(run_design(aircraft=data))
    assert tuned["config_sha256"] != plain["config_sha256"]
    # the override's value is taken as it stands, not rescaled by the control power
    assert tuned["longitudinal"]["law"]["R"][0][0] == pytest.approx(1.0 / math.radians(6.0) ** 2)
    assert plain["longitudinal"]["law"]["R"][0][0] != pytest.approx(1.0 / math.radians(6.0) ** 2)


def test_the_control_weights_follow_the_control_power_of_the_airframe():
    from steepland.design.control_authority import CONTROLS, authorities, scaled_controls
    from steepland.design.pipeline import aircraft_config, load_config
    cfg, _ = load_config()
    b737 = aircraft_data.load()
    md11 = aircraft_data.load(aircraft_data.resolve("md11"))
    # the reference keeps its configured weights exactly (its gains stay byte for byte)
    assert all(v == cfg[t]["control"][k] for (t, k), v in scaled_controls(cfg, b737, b737).items())
    assert aircraft_config("b737")[0] == cfg
    mine, ref = authorities(md11), authorities(b737)
    # the MD-11 data's elevator pitches it with about a quarter of the 737's acceleration per rad
    assert 3.5 < ref[("longitudinal", "delta_e_deg")] / mine[("longitudinal", "delta_e_deg")] < 4.5
    got = aircraft_config("md11")[0]
    for (t, k), (_, limit) in CONTROLS.items():
        v = got[t]["control"][k]
        effect = v * mine[(t, k)]
        if v < limit(md11):      # the same acceleration as the configured value on the 737
            assert effect == pytest.approx(cfg[t]["control"][k] * ref[(t, k)], rel=1e-12), k
        else:                    # capped at the MD-11's actuator limit
            assert v == pytest.approx(limit(md11), rel=1e-12) and effect < cfg[t]["control"][k] * ref[(t, k)], k
    assert got["longitudinal"]["control"]["delta_e_deg"] == pytest.approx(12.08, abs=0.01)


def test_the_md11_lands_the_default_scenario(tmp_path_factory):
    from steepland.cosim.flight import fly
    dest = tmp_path_factory.mktemp("md11")
    build_aircraft("md11", dest)
    flight = fly("default", ssp=dest / "steepland.ssp")
    td = flight.touchdown
    half_track = aircraft_data.load(aircraft_data.resolve("md11"))["y_main_gear"]
    assert td["time"] > 0.0
    assert abs(td["sink_rate"]) < 3.05                 # the touchdown box's sink limit
    assert abs(td["y_rwy"]) + half_track < 21.3        # both main gears inside 21.3 m (70 ft)
    assert 0.0 < td["x_rwy"] < 2743.2 - 304.8          # on the runway, past the GPIP
    # inside the touchdown box's long limit, 823 m past the threshold = 518 m past the GPIP
    # (measured 491.9 m at 1.78 m/s; 627.5 m before the control weights followed the airframe)
    assert td["x_rwy"] < 823.0 - 304.8


def test_the_md11_campaign_reports_its_own_gear_and_wingtip():
    from steepland.campaign.report import strike_bank_angle
    from steepland.campaign.spec import CampaignError, load, report_limits
    spec = load(Path(__file__).parents[1] / "campaigns" / "robustness_md11.toml")
    assert spec.report["aircraft"] == "md11"
    assert report_limits({"aircraft": "md11"}, "--set") == {"aircraft": "md11"}
    with pytest.raises(CampaignError, match="aircraft = 3"):
        report_limits({"aircraft": 3}, "--set")
    md11 = aircraft_data.load(aircraft_data.resolve("md11"))
    # the same rule on the MD-11's gear track, span and thrust line: a different angle
    assert math.degrees(strike_bank_angle(md11)[0]) != pytest.approx(math.degrees(strike_bank_angle()[0]), abs=0.5)


def test_a_drawn_intercept_is_placed_by_the_systems_own_autopilot(robustness):
    """A campaign's `approach.intercept` start point comes from the eq 111 and glideslope
    capture gains of the autopilot FMU the system ships, not from the B-737's gains."""
    import copy

    from steepland.design import gains_dict, run_design
    from steepland.ssp.scenarios import Scenario
    keys = ("aircraft.x0_rwy", "aircraft.y0_rwy", "aircraft.psi0")
    b737 = {}
    robustness._intercept(b737, math.radians(30.0), False)
    airspeed = float(robustness.value_of({}, "aircraft.airspeed0"))
    assert b737 == {k: Scenario("c", "", intercept_deg=30.0, airspeed=airspeed).parameters()[k] for k in keys}
    md11_gains = gains_dict(run_design(aircraft="md11"))
    other = copy.copy(robustness)
    other.autopilot_gains = md11_gains
    md11 = {}
    other._intercept(md11, math.radians(30.0), False)
    assert md11 == {k: Scenario("c", "", intercept_deg=30.0, airspeed=airspeed).parameters(md11_gains)[k]
                    for k in keys}
    # the MD-11's eq 111 engages farther out (380 m against 345 m at 30 deg)
    assert abs(md11["aircraft.y0_rwy"] - b737["aircraft.y0_rwy"]) > 10.0
