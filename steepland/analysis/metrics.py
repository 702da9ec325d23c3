"""The capture figures of one landing: the one definition, written out in docs/results.md
("Capture figures"), of what the paper's Section VI judges the captures by.

`landing_metrics(flight)` takes any `Flight` (steepland.fly, Master.run, or the in-process
loop's `Run.flight`): they carry the same names, the aircraft's true position and the
autopilot's mode flags.
"""

from __future__ import annotations

import math

import numpy as np

LATERAL_BAND = 3.0      # m, the localizer band
GLIDESLOPE_BAND = 1.5   # m, the glideslope band
#: rad: the glideslope of a flight that does not set the autopilot's glideslope_angle (the
#: FMU's start value, the B-737's 6 deg)
GLIDESLOPE = math.radians(6.0)
GLIDESLOPE_PARAMETER = "autopilot.glideslope_angle"
#: the autopilot's Boolean outputs that start each capture, and those whose first sample ends
#: the settling window (the manoeuvres after the captures)
LOCALIZER_ENGAGED = "autopilot.localizer_engaged"
GLIDESLOPE_ENGAGED = "autopilot.glideslope_engaged"
WINDOW_END = ("autopilot.decrab_active", "autopilot.flare_active")
#: landing_metrics' figures, each with its unit (NaN: the capture did not engage, or the
#: error did not settle within the window)
FIGURES = {"localizer_capture_time": "s", "localizer_engage_offset": "m", "lateral_overshoot": "m",
           "localizer_settling": "s", "glideslope_capture_time": "s", "glideslope_settling": "s"}


def _first(flags: np.ndarray) -> int | None:
    idx = np.flatnonzero(np.asarray(flags) > 0.5)
    return int(idx[0]) if idx.size else None


def _settle(t: np.ndarray, err: np.ndarray, start: int, end: int, band: float) -> float:
    """Seconds from t[start] until |err| is within band and stays there up to t[end]
    (NaN if it is outside at t[end], or if the capture engaged after t[end])."""
    if start > end:
        return math.nan
    out = np.flatnonzero(np.abs(err[start:end + 1]) > band)
    if out.size == 0:
        return 0.0
    last = start + int(out[-1]) + 1
    return float(t[last] - t[start]) if last <= end else math.nan


def glideslope_of(flight) -> float:
    """The glideslope (rad, positive) the flight's autopilot flew: its scenario's
    autopilot.glideslope_angle (steepland.glideslope: set when the design's is not 6 deg)."""
    scenario = getattr(flight, "scenario", None) or {}
    return float(scenario.get(GLIDESLOPE_PARAMETER, GLIDESLOPE))


def glideslope_error(flight) -> np.ndarray:
    """True CG height above the flight's glideslope through the GPIP (runway x = 0), m."""
    return flight["aircraft.height_cg"] + flight["aircraft.x_rwy"] * math.tan(glideslope_of(flight))


def landing_metrics(flight) -> dict[str, float]:
    """FIGURES of one landing (docs/results.md, "Capture figures")."""
    t = flight.time
    y = flight["aircraft.y_rwy"]
    end = len(t) - 1
    for k in WINDOW_END:
        i = _first(flight[k]) if k in flight else None
        if i is not None:
            end = min(end, i)
    out = dict.fromkeys(FIGURES, math.nan)
    i_loc = _first(flight[LOCALIZER_ENGAGED]) if LOCALIZER_ENGAGED in flight else None
    if i_loc is not None:
        side = -math.copysign(1.0, y[i_loc]) if y[i_loc] != 0 else 1.0
        out["localizer_capture_time"] = float(t[i_loc])
        out["localizer_engage_offset"] = float(abs(y[i_loc]))
        out["lateral_overshoot"] = float(max(0.0, np.max(side * y[i_loc:])))
        out["localizer_settling"] = _settle(t, y, i_loc, end, LATERAL_BAND)
    i_gs = _first(flight[GLIDESLOPE_ENGAGED]) if GLIDESLOPE_ENGAGED in flight else None
    if i_gs is not None:
        out["glideslope_capture_time"] = float(t[i_gs])
        out["glideslope_settling"] = _settle(t, glideslope_error(flight), i_gs, end, GLIDESLOPE_BAND)
    return out
