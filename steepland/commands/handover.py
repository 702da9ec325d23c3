"""`steepland handover DEST [--aircraft NAME]`: the autopilot FMU as a partner gets it.

DEST/steepland_autopilot.fmu carries in its documentation/ folder `handover.md`, written
here from the gains it ships and its own model description, self-contained (no links out
of the folder): the interface with units and signs, which commands are positions and which
rates, the design point and trim, the limits, the engagement conditions, the timing, the
host it needs and the parameters a partner may change without a new design. Beside it:
the FMI cross-check files (the B-737's, from fmus/autopilot/), the sensor FMU the
autopilot's inputs come from, `start.json` (a calm 30 deg intercept for that aircraft) and
`partner_example.py`, which flies the autopilot with fmpy only against any aircraft FMU
with steepland's aircraft interface.
"""

from __future__ import annotations

import json
import math
import re
import shutil
from pathlib import Path

from steepland_autopilot import guidance as gd
from steepland_autopilot.autopilot import HOLD_DELAY

from ..design.pipeline import GAINS_FILE, dumps, gains_dict, run_design
from ..runtime import aircraft_data

HERE = Path(__file__).resolve().parent
AUTOPILOT_DIR = HERE.parents[1] / "fmus" / "autopilot"
CROSS_CHECK = ("steepland_autopilot_in.csv", "steepland_autopilot_ref.csv", "steepland_autopilot_ref.opt")
#: the command outputs: position or rate command, and the sign
COMMANDS = {"aileron_cmd": "position", "elevator_cmd": "position", "rudder_rate_cmd": "rate",
            "stabilizer_rate_cmd": "rate", "throttle_rate_cmd": "rate"}
#: parameters that change the geometry or the schedule, not the design
FREE = ("runway_length", "gpip_from_threshold", "az_antenna_beyond_stop_end", "az_antenna_height",
        "el_antenna_x", "el_antenna_y", "el_antenna_height", "dme_offset_x", "dme_offset_y", "dme_offset_z",
        "decrab_height", "radar_blend_height", "radar_switch_height", "initial_wind_x_est",
        "initial_wind_y_est", "innovation_gate_sigma", "outputs_at_step_end", "gross_weight")


def _deg(x: float) -> str:
    return f"{math.degrees(x):.3f} deg"


