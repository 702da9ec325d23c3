"""Why no estimator on these sensors can find the MLS azimuth bias (issue 11, item 5).

    python tools/azimuth_bias_symmetry.py [--seed 3] [--until 60]

Flies two worlds (in-process closed loop, the default scenario: 10 kt crosswind, average
turbulence, the sensor draws of Table 2's seed N):

* A: the MLS azimuth bias b of that draw;
* B: no azimuth bias, but the whole world turned by b about the vertical through the
  azimuth antenna (the start position, the heading, the wind direction) and the yaw-gyro
  bias less b.

The azimuth antenna and the DME sit at the centre of the turn, so range and azimuth read the
same in both worlds; body-mounted gyros and accelerometers, the baro and the radar altimeter
(flat ground) do not see a turn about the vertical; the heading gyro reads the same because
its bias differs by b. Only the elevation antenna, 120 m off the centerline at the GPIP,
sees the turn, by millimetres. So the two worlds give the autopilot the same measurements,
it flies the same commands, and the true paths differ by the turn: R b off each other, R the
range to the azimuth antenna. The script prints the largest difference of each sensor output
and of the autopilot's commands and estimates between the worlds, and the true offsets.
Per sensor also the worlds' separation in noise sigmas, sqrt(sum over the 10 Hz samples of
(difference / white-noise sigma)^2): the most any estimator could learn about b from that
channel (the sample-to-sample noise is independent); well below 1, the worlds are the same
to it. The yaw-gyro bias's prior adds |b| / 0.229 deg. These closed-loop differences include
the loop's answer to the small ones; the geometric part alone, the signals of A's true path and
of that path turned by b, the commands the same, is printed last.
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from steepland.cosim.closed_loop import Scenario, fly, initial_state
from steepland.cosim.flight import SEEDED
from steepland.runtime.mls import MlsGeometry, mls_signals, runway_to_mls
from steepland_mls_sensors import table1 as T1
from steepland_mls_sensors.sensors import SensorModel

#: the sensor outputs compared, with their white-noise sigma (Table 1)
SENSORS = {"mls_azimuth": T1.MLS_AZ_NOISE, "mls_range": T1.DME_NOISE, "mls_elevation": T1.MLS_EL_NOISE,
           "psi_meas": T1.ATTITUDE_NOISE, "r_meas": T1.RATE_GYRO_NOISE, "fy_accel_meas": T1.ACCEL_NOISE,
           "baro_altitude": T1.BARO_NOISE}
AUTOPILOT = ("aileron_cmd", "rudder_rate_cmd", "elevator_cmd", "y_est", "wind_y_est", "psi_est")


def worlds(seed: int):
    sseed = seed + SEEDED["sensors"]
    b = SensorModel({"seed": sseed}).biases["mls_azimuth"]
    a = Scenario(seed=seed, sensor_seed=sseed)
    init = initial_state(a)
    x_az = MlsGeometry.from_runway().x_az
    px, py = init["x0"] - x_az, init["y0"]
    c, s = math.cos(b), math.sin(b)
    start = dict(x0=x_az + c * px - s * py, y0=s * px + c * py, height0=init["height0"],
                 psi0=init["psi0"] + b)
    turned = Scenario(seed=seed, sensor_seed=sseed, wind_from=a.wind_from + b, start=start,
                      sensor_params={"mls_az_bias_value": -b, "psi_bias_value": -b})
    return b, x_az, fly(a), fly(turned)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--seed", type=int, default=3, help="Table 2 seed whose sensor draws to use")
    ap.add_argument("--until", type=float, default=60.0, help="compare the first this many seconds")
    args = ap.parse_args(argv)
    b, x_az, A, B = worlds(args.seed)
    n = int(np.searchsorted(A.t, args.until))
    print(f"seed {args.seed}: azimuth bias {math.degrees(b):+.4f} deg; first {A.t[n - 1]:.1f} s compared")
    print(f"{'signal':<22}{'max |A - B|':>14}{'range in A':>14}{'separation':>12}")
    total = 0.0
    for comp, names in (("sensors", SENSORS), ("ap", AUTOPILOT)):
        for k in names:
            a, c = getattr(A, comp)[k][:n], getattr(B, comp)[k][:n]
            sep = ""
            if comp == "sensors":
                s2 = float(np.sum(((a - c)[::2] / SENSORS[k]) ** 2))    # the 10 Hz samples
                total += s2
                sep = f"{math.sqrt(s2):>12.3f}"
            print(f"{comp + '.' + k:<22}{np.max(np.abs(a - c)):>14.3e}{np.ptp(a):>14.3e}{sep}")
    prior = abs(b) / T1.ATTITUDE_BIAS
    geo = MlsGeometry.from_runway()
    c, s = math.cos(b), math.sin(b)
    d_az = d_el = 0.0
    for x, y, h in zip(*(A.truth[k][:n:2] for k in ("x_rwy", "y_rwy", "height_cg"))):
        _, az, el = mls_signals(*runway_to_mls(x, y, -h, geo), geo)
        px, py = x - x_az, y
        _, az_t, el_t = mls_signals(*runway_to_mls(x_az + c * px - s * py, s * px + c * py, -h, geo), geo)
        d_az += ((az + b - az_t) / T1.MLS_AZ_NOISE) ** 2       # A's biased azimuth against B's
        d_el += ((el - el_t) / T1.MLS_EL_NOISE) ** 2
    print(f"geometric part, the same path turned: azimuth {math.sqrt(d_az):.4f} sigma, elevation "
          f"{math.sqrt(d_el):.4f} sigma")
    print(f"all sensors together: {math.sqrt(total):.3f} sigma; with the yaw-gyro prior "
          f"({prior:.3f}): {math.hypot(math.sqrt(total), prior):.3f} sigma")
    print(f"{'t s':>5}{'range to az m':>15}{'y true A m':>12}{'y true B m':>12}{'A - B m':>9}{'R b m':>9}")
    for tt in (40.0, 50.0, args.until):
        i = min(int(np.searchsorted(A.t, tt)), n - 1)
        R = x_az - A.truth["x_rwy"][i]
        ya, yb = A.truth["y_rwy"][i], B.truth["y_rwy"][i]
        print(f"{A.t[i]:>5.0f}{R:>15.0f}{ya:>12.3f}{yb:>12.3f}{ya - yb:>9.3f}{R * b:>9.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
