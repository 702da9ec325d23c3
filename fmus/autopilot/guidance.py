"""Guidance pieces of the autopilot: engage criteria, the decrab schedule, the flare path.

Pure functions and small classes (standard library only), unit-tested on their own.
"""

from __future__ import annotations

import math

# lateral modes
LAT_ARMED, LAT_CAPTURE, LAT_TRACK, LAT_DECRAB = 0, 1, 2, 3
LAT_MODE_NAMES = {LAT_ARMED: "armed", LAT_CAPTURE: "localizer capture", LAT_TRACK: "localizer track",
                  LAT_DECRAB: "decrab"}
# vertical modes
(VERT_ARMED, VERT_ALT_HOLD, VERT_GS_CAPTURE, VERT_GS_TRACK, VERT_FLARE, VERT_FINAL,
 VERT_TOUCHDOWN) = range(7)
VERT_MODE_NAMES = {VERT_ARMED: "armed", VERT_ALT_HOLD: "altitude hold (3D law, before glideslope capture)",
                   VERT_GS_CAPTURE: "glideslope capture", VERT_GS_TRACK: "glideslope track",
                   VERT_FLARE: "flare path", VERT_FINAL: "constant sink rate to touchdown",
                   VERT_TOUCHDOWN: "touchdown (estimated)"}


def localizer_capture_criterion(y: float, psi: float, U0: float, ratio: float) -> bool:
    """Eq 111: |y| <= U0 |He(1,2)/He(1,6)| |psi|, while converging (y psi <= 0: left of
    the centerline, y < 0, heading right, psi > 0, or the other way round).

    This is the curve delta_A = -He(1,2) psi - He(1,6) y' = 0 of eq 110: inside it the
    law's first aileron command rolls the aircraft away from the centerline (no
    overshooting turn toward it)."""
    return abs(y) <= U0 * abs(ratio) * abs(psi) and y * psi <= 0.0


def localizer_capture_distance(psi: float, U0: float, ratio: float) -> float:
    """The |y| at which eq 111 engages for a heading psi."""
    return U0 * abs(ratio) * abs(psi)


def glideslope_capture_criterion(below: float, gamma: float, gamma_gs: float, U0: float,
                                 ratio: float) -> bool:
    """The glideslope counterpart of eq 111 (the paper gives no formula): the curve where
    the elevator row of the law, delta_e = -He(1,1) theta_p - He(1,5) h_gs, changes sign,
    with the pitch difference taken as the flight-path difference gamma - gamma_gs (the
    same airspeed, so the same angle of attack): capture engages when the height below
    the glideslope is at most U0 |He(1,1)/He(1,5)| |gamma - gamma_gs|, so that the first
    elevator command pitches toward the glideslope path without overshoot. Above the
    glideslope (below < 0) it engages at once (capture from above)."""
    return below <= U0 * abs(ratio) * abs(gamma - gamma_gs)


#: the converging capture's time constant, as a fraction of e0/(-e0dot), the time constant of
#: the exponential the aircraft is on at capture (docs/autopilot.md 7.8): with 1 the path of
#: a Table 2 capture (33 m below, closing at 5.6 m/s) is within 1.5 / 0.5 m of the glideslope
#: 18.1 / 24.6 s after the capture, with 0.65 after 15.1 / 19.9 s, asking for 71 % of the
#: exponential's initial flight-path rate
CAPTURE_TAU_RATIO = 0.65
CAPTURE_TAU_MIN, CAPTURE_TAU_MAX = 3.0, 20.0


