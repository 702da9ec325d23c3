"""Issue 14: `steepland campaign` and `steepland table2` check their arguments and the whole
campaign file before any landing flies (one line on stderr naming the file, key and value,
exit 2), and a campaign with failed runs exits 1."""

from __future__ import annotations

import json
import math
import subprocess
import sys

import pytest

from steepland.campaign.store import read_runs
from steepland.commands.cli import main

HEAD = '[campaign]\nname = "t"\nseed = 1\nruns = 2\nstop_time = 3.0\n'

# what follows [campaign], and what the one line must name
FILE_ERRORS = [
    ('[report]\nlong_m = "far"\n', ["[report] long_m = 'far'", "expected a distance in m"]),
    ("[report]\nbootstrap = 2.5\n", ["[report] bootstrap = 2.5", "whole number"]),
    ('[parameters]\n"wind.turbulence_level" = 2.7\n', ["[parameters] wind.turbulence_level = 2.7",
                                                      "not an Integer"]),
    ('[parameters]\n"aircraft.psi0" = "north"\n', ["[parameters] aircraft.psi0 = 'north'", "not a Real"]),
    ('[parameters]\n"wind.turbulence_levle" = 1\n', ["wind.turbulence_levle", "no such variable",
                                                    "did you mean 'wind.turbulence_level'?"]),
    ('[parameters]\n"wind.wind_from" = { value = 90.0, unit = "kt" }\n', ["wind.wind_from", "90.0 kt",
                                                                         "not a quantity in rad"]),
    ('[dispersions]\n"wind.turbulence_level" = { dist = "normal", sigma = 1.0 }\n',
     ["[dispersions] wind.turbulence_level", "Integer", "whole numbers"]),
    ('[dispersions]\n"wind.turbulence_level" = { dist = "choice", values = [0, 1.5] }\n',
     ["[dispersions] wind.turbulence_level", "whole numbers"]),
    ('[dispersions]\n"wind.wind_from" = { dist = "uniform", low = 0, high = 10, unit = "kt" }\n',
     ["[dispersions] wind.wind_from", "'kt' is not a unit of rad"]),
    ('[dispersions]\n"steady_wind.head" = { dist = "normal", sigma = 2.0, unit = "deg" }\n',
     ["steady_wind.head", "'deg' is not a unit of m/s"]),
    ('[dispersions]\n"aircraft.height0" = { dist = "normal", sigma = "big" }\n',
     ["aircraft.height0", "sigma = 'big'", "not a finite number"]),
]
HEAD_ERRORS = [
    ("stop_time = 3.0", "stop_time = -1.0", ["stop_time = -1.0", "expected a time in s > 0"]),
    ("runs = 2", 'runs = "two"', ["runs = 'two'", "whole number"]),
    ('name = "t"', "name = 7", ["name = 7", "a string"]),
]


def run_cli(capsys, *args) -> tuple[int, list[str]]:
    try:
        code = main(list(args))
    except SystemExit as exc:   # argparse
        code = exc.code
    return code, capsys.readouterr().err.splitlines()


def one_line(code, lines, names, prefix="steepland campaign"):
    assert code == 2, lines
    assert len(lines) == 1, lines
    assert lines[0].startswith(prefix)
    for name in names:
        assert name in lines[0], lines[0]


@pytest.mark.parametrize("body, names", FILE_ERRORS, ids=[b.split("\n")[1][:40] for b, _ in FILE_ERRORS])
def test_campaign_file_error_is_one_line_before_any_landing(system_ssp, tmp_path, capsys, body, names):
    path = tmp_path / "c.toml"
    path.write_text(HEAD + body)
    code, lines = run_cli(capsys, "campaign", "run", str(path), "--ssp", str(system_ssp), "--workers", "0",
                          "--no-progress", "--out", str(tmp_path / "out"))
    one_line(code, lines, [str(path), *names])
    assert not (tmp_path / "out").exists()   # nothing flew


