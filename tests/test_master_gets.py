"""Issue 15: the master leaves out a get whose values nobody reads before they are refreshed.

As a campaign records (only the touchdown latch and its figures), the sensors' outputs are
read by the autopilot only, which steps every other base step: the master then fetches them
only after the steps that precede an autopilot step. The flight must be the same, bit for
bit, as the one recording everything (every get made), and the gets must really be halved.
"""

from __future__ import annotations

import numpy as np

from steepland.campaign.runner import RECORD
from steepland.cosim import instances
from steepland.cosim.flight import resolve_scenario, seeded
from steepland.cosim.master import Master

STOP = 12.0


def _counting_backend(counts: dict):
    class Counting(instances.FmiInstance):
        def calls(self, gets, sets):
            c = super().calls(gets, sets)

            def counted(fn, key):
                def call():
                    counts[key] = counts.get(key, 0) + 1
                    return fn()
                return call
            return type(c)(c.step, [counted(g, (self.comp.name, b[0])) for g, b in zip(c.gets, gets)], c.sets)
    return Counting


def _fly(ssp, values, record, counts):
    instances.BACKENDS["counting"] = _counting_backend(counts)
    try:
        with Master(ssp, values, backend="counting") as m:
            return m.run(STOP, stop_on=None, record=record)
    finally:
        del instances.BACKENDS["counting"]


def test_unread_gets_are_left_out_and_the_flight_is_the_same(built_system):
    ssp = built_system
    with Master(ssp, {}) as probe:
        values = seeded(resolve_scenario("default", ssp, probe), 1, probe.components)
    all_counts, campaign_counts = {}, {}
    full = _fly(ssp, values, None, all_counts)
    # what a campaign records, and signals that show a stale sensor value at once (the
    # aircraft's and the autopilot's outputs are fetched at every one of their steps anyway)
    watched = ["aircraft.y_rwy", "aircraft.height_cg", "aircraft.theta", "autopilot.aileron_cmd",
               "autopilot.elevator_cmd", "autopilot.x_est"]
    lean = _fly(ssp, values, RECORD + watched, campaign_counts)
    assert set(watched) <= set(lean.keys())
    for key in lean.keys():
        assert np.array_equal(lean[key].view(np.int64), full[key].view(np.int64)), key
    n = round(STOP / 0.05)
    # everything recorded: every component's outputs after each of its steps (and at start)
    assert all_counts[("sensors", "Real")] > n
    # as a campaign records: the sensors' Real outputs only before the autopilot's steps
    assert abs(campaign_counts[("sensors", "Real")] - all_counts[("sensors", "Real")] / 2) <= 10
    # the aircraft feeds the sensors and the wind at every step: never left out
    assert campaign_counts[("aircraft", "Real")] == all_counts[("aircraft", "Real")]