def capture_time_constant(e0: float, e0dot: float) -> float:
    """Time constant of the glideslope capture path (an addition to the paper, whose law
    takes the glideslope error as it finds it: from above, or from below farther than the
    capture criterion, that is a step of several degrees in the flight path asked for, the
    elevator saturates and the loop, conditionally stable with the filter and the delay
    (lower gain margin -7 dB), can go into a limit cycle). e0 is the height below the
    glideslope at capture, e0dot its rate. Converging (e0 e0dot < 0): tau =
    CAPTURE_TAU_RATIO e0/(-e0dot) within [CAPTURE_TAU_MIN, CAPTURE_TAU_MAX]. With r =
    e0/(-e0dot), the path (capture_offset) starts with the flight-path rate (second
    derivative) e0dot (r - 2 tau)/tau^2: the exponential the aircraft is already on for
    tau = r (the law before: its last metres took the slow tail), 71 % of it and a faster
    tail for 0.65 r, none for r/2; otherwise CAPTURE_TAU_MAX."""
    if e0 * e0dot < 0.0:
        return min(max(CAPTURE_TAU_RATIO * e0 / -e0dot, CAPTURE_TAU_MIN), CAPTURE_TAU_MAX)
    return CAPTURE_TAU_MAX


def capture_offset(t: float, e0: float, e0dot: float, tau: float) -> tuple[float, float]:
    """(height below the glideslope, its rate) of the capture path t seconds after capture:
    e(t) = (e0 + (e0dot + e0/tau) t) exp(-t/tau), critically damped, starting at the
    aircraft's height AND flight path (no step in either), converging to the glideslope."""
    if t <= 0.0:
        return e0, e0dot
    f = math.exp(-t / tau)
    b = e0dot + e0 / tau
    e = (e0 + b * t) * f
    return e, (b - (e0 + b * t) / tau) * f


#: the largest vertical acceleration (m/s^2) the glideslope capture path may ask for, 0.2 g: a
#: design choice, just above what the B-737's 100 Table 2 captures ask (at most 1.88 m/s^2, row
#: 9 seed 2, high turbulence; 13 of them above 0.1 g), so that the paths the law was validated
#: on are unchanged, and below half of what the MD-11's campaign run 122 asked (4.19 m/s^2,
#: engaged 21.5 m below the glideslope closing at 9.9 m/s; docs/autopilot.md 7.15)
CAPTURE_ACCEL_MAX = 0.2 * 9.80665


def capture_accel0(e0: float, e0dot: float, tau: float) -> float:
    """The second derivative at t = 0 of capture_offset's path, (-2 e0dot tau - e0)/tau^2: the
    vertical acceleration the path asks for at the engagement (its largest: the critically
    damped path's acceleration decays from there)."""
    return (-2.0 * e0dot * tau - e0) / (tau * tau)


def _capture_accel_peak(e: float, edot: float, tau: float) -> float:
    """The largest |acceleration| of capture_offset's path from (e, edot): e''(s) = (c0 + c1 s)
    exp(-s/tau) has its value c0 at 0 and one extremum, c1 tau exp(-s*/tau) at s* = tau -
    c0/c1 (when s* > 0)."""
    b = edot + e / tau
    c0, c1 = e / (tau * tau) - 2.0 * b / tau, b / (tau * tau)
    peak = abs(c0)
    if c1 != 0.0 and tau - c0 / c1 > 0.0:
        peak = max(peak, abs(c1) * tau * math.exp(c0 / (c1 * tau) - 1.0))
    return peak


#: capture_plan's search for the switch: time steps (s) after the demand's return to the
#: bound, and the tail's time constants, as multiples of the path's (beyond the first time the
#: demand is within the bound, the critically damped path from there can still peak above it
#: later, on the other side; a slower tail asks for less)
CAPTURE_PLAN_STEP, CAPTURE_PLAN_STEPS = 0.05, 400
CAPTURE_TAIL_RATIOS = (1.0, 1.25, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0)


