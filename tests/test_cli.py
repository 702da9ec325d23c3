"""Issue 14: `steepland fly` reports every user error in one line (exit 2, no traceback),
and the command has --version, `python -m steepland`, `steepland scenarios` and defaults in --help."""

from __future__ import annotations

import subprocess
import sys
import tomllib
from importlib.metadata import version
from pathlib import Path

import pytest

from steepland.commands.cli import build_parser
from steepland.ssp.scenarios import ALL

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def ssp(system_ssp):
    return system_ssp


def steepland(*args, cwd) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "steepland", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=300)


TOMLS = {
    "badname.toml": "[wind]\nturbulence_levle = 1\n",
    "badcomp.toml": "[wnd]\nturbulence_level = 1\n",
    "badvalue.toml": '[aircraft]\npsi0 = "north"\n',
    "badint.toml": "[wind]\nturbulence_level = 2.7\n",
    "broken.toml": "[wind\n",
    "badbase.toml": 'base = "fig13_crosswnd"\n',
    "badbasefile.toml": 'base = "gone/nope.ssv"\n',
    "badunit.toml": '[wind]\nwind_from = { value = 10.0, unit = "kt" }\n',
    "badunitname.toml": '[wind]\nwind_from = { value = 10.0, unit = "grad" }\n',
}

# arguments after `fly`, and what the one line must name
ERRORS = [
    (["defualt"], ["'defualt'", "did you mean 'default'?"]),
    (["nope.toml"], ["nope.toml", "no such scenario file"]),
    (["badname.toml"], ["badname.toml", "wind.turbulence_levle = 1", "did you mean 'wind.turbulence_level'?"]),
    (["badcomp.toml"], ["badcomp.toml", "wnd.turbulence_level = 1", "no such component"]),
    (["badvalue.toml"], ["badvalue.toml", "aircraft.psi0 = 'north'", "not a Real"]),
    (["badint.toml"], ["badint.toml", "wind.turbulence_level = 2.7", "not an Integer"]),
    (["broken.toml"], ["broken.toml", "line 1"]),
    (["badbase.toml"], ["badbase.toml", "base = 'fig13_crosswnd'", "did you mean 'fig13_crosswind'?"]),
    (["badbasefile.toml"], ["badbasefile.toml", "base = 'gone/nope.ssv'", "no such file"]),
    (["badunit.toml"], ["badunit.toml", "wind.wind_from", "10.0 kt", "not a quantity in rad"]),
    (["badunitname.toml"], ["badunitname.toml", "wind.wind_from", "unit = 'grad'", "deg"]),
    (["--stop", "-5"], ["--stop", "'-5'", "positive finite"]),
    (["--stop", "nan"], ["--stop", "'nan'", "positive finite"]),
    (["--seed", "x"], ["--seed", "'x'"]),
]


@pytest.mark.parametrize("args, names", ERRORS, ids=[" ".join(a) for a, _ in ERRORS])
def test_fly_user_error_is_one_line(ssp, tmp_path, args, names):
    for name, text in TOMLS.items():
        (tmp_path / name).write_text(text)
    r = steepland("fly", "--ssp", str(ssp), *args, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    assert "Traceback" not in r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1, r.stderr
    assert lines[0].startswith("steepland fly: ")
    for name in names:
        assert name in lines[0]
    assert not (tmp_path / "results").exists()   # nothing flew


def test_fly_missing_archive_is_one_line(tmp_path):
    missing = tmp_path / "x" / "nope.ssp"
    r = steepland("fly", "--ssp", str(missing), cwd=tmp_path)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.splitlines() == [f"steepland fly: {missing}: no such system archive "
                                     "(`steepland build DEST` writes DEST/steepland.ssp)"]
    assert not missing.parent.exists()   # not built beside it


def test_debug_shows_the_traceback(ssp, tmp_path):
    for where in (["--debug", "fly"], ["fly", "--debug"]):
        r = steepland(*where, "--ssp", str(ssp), "defualt", cwd=tmp_path)
        assert r.returncode != 0
        assert "Traceback" in r.stderr and "MasterError" in r.stderr


def test_version_is_the_pyproject_version(tmp_path):
    declared = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["version"]
    assert version("steepland") == declared
    r = steepland("--version", cwd=tmp_path)
    assert r.returncode == 0
    assert r.stdout.strip() == f"steepland {declared}"


def test_scenarios_lists_name_and_description(ssp, tmp_path):
    r = steepland("scenarios", "--ssp", str(ssp), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    listed = {line.split()[0]: line.split(None, 1)[1] for line in r.stdout.splitlines()}
    assert set(listed) == set(ALL)
    for name, description in listed.items():
        assert description == ALL[name].description


@pytest.mark.parametrize("command, shown", [
    ("fly", ["(default: 1)", "(default: 400.0)", "(default: results)", "(default: default)"]),
    ("table2", ["(default: 1)", "(default: 400.0)"]),
    ("build", ["(default: build)"]),
    ("trim", ["(default: 61.73)", "(default: -6.0)"]),
    ("bench", ["(default: 100.0)", "(default: 5)"]),
])
def test_help_shows_defaults(command, shown, capsys):
    with pytest.raises(SystemExit):
        build_parser().parse_args([command, "--help"])
    text = " ".join(capsys.readouterr().out.split())   # argparse wraps lines
    for s in shown:
        assert s in text
    assert "(default: None)" not in text
