"""Which sensor errors drive the touchdown spread without turbulence (issue 11, item 2).

    python tools/height_error_sources.py [--seeds 20] [--out docs/img/height_error_sources.png]

Flies the default geometry in calm air without turbulence and without ground effect
(in-process closed loop, steepland.cosim.closed_loop), seeds 1..N (the sensor FMU's Table 1
biases drawn per seed), twice: with the radar/baro calibration of the paper's design (bias
random walks on 600 s in the blend, MLS elevation dropped at 60 m) and with this branch's
(5 s in the blend, elevation used down to 10 m). For each it fits the touchdown point and
the radar-bias estimate error at touchdown on the drawn biases (least squares) and prints
each bias's share (sd of its term); the figure plots both against the MLS elevation bias.
"""

from __future__ import annotations

import argparse
import copy
import json
from pathlib import Path

import numpy as np

from steepland.cosim.closed_loop import Scenario, fly
from steepland.design.pipeline import gains_dict, load_config, run_design
from steepland_mls_sensors.sensors import SensorModel

BIASES = ("mls_elevation", "mls_range", "radar_altitude", "baro_altitude", "theta", "fz", "fx")
ROOT = Path(__file__).resolve().parents[1]


def gains(old_calibration: bool) -> dict:
    cfg, _ = load_config()
    cfg = copy.deepcopy(cfg)
    if old_calibration:
        cfg["longitudinal"]["filter"]["process"].pop("blend_bias_time_scale_s", None)
    return json.loads(json.dumps(gains_dict(run_design(cfg))))


def flights(g: dict, switch: float, seeds: int) -> np.ndarray:
    rows = []
    for seed in range(1, seeds + 1):
        r = fly(Scenario(wind_speed=0.0, turbulence_level=0, ground_effect=0.0, seed=seed,
                         sensor_seed=seed + 1000003, autopilot_params={"radar_switch_height": switch}), gains=g)
        b = SensorModel({"seed": seed + 1000003}).biases
        rows.append([r.touchdown["x"], r.ap["radar_bias_est"][-1] - b["radar_altitude"]] + [b[k] for k in BIASES])
    return np.array(rows)


def shares(a: np.ndarray, col: int) -> dict:
    X = np.column_stack([a[:, 2:], np.ones(len(a))])
    c, *_ = np.linalg.lstsq(X, a[:, col], rcond=None)
    out = {k: float(np.std(c[i] * a[:, 2 + i])) for i, k in enumerate(BIASES)}
    out["residual"] = float(np.std(a[:, col] - X @ c))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--out", default=str(ROOT / "docs" / "img" / "height_error_sources.png"))
    args = ap.parse_args(argv)
    runs = {"paper's calibration (600 s, switch 60 m)": flights(gains(True), 60.0, args.seeds),
            "this law's (5 s in the blend, switch 10 m)": flights(gains(False), 10.0, args.seeds)}
    for name, a in runs.items():
        print(f"{name}: touchdown {a[:, 0].mean():.1f} +- {a[:, 0].std(ddof=1):.1f} m; "
              f"radar-bias error {a[:, 1].std(ddof=1):.3f} m sd")
        for col, what in ((0, "touchdown (m)"), (1, "radar-bias error (m)")):
            s = shares(a, col)
            print(f"  {what} per bias (sd of its term): " + ", ".join(f"{k} {v:.3g}" for k, v in s.items()))
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    fig = Figure(figsize=(10.0, 4.0))
    FigureCanvasAgg(fig)
    ax1, ax2 = fig.add_subplot(1, 2, 1), fig.add_subplot(1, 2, 2)
    for (name, a), mk in zip(runs.items(), ("o", "s")):
        el = np.degrees(a[:, 2])
        ax1.plot(el, a[:, 0], mk, label=name)
        ax2.plot(el, a[:, 1], mk, label=name)
    ax1.set_xlabel("MLS elevation bias, deg")
    ax1.set_ylabel("touchdown past the GPIP, m")
    ax2.set_xlabel("MLS elevation bias, deg")
    ax2.set_ylabel("radar-bias estimate error at touchdown, m")
    ax1.legend(fontsize=7)
    fig.suptitle(f"calm, no turbulence, no ground effect, seeds 1-{args.seeds}", fontsize=9)
    fig.tight_layout()
    fig.savefig(args.out, dpi=100)
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
