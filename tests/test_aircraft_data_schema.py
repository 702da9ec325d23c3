"""The aircraft data schema: a bad data file is refused by file, field and value before
anything is built; a design that cannot be stabilized fails with the reason; the B-737's
design pipeline output does not depend on where its design point is read from."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest
from cross_machine import assert_gains_text_close

from steepland.design import gains_dict, run_design
from steepland.design.lqr import DesignError, tracking_gains
from steepland.design.pipeline import GAINS_PATH, dumps
from steepland.runtime import aircraft_data
from steepland.runtime.aircraft_data import DEFAULT_PATH, FIELDS, load, load_tables, schema_markdown

ROOT = Path(__file__).resolve().parents[1]
TEXT = DEFAULT_PATH.read_text()


def _edit(tmp_path, old: str, new: str) -> Path:
    assert TEXT.count(old) == 1, old
    p = tmp_path / "x_landing.toml"
    p.write_text(TEXT.replace(old, new))
    return p


def _field_block(name: str, text: str = TEXT) -> str:
    """The whole table of a field, up to its blank line."""
    return re.search(rf"^\[{re.escape(name)}\]\n.*?\n\n", text, re.M | re.S).group(0)


def _with_value(name: str, value: str, text: str = TEXT) -> str:
    block = _field_block(name, text)
    return text.replace(block, re.sub(r"^value = .*$", f"value = {value}", block, count=1, flags=re.M))


def _write(tmp_path, text: str) -> Path:
    p = tmp_path / "x_landing.toml"
    p.write_text(text)
    return p


def test_every_field_of_the_b737_file_is_declared_and_documented():
    data = load()
    assert set(FIELDS) <= set(data)
    doc = (ROOT / "docs" / "aircraft-data.md").read_text()
    assert schema_markdown() in doc, "docs/aircraft-data.md: regenerate the table from schema_markdown()"


@pytest.mark.parametrize("name", ["CL_alpha", "mass", "spoiler_aileron_gearing", "de_max"])
def test_a_missing_field_is_refused_by_name(tmp_path, name):
    block = _field_block(name)
    p = _edit(tmp_path, block, "")
    with pytest.raises(ValueError, match=rf"{p}.*'{name}'.*missing"):
        load(p)


def test_an_unknown_field_is_refused_by_name(tmp_path):
    p = _edit(tmp_path, "[CL_alpha]\n", "[CL_alpah]\n")
    with pytest.raises(ValueError, match=r"'CL_alpah' is unknown"):
        load(p)
    p = _edit(tmp_path, 'name = "b737"\n', 'name = "b737"\nspan = 3\n')
    with pytest.raises(ValueError, match=r"'meta.span' is unknown"):
        load(p)


@pytest.mark.parametrize("value", ["nan", "inf", "-inf"])
def test_a_non_finite_value_is_refused(tmp_path, value):
    p = _write(tmp_path, _with_value("Cm_q", value))
    with pytest.raises(ValueError, match=rf"'Cm_q'.*{value}.*not finite"):
        load(p)


@pytest.mark.parametrize("name,bad", [("Cm_de", "1.08"), ("b", "2886.0"), ("mass", "-1.0"),
                                      ("engine_time_constant", "0.0")])
def test_an_out_of_range_value_is_refused(tmp_path, name, bad):
    p = _write(tmp_path, _with_value(name, bad))
    with pytest.raises(ValueError, match=rf"'{name}': value {re.escape(str(float(bad)))}.*outside"):
        load(p)


def test_a_wrong_unit_and_a_broken_relation_are_refused(tmp_path):
    p = _edit(tmp_path, '[b]\nvalue = 28.86456\nunit = "m"', '[b]\nvalue = 28.86456\nunit = "ft"')
    with pytest.raises(ValueError, match=r"'b'.*unit 'ft', expected 'm'"):
        load(p)
    p = _edit(tmp_path, "[thrust_idle]\nvalue = 8454.423", "[thrust_idle]\nvalue = 200000.0")
    with pytest.raises(ValueError, match=r"'thrust_idle'.*must not exceed key 'thrust_max'"):
        load(p)


def test_a_bad_table_and_a_bad_design_point_are_refused(tmp_path):
    p = _edit(tmp_path, "factor = [0.048,", "factor = [-0.048,")
    with pytest.raises(ValueError, match=r"'kCDge.factor': value -0.048"):
        load_tables(p)
    p = _edit(tmp_path, "design_airspeed_mps = 61.73", "design_airspeed_mps = 617.3")
    with pytest.raises(ValueError, match=r"'meta.design_airspeed_mps': value 617.3"):
        load(p)


def test_a_bad_data_file_is_refused_before_the_design(tmp_path):
    p = _write(tmp_path, _with_value("Cn_r", "3.5"))
    with pytest.raises(ValueError, match=r"'Cn_r': value 3.5"):
        run_design(aircraft=p)


def test_an_unstabilizable_law_fails_with_the_reason():
    # x' = 2 x (unstable, discrete), no input reaches it
    Phi, Gamma = np.array([[2.0]]), np.array([[0.0]])
    with pytest.raises(DesignError, match=r"test law: no stabilizing LQR gain"):
        tracking_gains(Phi, Gamma, np.zeros((1, 1)), np.eye(1), np.eye(1), np.eye(1),
                       np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), name="test law")


def test_an_airframe_the_law_cannot_stabilize_fails_with_the_axis(tmp_path):
    # no yaw control power, no yaw damping, weathercock instability: the Dutch roll and
    # the spiral cannot be held by the aileron alone at these weights
    text = TEXT
    for name, value in (("Cn_dr", "0.0"), ("Cn_beta", "-0.9"), ("Cl_dr", "0.0"), ("CY_dr", "0.0"),
                        ("Cn_r", "0.5"), ("Cn_da", "0.0"), ("Cn_dsp", "0.0")):
        text = _with_value(name, value, text)
    p = tmp_path / "unstable_landing.toml"
    p.write_text(text)
    with pytest.raises(DesignError, match=r"lateral"):
        run_design(aircraft=p)


def test_the_b737_gains_do_not_depend_on_where_the_design_point_is_read():
    """The design point now comes from the aircraft data; the committed gains file (what
    `steepland design` wrote from the configuration's repeated design point) is reproduced,
    by name and by default: the two designs here byte for byte (the same computation on the
    same machine), the committed file up to cross-machine rounding (test_design's
    test_shipped_gains_file_is_up_to_date says how much)."""
    by_default = dumps(gains_dict(run_design()))
    assert dumps(gains_dict(run_design(aircraft="b737"))) == by_default
    assert_gains_text_close(by_default, GAINS_PATH.read_text())


def test_a_configuration_that_disagrees_with_the_data_is_refused():
    from steepland.design.pipeline import load_config
    cfg, _ = load_config()
    cfg = dict(cfg, design=dict(cfg["design"], airspeed=70.0))
    with pytest.raises(ValueError, match=r"design.airspeed.*70.0.*design_airspeed_mps = 61.73"):
        run_design(cfg)


def test_known_data_sets_and_resolve(tmp_path):
    sets = aircraft_data.known()
    assert list(sets)[0] == "b737"
    assert aircraft_data.resolve("b737") == DEFAULT_PATH
    with pytest.raises(ValueError, match=r"'a380'.*neither a known data set"):
        aircraft_data.resolve("a380")
    assert math.isfinite(load(aircraft_data.resolve(str(DEFAULT_PATH)))["mass"])


def test_a_data_file_edited_between_loads_is_read_again(tmp_path):
    """The parsed file is kept (fmi2Reset re-creates the models, which read it again), but
    keyed by its bytes: an edit is seen at the next load, and a caller's changes to what it
    got do not reach the next one."""
    p = _write(tmp_path, TEXT)
    first = load(p)
    meta = aircraft_data.read_meta(p)
    meta["name"] = "changed by the caller"
    doc = aircraft_data._read(p)
    doc["mass"]["value"] = -1.0
    assert load(p) == first and aircraft_data.read_meta(p)["name"] != "changed by the caller"
    p.write_text(_with_value("mass", repr(first["mass"] + 1000.0)))
    assert load(p)["mass"] == first["mass"] + 1000.0
    p.write_text(TEXT.replace("[mass]", "[mass"))
    with pytest.raises(ValueError, match="not valid TOML"):
        load(p)