def handover_markdown(gains: dict, md, aircraft: str) -> str:
    """The hand-over document for these gains and this model description (fmpy's)."""
    d, ac, gu = gains["design"], gains["aircraft"], gains["guidance"]
    lines = [f"# steepland autopilot FMU: hand-over notes ({aircraft})", "",
             "Everything a partner needs is in this folder and in the FMU. The FMU is an FMI 2.0 "
             "co-simulation FMU (`steepland_autopilot`, GUID " + md.guid + ").", "",
             "## Interface", "",
             "Runway frame: origin at the glide path intercept point (GPIP) on the centerline, x along "
             "the centerline in the landing direction, y right, z down; heights positive up; angles in "
             "rad; SI units. Inputs are measurements (never the true state); commands go to the aircraft.",
             "", "| name | causality | type | unit | command kind | description |", "|---|---|---|---|---|---|"]
    for v in md.modelVariables:
        kind = COMMANDS.get(v.name, "")
        lines.append(f"| `{v.name}` | {v.causality} | {v.type} | {v.unit or ''} | {kind} | {v.description} |")
    lines += ["", "Positions: `aileron_cmd`, `elevator_cmd` (the aircraft's servos follow them). Rates: "
              "`rudder_rate_cmd`, `stabilizer_rate_cmd`, `throttle_rate_cmd` (the aircraft integrates them). "
              "Signs: positive aileron rolls right (right wing down); positive elevator and stabilizer are "
              "nose down; positive rudder yaws the nose left; throttle is a lever angle in rad, up is more "
              "thrust. In the armed mode every command is 0: aileron and elevator at 0, rates 0 (the "
              "aircraft holds its trim).", "",
              "## Design point and trim the gains assume", "",
              "| quantity | value |", "|---|---|",
              f"| aircraft data set | {aircraft} |",
              f"| true airspeed U0 | {d['U0']:.2f} m/s |", f"| flight path gamma0 | {_deg(d['gamma0'])} |",
              f"| angle of attack alpha0 | {_deg(d['alpha0'])} |", f"| pitch theta0 | {_deg(d['theta0'])} |",
              f"| air density | {d['rho']:.4g} kg/m3 |", f"| thrust | {ac['thrust_design']:.0f} N |",
              f"| mass (approach speed U0 at it; `gross_weight` accepted {d['mass_min']:.0f} to "
              f"{d['mass_max']:.0f} kg, U0 sqrt(gross_weight / mass) up to {d['approach_speed_ratio_max']:g} U0) "
              f"| {d['mass']:.0f} kg |",
              f"| stabilizer | {_deg(ac['stabilizer_design'])} |",
              f"| throttle | {_deg(ac['throttle_design'])} above idle |",
              f"| main gear (x, y, z from the CG, body axes) | {', '.join(f'{g:.3f}' for g in ac['gear'])} m |",
              "", "## Limits the autopilot applies to its commands", "", "| command | limit |", "|---|---|",
              f"| aileron | +-{_deg(ac['aileron_max'])} |",
              f"| elevator | {_deg(ac['elevator_min'])} to {_deg(ac['elevator_max'])} |",
              f"| rudder | +-{_deg(ac['rudder_max'])}, rate +-{_deg(ac['rudder_rate_max'])}/s |",
              f"| stabilizer | {_deg(ac['stabilizer_min'])} to {_deg(ac['stabilizer_max'])}, rate "
              f"+-{_deg(ac['stabilizer_rate_max'])}/s |",
              f"| throttle | {_deg(ac['throttle_min'])} to {_deg(ac['throttle_max'])}, rate "
              f"+-{_deg(ac['throttle_rate_max'])}/s |",
              f"| bank in decrab | {_deg(gu['bank_limit'])} |",
              "", "A rate command stops its actuator at the travel limits within one sample.", "",
              "## Engagement", "",
              f"* Localizer capture (eq 111 of the NASA steep-approach paper): engages when |y| <= U0 |r| "
              f"|psi - psi_crab| while the aircraft converges on the centerline, r = {gu['eq111_ratio']:.4f} s "
              f"(a 30 deg intercept engages {d['U0'] * abs(gu['eq111_ratio']) * math.pi / 6:.0f} m from the "
              f"centerline). The 3D law engages with it (vertical mode 1, altitude hold).",
              f"* Glideslope capture: when the height below the glideslope is at most U0 |g| |gamma - "
              f"gamma_gs|, g = {gu['gs_capture_ratio']:.4f} s; at once if true when the localizer engages.",
              f"* Localizer capture path (parameter `localizer_capture_bank`, default "
              f"{math.degrees(gd.LOC_CAPTURE_BANK):.0f} deg): from the capture on, the desired offset decays "
              "from the aircraft's offset and cross-track velocity, starting wings level, with a cross-track "
              "acceleration of at most g tan(localizer_capture_bank); 0 gives the paper's capture (the law "
              "takes the offset and heading error as it finds them). A capture that starts inside its curve "
              "(a cross-track velocity too large for its offset, e.g. engaged on unconverged estimates) "
              f"would cross the centerline at that bank: its path may bank up to "
              f"{math.degrees(gd.LOC_CAPTURE_BANK_MARGIN):.0f} deg more so that it crosses by at most "
              f"{gd.LOC_PATH_CROSSING:.1f} m.",
              f"* Parallel offset approach: with the heading within {math.degrees(gd.PARALLEL_HEADING):.0f} deg "
              f"of the crab heading and 0 < |y| <= {gd.PARALLEL_OFFSET_MAX:.0f} m, the right-hand side of eq 111 "
              f"is about 0 and eq 111 cannot be met. The capture path then engages the localizer "
              f"{HOLD_DELAY:.0f} s after the filters start, with a path bank of at most "
              f"{math.degrees(gd.PARALLEL_CAPTURE_BANK):.0f} deg (the estimates have not converged yet), "
              "and a note in the FMU's log says so. With "
              "`localizer_capture_bank` = 0 there is no path: the localizer stays armed and a warning in the "
              f"log says why. Parallel and farther than {gd.PARALLEL_OFFSET_MAX:.0f} m out, the localizer stays "
              "armed too, with a warning.",
              "* Decrab below the estimated CG height `decrab_height`, flare below `flare_height`, constant "
              "sink rate `touchdown_sink_rate` to touchdown.", "",
              "## Timing", "",
              f"Fixed communication step {d['T']} s. Inputs at doStep(t) are a sensor sample of the aircraft "
              "at t - 0.05 s. `outputs_at_step_end` = true (default): the host passes the outputs on when the "
              "0.1 s step ends (libcosim, steepland's master); false: at the next 0.05 s point. The law "
              "predicts its state over the delay it is told.", "",
              "## Host", "",
              "linux64 binary (a C shim in front of pythonfmu 0.7): the host process needs a Python 3.11 "
              "shared library and numpy importable from it; the FMU records the Python it was built with "
              "(resources/steepland_layer.txt) and the environment variables STEEPLAND_PYTHON and "
              "STEEPLAND_LIBPYTHON override it. No network, no files outside the FMU.", "",
              "## Parameters a partner may change without a new design", "",
              ", ".join(f"`{n}`" for n in FREE) + ": the runway and MLS geometry, heights of the schedule, "
              "initial wind estimates, the innovation gate, the output timing and the gross weight (within the "
              "design's mass range above: the approach speed follows it). `flare_height`, "
              "`touchdown_sink_rate` and `glideslope_angle` change the paths the law follows, not its gains: "
              f"the gains were designed at {_deg(-d['gamma0'])} and {d['U0']:.2f} m/s; another glideslope or "
              "approach speed, another aircraft or other limits need `steepland design` (a new FMU)."
              + _glideslope_note(gains), "",
              "## Files beside the FMU", "",
              "* `steepland_autopilot_in.csv`, `_ref.csv`, `_ref.opt`: FMI cross-check input and reference "
              "(30 s of the B-737's default approach; for another aircraft they are not produced).",
              "* `steepland_mls_sensors.fmu`: the sensor FMU whose outputs are this FMU's inputs.",
              "* `start.json`: a calm 30 deg intercept for this aircraft (aircraft and autopilot parameters).",
              "* `partner_example.py`: `python partner_example.py AIRCRAFT.fmu` flies it (fmpy only).", ""]
    return "\n".join(lines)