def capture_plan(e0: float, e0dot: float, tau: float,
                 accel_max: float = CAPTURE_ACCEL_MAX) -> tuple[float, float, float, float, float]:
    """The glideslope capture path planned at the engagement with its acceleration bounded,
    as (t1, a, e1, e1dot, tau1): the height below the glideslope follows e0 + e0dot t + a t^2/2
    (a constant acceleration +-accel_max in the direction the path asks) until t1, the first
    time (on a CAPTURE_PLAN_STEP grid) from which capture_offset's critically damped path with
    the time constant tau1 (the smallest of tau CAPTURE_TAIL_RATIOS that will do) never asks
    for more than accel_max; from t1 on it is that path from (e1, e1dot). t1 = 0, tau1 = tau
    (the path exactly capture_offset's from (e0, e0dot)) when tau's path from the engagement
    never asks for more. No such switch within the search (none of the cases tested): the
    demand's return to the bound, tau."""
    g0 = capture_accel0(e0, e0dot, tau)
    if _capture_accel_peak(e0, e0dot, tau) <= accel_max:
        return 0.0, 0.0, e0, e0dot, tau
    a = accel_max if g0 > 0.0 else -accel_max
    # the demand's first return to the bound: s (demand(t) - a) = A t^2 + B t + C, a downward
    # parabola, positive at 0 (when |g0| is beyond the bound), so one positive root
    t1 = 0.0
    if abs(g0) > accel_max:
        s = 1.0 if g0 > 0.0 else -1.0
        A = -accel_max / (2.0 * tau * tau)
        B = s * (-2.0 * a / tau - e0dot / (tau * tau))
        C = s * g0 - accel_max
        t1 = (-B - math.sqrt(B * B - 4.0 * A * C)) / (2.0 * A)
    for k in range(CAPTURE_PLAN_STEPS):
        t = t1 + k * CAPTURE_PLAN_STEP
        e, edot = e0 + e0dot * t + 0.5 * a * t * t, e0dot + a * t
        for ratio in CAPTURE_TAIL_RATIOS:
            if _capture_accel_peak(e, edot, ratio * tau) <= accel_max:
                return t, a, e, edot, ratio * tau
    return t1, a, e0 + e0dot * t1 + 0.5 * a * t1 * t1, e0dot + a * t1, tau


def bounded_capture_offset(t: float, e0: float, e0dot: float, tau: float, plan: tuple) -> tuple[float, float]:
    """(height below the glideslope, its rate) t seconds after the engagement of the path
    capture_plan(e0, e0dot, tau) planned (`plan`)."""
    t1, a, e1, e1dot, tau1 = plan
    if t < t1:
        return e0 + e0dot * t + 0.5 * a * t * t, e0dot + a * t
    return capture_offset(t - t1, e1, e1dot, tau1)


#: the bank angle the localizer capture path may ask for (a coordinated turn at the
#: approach speed): airline autopilots fly the localizer capture within 25-30 deg of bank
#: and the issue counts 30 deg as lost; 15 deg leaves the law room for the turbulence
LOC_CAPTURE_BANK = math.radians(15.0)
#: the time constant's floor: below it the bank limit sets tau (2.7-3.0 s for the 30 deg
#: intercepts of Table 2); 3.2 s keeps the default landing's largest bank below 16 deg
#: (docs/autopilot.md 7.6)
LOC_TAU_MIN, LOC_TAU_MAX = 3.2, 40.0


#: the capture path's tail: from LOC_TAIL_START time constants on, the path is flown in on a
#: quadruple pole LOC_TAIL_RATIO times as fast, started at the path's own offset, rate,
#: acceleration and jerk (docs/autopilot.md 7.7)
LOC_TAIL_START, LOC_TAIL_RATIO = 3.0, 0.65


def _quadruple_pole(t: float, y: float, v: float, acc: float, jerk: float,
                    tau: float) -> tuple[float, float, float, float]:
    """(offset, rate, acceleration, jerk) at t of (c0 + c1 t + c2 t^2 + c3 t^3) exp(-t/tau),
    the c chosen so that it starts at (y, v, acc, jerk)."""
    return quadruple_pole_at(t, quadruple_pole_coefficients(y, v, acc, jerk, tau))


