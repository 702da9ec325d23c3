"""tools/flare_last_seconds.py's elevator-step bound (docs/autopilot.md sec. 8.15): the
short-period model it integrates is checked against its own closed-form steady state (the
pull-up's angle of attack, from the 2x2 equilibrium of the alpha and q rows) and against the
elevator's own lift, which at first takes the aircraft down (the climb rate falls before the
angle of attack builds)."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from flare_last_seconds import elevator_step, short_period  # noqa: E402


def test_the_step_settles_on_the_short_period_equilibrium():
    _, za, zd, ma, mq, md = short_period()
    de = math.radians(-10.0)
    alpha, _ = np.linalg.solve([[za, 1.0], [ma, mq]], [-zd * de, -md * de])
    (_, alpha_deg, _), = elevator_step(-10.0, times=(40.0,), dt=2.0e-3)
    assert abs(alpha_deg - math.degrees(alpha)) < 0.01 * abs(math.degrees(alpha))


def test_the_elevator_first_takes_the_aircraft_down_and_answers_within_seconds():
    steps = elevator_step(-10.0, times=(0.3, 1.0, 2.0))
    climb = [v for _, _, v in steps]
    assert climb[0] < 0.0                     # the tail's download before alpha builds
    assert climb[0] < climb[1] < climb[2]
    assert 0.5 < climb[2] < 5.0               # a pull-up, metres per second within 2 s
