"""How often the autopilot's innovation gate rejects a sample in normal landings, and
how large the filters' normalised innovations get (docs/autopilot.md, "Outliers").

For each condition and seed the in-process closed loop (steepland/cosim/closed_loop.py) flies
the landing twice: with the gate off (innovation_gate_sigma = 0: every sample accepted,
the gate's statistics still kept) and with the default gate. It prints the largest
normalised innovation z = |nu_i| / sqrt(S_ii) and z / scale_i (what the gate compares
with GATE_SIGMA) past the warm-up, the rejections, and the touchdown differences.

    python tools/innovation_statistics.py              # 10 conditions x 3 seeds
    python tools/innovation_statistics.py --seeds 1    # quicker
    python tools/innovation_statistics.py --outliers 10 --magnitude 1000
        # the default landing with 1 % of the MLS and radar samples outliers of 1000
        # noise sigmas (sensor FMU fault injection), 10 outlier seeds, gate on and off
"""

from __future__ import annotations

import argparse
import math

import numpy as np

from steepland.cosim.closed_loop import KT, Scenario, fly
from steepland_autopilot.innovation_gate import GATE_SIGMA, WARMUP_SAMPLES

CONDITIONS = {
    "default: 10 kt cross, average turbulence": {},
    "calm, no turbulence": dict(wind_speed=0.0, turbulence_level=0),
    "10 kt head wind, shear": dict(wind_from=0.0, turbulence_level=0, shear_profile=1),
    "10 kt tail wind, shear": dict(wind_from=math.pi, turbulence_level=0, shear_profile=1),
    "quartering head, high turbulence": dict(wind_from=math.pi / 4, turbulence_level=2),
    "25 kt head, MIL moderate": dict(wind_speed=25.0 * KT, wind_from=0.0, turbulence_level=4),
    "15 kt cross, MIL moderate": dict(wind_speed=15.0 * KT, turbulence_level=4),
    "10 kt tail, MIL moderate": dict(wind_from=math.pi, turbulence_level=4),
    "15 kt cross, MIL severe": dict(wind_speed=15.0 * KT, turbulence_level=5),
    "40 deg intercept, no filter warm-up": dict(intercept_deg=40.0, warmup=0.1),
}


def gate_stats(run) -> dict[str, np.ndarray]:
    """The two gates' statistics of a flown landing, lateral channels then longitudinal."""
    gates = (run.autopilot.lat.gate, run.autopilot.lon.gate)
    out = {k: np.concatenate([getattr(g, k) for g in gates])
           for k in ("tested", "rejected", "z_max", "z_scaled_max")}
    out["channels"] = [f"{g.axis[:3]}.{m}" for g in gates for m in g.meas]
    return out


def outlier_landings(n: int, magnitude: float) -> None:
    print(f"default landing, 1 % of MLS and radar samples +-{magnitude:g} noise sigmas")
    print(f"{'outlier seed':>12s} {'gate':>5s} {'touchdown x (m)':>16s} {'y (m)':>7s} {'sink (m/s)':>10s} "
          f"{'rejected':>8s}")
    for seed in range(1, n + 1):
        sp = dict(outlier_probability_mls=0.01, outlier_probability_radar=0.01,
                  outlier_magnitude=magnitude, outlier_seed=seed)
        for gate in (True, False):
            try:
                r = fly(Scenario(sensor_params=sp,
                                 autopilot_params={} if gate else {"innovation_gate_sigma": 0.0}))
            except (OverflowError, ValueError) as exc:      # what the filters did before the gate
                print(f"{seed:12d} {'on' if gate else 'off':>5s}  {type(exc).__name__}: {exc}")
                continue
            td, st = r.touchdown, gate_stats(r)
            print(f"{seed:12d} {'on' if gate else 'off':>5s} {td['x']:16.1f} {td['y']:7.2f} "
                  f"{td['sink_rate']:10.2f} {int(st['rejected'].sum()):8d}")


def main(argv=None) -> None:
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("--seeds", type=int, default=3)
    a.add_argument("--outliers", type=int, default=0, help="outlier landings instead (number of seeds)")
    a.add_argument("--magnitude", type=float, default=1000.0, help="outlier size in noise sigmas")
    args = a.parse_args(argv)
    if args.outliers:
        outlier_landings(args.outliers, args.magnitude)
        return
    print(f"gate {GATE_SIGMA:g} sigma (adaptive scale), warm-up {WARMUP_SAMPLES} samples")
    print(f"{'condition':40s} seed  max z/scale (channel)   rejected  dx_td (m)  dy_td (m)  dsink (m/s)"
          "   gate off: td x, sink")
    z_max = zs_max = tested = rejected = None
    n = 0
    for name, kw in CONDITIONS.items():
        for seed in range(1, args.seeds + 1):
            scn = dict(kw, seed=seed, sensor_seed=seed)
            off = gate_stats(fo := fly(Scenario(**scn, autopilot_params={"innovation_gate_sigma": 0.0})))
            on = gate_stats(fn := fly(Scenario(**scn)))
            n += 1
            if z_max is None:
                channels = off["channels"]
                z_max, zs_max = off["z_max"], off["z_scaled_max"]
                tested, rejected = off["tested"], on["rejected"]
            else:
                z_max, zs_max = np.maximum(z_max, off["z_max"]), np.maximum(zs_max, off["z_scaled_max"])
                tested, rejected = tested + off["tested"], rejected + on["rejected"]
            j = int(np.argmax(off["z_scaled_max"]))
            a_, b_ = fo.touchdown, fn.touchdown
            d = [b_[k] - a_[k] for k in ("x", "y", "sink_rate")]
            print(f"{name:40s} {seed:4d}  {off['z_scaled_max'][j]:6.2f} ({channels[j]:13s})  "
                  f"{int(on['rejected'].sum()):8d}  {d[0]:9.3g}  {d[1]:9.3g}  {d[2]:11.3g}   "
                  f"{a_['x']:.1f} m, {a_['sink_rate']:.2f} m/s")
    print(f"\n{int(rejected.sum())} rejections in {int(tested.sum())} gated channel-samples ({n} landings)")
    print(f"{'channel':14s} {'samples':>8s} {'max z':>7s} {'max z/scale':>11s} {'rejected':>8s}")
    for i, ch in enumerate(channels):
        if tested[i]:
            print(f"{ch:14s} {tested[i]:8d} {z_max[i]:7.2f} {zs_max[i]:11.2f} {rejected[i]:8d}")


if __name__ == "__main__":
    main()
