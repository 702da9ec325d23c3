"""The four FMUs' contents and the default landing, pinned: a refactoring that moves or renames
steepland modules must leave both unchanged.

Across machines (docs/develop.md, "Reproducibility across machines"): the digests hold on any
machine, as the session build bundles the committed gains file (not gains designed here) and
the digest leaves out the compiled binaries. The touchdown is computed, and numpy's BLAS and
LAPACK kernels (chosen per CPU) round it differently in the last digits: it is compared to
the pin within TOUCHDOWN_REL_TOL (or TOUCHDOWN_ABS_TOL, SI units, for values near 0). Measured
in session 26 on an AMD EPYC without AVX-512 against these pins (recorded with AVX-512):
x_rwy 3.6e-8 m (9e-11 relative), time 6e-10 s, sink_rate 7.6e-11 m/s, psi 1.6e-10 relative,
y_rwy 1.7e-11 m. The pins are still recorded to the last digit (repr) on the machine of the
change; a rounding-only change below the tolerance must still be re-recorded and described.

How the figures were made (on branch `layout`, commit 5569e79, before steepland/ was split into
subpackages): `archive_digest` below over each FMU from `build_fmu`, and `steepland.fly("default",
ssp=...)` (seed 1) on the system of those four FMUs, touchdown values printed with repr().
The digest covers every file of the archive except the compiled binaries (they depend on the
machine's C compiler) and the layer file (it records the Python the FMU was built with); the
modelDescription.xml enters with its GUID blanked, because the GUID hashes the binaries too.
The autopilot digest was re-recorded after `int` was merged in (issue 11 changed the autopilot
model); built from `int` + the ruff commit without the move, the four archives compared entry
by entry with the moved tree's: aircraft, wind and sensors byte-identical, the autopilot
differing only in documentation/README.md (its README names steepland/cosim/closed_loop.py)
and so in its GUID. The touchdown was the same before and after. Re-recorded once more when
Autopilot._outputs became the public Autopilot.outputs (a rename in its model code), and for
all four when the FMU layer's fast input set (steepland/runtime/slave.py, bundled in every FMU)
took its "plain input" names from the layer's one per-variable table instead of a second test.
Re-recorded for aircraft, wind and sensors when their variable tables moved into
fmus/<name>/interface.py (a new file, fmu.py and sensors.py shorter, the README naming it), and
for the autopilot when its tables left autopilot.py and fmu.py the same way:
modelDescription.xml of each equal to the one before but for its GUID, the touchdown unchanged.
Re-recorded for all four when the private names other modules used became public (the
layer's set_values, variables and pending_error in steepland/runtime/slave.py, bundled in every
FMU; the aircraft model's air_tuple, cmd_tuple, clip_commands, rk4_tuples, eom, and the
vehicle's step_tuples and output_values): renames only, modelDescription.xml unchanged but for
the GUID, the touchdown unchanged.
The autopilot's again for issue 15's bit-identical speed-ups of its step (its outputs and the
touchdown unchanged: benchmarks/autopilot_step.py --baseline compares every output value).
The touchdown was re-recorded once, for a deliberate change of rounding only: the autopilot's
filters compute each time update as one fused matrix product (issue 15), which rounds the sums
differently from the separate products. The old pin was time 110.12230733157496, y_rwy
-0.23024907903382594, sink_rate 0.4845451901853739, theta 0.09692320095102337, phi
0.03638448247716722, psi 0.007699577348997799, x_rwy the same: every value within 1e-13
(tests/test_filter_fusion.py bounds the difference over a whole landing).
The autopilot digest and the landing re-recorded for issue 11's flare changes (the flare path
ends on the sink rate at the scheduled approach speed; no thrust added at the retard's speed
floor): seed 1 lands 371.7 m past the GPIP instead of 373.2 m.
The autopilot's again for issue 11 item 4 (branch `gust`): the parameter qbar_schedule_time and
its module qbar_schedule.py (default 0, the static scaling: the default landing is unchanged).
Re-recorded for issue 11 item 4 (branch `roll`): the autopilot's lateral law (its eta
feed-forward, the localizer capture path, a new parameter) changes its digest and the
default landing (373.2 m -> 357.5 m past the GPIP); the parallel-offset engagement (issue 12)
changes the digest again, not the landing.
After merging issue 11's lateral change (roll), the flare change and issue 15's fused filters
together: 356.47 m.
The aircraft's and the wind's again when steepland/aircraft_data.py (bundled in both) began to
keep a parsed data file for the next read of the same bytes (issue 15: fmi2Reset re-reads it);
the touchdown unchanged.
Re-recorded for issue 11 item 4 (branch `lon`): the longitudinal law feeds forward only the
paper's terms of eta (docs/autopilot.md 7.5): 356.47 m -> 408.16 m past the GPIP, sink
0.45 -> 0.63 m/s.
Re-recorded for all four for issue 14 item 6 (branch `bundle`): mls.py and aircraft_data.py
moved from steepland/ into steepland/runtime/ (the package of code bundled into the FMUs), so
their paths inside each archive and the imports naming them changed; the builder now follows
a bundled module's relative imports instead of copying every sibling in its package, so the
wind and sensors FMUs no longer ship runtime/frames.py, which they never import. Each archive's
file list differs from the one before only in those paths, modelDescription.xml equal to the
one before but for its GUID, the touchdown unchanged to the last digit.
The autopilot's again when its static q-bar factor was taken from the schedule that holds it
(DynamicPressureSchedule.k) instead of the same expression computed beside it; the touchdown
unchanged.
The autopilot's for issue 11 items 2-3 (branch `s19-prec`): the flare gain set weights the baro
sink rate at its flare noise and the flare's gust feed-forward is low-passed over 1 s
(docs/autopilot.md 8.2): 408.16 m -> 391.92 m past the GPIP, sink 0.63 -> 0.61 m/s.
The autopilot's and the sensors' again for issue 15 (session 19), code changed, outputs not:
the autopilot computes the estimates of a state once per step (a memo in _estimates), passes
eta to the filters as lists and builds _x3d on floats; the sensors pass the MLS signals they
have to mls_coverage (steepland/runtime/mls.py, bundled in both) instead of computing them
twice. benchmarks/autopilot_step.py --baseline 5b03f3a: 0 of 57,772 output values differ;
the touchdown unchanged to the last digit. The autopilot's once more when its FMU layer
(fmus/autopilot/fmu.py) began to publish the outputs with one dict update per kind and to pass
the core its own attribute dict instead of a copy of the inputs: the same values published,
the touchdown unchanged.
The autopilot's and the touchdown re-recorded for a deliberate change of rounding only (issue
15, session 19): eq 109's four gain products and the equilibrium's are one fused product each
(Autopilot._feedback, _equilibrium). The old pin was x_rwy 408.16017022155705, y_rwy
0.2457922462647658, sink_rate 0.6349225596915646, theta 0.10239920237910849, psi
0.007045015330906138, time and phi the same: every value within 2e-14 (tests/test_filter_fusion.py
bounds the difference over a whole landing).
The autopilot digest and the landing re-recorded for issue 11 item 5 (branch `s19-capture`): the
localizer capture path's desired heading includes the bank's share of the cross-track velocity
(Autopilot._capture_z); seed 1 lands 405.8 m past the GPIP instead of 408.2 m. Again for the
capture path as a quadruple pole (guidance.localizer_capture_path, no roll rate asked for at the
capture; time-constant floor 3.2 s): 407.1 m.
The autopilot's and the touchdown after merging session 19's branches: the flare's final
segment sink rate chosen at the hand-over (`s19-flare`, docs/autopilot.md 8.3), the flare
sink weighting (`s19-prec`), the capture path (`s19-capture`), fused products (`s19-speed`).
The autopilot's again when the airspeed estimate's squares became products (a diverged
estimate overflows to inf instead of raising): the touchdown unchanged.
The autopilot's again for the desired paths on floats (issue 15: `_capture_z` without the
direction cosines, the difference quotients and the decrab and equilibrium terms element-wise):
the outputs bit-identical, the touchdown unchanged. Again for the estimates reusing the velocity
that Kinematics.eta_and_velocity computes on the same state, and the equilibrium's vector built
from one list: bit-identical, the touchdown unchanged.
The autopilot's for issue 12 item 1 (branch `s19b-mass`): the approach-speed schedule's design
mass and accepted mass range (and its 1.08 U0 cap, and the flare path's 0.09 rad touchdown
pitch rise) are read from the gains file, which `steepland design` now writes them into,
instead of compiled-in B-737 constants; gross_weight is declared 1,000-1,000,000 kg (was
20,000-100,000) with the design's mass as its start value and a mass outside the design's
range refused at initialization: gains file, model code and modelDescription changed, the
values the B-737 flies not, the touchdown unchanged to the last digit.
The autopilot's again for a review: one memo per state and step instead of two (estimates,
velocity) and the horizontal speed of the crab, capture and decrab paths in one helper: the
outputs bit-identical (0 of 57,564 differ from the commit before), the touchdown unchanged.
The autopilot's again for issue 15 (session 20): the step's commands on Python floats to
_limit, eq 117's alpha from the L_BE entries it needs, _read's first pass for a step with every
input good: the outputs bit-identical (0 of 57,564 differ from 7e074ed), the touchdown unchanged.
The autopilot's and the touchdown re-recorded for a deliberate change of rounding only (issue
15, session 20): the desired lateral path's 2x2 rate product (Autopilot._moving_path) is a
Python sum instead of numpy's fused product. The old pin was time 110.3217201986611, x_rwy
393.7167634922728, y_rwy 0.23263878597039192, sink_rate 0.618967582445447, theta
0.10535371935667319, phi 0.03478444968209165, psi 0.007471137573020082: x_rwy moved by
2.3e-13 m, every other value by less than 3e-14 (tests/test_filter_fusion.py bounds the
difference over a whole landing).
The autopilot's again for the filter update taking the gain set's mask as is when every channel
is valid: bit-identical (0 of 57,564 output values differ), the touchdown unchanged.
The autopilot's and the touchdown for issue 11 (branch `s20-retard`, docs/autopilot.md 8.4):
the final ramp starts with the flare integral cleared, and at the retard's speed floor a speed
hold of its own (PI, at most 4 deg of lever above idle) drives the throttle: seed 1 lands
394.1 m past the GPIP at 0.616 m/s instead of 393.7 m at 0.619 m/s.
The autopilot digest and the landing re-recorded for issue 11 item 5 (branch `s20-capture`): the
localizer capture path's tail (a faster quadruple pole from 3 time constants on) and the
parallel-offset path's 10 deg bank, a warning for a parallel approach beyond 300 m, NaN instead
of a ValueError for an infinite attitude in eq 117: seed 1 lands 394.1 m past the GPIP instead
of 393.7 m.
The autopilot's again for a review: the parallel-heading test of the localizer's arming
logic from one guidance function (guidance.parallel_heading) instead of a second inline copy:
the outputs bit-identical, the touchdown unchanged.
The autopilot digest and the landing re-recorded for issue 11 item 5 (branch `s21-capture`,
docs/autopilot.md 7.8): the MLS elevation bias estimated against the baro and taken off the
measured elevation (a new Boolean parameter and a new output), and the glideslope capture
path's time constant 0.65 of the exponential the aircraft is on at capture (floor 3 s): seed 1
lands 392.5 m past the GPIP at 0.605 m/s instead of 394.5 m at 0.611 m/s.
The autopilot's for issue 11 item 4 (branch `s21-longland`, docs/autopilot.md 8.8): the
final segment's long-landing protection (thrust to idle, a steeper ramp, a nose-down share once
the predicted touchdown passes 480 m past the GPIP); the default landing does not trigger it
and its touchdown is unchanged.
The wind's, the sensors' and the autopilot's for issue 15 (session 21, round 2), code changed,
outputs not: the sensors read their per-sample noise and jitter from blocks of 128 samples
(the same values), MlsGeometry's x_e, y_e, z_e are attributes made once (steepland/runtime/mls.py,
bundled in the sensors and the autopilot), the turbulence's design-grid clamps are written out.
benchmarks/wind_sensors_step.py --baseline c046804: 0 values differ; the touchdown unchanged.
The autopilot's for issue 15 (session 21, round 3), code changed, outputs not: the ground-effect
model skipped above the CG height where no attitude reaches its tables (one comparison a state),
the flare's forcing from the state's memo, the elevation-bias fit on locals and its constants
made once: benchmarks/autopilot_step.py --baseline 9efc194: 0 values differ; the touchdown unchanged.
The autopilot's for issue 15 (session 22), code changed, outputs not: the localizer capture
path's tail start made once per capture, the throttle lever once per state (benchmarks/
autopilot_step.py --baseline e2e1ea4: 0 values differ); the touchdown unchanged.
The autopilot's and the touchdown re-recorded for a deliberate change of rounding only (issue
15, session 22): eq 109's fused product takes the desired path's zeta = zdot - A z folded into
its gain matrix (Autopilot._fused_law) instead of forming zeta first. The old pin was time
110.34697372090591, x_rwy 397.17684905300996, y_rwy 0.219987555503979, sink_rate
0.6701232921929199, theta 0.1065745837352006, phi 0.03471124399332735, psi
0.007380851423701195: x_rwy moved by 1.1e-12 m, every other value by less than 1e-13
(tests/test_filter_fusion.py bounds the difference over a whole landing).
Again for the filters' usual measurement update (every channel valid, none rejected by the
gate) as one product for nu and X- (filters.py): the pin before was time 110.34697372090585,
x_rwy 397.1768490530089, y_rwy 0.2199875555039709, sink_rate 0.6701232921929181, theta
0.1065745837352003, phi 0.034711243993327756, psi 0.007380851423701201; against main's
(e2e1ea4) above, x_rwy moved by 1.3e-12 m, y_rwy by 4.2e-13 m, the others by less than 4e-13.
The autopilot's for issue 11 items 2-3 (branch `s22-sink`, docs/autopilot.md 8.11): the flare's
model-lift feed-forward takes its own low-pass, flare_ground_effect_time_constant_s, set to the
1 s it had; the touchdown unchanged.
The autopilot's for issue 11 item 4 (session 22, branch `s22-tdloop`): the final segment's
touchdown-point loop (flare_control.steer_final and its three constants in the gains,
docs/autopilot.md 8.10); it does not act in the default landing: the touchdown unchanged.
The autopilot's for issue 15 (session 22, second round, branch `s22b-speed`), code changed,
outputs not: Kinematics.eta_and_velocity reads its constants as floats of one tuple and forms
sf st, cf st and 1 + u' once; the capture solve skips the first pass's cos/sin of 0 and clips
without min/max; the step's state memo is searched newest first. benchmarks/autopilot_step.py
--baseline 0aecef7: 0 of 58,671 output values differ; the touchdown unchanged.
A deliberate change to an FMU's model code, data or interface changes its digest: re-record it
with the commands above and say why in the commit.
The autopilot's and the landing re-recorded for issue 11's decrab law (branch `s22-lateral`,
docs/autopilot.md 7.10: the gains file's lateral.law_decrab flown from the decrab on): seed 1
lands 397.6 m past the GPIP instead of 397.2 m, 0.668 instead of 0.670 m/s.
The autopilot's for issue 11 items 3-4 (session 23, branch `s23-long`, docs/autopilot.md 8.10):
the air-path pitch rate's wind signal (steady part, low-pass) and the speed floor's
persistence, three constants in the gains, all off: the touchdown unchanged.
The aircraft's for issue 12 (session 24, branch `s24-md11`): the first contact with the runway
plane is that of a main gear, the nose gear or the CG (vehicle.CONTACT_*), recorded with two new
outputs, td_speed and the Integer td_contact (docs/aircraft.md, "Ground contact"). The pin gains
those two keys (speed and contact 1, a main gear); its seven values before are unchanged to the
last digit. The autopilot's for the same branch: the Boolean parameter altitude_hold_while_armed
(default false; with hold_while_armed, ALT hold from the heading hold's start): the touchdown
unchanged.
The autopilot's and the landing re-recorded for issue 11 item 5 (session 24, branch `s24-loc`,
docs/autopilot.md 7.12: the localizer capture path re-planned from the estimates once per time
constant from 5 to 14 tau): seed 1 lands 397.43 m past the GPIP instead of 397.53 m, at 0.673
instead of 0.669 m/s; the pin before was time 110.35203680102705, x_rwy 397.52952294051, y_rwy
0.078122095913391, sink_rate 0.6685270297786348.
The autopilot's for issue 11 item 2 (session 24, branch `s24-sink`, docs/autopilot.md 8.12): the
landing's margins for the turbulence measured on the glideslope (turbulence_level.py, optional
gains keys, absent: off): the gains file and the touchdown unchanged.
The autopilot's for issue 11 (session 24, branch `s24-nose`, docs/autopilot.md 8.13): the final
segment's pitch-attitude floor (flare_control.pitch_floor, four new gains keys, its gain 0: off):
the touchdown unchanged.
The autopilot's for issue 12 (session 25, branch `s25-md11`, docs/autopilot.md 7.15): the
glideslope capture path's acceleration bounded (guidance.capture_plan) and the longitudinal
law's first elevator command beyond the stops continued from the one before (a decaying offset):
neither acts in the default landing, the touchdown unchanged.
The autopilot's and the landing re-recorded for issue 11 item 5 (session 25, branch `s25-loc`,
docs/autopilot.md 7.13: the gains file's lateral.law_track, a tighter offset, flown from 8
capture time constants after the capture to the decrab, the capture path re-planned up to then
only): seed 1 lands 397.42 m past the GPIP instead of 397.43 m, at 0.669 instead of 0.673 m/s;
the pin before was time 110.36960472009306, x_rwy 397.4254135759551, y_rwy 0.07612085169283386,
sink_rate 0.6727698398363868, theta 0.10660910605594157, phi 0.033353220487197736, psi
0.007755833985149527, speed 57.443040784214475.
The aircraft's for session 26 (branch `s26-tidy`): Vehicle.ground_speed_3d renamed
speed_relative_to_runway and its docstring and Touchdown's say what td_speed is (the CG's
speed relative to the runway, vertical included, not the ground speed): renames/refactor only,
touchdown unchanged.
Re-recorded for the flare's pitch-attitude ceiling (branch `s26-b7long`, docs/autopilot.md
sec. 8.19, on by default): the autopilot digest for the new code and gains; the ceiling
never acts in the default landing (in process bit for bit with it on and off), and the touchdown
moves by 4e-8 m only, as main's own system does on this machine (the gains file is main's with the
ceiling's five entries added; this machine's `steepland design` differs from it in the last digits,
and main's build here lands 397.4189943128155 m against its pin 397.41899434855094 m): the pins
are this machine's test build's.
The autopilot's for issue 12 (session 26, md11): a new optional flare entry,
`flare_throttle_advance_max_dps` (FlareControl.throttle_rate; absent from both design files, the
law's rate as before): the FMU's source changed, not its gains or its landing.
Re-recorded in session 26 (s26-gs, docs/autopilot.md 7.16): the glideslope track law
([longitudinal.track_weights] h_m 0.75, [guidance] gs_track_law_time 3) is on by default, so the
autopilot digest and the default landing changed; the pin before was time 110.35180364267903,
x_rwy 397.41899434855094, y_rwy 0.008374218616058901, sink_rate 0.6687186125400446, theta
0.10646255607211742, phi 0.033378496979841805, psi 0.007900506651055374, speed 57.46250731557923.
The autopilot's digest re-recorded for session 26's head-wind entries (branch `s26-tsd`,
docs/autopilot.md 8.20: the flare integral's gust hold, the aim point's and the final
segment's head-wind shifts, all off): the default landing is main's bit for bit (flown side by
side), the touchdown pin not re-recorded.
The autopilot's for issue 11 item 2 (session 26, branch `s26-sink`, docs/autopilot.md 8.18
round 2): the optional [guidance] keys flare_ground_effect_lag_gear_height and
flare_ground_effect_lag_runway_s (absent from the gains file: off); the touchdown unchanged
(on one machine, main's sources and these gave the same repr of the default landing, the
committed gains file's build and the freshly designed one's).
The autopilot digest and the landing re-recorded for the session-26 merge's flare setting (docs/
autopilot.md sec. 8.20, "On by default"): the air-path pitch rate with the flare integral's gust
hold above the path, on for the B-737 (the MD-11's design file keeps both off; its default landing
unchanged to the byte): seed 1 lands 396.74 m past the GPIP instead of 397.62 m, at 0.673 instead
of 0.675 m/s; the pin before was time 110.35162606496498, x_rwy 397.6187520281159, y_rwy
0.006294332593104906, sink_rate 0.6748709449448631, theta 0.10521191353707027, phi
0.03341189734787442, psi 0.007851311152853232, speed 57.59739421584245.
The autopilot's for issue 12 item 2 (session 26, branch `s26-md11pc`, docs/md11-data.md
"Session 26 ... md11pc"): the optional [guidance] key flare_turbulence_gust_share
(turbulence_level.py; absent from the B-737's gains file: off, so the default landing is
unchanged); the touchdown pin not re-recorded.
"""

