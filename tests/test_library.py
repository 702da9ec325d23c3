"""Issue 14: `steepland.fly` shows its signature, its defaults are the CLI's, and a Flight is a
read-only mapping of its signals that knows their units (from the FMUs' modelDescription)."""

from __future__ import annotations

import inspect
import math
from collections.abc import Mapping

import numpy as np
import pytest
from fmpy import read_model_description

import steepland
from steepland.commands.cli import build_parser
from steepland.cosim.master import MasterError


@pytest.fixture(scope="module")
def ssp(system_ssp):
    return system_ssp


@pytest.fixture(scope="module")
def flight(ssp):
    return steepland.fly("default", ssp=ssp, stop_time=5.0)


def test_fly_shows_its_signature_and_docstring():
    params = inspect.signature(steepland.fly).parameters
    assert list(params)[:5] == ["scenario", "seed", "overrides", "ssp", "stop_time"]
    assert "seed" in inspect.getdoc(steepland.fly) and "stop_time" in inspect.getdoc(steepland.fly)


def test_fly_defaults_are_the_cli_defaults():
    params = inspect.signature(steepland.fly).parameters
    cli = build_parser().parse_args(["fly"])
    assert params["scenario"].default == cli.scenario
    assert params["seed"].default == cli.seed == 1
    assert params["stop_time"].default == cli.stop


def test_default_seed_is_seed_1(ssp, flight):
    seeded = steepland.fly("default", seed=1, ssp=ssp, stop_time=5.0)
    assert flight.seed == 1
    assert flight.scenario["wind.seed"] == seeded.scenario["wind.seed"]
    for key in flight:
        assert np.array_equal(flight[key], seeded[key]), key


def test_flight_is_a_read_only_mapping(flight):
    assert isinstance(flight, Mapping)
    keys = list(flight.keys())
    assert keys == list(flight) == list(flight.result.keys())
    assert len(flight) == len(keys) > 10
    assert "aircraft.x_rwy" in flight and "aircraft.nope" not in flight
    assert len(flight["aircraft.x_rwy"]) == len(flight.time)
    with pytest.raises(TypeError):
        flight["aircraft.x_rwy"] = np.zeros(3)
    with pytest.raises(KeyError):
        flight["aircraft.nope"]


def test_flight_units_are_the_model_descriptions(flight, built_fmu):
    assert flight.units["aircraft.x_rwy"] == "m"
    assert set(flight.units) == set(flight)
    md = read_model_description(built_fmu("aircraft"))
    declared = {v.name: v.unit for v in md.modelVariables}
    for key, unit in flight.units.items():
        comp, _, var = key.partition(".")
        if comp == "aircraft":
            assert unit == declared[var], key
    assert flight.units["aircraft.theta"] == "rad"


def test_fly_refuses_bad_input_before_flying(ssp):
    with pytest.raises(MasterError, match=r"overrides: parameter wind\.turbulence_levle = 1: no such "
                                          r"variable; did you mean 'wind\.turbulence_level'\?"):
        steepland.fly("default", ssp=ssp, overrides={"wind.turbulence_levle": 1})
    with pytest.raises(MasterError, match=r"wind\.turbulence_level = 2\.7: not an Integer"):
        steepland.fly("default", ssp=ssp, overrides={"wind.turbulence_level": 2.7})
    for bad in (-5.0, math.nan, math.inf, 0.0):
        with pytest.raises(ValueError, match="stop_time"):
            steepland.fly("default", ssp=ssp, stop_time=bad)


def test_scenario_toml_base_is_a_name_or_a_path_next_to_the_toml(ssp, tmp_path, monkeypatch):
    """`base` names a scenario of the archive, or a file relative to the TOML's own folder
    (not the current one); a value may carry a unit, converted to the variable's SI unit."""
    from steepland.cosim.flight import resolve_scenario
    from steepland.ssp.scenarios import ALL
    folder = tmp_path / "mine"
    folder.mkdir()
    (folder / "cross.toml").write_text('base = "fig13_crosswind"\n[wind]\n'
                                       'wind_from = { value = 270.0, unit = "deg" }\n'
                                       'wind_speed = { value = 20.0, unit = "kt" }\n')
    (folder / "calm.toml").write_text('base = "cross.toml"\n[wind]\nturbulence_level = 0\n')
    monkeypatch.chdir(tmp_path)   # elsewhere: the base file is found beside calm.toml
    values = resolve_scenario("mine/calm.toml", ssp)
    expected = {k: v for k, v in ALL["fig13_crosswind"].parameters().items()}
    for key, value in expected.items():
        if key not in ("wind.wind_from", "wind.wind_speed", "wind.turbulence_level"):
            assert values[key] == pytest.approx(value), key
    assert values["wind.wind_from"] == pytest.approx(1.5 * math.pi)
    assert values["wind.wind_speed"] == pytest.approx(20 * 1852 / 3600)
    assert values["wind.turbulence_level"] == 0
    flight = steepland.fly("mine/calm.toml", ssp=ssp, stop_time=1.0)
    assert flight.scenario["wind.wind_from"] == pytest.approx(1.5 * math.pi)
