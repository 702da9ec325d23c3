"""Instructions per base step, counted by valgrind (callgrind): a figure other jobs cannot move.

    .venv/bin/python benchmarks/instructions.py [--baseline DIR | --baseline-ssp FILE]
                                                [--record all|campaign] [--short 2] [--long 12]

On a shared machine the wall and even the CPU time of a step move by tens of percent
with the other jobs; the number of instructions executed does not. This script runs one
approach (scenario default, seed 1) under `valgrind --tool=callgrind` twice, `--short`
and `--long` seconds, for this checkout's master and, with `--baseline DIR`, for the
steepland package in DIR (an older checkout), or with `--baseline-ssp FILE` for this
checkout's master flying a system built from an older checkout (its FMUs); the difference of the two runs over their
difference in steps is the cost of a step, split by callgrind's inclusive counts into
the FMUs' fmi2DoStep, their fmi2Get*/fmi2Set* (inside the FMU: pythonfmu and the model's
Python get/set), and the rest: the master's loop, the ctypes marshalling of every call,
the value copies and the recording. The four FMUs share one pythonfmu library in the
process, so the FMU calls are summed over the FMUs. The two runs' setups (instantiation,
initialization) differ a little in their counts, which the difference spreads over the
steps: the "other FMI calls" row (0 if the setups cost the same) shows the size of that
error, a few thousand instructions per step with the default 200 steps, ten times more
with 40. Each valgrind run takes one to several minutes; the runs go in parallel. Instructions are not time (cache misses, branches), but
the same work gives the same count; the children run with one OpenBLAS/OpenMP thread,
PYTHONHASHSEED=0 and, where it exists, `setarch -R` so that it does (benchmarks/callgrind_run.py). The split needs pythonfmu's fmi2 functions: a system
whose shim calls the layer directly while stepping (docs/fmu-layer.md, "Direct calls while
stepping") counts its steps' FMU calls in the last row but one, and only the whole step
compares across the two; benchmarks/step_costs.py splits a step by time. This is a
measurement, not a test: nothing is asserted.

No split per FMU (looked at in session 25, on the default system of commit 1342509). The
FMUs' shims do call the layer directly while stepping, and this script then printed 0.0 k for
the doStep and get/set rows and the whole 883.0 k step in "master, ctypes, recording". In the
profile of a 2 s run, callgrind_annotate names one pythonfmu-export.so for all four FMUs (the
first FMU's path), and of the four shims it names only steepland_autopilot.so. No fmi2DoStep
appears under any object: the entry points that ctypes calls count under an unnamed "???"
frame. Below that, the four models' Python runs in the one interpreter's
_PyEval_EvalFrameDefault, which callgrind cannot split by Python module (Python 3.11). So
neither the inclusive counts by object nor those by function separate the FMUs. For the
autopilot alone: benchmarks/autopilot_instructions.py (its step counted in process); for every
FMU by time: benchmarks/step_costs.py.
"""

from __future__ import annotations

import argparse
import collections
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from callgrind_run import counted_command

STEPS_PER_S = 20
_CHILD = """
import importlib, sys
from pathlib import Path
baseline, stop, record = sys.argv[1], float(sys.argv[2]), sys.argv[3]
from steepland.commands.bench import cosim_module, load_package
if baseline:
    pkg = load_package(Path(baseline), "steepland_baseline")
else:
    import steepland as pkg
from steepland.campaign.runner import RECORD
from steepland.cosim.flight import resolve_scenario, seeded
from steepland.cosim.master import Master
ssp = sys.argv[4]
values = resolve_scenario("default", ssp)
with Master(ssp, {}) as m:
    values = seeded(values, 1, m.components)
rec = None if record == "all" else RECORD
master = cosim_module(pkg, "master").Master
for stop_time in (1.0, stop):  # the first run pays the FMUs' first instantiation and imports
    with master(ssp, values) as m:
        m.run(stop_time, stop_on=None, record=rec)
"""
_LINE = re.compile(r"\s*([\d,]+)\s+(?:\([^)]*\)\s+)?(\S.*)$")
_FMI = re.compile(r":(fmi2\w+) \[.*?pythonfmu-export\.so\]")


def counts(out_file: Path) -> tuple[int, dict[str, int]]:
    """Total instructions and the inclusive count of every fmi2 function of the FMUs."""
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", str(out_file)],
                          capture_output=True, text=True, check=True).stdout
    total, per = 0, collections.defaultdict(int)
    for line in text.splitlines():
        m = _LINE.match(line)
        if not m:
            continue
        ir, what = int(m.group(1).replace(",", "")), m.group(2)
        if "PROGRAM TOTALS" in what:
            total = ir
        elif (f := _FMI.search(what)) is not None:
            per[f.group(1)] += ir
    return total, per


def split(total: int, per: dict[str, int]) -> dict[str, int]:
    dostep = per.get("fmi2DoStep", 0)
    io = sum(v for k, v in per.items() if re.fullmatch(r"fmi2(Get|Set)(Real|Integer|Boolean)", k))
    other = sum(per.values()) - dostep - io
    return {"doStep, all FMUs": dostep, "get/set inside the FMUs": io, "other FMI calls": other,
            "master, ctypes, recording": total - dostep - io - other, "whole step": total}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--ssp", default="build/steepland.ssp")
    group = ap.add_mutually_exclusive_group()
    group.add_argument("--baseline", help="a folder holding an older steepland package")
    group.add_argument("--baseline-ssp", help="a system built from an older checkout, flown by this master")
    ap.add_argument("--record", choices=("all", "campaign"), default="all")
    ap.add_argument("--short", type=float, default=2.0)
    ap.add_argument("--long", type=float, default=12.0)
    args = ap.parse_args()
    # column -> (the steepland package's folder, "" for this checkout's; the system flown)
    masters = {"this checkout": ("", args.ssp)}
    if args.baseline:
        masters = {"baseline": (str(Path(args.baseline).resolve()), args.ssp), **masters}
    elif args.baseline_ssp:
        masters = {"baseline": ("", args.baseline_ssp), **masters}
    with tempfile.TemporaryDirectory() as tmp:
        script = Path(tmp) / "child.py"
        script.write_text(_CHILD)
        jobs = {}
        for name, (package, ssp) in masters.items():
            for stop in (args.short, args.long):
                out = Path(tmp) / f"cg.{len(jobs)}"
                cmd, env = counted_command(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                                            sys.executable, str(script), package, str(stop), args.record, ssp])
                jobs[(name, stop)] = (subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                                       env=env), out)
        for (name, stop), (proc, _) in jobs.items():
            if proc.wait() != 0:
                raise SystemExit(f"valgrind run of {name}, {stop} s failed with status {proc.returncode}")
        steps = round((args.long - args.short) * STEPS_PER_S)
        table = {}
        for name in masters:
            short = split(*counts(jobs[(name, args.short)][1]))
            long = split(*counts(jobs[(name, args.long)][1]))
            table[name] = {k: (long[k] - short[k]) / steps for k in long}
    print(f"instructions per 0.05 s base step (thousands), callgrind, scenario default (seed 1), recording "
          f"{args.record}, ({args.long:g} s run - {args.short:g} s run) / {steps} steps")
    print(f"{'':<30}" + "".join(f"{name:>16}" for name in masters))
    for key in next(iter(table.values())):
        print(f"{key:<30}" + "".join(f"{table[n][key] / 1e3:>16.1f}" for n in masters))


if __name__ == "__main__":
    main()
