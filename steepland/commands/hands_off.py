"""`steepland hands-off`: the trimmed aircraft FMU flown hands-off through fmpy."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from fmpy import simulate_fmu

from ..fmi.builder import FMUS, build_fmu
from ..glideslope import design_point


def fly_hands_off(fmu: str, duration: float = 60.0, start_values: dict | None = None):
    """Simulate the aircraft FMU from its trim at its data's design point (airspeed and
    glideslope: the B-737's 61.73 m/s on -6 deg) with fixed controls, still air."""
    airspeed, gamma = design_point(fmu)
    start = {"x0_rwy": -4500.0, "height0": 450.0, "airspeed0": airspeed, "gamma0": gamma}
    start.update(start_values or {})
    return simulate_fmu(fmu, stop_time=duration, output_interval=0.05, start_values=start,
                        output=["x_rwy", "y_rwy", "height_cg", "airspeed_true", "flight_path_angle",
                                "alpha", "theta", "phi", "psi", "stabilizer", "thrust",
                                "trim_residual", "touchdown"])


def main(args) -> int:
    build = Path(args.build_dir)
    fmu = build / "steepland_aircraft.fmu"
    if not fmu.exists():
        print(f"building {fmu} ...")
        fmu = build_fmu(FMUS["aircraft"], build)
    res = fly_hands_off(str(fmu), args.duration)
    t = res["time"]
    v = res["airspeed_true"]
    g = np.degrees(res["flight_path_angle"])
    airspeed, gamma = design_point(fmu)
    print(f"steepland hands-off: {fmu}, {t[-1]:.1f} s at 20 Hz through fmpy, still air, controls fixed, "
          f"from the trim at its data's design point ({airspeed:.2f} m/s on {math.degrees(gamma):.3g} deg)")
    print(f"  trim residual            {res['trim_residual'][0]:.2e} (max |state derivative|, SI)")
    print(f"  trim alpha / theta       {math.degrees(res['alpha'][0]):.3f} / "
          f"{math.degrees(res['theta'][0]):.3f} deg")
    print(f"  trim stabilizer, thrust  {math.degrees(res['stabilizer'][0]):.3f} deg, "
          f"{res['thrust'][0]:.0f} N")
    print(f"  airspeed   start {v[0]:.3f}  end {v[-1]:.3f}  max dev {np.max(np.abs(v - v[0])):.2e} m/s")
    print(f"  path angle start {g[0]:.4f}  end {g[-1]:.4f}  max dev {np.max(np.abs(g - g[0])):.2e} deg")
    print(f"  height     start {res['height_cg'][0]:.1f}  end {res['height_cg'][-1]:.1f} m; "
          f"x {res['x_rwy'][0]:.1f} -> {res['x_rwy'][-1]:.1f} m; y drift {res['y_rwy'][-1]:.2e} m")
    return 0
