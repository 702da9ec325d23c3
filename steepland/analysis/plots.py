"""Time histories of a landing, laid out like the paper's Figures 5-20.

One PNG per flight: lateral offset, height and glideslope error, roll, yaw, sideslip,
sink rate, airspeed, the five surface/throttle positions, the autopilot's wind estimate
against the wind model's truth, the autopilot's modes as bars over time, and a plan view
of the last part of the ground track with the touchdown box. Every time panel marks the
instants the autopilot's modes engage (dotted lines) and the touchdown; the top axis gives
the distance to the GPIP along the runway. The paper's reference values are drawn where
they apply (grey, dashed):

* the sink rate the flare commands at touchdown, 0.64 m/s (the autopilot's
  touchdown_sink_rate), and Table 2's mean touchdown point, 415.7 m past the GPIP,
  with its standard deviation, 34.51 m (steepland.ssp.scenarios.TABLE2_PAPER_SUMMARY);
* the lateral overshoot after localizer capture, "rarely exceeding 7.6 m" (Section VI).

The touchdown box is the campaign report's (steepland/campaign/report.py: 60 m to 823 m
past the threshold, 21.3 m either side of the centerline, the threshold 304.8 m before the
GPIP). Panels whose signals the system does not have (no autopilot, say) are left out.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .metrics import glideslope_of

DEG = 180.0 / math.pi
PAPER = "grey"
#: the paper's reference values drawn on the plot (see the module docstring)
PAPER_SINK_RATE = 0.64          # m/s, commanded at touchdown
PAPER_OVERSHOOT = 7.6           # m, lateral overshoot after localizer capture, rarely exceeded

#: autopilot outputs the wind panel and the mode timeline use (name in the FMU, label)
WIND_ESTIMATES = (("autopilot.wind_x_est", "wind.wind_x_rwy", "along-runway wind"),
                  ("autopilot.wind_y_est", "wind.wind_y_rwy", "cross-runway wind"))
MODE_SIGNALS = ("autopilot.localizer_engaged", "autopilot.glideslope_engaged", "autopilot.decrab_active",
                "autopilot.radar_altimeter_active", "autopilot.flare_active")
MODE_LABELS = {"localizer_engaged": "localizer", "glideslope_engaged": "glideslope", "decrab_active": "decrab",
               "radar_altimeter_active": "radar altimeter", "flare_active": "flare"}


def _panels(f):
    """(label, [(values, legend)], paper reference lines [(value, text)]) per time panel."""
    g = f.__getitem__
    has = lambda k: k in f  # noqa: E731
    x = g("aircraft.x_rwy")
    h = g("aircraft.height_cg")
    gs = glideslope_of(f)
    path = -x * math.tan(gs)
    panels = [
        ("lateral offset (m)", [(g("aircraft.y_rwy"), "y, CG")],
         [(PAPER_OVERSHOOT, "paper: overshoot rarely > 7.6 m"), (-PAPER_OVERSHOOT, None)]),
        ("height (m)", [(h, "CG height"), (np.maximum(path, 0.0), f"{math.degrees(gs):.3g} deg glideslope")], []),
        ("glideslope error (m)", [(h - path, "height - glideslope")], []),
        ("roll (deg)", [(g("aircraft.phi") * DEG, "phi")], []),
        ("yaw (deg)", [(g("aircraft.psi") * DEG, "psi")], []),
        ("sideslip (deg)", [(g("aircraft.beta") * DEG, "beta (air)")], []),
        ("sink rate (m/s)", [(g("aircraft.sink_rate"), "CG")],
         [(PAPER_SINK_RATE, "paper: 0.64 m/s commanded at touchdown")]),
        ("airspeed (m/s)", [(g("aircraft.airspeed_true"), "true")], []),
        ("surfaces (deg)", [(g(f"aircraft.{s}") * DEG, s) for s in ("aileron", "rudder", "elevator", "stabilizer")],
         []),
        ("throttle (deg)", [(g("aircraft.throttle") * DEG, "lever")], []),
    ]
    wind = [(g(est), f"{label}, estimate") for est, _, label in WIND_ESTIMATES if has(est)]
    wind += [(g(true), f"{label}, truth") for _, true, label in WIND_ESTIMATES if has(true)]
    if wind:
        panels.append(("wind (m/s)", wind, []))
    return panels


def mode_changes(f) -> list[tuple[float, str, bool]]:
    """(time, mode, engaged) at every change of an autopilot mode flag, in time order."""
    out = []
    for name in MODE_SIGNALS:
        if name in f:
            on = np.asarray(f[name]) > 0.5
            for k in np.flatnonzero(on[1:] != on[:-1]) + 1:
                out.append((float(f.time[k]), MODE_LABELS[name.split(".")[1]], bool(on[k])))
            if on.size and on[0]:
                out.append((float(f.time[0]), MODE_LABELS[name.split(".")[1]], True))
    return sorted(out)


def _distance_axis(ax, t: np.ndarray, x: np.ndarray) -> None:
    """Top axis: distance to the GPIP along the runway (km), from the time axis."""
    d = -np.maximum.accumulate(x) / 1000.0        # never increases: the aircraft flies forward
    if len(t) < 2:
        return
    # continued at the end speeds beyond the flight, so that ticks in the margins do not pile up
    span = float(t[-1] - t[0])
    v0, v1 = (d[1] - d[0]) / (t[1] - t[0]), (d[-1] - d[-2]) / (t[-1] - t[-2])
    t = np.concatenate(([t[0] - span], t, [t[-1] + span]))
    d = np.concatenate(([d[0] - v0 * span], d, [d[-1] + v1 * span]))
    t_up, d_up = t[::-1], d[::-1]
    top = ax.secondary_xaxis("top", functions=(lambda s: np.interp(s, t, d),
                                               lambda k: np.interp(k, d_up, t_up)))
    top.set_xlabel("distance to the GPIP (km)", fontsize=7)
    top.tick_params(labelsize=6)


def _modes_panel(ax, f, colors) -> None:
    names = [m for m in MODE_SIGNALS if m in f]
    for row, name in enumerate(names):
        on = np.asarray(f[name]) > 0.5
        edges = np.flatnonzero(np.diff(np.concatenate(([False], on, [False])).astype(int)))
        spans = [(f.time[a], f.time[min(b, len(f.time) - 1)] - f.time[a]) for a, b in zip(edges[::2], edges[1::2])]
        label = MODE_LABELS[name.split(".")[1]]
        ax.broken_barh(spans, (row - 0.35, 0.7), color=colors[label])
    ax.set_yticks(range(len(names)), [MODE_LABELS[n.split(".")[1]] for n in names], fontsize=7)
    ax.set_ylim(-0.6, len(names) - 0.4)
    ax.invert_yaxis()
    ax.set_ylabel("autopilot modes", fontsize=8)


def _runway_panel(ax, f) -> None:
    from matplotlib.patches import Rectangle

    from ..campaign.report import DEFAULTS, GPIP_FROM_THRESHOLD
    from ..ssp.scenarios import TABLE2_PAPER_SUMMARY as paper
    x, y = f["aircraft.x_rwy"], f["aircraft.y_rwy"]
    near = x > -1500.0
    ax.plot(x[near], y[near], lw=1.0, label="ground track (CG)")
    lo, hi = DEFAULTS["short_m"] - GPIP_FROM_THRESHOLD, DEFAULTS["long_m"] - GPIP_FROM_THRESHOLD
    lat = DEFAULTS["lateral_m"]
    ax.add_patch(Rectangle(
        (lo, -lat), hi - lo, 2 * lat, fill=False, ec="tab:red", lw=1.0,
        label=f"touchdown box ({DEFAULTS['short_m']:g}-{DEFAULTS['long_m']:g} m past the threshold, "
              f"+-{lat:g} m)"))
    m, s = paper["touchdown_mean"], paper["touchdown_std"]
    ax.axvspan(m - s, m + s, color=PAPER, alpha=0.2, lw=0)
    ax.axvline(m, color=PAPER, ls="--", lw=1.0, label=f"paper: touchdown {m:g} +- {s:g} m (Table 2)")
    ax.axvline(-GPIP_FROM_THRESHOLD, color="k", lw=0.8)
    ax.text(-GPIP_FROM_THRESHOLD, lat * 1.6, " threshold", fontsize=6, va="center")
    ax.axvline(0.0, color="k", lw=0.5, ls=":")
    ax.text(0.0, lat * 1.6, " GPIP", fontsize=6, va="center")
    if f.landed:
        td = f.touchdown
        ax.plot([td["x_rwy"]], [td["y_rwy"]], "kx", ms=7, label=f"touchdown {td['x_rwy']:.0f} m, "
                                                                 f"{td['y_rwy']:+.1f} m")
    ax.set_xlim(-1500.0, max(hi + 100.0, float(x[-1]) + 50.0))
    ax.set_ylim(-2.2 * lat, 2.2 * lat)
    ax.set_xlabel("x along the runway from the GPIP (m)", fontsize=8)
    ax.set_ylabel("y (m)", fontsize=8)
    ax.legend(fontsize=6, loc="lower left")


def _style(ax, label: str) -> None:
    ax.set_ylabel(label, fontsize=8)
    ax.grid(alpha=0.3)
    ax.tick_params(labelsize=7)


def plot_flight(flight, path: str | Path, title: str = "") -> Path:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t = flight.time
    panels = _panels(flight)
    changes = mode_changes(flight)
    palette = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    colors = {label: palette[(i + 4) % len(palette)] for i, label in enumerate(MODE_LABELS.values())}
    cols = 2
    rows = math.ceil(len(panels) / cols)
    fig = plt.figure(figsize=(12, 2.1 * rows + 2.6))
    grid = fig.add_gridspec(rows + 1, cols, height_ratios=[1.0] * rows + [1.3])
    first = None
    axes = []
    for i, (label, curves, refs) in enumerate(panels):
        ax = fig.add_subplot(grid[i // cols, i % cols], sharex=first)
        first = first or ax
        axes.append(ax)
        for y, name in curves:
            ax.plot(t, y, lw=1.0, label=name)
        for value, text in refs:
            ax.axhline(value, color=PAPER, ls="--", lw=0.9, label=text)
        _style(ax, label)
        if len(curves) > 1 or refs:
            ax.legend(fontsize=6, loc="best")
    bottom = fig.add_subplot(grid[rows, 0], sharex=first)
    has_modes = any(m in flight for m in MODE_SIGNALS)
    if has_modes:
        _modes_panel(bottom, flight, colors)
        axes.append(bottom)
    else:
        bottom.set_visible(False)
    for ax in axes:
        for when, mode, engaged in changes:
            if engaged:
                ax.axvline(when, color=colors[mode], ls=":", lw=1.0)
        if flight.landed:
            ax.axvline(flight.touchdown["time"], color="k", ls="-", lw=0.6)
    for ax in axes[:cols]:
        _distance_axis(ax, t, flight["aircraft.x_rwy"])
    for ax in axes:
        if ax is not bottom:
            ax.tick_params(labelbottom=False)
    (bottom if has_modes else axes[-1]).set_xlabel("time (s); dotted: a mode engages; solid: touchdown",
                                                   fontsize=8)
    if len(panels) % cols:   # an empty slot beside the last time panel: give it a time axis label
        axes[len(panels) - 1].set_xlabel("time (s)", fontsize=8)
    _runway_panel(fig.add_subplot(grid[rows, 1]), flight)
    td = flight.touchdown
    summary = (f"touchdown {td['x_rwy']:.1f} m past the GPIP, {td['y_rwy']:+.2f} m lateral, "
               f"sink {td['sink_rate']:.2f} m/s" if flight.landed else "no touchdown")
    engaged = ", ".join(f"{mode} {when:.0f} s" for when, mode, on in changes if on)
    if engaged:
        summary += f"; engaged: {engaged}"
    fig.suptitle(f"{title}\n{summary}" if title else summary, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
