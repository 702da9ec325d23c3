"""The idle-thrust margin of an airframe on its steep path, and the steepest glideslope that
keeps the reference's (issue 12 item 2: "the steepest glideslope ... document what limits it,
e.g. idle thrust").

The margin is the thrust above idle on the straight path, per unit weight
(steepland.analysis.linear_models.approx_trim of the data set's derivative set). The B-737
data fly their design speed (61.73 m/s) on 6 deg with 0.688 % of their weight above idle, and
keep at least 0.532 % from there to 10 m/s faster (the minimum is at +5.4 m/s). The MD-11
data's margin falls with speed: on 6 deg 0.378 % at its 65.70 m/s and none from 68.3 m/s on,
so a tail wind or a gust puts it at idle where the B-737 still has thrust to take off.

    python tools/idle_margin_speed.py --aircraft md11 --stall 56.9251   # speeds on its path
    python tools/idle_margin_speed.py --aircraft md11 --glideslope      # the steepest path

--glideslope prints, for paths from 6 deg down by 0.1 deg, the margin at the approach speed
and its minimum over the approach speed to --band m/s (default 10) above it, and the steepest
of them whose minimum is at least the reference's over the same band on its own path: the
glideslope of the data set (meta.design_gamma_rad; docs/md11-data.md). On the MD-11 data
derived at -6 deg it is 5.3 deg (the exact crossing 5.315 deg); re-derived at -5.3 deg (the
data set shipped) the crossing is the same to 1e-6 deg: the margin hardly depends on where the
derivatives were taken.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from steepland.analysis.linear_models import G0, approx_trim  # noqa: E402
from steepland.runtime import aircraft_data  # noqa: E402

BAND_STEP = 0.5    # m/s: the speeds of the band


def margin(data: dict, speed: float, gamma: float) -> float:
    """Thrust above idle over weight on the straight path gamma (rad) at `speed` (m/s)."""
    trim = approx_trim(data, U0=speed, gamma0=gamma)
    return (trim.thrust - data["thrust_idle"]) / (data["mass"] * G0)


def band_margin(data: dict, gamma: float, band: float) -> float:
    """The smallest margin from the data's design speed to `band` m/s above it, on gamma."""
    u0 = data["design_airspeed_mps"]
    return min(margin(data, u0 + dv, gamma) for dv in np.arange(0.0, band + 1e-9, BAND_STEP))


def steepest_glideslope(d: dict, ref: dict, band: float, name: str) -> int:
    target = band_margin(ref, ref["design_gamma_rad"], band)
    print(f"reference: {100 * target:.3f} % of its weight above idle at least, from "
          f"{ref['design_airspeed_mps']:.2f} to {ref['design_airspeed_mps'] + band:.2f} m/s on "
          f"{-math.degrees(ref['design_gamma_rad']):.1f} deg")
    chosen = None
    for tenths in range(60, 9, -1):
        gamma = -math.radians(tenths / 10.0)
        m0, mb = margin(d, d["design_airspeed_mps"], gamma), band_margin(d, gamma, band)
        print(f"{name} on {tenths / 10:.1f} deg: {100 * m0:6.3f} % at {d['design_airspeed_mps']:.2f} m/s, "
              f"at least {100 * mb:6.3f} % up to +{band:g} m/s")
        if mb >= target:
            chosen = tenths / 10.0
            break
    if chosen is None:
        print(f"{name}: no glideslope of 1 deg or steeper keeps the reference's margin")
        return 1
    exact = brentq(lambda g: band_margin(d, -g, band) - target, math.radians(chosen), math.radians(chosen + 0.1))
    print(f"{name}: steepest glideslope with the reference's margin {chosen:.1f} deg "
          f"(crossing at {math.degrees(exact):.4f} deg)")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--aircraft", default="md11")
    ap.add_argument("--reference", default="b737")
    ap.add_argument("--stall", type=float, help="the data set's 1-g stall speed, m/s (the tool's diagnostics)")
    ap.add_argument("--glideslope", action="store_true",
                    help="print the steepest glideslope (0.1 deg steps) that keeps the reference's margin")
    ap.add_argument("--band", type=float, default=10.0, help="speeds above the approach speed, m/s (--glideslope)")
    a = ap.parse_args(argv)
    ref = aircraft_data.load(aircraft_data.resolve(a.reference))
    d = aircraft_data.load(aircraft_data.resolve(a.aircraft))
    if a.glideslope:
        return steepest_glideslope(d, ref, a.band, a.aircraft)
    gamma = d["design_gamma_rad"]
    target = margin(ref, ref["design_airspeed_mps"], ref["design_gamma_rad"])
    print(f"{a.reference}: {100 * target:.3f} % of its weight above idle at {ref['design_airspeed_mps']:.2f} m/s")
    u0 = d["design_airspeed_mps"]
    for v in [u0 + dv for dv in (-6, -4, -2, -1, 0, 1, 2, 3, 4, 6, 8, 10)]:
        try:
            m = margin(d, v, gamma)
        except ValueError as exc:      # beyond the stabilizer's travel, or no straight path
            print(f"{a.aircraft} at {v:6.2f} m/s: {exc}")
            continue
        print(f"{a.aircraft} at {v:6.2f} m/s: {m * d['mass'] * G0 / 1e3:7.2f} kN above idle, {100 * m:6.3f} %")
    try:
        v = brentq(lambda s: margin(d, s, gamma) - target, u0 - 6.0, u0 + 10.0)
    except ValueError:                 # no sign change: the margin is above (or below) it throughout
        print(f"{a.aircraft}: no speed from {u0 - 6.0:.2f} to {u0 + 10.0:.2f} m/s has the reference's margin")
        return 0
    line = f"{a.aircraft}: the reference's margin at {v:.3f} m/s"
    if a.stall:
        line += f" = {v / a.stall:.4f} x the stall speed {a.stall:g} m/s"
    print(line + f" (path {math.degrees(gamma):.1f} deg)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
