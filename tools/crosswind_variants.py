"""The crosswind estimate with the lateral filter's rudder noise moved (issue 11, item 6;
docs/autopilot.md 7.10), flown in process (steepland.cosim.closed_loop).

    python tools/crosswind_variants.py [--seeds 8]

Per filter variant (the design; no rudder-rate input noise; the rudder-rate noise moved to
the rudder's effect rows, lateral.filter.process.rudder_moment_noise_deg 1, 3, 10) it prints:
- the default scenario without sensor biases or turbulence, means over 60-89 s: the true
  aerodynamic sideslip and rudder, and the crosswind-estimate error (the steady offset of
  7.9: is the truth's sideslip the crab's, or the filter's own error?);
- the implemented loop's margins at the aileron and the rudder-rate inputs (gain margins
  down/up, phase margin; steepland.design.report.loop_margins);
- for fig13_crosswind, fig15_quartering and fig16_quartering_high (seeds 1-N, sensor
  biases and turbulence as flown): how many seeds keep |wind_y_est - wind_y_rwy| below
  0.5 m/s from 30 s on (from the filter's start, within the first 90 s), and the rms of
  that error after 30 s over the seeds.
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from steepland.cosim.closed_loop import Scenario, fly  # noqa: E402
from steepland.design.pipeline import gains_dict, load_config, run_design  # noqa: E402
from steepland.design.report import loop_margins  # noqa: E402
from steepland.ssp.scenarios import WIND, WIND_FROM  # noqa: E402

BAND, GOAL, STOP = 0.5, 30.0, 90.0
CASES = (("fig13", "cross+", 1), ("fig15", "quartering", 1), ("fig16", "quartering", 2))
VARIANTS = (("design (rudder-rate noise 1 deg/s)", None, None), ("no rudder-rate noise", 0.0, None),
            ("rudder noise on its effect rows, 1 deg", 0.0, 1.0), ("... 3 deg", 0.0, 3.0),
            ("... 10 deg", 0.0, 10.0))


def error(run) -> np.ndarray:
    return np.asarray(run.ap["wind_y_est"]) - np.asarray(run.wind["wind_y_rwy"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seeds", type=int, default=8)
    a = ap.parse_args()
    print("| filter | margins: aileron / rudder rate | calm, no bias: true sideslip / rudder, error (60-89 s) | "
          + " | ".join(f"{c}: within 0.5 m/s from 30 s, rms after 30 s" for c, _, _ in CASES) + " |")
    print("|---|---|---|" + "---|" * len(CASES))
    base, _ = load_config()
    for name, rudder_rate, moment in VARIANTS:
        cfg = copy.deepcopy(base)
        pr = cfg["lateral"]["filter"]["process"]
        if rudder_rate is not None:
            pr["input_dps"][1] = rudder_rate
        if moment is not None:
            pr["rudder_moment_noise_deg"] = moment
        design = run_design(cfg)
        g = gains_dict(design)
        margins = " / ".join(f"{m['gm_low_db']:.1f}/{m['gm_db']:+.1f} dB {m['pm_deg']:.1f} deg"
                             for m in loop_margins(design, "lateral"))
        r = fly(Scenario(sensor_params={"bias_enabled": False}, turbulence_level=0), gains=g)
        m = (r.t > 60.0) & (r.t < 89.0)
        cells = [margins, f"{np.degrees(np.mean(r.truth['beta'][m])):+.3f} / {np.degrees(np.mean(r.truth['rudder'][m])):+.3f} deg, "
                 f"{np.mean(error(r)[m]):+.3f} m/s"]
        for _, wind, level in CASES:
            ok, sq = 0, []
            for s in range(1, a.seeds + 1):
                r = fly(Scenario(seed=s, sensor_seed=s, wind_from=WIND_FROM[wind], wind_speed=WIND,
                                 turbulence_level=level, t_max=STOP + 1.0), gains=g)
                e, t = error(r), r.t
                late = (t >= GOAL) & (t <= STOP)
                ok += bool(np.all(np.abs(e[late]) < BAND))
                sq.append(np.mean(e[late] ** 2))
            cells.append(f"{ok} of {a.seeds}, {np.sqrt(np.mean(sq)):.2f} m/s")
        print(f"| {name} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
