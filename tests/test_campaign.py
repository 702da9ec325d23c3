"""Monte Carlo campaigns: seeded parameters, Dask runs, resume, failure isolation, determinism.

The system is the open-loop archive (aircraft, wind, sensors) built into a temporary
folder, and the runs are hands-off 6 degree descents from 60 m (about 9 s of flight
each), so that a campaign of tens of runs takes seconds.
"""

from __future__ import annotations

import math
import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest

from steepland.campaign import runner
from steepland.campaign.report import make_report
from steepland.campaign.runner import CLUSTER_CONFIG, Campaign
from steepland.campaign.spec import CampaignError, ResolvedCampaign, from_dict, load
from steepland.campaign.store import read_runs
from steepland.ssp.pack import pack, system_files
from steepland.ssp.scenarios import ALL
from steepland.ssp.system import COMPONENTS, ssv_text
from steepland.ssp.system_build import variable_table

REPO = Path(__file__).resolve().parents[1]
OPEN_LOOP = COMPONENTS[:3]  # aircraft, wind, sensors
GAMMA = math.radians(-6.0)
DESCENT = {"aircraft.height0": 60.0, "aircraft.x0_rwy": -60.0 / math.tan(-GAMMA), "aircraft.y0_rwy": 0.0,
           "aircraft.psi0": 0.0, "aircraft.gamma0": GAMMA, "aircraft.airspeed0": 61.73,
           "wind.turbulence_level": 1, "wind.wind_speed": 0.0, "wind.wind_from": 0.0, "wind.shear_profile": 0}
N = 24


@pytest.fixture(scope="module")
def ssp(built_fmu, tmp_path_factory):
    for name in ("aircraft", "wind", "mls_sensors"):
        built_fmu(name)
    build = Path(built_fmu("aircraft")).parent
    d = tmp_path_factory.mktemp("campaign_ssp")
    (d / "scenarios").mkdir()
    (d / "SystemStructure.ssd").write_text(system_files(build, OPEN_LOOP))
    types, units = variable_table(build, OPEN_LOOP)
    names = {s.name for s in OPEN_LOOP}
    scenarios = {s.name: s.parameters() for s in ALL.values()}
    scenarios["descent60"] = DESCENT
    for name, values in scenarios.items():
        values = {k: v for k, v in values.items() if k.split(".")[0] in names}
        (d / "scenarios" / f"{name}.ssv").write_text(ssv_text(name, values, types, units))
    return pack(build, d, d / "open_loop.ssp", OPEN_LOOP)


def campaign_text(runs=N, seed=11, extra=""):
    return f"""
[campaign]
name = "test"
seed = {seed}
runs = {runs}
scenario = "descent60"
stop_time = 30.0

[dispersions]
"wind.turbulence_level" = {{ dist = "choice", values = [0, 1, 2] }}
"steady_wind.head" = {{ dist = "normal", sigma = 4.0, unit = "kt" }}
"steady_wind.cross" = {{ dist = "normal", sigma = 4.0, unit = "kt" }}
"wind.shear_profile" = {{ dist = "bernoulli", p = 0.3 }}
"aircraft.height0" = {{ dist = "normal", sigma = 2.0, add = true }}
# a run forced to fail: the aircraft FMU refuses airspeed0 > 120 m/s at initialization (fmi2Error)
"aircraft.airspeed0" = {{ dist = "choice", values = [61.73, 200.0], weights = [0.85, 0.15] }}
{extra}
"""


def write_campaign(tmp_path, **kw) -> Path:
    p = tmp_path / "campaign.toml"
    p.write_text(campaign_text(**kw))
    return p


@pytest.fixture(scope="module")
def clients():
    """Two LocalClusters on this machine: 2 workers and 1 worker (one thread each)."""
    import dask
    from distributed import Client, LocalCluster
    made = {}
    with dask.config.set(CLUSTER_CONFIG), warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)  # "port 8787 in use" (its HTTP server)
        for n in (2, 1):
            cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                                   silence_logs=40)
            made[n] = (cluster, Client(cluster))
    yield {n: c for n, (_, c) in made.items()}
    for cluster, client in made.values():
        client.close()
        cluster.close()


@pytest.fixture(scope="module")
def full_run(ssp, clients, tmp_path_factory):
    """The test campaign, run once with 2 workers."""
    d = tmp_path_factory.mktemp("full")
    path = write_campaign(d)
    stats = Campaign(path, ssp, d / "out").run(client=clients[2], progress=False)
    return path, d / "out", stats


