"""This checkout's master against an older checkout's, bit for bit, over full approaches.

    .venv/bin/python benchmarks/compare_masters.py DIR [--ssp build/steepland.ssp]

DIR holds the older steepland package (e.g. `git archive main steepland | tar -x -C DIR`),
loaded under another name in this process. Each scenario and seed is flown to touchdown
by both masters, once recording every output and once recording what a campaign run
records, and every column is compared bit for bit (NaN equals NaN, -0.0 differs from
0.0). A companion to the speed benchmarks: a faster master must give the same numbers.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from steepland.campaign.runner import RECORD
from steepland.commands.bench import cosim_module, load_package
from steepland.cosim.flight import resolve_scenario, seeded
from steepland.cosim.master import Master

CASES = [("default", 1), ("table2_03", 7), ("table2_14", 2), ("table2_19", 4), ("fig16_quartering_high", 9)]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("baseline", help="folder holding the older steepland package")
    ap.add_argument("--ssp", default="build/steepland.ssp")
    args = ap.parse_args()
    old = cosim_module(load_package(Path(args.baseline), "steepland_baseline"), "master")
    differing = 0
    for scenario, seed in CASES:
        values = resolve_scenario(scenario, args.ssp)
        with Master(args.ssp, {}) as m:
            values = seeded(values, seed, m.components)
        for label, record in (("all", None), ("campaign", RECORD)):
            with old.Master(args.ssp, values) as m:
                a = m.run(400.0, record=record)
            with Master(args.ssp, values) as m:
                b = m.run(400.0, record=record)
            same_layout = list(a.keys()) == list(b.keys()) and np.array_equal(a.time, b.time)
            bad = [k for k in a.keys() if k not in b.keys() or
                   not np.array_equal(a[k].view(np.int64), b[k].view(np.int64))] if same_layout else ["layout"]
            differing += len(bad)
            print(f"{scenario} seed {seed}, recording {label}: {len(a.time) - 1} steps, landed "
                  f"{bool(a['aircraft.touchdown'][-1])}, {len(a.keys())} columns, differing: {bad or 'none'}")
    print("bit for bit identical" if not differing else f"{differing} columns differ")
    return 1 if differing else 0


if __name__ == "__main__":
    sys.exit(main())
