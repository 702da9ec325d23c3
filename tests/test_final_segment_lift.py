"""tools/final_segment_lift.py's split of the final segment's sink-rate growth (docs/autopilot.md
sec. 8.18): on a made-up segment whose sink rate grows only from the airspeed's fall, the
dynamic-pressure term carries the whole growth, with the sign of a lift loss, and the other
terms and the rest are nil; a nose-up angle of attack then takes sink away."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tools"))
from final_segment_lift import RHO, aircraft_data, sink_terms  # noqa: E402

MASS = 45000.0


def _segment(alpha_rate: float = 0.0):
    d = aircraft_data()
    t = np.arange(0.0, 2.0 + 1e-9, 0.01)
    k = 100  # the hand-over at t = 1 s
    after = np.clip(t - t[k], 0.0, None)
    V = 60.0 - 0.5 * after  # the idle's deceleration, from the hand-over
    alpha = 0.11 + alpha_rate * after
    qs = 0.5 * RHO * V**2 * d["S"]
    cl = d["CL_0"] + d["CL_alpha"] * alpha + d["CL_de"] * (-0.05 - d["de_ref"])
    lift_loss = qs[k] * cl[k] - qs * cl  # N, 0 before the hand-over
    vz = (
        0.64
        + np.concatenate([[0.0], np.cumsum((lift_loss[1:] + lift_loss[:-1]) / 2.0 * np.diff(t))])
        / MASS
    )
    truth = {
        "airspeed_true": V,
        "alpha": alpha,
        "q_body": np.zeros_like(t),
        "elevator": np.full_like(t, -0.05),
        "thrust": np.full_like(t, 12e3),
        "theta": np.full_like(t, 0.1),
        "vz_rwy": vz,
    }
    return t, truth, k, d


def test_the_speed_loss_alone_is_the_dynamic_pressure_term():
    t, truth, k, d = _segment()
    out = sink_terms(t, truth, np.zeros_like(t), k, MASS, d)
    growth = truth["vz_rwy"][-1] - truth["vz_rwy"][k]
    assert growth > 0.05  # a lift loss makes sink
    assert abs(out["dynamic pressure"] - growth) < 1e-3 * growth
    for name in ("alpha", "pitch rate", "elevator", "ground effect", "thrust"):
        assert out[name] == 0.0, name
    assert abs(out["carried"]) < 1e-3 and abs(out["rest"]) < 2e-3


def test_a_rising_angle_of_attack_takes_sink_away():
    t, truth, k, d = _segment(alpha_rate=0.005)
    out = sink_terms(t, truth, np.zeros_like(t), k, MASS, d)
    assert out["alpha"] < 0.0 < out["dynamic pressure"]
    assert abs(out["rest"] + out["alpha-dot"]) < 2e-3  # (the made-up sink has no alpha-dot lift)