def quadruple_pole_coefficients(y: float, v: float, acc: float, jerk: float,
                                tau: float) -> tuple[float, float, float, float, float]:
    """(1 / tau, c0, c1, c2, c3) of _quadruple_pole's path from (y, v, acc, jerk): fixed by its
    start, so a caller that evaluates one path at many times may make them once."""
    a = 1.0 / tau
    c0 = y
    c1 = v + a * c0
    c2 = 0.5 * (acc + 2.0 * a * c1 - a * a * c0)
    c3 = (jerk + 6.0 * a * c2 - 3.0 * a * a * c1 + a * a * a * c0) / 6.0
    return a, c0, c1, c2, c3


def quadruple_pole_at(t: float, coefficients: tuple) -> tuple[float, float, float, float]:
    """_quadruple_pole at t, of the path whose quadruple_pole_coefficients are given."""
    a, c0, c1, c2, c3 = coefficients
    f = math.exp(-t * a)
    P = c0 + (c1 + (c2 + c3 * t) * t) * t
    dP = c1 + (2.0 * c2 + 3.0 * c3 * t) * t
    ddP = 2.0 * c2 + 6.0 * c3 * t
    return (P * f, (dP - a * P) * f, (ddP - 2.0 * a * dP + a * a * P) * f,
            (6.0 * c3 - 3.0 * a * ddP + 3.0 * a * a * dP - a * a * a * P) * f)


def localizer_capture_tail_start(y0: float, y0dot: float, tau: float) -> tuple[float, float, float, float]:
    """(offset, rate, acceleration, jerk) of localizer_capture_path at its tail's start,
    LOC_TAIL_START tau after the capture: fixed by the capture, so its owner makes it once."""
    return _quadruple_pole(LOC_TAIL_START * tau, y0, y0dot, 0.0, 0.0, tau)


def localizer_capture_path(t: float, y0: float, y0dot: float, tau: float,
                           tail: tuple | None = None) -> tuple[float, float, float]:
    """(offset, rate, acceleration) of localizer_capture_state."""
    return localizer_capture_state(t, y0, y0dot, tau, tail)[:3]


def localizer_capture_state(t: float, y0: float, y0dot: float, tau: float,
                            tail: tuple | None = None) -> tuple[float, float, float, float]:
    """(offset, its rate, its acceleration) t seconds after the localizer capture on its
    path (an addition to the paper, whose law takes the offset and the heading error as it
    finds them at eq 111): y(t) = (y0 + b1 t + b2 t^2 + b3 t^3) exp(-t/tau), a quadruple pole,
    that starts at the aircraft's offset and cross-track velocity with zero cross-track
    acceleration AND jerk (wings level, and no roll rate asked for at once) and converges
    without a second turn. The triple pole before it (b3 = 0) asked for its roll rate at the
    capture; the aircraft lagged it and then overbanked the path by 5-7 deg
    (docs/autopilot.md 7.6). From LOC_TAIL_START tau on, the tail: a faster quadruple pole
    continuing it (offset to jerk), so that the last metres do not take the polynomial's
    slow decay (the 30 deg intercept's path was within 1 m only 31 s after the capture).
    `tail`: localizer_capture_tail_start(y0, y0dot, tau), if the caller keeps it.
    Returns (offset, rate, acceleration, jerk)."""
    t = max(t, 0.0)
    t1 = LOC_TAIL_START * tau
    if t <= t1:
        return _quadruple_pole(t, y0, y0dot, 0.0, 0.0, tau)
    if tail is None:
        tail = localizer_capture_tail_start(y0, y0dot, tau)
    return _quadruple_pole(t - t1, *tail, LOC_TAIL_RATIO * tau)


