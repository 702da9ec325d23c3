"""The steepland command line."""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path


class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Show each option's default, unless its help says it or there is none to show."""

    def _get_help_string(self, action):
        if action.default is None or action.default is False or "(default:" in (action.help or ""):
            return action.help
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """Shows defaults in --help, and reports a usage error in one line (exit 2)."""

    def __init__(self, *args, **kwargs):
        kwargs.setdefault("formatter_class", _HelpFormatter)
        super().__init__(*args, **kwargs)
        # accepted before or after the command; SUPPRESS: a command's parser leaves the main one's value
        self.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                          help="on an error, show the Python traceback")

    def error(self, message):
        self.exit(2, f"{self.prog}: {message} (see {self.prog} --help)\n")


def _seconds(text: str) -> float:
    """A positive, finite number of seconds (argparse type)."""
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive finite number of seconds")
    return value


def _count(text: str) -> int:
    """A positive integer (argparse type)."""
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"{text!r} is not a positive integer")
    return value


def _cmd_build(args) -> int:
    from ..fmi.builder import available_fmus, build_all
    if args.aircraft:   # one data file drives the four FMUs and the system
        from .aircraft_build import build_aircraft
        if args.fmu:
            print("steepland build: --aircraft builds all four FMUs; leave out --fmu", file=sys.stderr)
            return 2
        try:
            for path in build_aircraft(args.aircraft, Path(args.dest) if args.dest else None):
                print(f"built {path}")
        except ValueError as exc:    # bad data file or a design that cannot be stabilized
            if args.debug:
                raise
            print(f"steepland build: {exc}", file=sys.stderr)
            return 2
        return 0
    args.dest = args.dest or "build"
    names = args.fmu or None
    unknown = [n for n in names or [] if n not in available_fmus()]
    if unknown:
        print(f"steepland build: unknown FMU {', '.join(unknown)}; known: {', '.join(available_fmus())}",
              file=sys.stderr)
        return 2
    dest = Path(args.dest)
    dest.mkdir(parents=True, exist_ok=True)
    data = {}
    if names is None or "autopilot" in names:   # the autopilot ships the gains designed now, kept in DEST
        from ..design import GAINS_FILE, run_design, write_gains
        gains_path = write_gains(run_design(), dest / GAINS_FILE)
        data["autopilot"] = {GAINS_FILE: gains_path.read_bytes()}
        print(f"designed {gains_path}")
    for path in build_all(dest, names, data):
        print(f"built {path}")
    if not names:
        from ..ssp.system_build import build_system
        print(f"built {build_system(dest, Path(args.ssp_dir) if args.ssp_dir else None)}")
    return 0


def _cmd_aircraft(args) -> int:
    from .aircraft_build import aircraft_main
    return aircraft_main(args)


def _cmd_handover(args) -> int:
    from .handover import handover_main
    return handover_main(args)


def _cmd_design(args) -> int:
    from ..design import GAINS_FILE, GAINS_PATH
    from ..design import main as design_main
    if args.output is None and not GAINS_PATH.parent.is_dir():   # installed, not a checkout
        args.output = GAINS_FILE   # the current folder: never into the installed package
    return design_main(args)


def _cmd_trim(args) -> int:
    from .trim_report import print_trim
    return print_trim(args)


def _cmd_modes(args) -> int:
    from .modes_report import print_modes
    return print_modes(args)


def _cmd_hands_off(args) -> int:
    from .hands_off import main as hands_off_main
    return hands_off_main(args)


def _cmd_fly(args) -> int:
    from .fly_command import fly_main
    return fly_main(args)


def _cmd_scenarios(args) -> int:
    from .fly_command import scenarios_main
    return scenarios_main(args)


def _cmd_table2(args) -> int:
    from .fly_command import table2_main
    return table2_main(args)


def _cmd_bench(args) -> int:
    from .bench import main as bench_main
    return bench_main(args)