def _glideslope_note(gains: dict) -> str:
    """For a design whose glideslope is not the FMU's start value of `glideslope_angle`."""
    from ..glideslope import autopilot_parameters
    gs = autopilot_parameters(gains).get("glideslope_angle")
    return "" if gs is None else (f" Set `glideslope_angle` = {gs!r} rad ({math.degrees(gs):.3g} deg), the "
                                  "design's: its start value is the 6 deg of the B-737's design (`start.json` "
                                  "sets it).")


def start_parameters(gains: dict) -> dict:
    """start.json: the calm 30 deg intercept (fig07_intercept30) for the aircraft of `gains`,
    split by component (the wind FMU is not part of the kit)."""
    from ..ssp.scenarios import ALL, for_aircraft
    values = for_aircraft(ALL["fig07_intercept30"], gains).parameters(gains)
    out: dict[str, dict] = {}
    for key, value in values.items():
        comp, _, name = key.partition(".")
        if comp in ("aircraft", "sensors", "autopilot"):
            out.setdefault(comp, {})[name] = value
    return out


#: a link of the package README into the source tree, [text](target) (an #anchor stays)
_LINK_OUT = re.compile(r"\[([^\]]+)\]\((?!#)[^)]*\)")


def kit_readme(gains: dict, aircraft: str | None) -> str:
    """The autopilot package's README as the kit's documentation/README.md: its links into the
    source tree, which the kit does not have, as plain text; for another aircraft than the
    B-737 (aircraft: its name), a first paragraph saying which design the FMU carries, since
    the README describes the B-737's and the interface's start values are the B-737's."""
    text = (Path(gd.__file__).resolve().parent / "README.md").read_text()
    text = _LINK_OUT.sub(r"\1 (in the steepland source tree, not part of this kit)", text)
    if aircraft is None:
        return text
    from ..glideslope import glideslope_angle
    d, gs = gains["design"], glideslope_angle(gains)
    title, _, rest = text.partition("\n")
    return (f"{title}\n\n**This FMU carries the {aircraft} design**: gains for {d['U0']:.2f} m/s on a "
            f"{math.degrees(gs):.3g} deg glideslope (handover.md, \"Design point and trim\"). The text below "
            f"describes the law as designed for the paper's B-737 on 6 deg; the start values in its tables "
            f"are the FMU interface's, the same for every design: set `glideslope_angle` = {gs!r} rad "
            f"({math.degrees(gs):.3g} deg), as start.json does.\n{rest}")


def handover(dest, aircraft: str = "b737") -> list[Path]:
    """Write the kit into dest; return the files written."""
    from fmpy import read_model_description

    from ..fmi.builder import FMUS, build_fmu
    path = aircraft_data.resolve(aircraft)
    name = aircraft_data.read_meta(path)["aircraft"]
    text = dumps(gains_dict(run_design(aircraft=path)))
    gains = json.loads(text)
    dest = Path(dest)
    dest.mkdir(parents=True, exist_ok=True)
    data = {GAINS_FILE: text.encode()}
    fmu = build_fmu(FMUS["autopilot"], dest, data=data)        # its model description, for the table
    doc = handover_markdown(gains, read_model_description(str(fmu)), name)
    readme = kit_readme(gains, None if path.resolve() == aircraft_data.DEFAULT_PATH.resolve() else name)
    fmu = build_fmu(FMUS["autopilot"], dest, data=data,
                    documentation={"handover.md": doc.encode(), "README.md": readme.encode()})
    written = [fmu, build_fmu(FMUS["mls_sensors"], dest)]
    if path.resolve() == aircraft_data.DEFAULT_PATH.resolve():
        for f in CROSS_CHECK:
            shutil.copyfile(AUTOPILOT_DIR / f, dest / f)
            written.append(dest / f)
    (dest / "start.json").write_text(json.dumps(start_parameters(gains), indent=1, sort_keys=True) + "\n")
    shutil.copyfile(HERE / "partner_example.py", dest / "partner_example.py")
    return written + [dest / "start.json", dest / "partner_example.py"]


def handover_main(args) -> int:
    for p in handover(args.dest, args.aircraft):
        print(f"wrote {p}")
    return 0