#: the capture path re-planned from the estimates: at these multiples of its time constant
#: after the capture (once per tau from 5 to 14 tau: 16-45 s for Table 2's 3.2 s; the path
#: is 20 m out at 5 tau, and the aircraft came to trail it by 2-3.5 m), the rest of the path is
#: replaced by a tail (a quadruple pole of LOC_REPLAN_RATIO tau) that starts at the ESTIMATED
#: offset and cross-track velocity and at the path's own acceleration and jerk (so the
#: desired bank and roll rate stay continuous). The law's position loop took a 3.5 m trail
#: back at only about 0.4 m/s; a re-planned tail flies it in as a path, its bank fed forward.
#: Re-planning on to the decrab (60 tau) settled fewer (79 of 100 against 82, in process): in
#: track it follows the turbulence (docs/autopilot.md 7.12)
LOC_REPLAN_TIMES = tuple(float(k) for k in range(5, 15))
#: the re-planned tail's time constant, in the capture path's: faster than the first tail's
#: 0.65 (the re-planned offsets are metres, not hundreds of metres); in process 0.65 / 0.5 / 0.4
#: settled 82 / 87 / 88 of Table 2's 100, but with 0.4 the calm head-wind rows (4 and 19, seed
#: 3) swing back out of the band after 40 s (48.9 s) (docs/autopilot.md 7.12)
LOC_REPLAN_RATIO = 0.5
#: from this multiple of the capture path's time constant after the capture (25.6 s for Table
#: 2's 3.2 s) to the decrab the law is the design's localizer-track law ([lateral.track_weights],
#: a tighter offset), if it has one; the path is then re-planned no more (LOC_REPLAN_TIMES up to
#: this one only): a re-plan restarts the path at the aircraft, where a tighter offset loop has
#: nothing to pull against. In Table 2's turbulence the re-plans on to 14 tau let a gust's
#: 2.3 m stall stand for 5 s, and the aircraft then closed the line at 0.3 m/s (docs/autopilot.md
#: 7.13)
LOC_TRACK_LAW_TIME = 8.0


def localizer_replan_coefficients(start: tuple, tau: float) -> tuple[float, float, float, float, float]:
    """The quadruple_pole_coefficients of a re-plan of the capture path of time constant tau
    that started at `start` = (offset, rate, acceleration, jerk): fixed by the re-plan, so a
    caller that evaluates it every step may make them once (Autopilot._capture_state)."""
    return quadruple_pole_coefficients(*start, LOC_REPLAN_RATIO * tau)


def localizer_replanned_state(t: float, start: tuple, tau: float,
                              coefficients: tuple | None = None) -> tuple[float, float, float, float]:
    """(offset, rate, acceleration, jerk) t seconds after a re-plan of the capture path of
    time constant tau that started at `start` = (offset, rate, acceleration, jerk);
    `coefficients`: its localizer_replan_coefficients, if the caller keeps them."""
    return quadruple_pole_at(max(t, 0.0), coefficients or localizer_replan_coefficients(start, tau))


def _capture_path_peaks(y0: float, y0dot: float, tau: float) -> tuple[float, float]:
    """(largest |cross-track acceleration|, how far it crosses the centerline) of
    localizer_capture_path over ten time constants, sampled at tau / 10."""
    tail = localizer_capture_tail_start(y0, y0dot, tau)
    side = -1.0 if y0 > 0.0 else 1.0
    peak, cross = 0.0, 0.0
    for i in range(101):
        y, _, acc = localizer_capture_path(tau * i / 10.0, y0, y0dot, tau, tail)
        peak, cross = max(peak, abs(acc)), max(cross, side * y)
    return peak, cross