TD = ["td_time", "td_x_rwy", "td_y_rwy", "td_sink_rate", "td_theta", "td_phi", "td_psi"]


def _same(a, b, cols=("run", "status", "error", "landed", "parameters", *TD)):
    for c in cols:
        x, y = a.column(c).to_pylist(), b.column(c).to_pylist()
        if c in TD:
            assert np.array_equal(np.array(x, float), np.array(y, float), equal_nan=True), c
        else:
            assert x == y, c


# ---- the campaign file ------------------------------------------------------------------------

def test_parameters_depend_only_on_seed_and_run(ssp, tmp_path):
    spec = load(write_campaign(tmp_path))
    a, b = ResolvedCampaign(spec, ssp), ResolvedCampaign(spec, ssp)
    forward = [a.parameters(i) for i in range(6)]
    backward = [b.parameters(i) for i in reversed(range(6))][::-1]
    assert forward == backward
    assert forward[0] != forward[1]
    # the wind FMU and the sensors get their own seeds, different per run
    assert forward[0]["wind.seed"] != forward[0]["sensors.seed"] != forward[1]["sensors.seed"]
    # biases: explicit values drawn with Table 1's sigmas, the FMU's own draw switched off
    p = forward[0]
    assert p["sensors.mls_az_bias_sigma"] == 0.0 and p["sensors.attitude_bias_sigma"] == 0.0
    assert p["sensors.mls_az_bias_value"] != 0.0
    # head and cross components map onto the wind FMU's speed and direction
    assert p["wind.wind_speed"] > 0 and -math.pi <= p["wind.wind_from"] <= math.pi
    assert p["aircraft.height0"] != 60.0 and isinstance(p["wind.turbulence_level"], int)
    # another seed gives other draws; adding a dispersion changes no other draw
    other = ResolvedCampaign(load(write_campaign(tmp_path, seed=12)), ssp)
    assert other.parameters(0)["wind.seed"] != p["wind.seed"]
    more = ResolvedCampaign(load(write_campaign(tmp_path, extra='"aircraft.psi0" = { dist = "normal", '
                                                                'sigma = 1.0, unit = "deg" }')), ssp)
    q = more.parameters(0)
    assert q.pop("aircraft.psi0") != 0.0
    p = dict(p)
    p.pop("aircraft.psi0")
    assert q == p


def test_statistics_of_the_draws(ssp, tmp_path):
    spec = load(write_campaign(tmp_path, runs=400))
    r = ResolvedCampaign(spec, ssp)
    runs = [r.parameters(i) for i in range(400)]
    az = np.array([p["sensors.mls_az_bias_value"] for p in runs])
    assert np.std(az) == pytest.approx(math.radians(0.0125), rel=0.15)  # Table 1 azimuth bias sigma
    head = np.array([p["wind.wind_speed"] * math.cos(p["wind.wind_from"]) for p in runs])
    assert np.std(head) == pytest.approx(4.0 * 1852 / 3600, rel=0.15)
    assert set(p["wind.turbulence_level"] for p in runs) == {0, 1, 2}
    assert 0.2 < np.mean([p["wind.shear_profile"] for p in runs]) < 0.4


def test_campaign_file_errors(ssp, tmp_path):
    with pytest.raises(CampaignError, match="no such variable"):
        ResolvedCampaign(load(write_campaign(tmp_path, extra='"wind.nope" = 1.0')), ssp)
    with pytest.raises(CampaignError, match="no such component"):
        ResolvedCampaign(load(write_campaign(tmp_path, extra='"autopilot.x_error0" = 1.0')), ssp)
    # an optional dispersion of a component the system lacks (the autopilot, today) is skipped
    with pytest.warns(UserWarning, match="skipped"):
        r = ResolvedCampaign(load(write_campaign(tmp_path, extra='"autopilot.x_error0" = { dist = "normal", '
                                                                 'sigma = 1.0, optional = true }')), ssp)
    assert r.skipped == ["autopilot.x_error0"] and "autopilot.x_error0" not in r.parameters(0)
    with pytest.raises(CampaignError, match="sigma"):
        from_dict({"campaign": {"seed": 1, "runs": 1}, "dispersions": {"wind.seed": {"dist": "normal"}}})
    with pytest.raises(CampaignError, match="dist"):
        from_dict({"campaign": {"seed": 1, "runs": 1}, "dispersions": {"wind.seed": {"dist": "gauss"}}})