@pytest.mark.parametrize("old, new, names", HEAD_ERRORS, ids=[n for _, n, _ in HEAD_ERRORS])
def test_campaign_table_error_is_one_line(system_ssp, tmp_path, capsys, old, new, names):
    path = tmp_path / "c.toml"
    path.write_text(HEAD.replace(old, new))
    code, lines = run_cli(capsys, "campaign", "run", str(path), "--ssp", str(system_ssp), "--workers", "0")
    one_line(code, lines, [str(path), *names])


@pytest.mark.parametrize("args, names", [
    (["--runs", "-1"], ["--runs", "'-1'"]),
    (["--workers", "x"], ["--workers", "'x'"]),
    (["--max-runs", "0"], ["--max-runs", "'0'"]),
])
def test_campaign_argument_error_is_one_line(tmp_path, capsys, args, names):
    path = tmp_path / "c.toml"
    path.write_text(HEAD)
    code, lines = run_cli(capsys, "campaign", "run", str(path), *args)
    one_line(code, lines, names)


def test_report_set_refuses_a_word(tmp_path, capsys):
    code, lines = run_cli(capsys, "campaign", "report", str(tmp_path), "--set", "long_m=far")
    one_line(code, lines, ["--set long_m = 'far'", "expected a distance in m"])


@pytest.mark.parametrize("args, names", [(["--seeds", "0"], ["--seeds", "'0'"]),
                                         (["--stop", "nan"], ["--stop", "'nan'"])])
def test_table2_argument_error_is_one_line(capsys, args, names):
    code, lines = run_cli(capsys, "table2", *args)
    one_line(code, lines, names, "steepland table2")


def test_no_traceback_from_a_bad_report_value(system_ssp, tmp_path):
    path = tmp_path / "far.toml"
    path.write_text(HEAD + '[report]\nlong_m = "far"\n')
    r = subprocess.run([sys.executable, "-m", "steepland", "campaign", "run", str(path), "--ssp", str(system_ssp),
                        "--workers", "0"], cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert r.stderr.splitlines() == [f"steepland campaign: {path}: [report] long_m = 'far': "
                                     "expected a distance in m"]


def test_campaign_with_failed_runs_exits_1(system_ssp, tmp_path, capsys):
    """Every run fails: the aircraft FMU refuses airspeed0 > 120 m/s at initialization."""
    path = tmp_path / "c.toml"
    path.write_text(HEAD + '[parameters]\n"aircraft.airspeed0" = 200.0\n')
    out = tmp_path / "out"
    code, lines = run_cli(capsys, "campaign", "run", str(path), "--ssp", str(system_ssp), "--workers", "0",
                          "--no-progress", "--no-report", "--out", str(out))
    assert code == 1, lines
    assert lines[-1].startswith("steepland campaign: 2 of 2 stored runs failed (runs 0, 1)")
    assert read_runs(out).column("status").to_pylist() == ["failed", "failed"]


def test_campaign_value_with_a_unit_flies_in_si(system_ssp, tmp_path, capsys):
    path = tmp_path / "c.toml"
    path.write_text(HEAD.replace("runs = 2", "runs = 1")
                    + '[parameters]\n"wind.wind_from" = { value = 90.0, unit = "deg" }\n'
                    + '"wind.wind_speed" = { value = 10.0, unit = "kt" }\n')
    out = tmp_path / "out"
    code, lines = run_cli(capsys, "campaign", "run", str(path), "--ssp", str(system_ssp), "--workers", "0",
                          "--no-progress", "--no-report", "--out", str(out))
    assert code == 0, lines
    params = json.loads(read_runs(out).column("parameters").to_pylist()[0])
    assert params["wind.wind_from"] == pytest.approx(math.pi / 2)
    assert params["wind.wind_speed"] == pytest.approx(10 * 1852 / 3600)
