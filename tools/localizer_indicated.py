"""Localizer settling against the true centerline and against the line the MLS indicates
(issue 11, item 5).

    python tools/localizer_indicated.py [--rows 1-20] [--seeds 5] [--ssp build/steepland.ssp]

Flies Table 2 rows with seeds 1..N exactly as `steepland table2` does (steepland.fly on the
row's parameters). For each landing it prints the localizer settling time of
steepland.analysis.metrics (3 m band around the TRUE centerline, from the capture until the
decrab) and the same figure around the centerline the MLS azimuth indicates. No sensor
measures the azimuth bias b, so the law flies that indicated line, which lies c R from the
true one (R the DME range, c = sin b). c is read off the recorded signals: the median of
y_meas / R - y / R with y_meas = -R sin(Az_meas) (eq 70: the azimuth is positive left, y
right), over the samples after the capture where the aircraft moves less than 0.5 m/s across
the track (the MLS jitter, a random age of the angle datum, biases the azimuth by its rate
while the aircraft crosses); the median removes the noise. Each line also splits the true
offset 40 s after the capture into the indicated line's (the bias) and the aircraft's from that
line, with that deviation's extremes to the window's end (settling_budget).
"""

from __future__ import annotations

import argparse
import math
import statistics

import numpy as np

import steepland
from steepland.analysis.metrics import LATERAL_BAND, LOCALIZER_ENGAGED, WINDOW_END, _first, _settle
from steepland.ssp.scenarios import TABLE2


def _rows(text: str) -> list[int]:
    out = []
    for part in text.split(","):
        a, _, b = part.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    bad = [r for r in out if not 1 <= r <= len(TABLE2)]
    if bad:
        raise SystemExit(f"--rows: {bad} not in 1-{len(TABLE2)}")
    return out


def indicated_settling(flight) -> tuple[float, float, float]:
    """(settling against the true centerline, against the indicated one, c = sin b)."""
    ts, ti, c, _ = settling_budget(flight)
    return ts, ti, c


def settling_budget(flight) -> tuple[float, float, float, dict]:
    """indicated_settling's three figures and where the true-centerline settling goes
    (docs/autopilot.md 7.12), 40 s after the capture and from then to the window's end:
    "bias": the indicated line's true offset -c R at 40 s (what the law cannot see);
    "dev": the aircraft's offset from the indicated line at 40 s (the capture's trail and the
    turbulence), "dev_min" / "dev_max" its extremes to the window's end, "est_mean" the mean
    of the filter's offset estimate minus the offset from the indicated line (the filter's
    own error) and "law_mean" the mean estimated offset (the law's steady offset) there."""
    t = flight.time
    y = np.asarray(flight["aircraft.y_rwy"])
    rng = np.asarray(flight["sensors.mls_range"])
    az = np.asarray(flight["sensors.mls_azimuth"])
    end = len(t) - 1
    for k in WINDOW_END:
        i = _first(flight[k])
        if i is not None:
            end = min(end, i)
    i_loc = _first(flight[LOCALIZER_ENGAGED])
    if i_loc is None:
        return math.nan, math.nan, math.nan
    # where the aircraft hardly moves across the track: the jitter's age times the azimuth
    # rate (sensors.py) is then no bias of its own (0.008 deg during a 30 m/s intercept)
    still = np.abs(np.asarray(flight["aircraft.vy_rwy"])) < 0.5
    still[:i_loc] = False
    still[end + 1:] = False
    if not still.any():
        return math.nan, math.nan, math.nan
    c = float(np.median(-np.sin(az[still]) - y[still] / rng[still]))
    err_ind = y + c * rng          # the true offset from the line where y_meas = 0
    i40 = min(i_loc + int(np.searchsorted(t[i_loc:], t[i_loc] + 40.0 - 1e-9)), end)
    y_est = np.asarray(flight["autopilot.y_est"])[i40:end + 1]
    after = err_ind[i40:end + 1]
    budget = {"bias": float(-c * rng[i40]), "dev": float(err_ind[i40]), "dev_min": float(after.min()),
              "dev_max": float(after.max()), "est_mean": float(np.mean(y_est - after)),
              "law_mean": float(np.mean(y_est))}
    return _settle(t, y, i_loc, end, LATERAL_BAND), _settle(t, err_ind, i_loc, end, LATERAL_BAND), c, budget


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--rows", default=f"1-{len(TABLE2)}")
    ap.add_argument("--seeds", type=int, default=5)
    ap.add_argument("--ssp", default=None)
    a = ap.parse_args()
    true_s, ind_s = [], []
    by_seed = {s: [0, 0, 0] for s in range(1, a.seeds + 1)}
    for r in _rows(a.rows):
        for s in range(1, a.seeds + 1):
            f = steepland.fly(TABLE2[r - 1].parameters(), seed=s, stop_time=400.0, ssp=a.ssp)
            ts, ti, c, bud = settling_budget(f)
            true_s.append(ts)
            ind_s.append(ti)
            by_seed[s][0] += 1
            by_seed[s][1] += ts <= 40.0
            by_seed[s][2] += ti <= 40.0
            print(f"row {r:2d} seed {s}: settled {ts:5.1f} s (true centerline), {ti:5.1f} s (indicated; "
                  f"b {math.degrees(math.asin(c)):+.4f} deg, {c * 5400.0:+.2f} m at 5.4 km); at 40 s: "
                  + ", ".join(f"{k} {v:+.2f} m" for k, v in bud.items()), flush=True)
    fin = [v for v in ind_s if not math.isnan(v)]
    print(f"within 40 s: true centerline {sum(v <= 40 for v in true_s)} of {len(true_s)}, indicated "
          f"{sum(v <= 40 for v in ind_s)} of {len(ind_s)} (median {statistics.median(fin):.1f} s, "
          f"slowest {max(fin):.1f} s, not settled {len(ind_s) - len(fin)})")
    for s, (n, kt, ki) in by_seed.items():
        print(f"seed {s}: true {kt} of {n}, indicated {ki} of {n}")


if __name__ == "__main__":
    main()
