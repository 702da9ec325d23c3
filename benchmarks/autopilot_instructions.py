"""Instructions per autopilot step (valgrind's callgrind), which the machine's load cannot move.

    .venv/bin/python benchmarks/autopilot_instructions.py [--baseline REV]

Flies the default landing (seed 1) in-process and keeps its autopilot inputs (in a temporary
JSON file), then runs itself under ``valgrind --tool=callgrind`` twice per tree (this tree's
fmus/autopilot and, with ``--baseline REV``, the one at git revision REV, as
benchmarks/autopilot_step.py loads it), replaying the inputs into one `Autopilot` core 0 and 2
times; the difference of the two runs' totals over the replayed steps is the cost of a step.
The landing is flown outside valgrind: under it (valgrind 3.19 here) the closed loop went to
NaN. The children run with one OpenBLAS/OpenMP thread, PYTHONHASHSEED=0 and, where it exists,
``setarch -R`` (benchmarks/callgrind_run.py says why): without them the same tree counted up to
1.4 k instructions a step apart. About a minute a run; nothing is asserted.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from callgrind_run import counted_command

REPLAYS = 2


def child(rev: str, replays: int, recorded: str) -> None:
    """The run valgrind counts: the recorded landing's inputs replayed `replays` times."""
    import importlib

    from revision import package_at

    from steepland_autopilot.autopilot import load_gains

    if rev == "tree":
        from steepland_autopilot.autopilot import Autopilot
    else:
        name = package_at(rev, "fmus/autopilot", "steepland_autopilot_baseline", (".py", ".json"))
        Autopilot = importlib.import_module(f"{name}.autopilot").Autopilot
    with open(recorded) as f:
        rec = json.load(f)
    params, inputs = rec["params"], rec["inputs"]
    ap = Autopilot(load_gains(), params)
    for _ in range(replays):
        ap.reset()
        for t, m in inputs:
            ap.step(t, m)
    print(f"steps {len(inputs)}")


def record(path: Path) -> None:
    """The default landing's autopilot parameters and inputs, as JSON."""
    from steepland.cosim.closed_loop import Scenario, fly

    scn = Scenario(seed=1, sensor_seed=1)
    run = fly(scn)
    params = {"outputs_at_step_end": scn.hold_autopilot_outputs, **scn.autopilot_params}
    path.write_text(json.dumps({"params": params, "inputs": [(t, dict(m)) for t, m in run.ap_inputs]}))


def counted(rev: str, replays: int, recorded: Path) -> tuple[int, int]:
    """(instructions of the whole run, autopilot steps per replay)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / "callgrind.out"
        cmd, env = counted_command(["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}",
                                    sys.executable, __file__, "--child", rev, str(replays), str(recorded)])
        r = subprocess.run(cmd, capture_output=True, text=True, env=env)
        if r.returncode != 0:
            raise SystemExit(f"valgrind run of {rev} failed:\n{r.stderr[-2000:]}")
        total = int(re.search(r"^summary: (\d+)", out.read_text(), re.M).group(1))
    return total, int(re.search(r"steps (\d+)", r.stdout).group(1))


def main() -> None:
    if len(sys.argv) == 5 and sys.argv[1] == "--child":
        child(sys.argv[2], int(sys.argv[3]), sys.argv[4])
        return
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", metavar="REV", help="also count fmus/autopilot at git revision REV")
    args = ap.parse_args()
    trees = ([args.baseline] if args.baseline else []) + ["tree"]
    per_step = {}
    with tempfile.TemporaryDirectory() as tmp:
        recorded = Path(tmp) / "landing.json"
        record(recorded)
        for rev in trees:
            (n0, steps), (n2, _) = counted(rev, 0, recorded), counted(rev, REPLAYS, recorded)
            per_step[rev] = (n2 - n0) / (REPLAYS * steps)
            print(f"{'this tree' if rev == 'tree' else rev[:10]:<14}{per_step[rev]:12,.0f} instructions per "
                  f"10 Hz step ({steps} steps replayed {REPLAYS} times)")
    if args.baseline:
        print(f"ratio (this tree / {args.baseline[:10]}): {per_step['tree'] / per_step[args.baseline]:.3f}")


if __name__ == "__main__":
    main()