def localizer_capture_time_constant(y0: float, y0dot: float, accel_max: float,
                                    accel_ceiling: float | None = None) -> float:
    """The shortest time constant of localizer_capture_path, from LOC_TAU_MIN up in 5 %
    steps, whose largest cross-track acceleration is at most accel_max (g tan of the
    capture bank); LOC_TAU_MAX if none is.

    With accel_ceiling: a capture that starts inside its curve (a cross-track velocity
    too large for its offset: eq 111 met on estimates that had not converged yet, or a
    late engagement) has no path within accel_max that does not cross the centerline,
    and the aircraft follows it across (23 m from 341 m off at 34.7 m/s, docs/autopilot.md
    7.11). Then the longest shorter time constant whose path crosses by at most
    LOC_PATH_CROSSING is taken, its acceleration up to accel_ceiling; if even that
    crosses, the one whose acceleration is at the ceiling."""
    tau = LOC_TAU_MIN
    while tau < LOC_TAU_MAX:
        peak, cross = _capture_path_peaks(y0, y0dot, tau)
        if peak <= accel_max:
            break
        tau *= 1.05
    else:
        return LOC_TAU_MAX
    if accel_ceiling is None or cross <= LOC_PATH_CROSSING:
        return tau
    while tau > LOC_TAU_MIN:
        shorter = max(tau / 1.05, LOC_TAU_MIN)
        peak, cross = _capture_path_peaks(y0, y0dot, shorter)
        if peak > accel_ceiling:
            return tau
        tau = shorter
        if cross <= LOC_PATH_CROSSING:
            break
    return tau


#: how far (m) a capture path may cross the centerline before its bank is raised toward
#: the ceiling (localizer_capture_time_constant); the default capture's path crosses by 0
LOC_PATH_CROSSING = 0.5
#: the ceiling is the capture bank plus this: 20 deg for the 15 deg path, inside the
#: 25-30 deg airline autopilots use for a localizer capture (LOC_CAPTURE_BANK)
LOC_CAPTURE_BANK_MARGIN = math.radians(5.0)


#: a straight-in approach parallel to the centerline (issue 12): heading within this of the
#: crab heading and offset within PARALLEL_OFFSET_MAX (inside the eq 111 distance of a 30 deg
#: intercept, 345 m): eq 111 (|y| <= U0 ratio |psi|, converging) is then never met
PARALLEL_HEADING = math.radians(5.0)
PARALLEL_OFFSET_MAX = 300.0
#: the bank the capture path may ask for on a parallel offset. That capture engages 5 s after
#: the filters start, on estimates that have not converged (150 m offset, 10 kt crosswind:
#: offset 8 m, drift 2 m/s and crosswind 2.6 m/s off), and the law adds 8-10 deg of bank to the
#: path's while they converge: with the 15 deg path the aircraft banked 23.3-24.6 deg, at the
#: 25 deg an airline localizer capture is flown within. 10 deg leaves 6.6 deg of margin
#: (16.7-19.1 deg, seeds 1-8; docs/autopilot.md 7.7)
PARALLEL_CAPTURE_BANK = math.radians(10.0)


def parallel_heading(psi: float) -> bool:
    """The heading psi (from the crab heading) is parallel to the centerline: |psi| <=
    PARALLEL_HEADING."""
    return abs(psi) <= PARALLEL_HEADING


def parallel_offset(y: float, psi: float) -> bool:
    """The aircraft flies parallel to the centerline, off it: parallel_heading(psi) and
    0 < |y| <= PARALLEL_OFFSET_MAX. The localizer capture path (localizer_capture_path)
    flies such an offset in; the paper's capture cannot engage."""
    return parallel_heading(psi) and 0.0 < abs(y) <= PARALLEL_OFFSET_MAX


def decrab_fraction(t: float, tau: float, tau_easy: float) -> float:
    """Fraction of the crab angle removed t seconds after decrab engaged: the desired
    heading decays to the runway heading, psi_d = psi_crab (1 - s), with
        s' = (1 - s) g(t) / tau,   g(t) = 1 - exp(-t / tau_easy)  (exponential easy-on),
    i.e. a desired yaw rate proportional to the remaining yaw deviation (paper IV.B),
    introduced smoothly: s = 1 - exp(-(t - tau_easy (1 - exp(-t/tau_easy))) / tau)."""
    if t <= 0.0:
        return 0.0
    return 1.0 - math.exp(-(t - tau_easy * (1.0 - math.exp(-t / tau_easy))) / tau)