from __future__ import annotations

import hashlib
import math
import re
import zipfile
from pathlib import Path

import pytest

import steepland
from steepland.runtime.slave import LAYER_FILE

SOURCE_DIGESTS = {
    "aircraft": "18179453c8e4215a8bfa52353d2caf524e3d49ee102fd088d0f8ab35187be0f3",
    "autopilot": "4f9489ff0f35c76cd5e1e944bd85cf316e7637b7e17bca5680b8028d989dde2d",
    "mls_sensors": "d0766897466f3e5cf7be16761906365563f264e125eec58aedf7588f9bc30e0d",
    "wind": "edcfbb8c85ca192c2a5e9f7965ea55927f6bf552b32733317db35212cc2058c3",
}

#: touchdown of the default landing, seed 1, 120 s limit
DEFAULT_TOUCHDOWN = {
    "time": 110.33558640251391,
    "x_rwy": 396.7401272761742,
    "y_rwy": 0.006303647981259173,
    "sink_rate": 0.6730351607374265,
    "theta": 0.10515259208122403,
    "phi": 0.033467899494882825,
    "psi": 0.007869154988270146,
    "speed": 57.61617106162694,
    "contact": 1.0,
}


def archive_digest(fmu: str | Path) -> str:
    h = hashlib.sha256()
    with zipfile.ZipFile(fmu) as z:
        for name in sorted(z.namelist()):
            if name.startswith("binaries/") or name.endswith(LAYER_FILE):
                continue
            content = z.read(name)
            if name == "modelDescription.xml":
                content = re.sub(rb'guid="\{[0-9a-f-]+\}"', b'guid=""', content, count=1)
            h.update(name.encode() + b"\0" + content + b"\0")
    return h.hexdigest()