@pytest.mark.filterwarnings("ignore:.*skipped \\(optional\\)")  # the autopilot is not in this archive
@pytest.mark.parametrize("name", ["paper.toml", "mil_light_moderate.toml"])
def test_shipped_campaign_files_resolve(ssp, name):
    r = ResolvedCampaign(load(REPO / "campaigns" / name), ssp)
    params = [r.parameters(i) for i in range(40)]
    if name == "paper.toml":
        assert r.case_labels == [f"table2_{i:02d}" for i in range(1, 21)]
        assert {p["wind.turbulence_level"] for p in params} == {0, 1, 2}
        assert {round(p["wind.wind_speed"], 2) for p in params} == {0.0, 5.14}
    else:
        assert {p["wind.turbulence_level"] for p in params} == {3, 4}
        assert all(math.radians(9.99) < p["aircraft.psi0"] < math.radians(40.01) for p in params)


# ---- running ---------------------------------------------------------------------------------------

def test_small_campaign_with_two_workers_completes(full_run):
    path, out, stats = full_run
    assert stats["stored"] == N and stats["ok"] + stats["failed"] == N and not stats["interrupted"]
    t = read_runs(out)
    assert t.column("run").to_pylist() == list(range(N))
    ok = [s == "ok" for s in t.column("status").to_pylist()]
    assert all(t.column("landed").to_pylist()[i] for i in range(N) if ok[i])
    x = np.array(t.column("td_x_rwy").to_pylist(), float)[ok]
    assert np.all(np.isfinite(x)) and np.all(np.abs(x) < 400.0)      # touched down near the GPIP
    assert len(set(t.column("worker").to_pylist())) == 2               # both workers flew
    rep = make_report(out)
    assert {"long", "short", "lateral", "sink_rate", "bank", "pitch"} == set(rep["risks"])
    assert rep["risks"]["sink_rate"]["n"] == sum(ok)
    for png in ("hist_touchdown_x.png", "hist_sink_rate.png", "hist_lateral.png", "hist_bank.png",
                "scatter_touchdown.png"):
        assert (out / "report" / png).stat().st_size > 1000
    assert "Touchdown-box risk" in (out / "report" / "report.md").read_text()


def test_failed_run_is_recorded_and_the_others_complete(full_run):
    _, out, _ = full_run
    t = read_runs(out)
    speed = t.column("p.aircraft.airspeed0").to_pylist()
    status = t.column("status").to_pylist()
    errors = t.column("error").to_pylist()
    bad = [i for i, v in enumerate(speed) if v == 200.0]
    assert bad, "the test campaign must contain a run forced to fail"
    for i in range(N):
        if i in bad:
            assert status[i] == "failed" and "airspeed0" in errors[i] and "status 3" in errors[i]
        else:
            assert status[i] == "ok" and errors[i] is None


def test_same_results_with_one_and_two_workers(full_run, ssp, clients, tmp_path):
    path, out2, _ = full_run
    Campaign(path, ssp, tmp_path / "out1").run(client=clients[1], progress=False)
    _same(read_runs(out2), read_runs(tmp_path / "out1"))
    assert len(set(read_runs(tmp_path / "out1").column("worker").to_pylist())) == 1


