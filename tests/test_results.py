"""Issue 14: units travel with the results (Parquet field metadata; a CSVW sidecar beside a
plain CSV), `table2` shows progress and writes CSV and Markdown, the landing plot marks the
autopilot's mode changes, and probabilities are written for people."""

from __future__ import annotations

import csv
import json
import math
import subprocess
import sys

import numpy as np
import pyarrow.parquet as pq
import pytest

import steepland
from steepland.analysis.plots import MODE_LABELS, MODE_SIGNALS, mode_changes, plot_flight
from steepland.readable import probability
from steepland.units import csv_metadata_path, read_csv_units


@pytest.fixture(scope="module")
def flight(system_ssp):
    # 30 s of the default approach: the localizer and glideslope captures engage at about 21 s
    return steepland.fly("default", ssp=system_ssp, stop_time=30.0)


def test_csv_is_plain_and_its_units_are_beside_it(flight, tmp_path):
    path = flight.write_csv(tmp_path / "f.csv")
    with open(path) as fh:
        header = next(csv.reader(fh))
    assert header == ["time", *flight]                  # one header row: any CSV reader takes it
    data = np.loadtxt(path, delimiter=",", skiprows=1)
    assert data.shape == (len(flight.time), len(header))
    assert np.array_equal(data[:, header.index("aircraft.x_rwy")], flight["aircraft.x_rwy"])
    units = read_csv_units(path)
    assert csv_metadata_path(path).name == "f.csv-metadata.json"
    assert units == {"time": "s", **{k: u or "1" for k, u in flight.units.items()}}
    assert units["aircraft.x_rwy"] == "m" and units["aircraft.theta"] == "rad"


def test_parquet_fields_carry_their_units(flight, tmp_path):
    schema = pq.read_schema(flight.write_parquet(tmp_path / "f.parquet"))
    units = {f.name: f.metadata[b"unit"].decode() for f in schema}
    assert units == {"time": "s", **{k: u or "1" for k, u in flight.units.items()}}
    assert units["aircraft.airspeed_true"] == "m/s"


def test_mode_changes_are_the_flag_edges(flight):
    changes = mode_changes(flight)
    for name in MODE_SIGNALS:
        on = np.asarray(flight[name]) > 0.5
        edges = [float(flight.time[k]) for k in np.flatnonzero(np.diff(on.astype(int))) + 1]
        label = MODE_LABELS[name.split(".")[1]]
        assert [t for t, mode, _ in changes if mode == label] == edges, name
    engaged = {mode: t for t, mode, on in changes if on}
    assert 10.0 < engaged["localizer"] < 30.0 and 10.0 < engaged["glideslope"] < 30.0


def test_landing_plot_is_written(flight, tmp_path):
    png = plot_flight(flight, tmp_path / "f.png", "test")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 50_000


def test_table2_shows_progress_and_writes_csv_and_markdown(system_ssp, tmp_path):
    r = subprocess.run([sys.executable, "-m", "steepland", "table2", "--ssp", str(system_ssp), "--stop", "0.5",
                        "--out", "t2"], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 1, r.stderr             # 0.5 s: nothing lands
    progress = [line for line in r.stderr.splitlines() if line.startswith("table2 ")]
    assert [line.split()[1] for line in progress] == [f"{k}/20" for k in range(1, 21)]
    assert "no touchdown within 0.5 s" in progress[0]
    out = tmp_path / "t2"
    with open(out / "table2.csv") as fh:
        rows = list(csv.DictReader(fh))
    assert [row["scenario"] for row in rows] == [f"table2_{k:02d}" for k in range(1, 21)]
    assert all(row["landed"] == "0" and math.isnan(float(row["td_x_rwy"])) for row in rows)
    units = read_csv_units(out / "table2.csv")
    assert units["td_x_rwy"] == "m" and units["td_sink_rate"] == "m/s" and "scenario" not in units
    md = (out / "table2.md").read_text()
    assert md.count("\n| ") >= 20 + 4 and "| 1 | calm wind, no turbulence |" in md


def test_campaign_records_carry_units(system_ssp, tmp_path):
    from steepland.campaign.report import make_report
    from steepland.campaign.runner import Campaign
    from steepland.campaign.spec import from_dict
    from steepland.campaign.store import read_runs
    spec = from_dict({"campaign": {"name": "u", "seed": 3, "runs": 1, "stop_time": 1.0},
                      "dispersions": {"aircraft.height0": {"dist": "normal", "sigma": 1.0, "add": True}}})
    out = tmp_path / "out"
    Campaign(spec, system_ssp, out).run(workers=0, progress=False)
    schema = read_runs(out).schema
    assert schema.field("td_x_rwy").metadata[b"unit"] == b"m"
    assert schema.field("p.aircraft.height0").metadata[b"unit"] == b"m"
    make_report(out)
    units = read_csv_units(out / "report" / "touchdowns.csv")
    assert units["td_sink_rate"] == "m/s" and units["p.aircraft.height0"] == "m"
    meta = json.loads(csv_metadata_path(out / "report" / "touchdowns.csv").read_text())
    assert meta["url"] == "touchdowns.csv"


@pytest.mark.parametrize("p, text", [(0, "0"), (1.0, "1"), (0.25, "0.25"), (0.0123, "0.0123"),
                                     (7.17e-5, "7.2e-5"), (7.17e-139, "< 1e-12"), (math.nan, "n/a"),
                                     (None, "n/a")])
def test_probabilities_are_written_for_people(p, text):
    assert probability(p) == text