class FlarePath:
    """The fixed flare path: CG height as a function of the distance x to the GPIP.

    Starts on the glideslope at the flare height h_f (x_f = -h_f / tan(gs), slope
    -tan(gs)) and ends at x_1 with the slope -v_td/V of the touchdown sink rate v_td at
    the design speed V; in between the slope changes along a smoothstep,
        h'(x) = -tan(gs) + (tan(gs) - v_td/V) S(s),  S = 3 s^2 - 2 s^3,  s = (x - x_f)/L,
    so the curvature (the pitch rate the path asks for) is zero at both ends and at most
    1.5 (tan gs - v_td/V)/L in the middle: no jerk when the flare engages and none when
    it hands over to the constant sink rate. Integrated: a quartic in s. Its length L
    follows from the aim point: the path ends at the height from which the constant sink
    rate brings the main gear down exactly aim_x past the GPIP,
        h_f - d - (v_td/V)(aim_x - x_f) = L (tan gs - v_td/V) / 2,
    d the CG height above the gear. From x_1 on the law commands the constant sink rate
    (in time, not in x: a float in a head wind does not stretch it, paper V)."""

    def __init__(self, flare_height: float, gs_angle: float, sink_rate: float, aim_x: float,
                 gear_offset: float, speed: float):
        self.h_f = float(flare_height)
        self.tan_gs = math.tan(gs_angle)
        self.x_f = -self.h_f / self.tan_gs
        self.v_td = float(sink_rate)
        self.s1 = self.v_td / speed
        self.gear_offset = float(gear_offset)
        self.aim_x = float(aim_x)
        if not self.s1 < self.tan_gs:
            raise ValueError(f"flare path: touchdown sink rate {sink_rate!r} m/s is not below the "
                             f"glideslope's {speed * self.tan_gs:.2f} m/s")
        L = 2.0 * (self.h_f - self.gear_offset - self.s1 * (self.aim_x - self.x_f)) / (self.tan_gs - self.s1)
        self.L = L
        self.x_1 = self.x_f + L
        self.h_1 = self.h_f - L * (self.tan_gs + self.s1) / 2.0
        self.end_gear_height = self.h_1 - self.gear_offset
        if not (L > 10.0 and self.end_gear_height >= 0.0):
            raise ValueError(f"flare path: no path from the flare height {flare_height!r} m to the aim "
                             f"point {aim_x!r} m (length {L:.1f} m, end gear height "
                             f"{self.end_gear_height:.2f} m): move the aim point")

    def height(self, x: float) -> float:
        if x <= self.x_f:
            return -x * self.tan_gs
        if x >= self.x_1:
            return self.h_1 - self.s1 * (x - self.x_1)
        s = (x - self.x_f) / self.L
        dm = (self.tan_gs - self.s1) * self.L
        return self.h_f - self.tan_gs * self.L * s + dm * (s ** 3 - 0.5 * s ** 4)

    def slope(self, x: float) -> float:
        """dh/dx (negative while descending)."""
        if x <= self.x_f:
            return -self.tan_gs
        if x >= self.x_1:
            return -self.s1
        s = (x - self.x_f) / self.L
        return -self.tan_gs + (self.tan_gs - self.s1) * (3.0 * s * s - 2.0 * s ** 3)

    def curvature(self, x: float) -> float:
        """d2h/dx2."""
        if x <= self.x_f or x >= self.x_1:
            return 0.0
        s = (x - self.x_f) / self.L
        return (self.tan_gs - self.s1) * 6.0 * s * (1.0 - s) / self.L

    def monotonic(self, n: int = 200) -> bool:
        return all(self.slope(self.x_f + (self.x_1 - self.x_f) * i / n) <= 0.0 for i in range(n + 1))