def test_resume_after_a_partial_run_has_exactly_n_runs(full_run, ssp, clients, tmp_path):
    path, out_full, _ = full_run
    out = tmp_path / "out"
    first = Campaign(path, ssp, out).run(client=clients[2], max_runs=N // 2, progress=False)
    assert first["stored"] == N // 2
    second = Campaign(path, ssp, out).run(client=clients[2], progress=False)
    assert second["submitted"] == N - N // 2 and second["stored"] == N
    rows = sum(pq.read_metadata(p).num_rows for p in (out / "runs").glob("part-*.parquet"))
    assert rows == N                                        # nothing run twice
    _same(read_runs(out_full), read_runs(out))             # and nothing different
    # nothing left: a third call submits nothing
    assert Campaign(path, ssp, out).run(client=clients[2], progress=False)["submitted"] == 0
    # a results directory of another campaign is refused
    other = write_campaign(tmp_path, seed=99)
    with pytest.raises(CampaignError, match="another campaign file"):
        Campaign(other, ssp, out).run(client=clients[2], progress=False)


def test_resume_after_kill_has_exactly_n_runs(full_run, ssp, tmp_path):
    path, out_full, _ = full_run
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "steepland.campaign.cli", "campaign", "run", str(path), "--ssp", str(ssp),
           "--out", str(out), "--workers", "2", "--no-progress", "--no-report"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    try:
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline and not list((out / "runs").glob("part-*.parquet")):
            time.sleep(0.05)
        os.killpg(proc.pid, signal.SIGKILL)  # the client, its scheduler and workers, at once
    finally:
        proc.wait()
    stored = read_runs(out)
    assert stored is not None and 0 < stored.num_rows
    done_before = stored.num_rows
    print(f"killed with {done_before} of {N} runs stored")
    done = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    assert done.returncode == 1   # exit 1: the campaign has runs forced to fail
    t = read_runs(out)
    assert t.column("run").to_pylist() == list(range(N))
    rows = sum(pq.read_metadata(p).num_rows for p in (out / "runs").glob("part-*.parquet"))
    assert rows == N, f"{rows} records for {N} runs ({done_before} stored before the kill)"
    _same(read_runs(out_full), t)


def test_chunked_runs_store_the_same_rows_as_one_run_per_task(full_run, ssp, clients, tmp_path):
    """Several runs per Dask task (3 and 5) store every column of every run as one run per task
    does (the default for this small campaign: full_run), bit for bit; only which worker flew
    it and its wall time may differ."""
    path, out_one, _ = full_run
    assert runner.chunk_size(N, 2) == 1
    for chunk in (3, 5):
        Campaign(path, ssp, tmp_path / f"out{chunk}").run(client=clients[2], progress=False, chunk=chunk)
    tables = [read_runs(d) for d in (out_one, tmp_path / "out3", tmp_path / "out5")]
    cols = [c for c in tables[0].column_names if c not in ("worker", "wall_s")]
    assert {"stopped_at", "parameters", "td_x_rwy", "error"} <= set(cols)
    for t in tables[1:]:
        assert sorted(t.column_names) == sorted(tables[0].column_names)
        for c in cols:
            x, y = tables[0].column(c).to_pylist(), t.column(c).to_pylist()
            if isinstance(x[0], float):
                assert np.array_equal(np.array(x, float), np.array(y, float), equal_nan=True), c
            else:
                assert x == y, c


def test_chunk_size():
    assert runner.chunk_size(2000, 2) == runner.MAX_CHUNK
    assert runner.chunk_size(100, 2) == 3 and runner.chunk_size(100, 1) == 6
    assert runner.chunk_size(32, 2) == 1 and runner.chunk_size(0, 4) == 1


def test_bad_chunk_is_refused(ssp, tmp_path):
    with pytest.raises(CampaignError, match="chunk = 0"):
        Campaign(write_campaign(tmp_path), ssp, tmp_path / "out").run(workers=1, progress=False, chunk=0)


class _Deadline:
    """Fails the test (TimeoutError in the main thread) if its block runs longer than `seconds`:
    a campaign that hangs must fail its test, not stall the suite."""

    def __init__(self, seconds: float):
        self.seconds = seconds

    def _expired(self, signum, frame):
        raise TimeoutError(f"still running after {self.seconds:g} s")

    def __enter__(self):
        self._old = signal.signal(signal.SIGALRM, self._expired)
        signal.setitimer(signal.ITIMER_REAL, self.seconds)

    def __exit__(self, *exc):
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, self._old)


@pytest.mark.parametrize("chunk", [None, 4])
def test_worker_crash_marks_the_run_failed(ssp, tmp_path, monkeypatch, chunk):
    """With chunk 4 the crash takes down a chunk of four runs: its runs are flown again one per
    task, and only the crashing one is recorded as failed. Bounded twice: the campaign's own
    stall timeout (it would raise naming the runs in flight), and the test's deadline."""
    path = write_campaign(tmp_path, runs=8)
    monkeypatch.setenv(runner.CRASH_ENV, "3")  # inherited by the LocalCluster's worker processes
    with _Deadline(600.0):
        stats = Campaign(path, ssp, tmp_path / "out").run(workers=2, progress=False, chunk=chunk,
                                                          stall_timeout=240.0)
    t = read_runs(tmp_path / "out")
    assert stats["stored"] == 8 and t.column("run").to_pylist() == list(range(8))
    status, errors = t.column("status").to_pylist(), t.column("error").to_pylist()
    records = list(zip(status, errors))
    assert status[3] == "failed" and "worker crashed" in errors[3], records
    speed = t.column("p.aircraft.airspeed0").to_pylist()
    assert all(status[i] == "ok" for i in range(8) if i != 3 and speed[i] != 200.0), records


