"""Issue 15: FMU instances reused across runs (fmi2Reset) fly exactly like fresh ones.

The system is the full four-FMU archive (aircraft, wind with turbulence, MLS and
sensors with noise and biases, autopilot) that `steepland build` makes, built into a
temporary folder. A reset instance must forget everything of the run before: the
state, the random generators, and every parameter the new run does not set itself,
which must be back at its start value. So a run that sets a parameter the next one
leaves alone comes first; every run on reset instances is compared bit for bit, in
every output of every FMU, with the same run on instances made for it.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from steepland.campaign import runner
from steepland.campaign.runner import Campaign
from steepland.campaign.spec import from_dict
from steepland.cosim.flight import resolve_scenario, seeded
from steepland.cosim.master import Master

STOP = 25.0  # s: the localizer capture turn, turbulence, sensor noise and the filters all at work


@pytest.fixture(scope="module")
def system(built_system):
    return built_system


def _values(ssp, scenario: str, seed: int, m: Master, **extra) -> dict:
    return {**seeded(resolve_scenario(scenario, ssp, m), seed, m.components), **extra}


def _assert_same(a, b, label: str) -> None:
    assert list(a.keys()) == list(b.keys()), label
    assert np.array_equal(a.time, b.time), label
    for key in a.keys():
        # compare the bits: NaN == NaN, and -0.0 differs from 0.0
        assert np.array_equal(a[key].view(np.int64), b[key].view(np.int64)), (label, key)


def test_a_reset_instance_flies_like_a_fresh_one(system):
    # run 1 sets a start estimate of the autopilot's wind filter and an aircraft parameter that
    # runs 2 and 3 leave at their start values; run 3 repeats run 2's seed on twice-reset instances
    with Master(system, {}) as probe:
        runs = [_values(system, "table2_14", 3, probe, **{"autopilot.initial_wind_x_est": 4.0,
                                                          "aircraft.air_density": 1.15}),
                _values(system, "table2_08", 5, probe),
                _values(system, "table2_08", 5, probe)]
    reused = []
    with Master(system, {}, reuse_instances=True) as m:
        instances = None
        for values in runs:
            m.parameters = m.check_parameters(values)
            reused.append(m.run(STOP, stop_on=None))
            now = [c.fmu for c in m.components.values()]
            assert instances is None or now == instances, "the instances were not kept"
            instances = now
    assert len(instances) == 4 and all(f is not None for f in instances)
    fresh = []
    for values in runs:
        with Master(system, values) as m:
            fresh.append(m.run(STOP, stop_on=None))
    for i, (a, b) in enumerate(zip(reused, fresh)):
        _assert_same(a, b, f"run {i + 1}")
    # the runs differ among themselves, so the comparison can tell them apart
    assert not np.array_equal(fresh[0]["aircraft.y_rwy"], fresh[1]["aircraft.y_rwy"])
    assert not np.array_equal(fresh[0]["wind.u_gust_body"], fresh[1]["wind.u_gust_body"])
    assert np.any(fresh[1]["wind.u_gust_body"] != 0.0) and np.any(np.diff(fresh[1]["sensors.phi_meas"]) != 0.0)


RECORD = ["aircraft.x_rwy", "aircraft.y_rwy", "aircraft.height_cg", "aircraft.theta", "wind.u_gust_body",
          "wind.v_gust_body", "sensors.phi_meas", "sensors.mls_azimuth", "autopilot.phi_cmd",
          "autopilot.wind_x_est", "autopilot.x_est", "autopilot.lateral_mode"]


def _campaign(runs: int):
    return from_dict({
        "campaign": {"name": "reuse", "seed": 29, "runs": runs, "stop_time": STOP,
                     "cases": ["table2_01", "table2_08", "table2_14", "table2_19"],
                     "sensor_biases": "campaign", "component_seeds": True, "record": RECORD},
        "dispersions": {"aircraft.height0": {"dist": "normal", "sigma": 5.0, "add": True},
                        "steady_wind.head": {"dist": "normal", "sigma": 3.0, "unit": "kt"}},
    })


def test_a_campaign_on_reused_instances_equals_one_on_fresh_instances(system, tmp_path):
    spec = _campaign(6)
    c = Campaign(spec, system, tmp_path / "reused")
    tasks = [c.task(i) for i in range(spec.runs)]
    # a failed run in the middle: the aircraft FMU refuses an airspeed0 above 120 m/s at initialization
    tasks[2]["parameters"]["aircraft.airspeed0"] = 200.0
    try:
        reused = [runner.execute(t, c.ssp_sha, str(system), reuse=True) for t in tasks]
    finally:
        runner.close_masters()
    try:
        fresh = [runner.execute(t, c.ssp_sha, str(system), reuse=False) for t in tasks]
    finally:
        runner.close_masters()
    assert reused[2]["status"] == "failed" and "airspeed0" in reused[2]["error"], reused[2]
    assert fresh[2]["error"] == reused[2]["error"]
    assert [r["status"] for i, r in enumerate(reused) if i != 2] == ["ok"] * 5
    keys = ["stopped_at", *[f"final.{r}" for r in RECORD]]
    for a, b in zip(reused, fresh):
        for k in keys:
            x, y = np.float64(a.get(k, math.nan)), np.float64(b.get(k, math.nan))
            assert x.view(np.int64) == y.view(np.int64), (a["run"], k, x, y)
    finals = [r["final.autopilot.wind_x_est"] for i, r in enumerate(reused) if i != 2]
    assert len(set(finals)) == 5 and all(math.isfinite(v) for v in finals)


def test_the_campaign_opens_the_system_once(system, tmp_path, monkeypatch):
    opened = []
    init = Master.__init__

    def counting(self, *args, **kwargs):
        opened.append(args[0] if args else kwargs.get("ssp"))
        init(self, *args, **kwargs)

    monkeypatch.setattr(Master, "__init__", counting)
    spec = _campaign(4)
    spec.scenario = "table2_03"
    c = Campaign(spec, system, tmp_path / "out")
    assert len(opened) == 1, opened
    assert len(c.resolved.cases) == 4 and c.resolved.base["wind.turbulence_level"] == 2