def build_parser() -> argparse.ArgumentParser:
    from .. import __version__
    from ..cosim.flight import DEFAULT_SEED, DEFAULT_STOP_TIME
    parser = _Parser(prog="steepland", description=__doc__)
    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    parser.set_defaults(debug=False)
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("build", help="build every FMU and the system into build/ (or DEST)",
                       description="Design the autopilot and build the four FMUs and the system archive "
                                   "DEST/steepland.ssp; nothing is written outside DEST.")
    p.add_argument("dest", nargs="?", default=None,
                   help="output folder; with --aircraft build/NAME (default: build)")
    p.add_argument("--fmu", action="append", help="build only this FMU (repeatable)")
    p.add_argument("--aircraft", metavar="NAME|FILE",
                   help="build the four FMUs and the system for this aircraft data set "
                        "(`steepland aircraft` lists them) or data file")
    p.add_argument("--ssp-dir", help="also write the system's .ssd and .ssv files here (in a checkout, "
                                     "`--ssp-dir ssp` refreshes the committed copy)")
    p.set_defaults(func=_cmd_build)

    p = sub.add_parser("aircraft", help="list the aircraft data sets (name first, one per line)")
    p.set_defaults(func=_cmd_aircraft)

    p = sub.add_parser("handover", help="write the autopilot FMU for a partner, with its hand-over notes, "
                                        "the sensor FMU, cross-check files and an fmpy example")
    p.add_argument("dest", help="output folder")
    p.add_argument("--aircraft", default="b737", help="aircraft data set or data file the autopilot is for")
    p.set_defaults(func=_cmd_handover)

    p = sub.add_parser("design", help="design the autopilot's filters and control law (writes its gains)")
    p.add_argument("--config", help="design configuration (default: steepland/data/autopilot_design.toml)")
    p.add_argument("--output", help="gains file (default: fmus/autopilot/autopilot_gains.json in a source "
                                    "checkout, else autopilot_gains.json in the current folder)")
    p.add_argument("--report", action="store_true", help="print eigenvalues and stability margins")
    p.set_defaults(func=_cmd_design)

    p = sub.add_parser("trim", help="trim the nonlinear B-737 and print the trim")
    p.add_argument("--airspeed", type=float, default=61.73, help="true airspeed, m/s")
    p.add_argument("--gamma-deg", type=float, default=-6.0, help="flight-path angle, degrees")
    p.set_defaults(func=_cmd_trim)

    p = sub.add_parser("modes", help="print the modes of the linear models")
    p.add_argument("--airspeed", type=float, default=61.73, help="true airspeed, m/s")
    p.add_argument("--gamma-deg", type=float, default=-6.0, help="flight-path angle, degrees")
    p.set_defaults(func=_cmd_modes)

    p = sub.add_parser("hands-off", help="fly the trimmed aircraft FMU hands-off and print a summary")
    p.add_argument("--duration", type=float, default=60.0, help="seconds to fly")
    p.add_argument("--build-dir", default="build",
                   help="where the aircraft FMU is (the B-737's is built if missing; build/md11: the MD-11's)")
    p.set_defaults(func=_cmd_hands_off)

    p = sub.add_parser("fly", help="fly one landing, print the touchdown, plot it")
    p.add_argument("scenario", nargs="?", default="default",
                   help="scenario name (`steepland scenarios` lists them), or a .ssv/.toml file")
    p.add_argument("--seed", type=int, default=DEFAULT_SEED, help="seed of every random source")
    p.add_argument("--ssp", default="build/steepland.ssp",
                   help="system archive (built if missing, when it is the default one)")
    p.add_argument("--stop", type=_seconds, default=DEFAULT_STOP_TIME, help="time limit, s")
    p.add_argument("--out", default="results", help="folder for the PNG and CSV")
    p.add_argument("--parquet", action="store_true", help="also write Parquet")
    p.set_defaults(func=_cmd_fly)

    p = sub.add_parser("scenarios", help="list the scenarios of the system archive, with their descriptions")
    p.add_argument("--ssp", default="build/steepland.ssp",
                   help="system archive (built if missing, when it is the default one)")
    p.set_defaults(func=_cmd_scenarios)

    p = sub.add_parser("table2", help="the paper's 20 Table 2 conditions beside the paper's figures")
    p.add_argument("--seeds", type=_count, default=1, help="seeds per condition")
    p.add_argument("--ssp", default="build/steepland.ssp",
                   help="system archive (built if missing, when it is the default one)")
    p.add_argument("--stop", type=_seconds, default=DEFAULT_STOP_TIME, help="time limit per landing, s")
    p.add_argument("--out", default="results", help="folder for table2.md, table2.csv and its units")
    p.set_defaults(func=_cmd_table2)

    p = sub.add_parser("bench", help="time one approach through our master, in-process, libcosim, "
                                     "fmpy.ssp.simulate_ssp")
    p.add_argument("--ssp", default="build/steepland.ssp", help="system archive")
    p.add_argument("--scenario", default="default", help="scenario name or file")
    p.add_argument("--stop", type=float, default=100.0, help="simulated seconds")
    p.add_argument("--repeat", type=int, default=5, help="runs per master, interleaved (min and median shown)")
    p.add_argument("--no-libcosim", action="store_true", help="skip libcosim")
    p.add_argument("--baseline", help="also time the masters of the steepland package in this folder "
                                      "(an older checkout), in the same run")
    p.set_defaults(func=_cmd_bench)

    from ..campaign.cli import (
        add_parser as add_campaign_parser,  # `steepland campaign run|report`
    )
    add_campaign_parser(sub)

    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    from ..cosim.master import MasterError
    from ..ssp.archive import ArchiveError
    try:
        return args.func(args)
    except (MasterError, ArchiveError) as exc:
        if args.debug:
            raise
        # one line: the message names the file, the key and the value
        print(f"steepland {args.command}: {' '.join(str(exc).split())}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
