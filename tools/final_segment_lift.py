"""Where the calm rows' touchdown sink rate comes from: the final segment's sink-rate growth split
by the lift terms that make it (issue 11, item 2; docs/autopilot.md sec. 8.18).

    python tools/final_segment_lift.py [--rows 1,4,7,10,13,16,19,20] [--seeds 5]

Flies each row in process as tools/final_segment_sink.py does (the row's start and wind, every
sensor error on, sensor seed 1000 + seed) and prints, per landing and as the mean: the sink rate
the flare path asks for at its end (touchdown_sink_rate x ground speed / approach speed, the
path's slope flown at the hand-over's ground speed), the true sink rate at the hand-over to the
final segment and at touchdown, and the growth between them split into

* carried: the vertical acceleration the aircraft has at the hand-over (its mean over the 0.3 s
  before), kept through the segment;
* the change of each lift term from its hand-over value, integrated over the segment and
  divided by the mass (a lift loss is a sink-rate gain): the dynamic pressure (the airspeed's
  fall at idle), the angle of attack, the pitch rate, the alpha-dot and the elevator terms of
  the data set's CL (steepland/data/b737_landing.toml), the ground effect's lift (the
  autopilot's model, fmus/autopilot/ground_effect_model.py, evaluated on the true state) and
  the thrust's vertical share;
* the rest: what the linear terms leave of the true growth (the drag, the path angle's tilt of
  lift and drag, the terms' cross products).

It also prints the main gear's sink rate beside the CG's at the last sample (the touchdown's
pitch rotation), the filter's sink-rate error there, and how far the aircraft is below the
final ramp at touchdown.
"""

from __future__ import annotations

import argparse
import statistics
import tomllib
from pathlib import Path

import numpy as np
from flare_sink_estimate import NO_TURBULENCE, _row_scenario

from steepland.cosim.closed_loop import fly

VERT_FINAL = 5
DATA = Path(__file__).resolve().parents[1] / "steepland" / "data" / "b737_landing.toml"
RHO = 1.225  # kg/m^3: the aircraft FMU's sea-level air


def aircraft_data(path: Path = DATA) -> dict[str, float]:
    with open(path, "rb") as f:
        return {
            k: float(v["value"])
            for k, v in tomllib.load(f).items()
            if isinstance(v, dict) and isinstance(v.get("value"), (int, float))
        }


def sink_terms(
    t: np.ndarray, truth: dict, ge_lift: np.ndarray, k: int, mass: float, d: dict
) -> dict[str, float]:
    """The sink-rate growth (m/s) from sample k to the last one, by lift term (see the module
    docstring). truth: the aircraft's true signals (closed_loop's names); ge_lift: the ground
    effect's lift increment (N) at each sample."""
    V, alpha = truth["airspeed_true"], truth["alpha"]
    qs = 0.5 * RHO * V**2 * d["S"]
    half_c = d["cbar"] / (2.0 * V)
    cl = {
        "alpha": d["CL_0"] + d["CL_alpha"] * alpha,
        "pitch rate": d["CL_q"] * truth["q_body"] * half_c,
        "alpha-dot": d["CL_alphadot"] * np.gradient(alpha, t) * half_c,
        "elevator": d["CL_de"] * (truth["elevator"] - d["de_ref"]),
        "ground effect": ge_lift / qs,
    }
    force = {"dynamic pressure": (qs - qs[k]) * sum(c[k] for c in cl.values())}
    force.update({name: qs * (c - c[k]) for name, c in cl.items()})
    force["thrust"] = (truth["thrust"] - truth["thrust"][k]) * np.sin(truth["theta"])
    seg = slice(k, len(t))
    out = {name: -float(np.trapezoid(f[seg], t[seg])) / mass for name, f in force.items()}
    growth = np.gradient(truth["vz_rwy"], t)
    pre = (t >= t[k] - 0.3) & (t <= t[k])
    out["carried"] = float(np.mean(growth[pre])) * float(t[-1] - t[k])
    out["rest"] = float(truth["vz_rwy"][-1] - truth["vz_rwy"][k]) - sum(out.values())
    return out


def landing(row: int, seed: int, d: dict) -> dict[str, float]:
    scn = _row_scenario(row, 1.0, {})
    scn.seed, scn.sensor_seed = seed, seed + 1000
    r = fly(scn)
    t, a, tr, td = r.t, r.ap, r.truth, r.touchdown
    final = np.flatnonzero(a["vertical_mode"] >= VERT_FINAL)
    if not td["happened"] or not final.size:
        raise RuntimeError(f"row {row} seed {seed}: no touchdown from the final segment")
    k, ap = int(final[0]), r.autopilot
    ge = ap.ground_effect
    ge_lift = np.array(
        [
            (
                ge.increments(
                    tr["height_cg"][n],
                    tr["phi"][n],
                    tr["theta"][n],
                    tr["alpha"][n],
                    tr["airspeed_true"][n],
                )
                or (0.0, 0.0, 0.0)
            )[1]
            for n in range(len(t))
        ]
    )
    out = sink_terms(t, tr, ge_lift, k, ge.m, d)
    dt = float(t[-1] - t[-2])
    out.update(
        {
            "path end": ap.v_td * float(tr["vx_rwy"][k]) / ap.v_app,
            "hand-over": float(tr["vz_rwy"][k]),
            "touchdown": td["sink_rate"],
            "final s": td["time"] - float(t[k]),
            "gear - CG": float(
                tr["height_cg"][-1]
                - tr["height_cg"][-2]
                - tr["height_main_gear"][-1]
                + tr["height_main_gear"][-2]
            )
            / dt,
            "filter error": float(a["vz_est"][-1] - tr["vz_rwy"][-1]),
            "below ramp": float(a["height_cmd"][-1] - a["height_est"][-1]),
        }
    )
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--rows", default=",".join(map(str, NO_TURBULENCE)))
    ap.add_argument("--seeds", type=int, default=5)
    args = ap.parse_args(argv)
    d = aircraft_data()
    runs = []
    for row in map(int, args.rows.split(",")):
        for seed in range(1, args.seeds + 1):
            runs.append(landing(row, seed, d))
            print(
                f"row {row:2d} seed {seed}: "
                + " ".join(f"{k} {v:+.3f}" for k, v in runs[-1].items()),
                flush=True,
            )
    print(
        f"mean of {len(runs)}: "
        + ", ".join(f"{k} {statistics.mean(r[k] for r in runs):+.3f}" for k in runs[0])
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