@pytest.mark.parametrize("name", sorted(SOURCE_DIGESTS))
def test_fmu_contents_are_the_recorded_ones(built_fmu, name):
    digest = archive_digest(built_fmu(name))
    assert digest == SOURCE_DIGESTS[name], f"{name}: contents changed, digest now {digest}"


#: the touchdown's tolerance against a pin recorded on another machine (module docstring):
#: 60x the largest relative difference measured (psi), 1/1600 of the smallest behavioural
#: change re-recorded (x_rwy 6.4e-3 m, 1.6e-5 relative, session 23)
TOUCHDOWN_REL_TOL, TOUCHDOWN_ABS_TOL = 1e-8, 1e-9


def touchdown_differences(touchdown: dict, pin: dict) -> dict:
    """The values of touchdown that are not pin's to cross-machine rounding (all keys kept)."""
    assert touchdown.keys() == pin.keys(), (sorted(touchdown), sorted(pin))
    return {k: (v, pin[k]) for k, v in touchdown.items()
            if not math.isclose(v, pin[k], rel_tol=TOUCHDOWN_REL_TOL, abs_tol=TOUCHDOWN_ABS_TOL)}


def test_default_landing_touches_down_where_recorded(system_ssp):
    touchdown = steepland.fly("default", ssp=system_ssp).touchdown
    assert not touchdown_differences(touchdown, DEFAULT_TOUCHDOWN), f"touchdown now {touchdown!r}"