def test_a_hung_worker_stops_the_campaign_naming_its_runs(ssp, tmp_path, monkeypatch):
    """Run 0 never returns on the only worker: after stall_timeout the campaign records both
    runs in flight as failed on that worker (the scheduler sends a group this small to the
    worker at once: run 1 waits behind run 0 there), stores them, and raises CampaignError
    naming them instead of waiting for ever."""
    path = write_campaign(tmp_path, runs=2)
    monkeypatch.setenv(runner.HANG_ENV, "0")
    t0 = time.monotonic()
    with _Deadline(300.0), pytest.raises(CampaignError, match=r"within 5 s; runs 0, 1 recorded as failed"):
        Campaign(path, ssp, tmp_path / "out").run(workers=1, progress=False, stall_timeout=5.0)
    assert time.monotonic() - t0 < 290.0
    t = read_runs(tmp_path / "out")
    assert t.column("run").to_pylist() == [0, 1] and t.column("status").to_pylist() == ["failed"] * 2
    for error in t.column("error").to_pylist():
        assert error.startswith("no result within 5 s: its task was on worker tcp://"), error
        assert error.endswith(", which did not return it (hung or lost)"), error


def test_a_bad_stall_timeout_is_refused(ssp, tmp_path):
    for bad in (0.0, -1.0, math.inf, math.nan, "60"):
        with pytest.raises(CampaignError, match="stall_timeout"):
            Campaign(write_campaign(tmp_path), ssp, tmp_path / "out").run(workers=1, progress=False,
                                                                         stall_timeout=bad)


def test_a_reused_master_flies_like_a_fresh_one(ssp, tmp_path):
    c = Campaign(write_campaign(tmp_path), ssp, tmp_path / "out")
    tasks = [t for t in (c.task(i) for i in range(N)) if t["parameters"]["aircraft.airspeed0"] < 100][:3]
    try:
        first = [runner.execute(t, c.ssp_sha, str(ssp)) for t in tasks]
        again = runner.execute(tasks[0], c.ssp_sha, str(ssp))          # the same master, a fourth run
        runner.close_masters()
        fresh = runner.execute(tasks[0], c.ssp_sha, str(ssp), reuse=False)
    finally:
        runner.close_masters()
    assert first[0]["landed"] and first[0]["status"] == "ok"
    for rec in (again, fresh):
        assert [rec[k] for k in TD] == [first[0][k] for k in TD]
    assert first[1]["td_x_rwy"] != first[0]["td_x_rwy"]


def test_a_campaign_disperses_every_aircraft_dispersion_parameter(ssp):
    """Every parameter of steepland_aircraft.dispersion can be dispersed like any other, and
    the system initializes (the FMU trims) and flies with the drawn values."""
    from steepland.cosim.master import Master
    from steepland_aircraft.dispersion import PARAMETERS

    spec = {"campaign": {"name": "aircraft-dispersions", "seed": 7, "runs": 4, "scenario": "descent60"},
            "dispersions": {f"aircraft.{name}": {"dist": "uniform", "low": lo, "high": hi}
                            for name, _, _, (lo, hi), _ in PARAMETERS}}
    # heavy and far forward runs out of stabilizer at 61.73 m/s (test_aircraft_dispersion.py)
    spec["dispersions"]["aircraft.cg_mac"]["low"] = 0.2
    resolved = ResolvedCampaign(from_dict(spec), ssp)
    runs = [resolved.parameters(i) for i in range(4)]
    for name, _, _, (lo, hi), _ in PARAMETERS:
        values = [r[f"aircraft.{name}"] for r in runs]
        assert all(lo <= v <= hi for v in values) and len(set(values)) == 4, name
    for run in runs:
        with Master(ssp, run) as m:
            res = m.run(0.5, stop_on=None)
        assert res["aircraft.trim_residual"][0] < 1e-9
        assert res["aircraft.trim_alpha"][0] > 0.0
