"""Run a steepland .ssp in Ecos (ecospy), a third, independent master, for comparison.

`python -m steepland.cosim.ecos_run SSP OUT.npz STOP [SCENARIO_NAME]` runs Ecos in its own
process (its library needs libtbb.so.12 from the tbb wheel, found through
LD_LIBRARY_PATH, which must be set before the process starts) and saves every Real output
of every component after every base step, named component.variable, plus `time`.

Ecos reads only component-level ssd:ParameterBindings and chooses them by the name of
their ssv:ParameterSet (it ignores the system-level binding). `steepland build` binds
every scenario to each component it sets as a set named after the scenario, so the
scenario is chosen with `init(parameter_set=name)`, from the archive alone.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

from .crosscheck import run_and_save, run_in_subprocess

STEP = 0.05


def run_ecos(ssp: str | Path, stop_time: float, scenario: str | None = None) -> dict[str, np.ndarray]:
    """scenario: the name of a parameter set in the .ssd (None: the FMUs' start values)."""
    from ecospy import EcosSimulation

    from .master import Master

    with Master(ssp) as m:
        outputs = [f"{c.name}::{v.name}" for c in m.components.values() for v in c.md.modelVariables
                   if v.causality == "output" and v.type == "Real"]
    rows: dict[str, list] = {"time": []}
    with EcosSimulation(ssp_path=str(ssp), step_size=STEP) as sim:
        sim.init(parameter_set=scenario)
        for _ in range(round(stop_time / STEP)):
            sim.step()
            rows["time"].append(sim.get_time())
            for ident in outputs:
                rows.setdefault(ident.replace("::", "."), []).append(sim.get_real(ident))
    return {k: np.array(v) for k, v in rows.items()}


def run_ecos_in_subprocess(ssp: str | Path, stop_time: float, out: str | Path,
                           scenario: str | None = None, timeout: float = 600) -> dict[str, np.ndarray]:
    env = dict(os.environ)
    lib = str(Path(sys.prefix) / "lib")  # where the tbb wheel puts libtbb.so.12
    env["LD_LIBRARY_PATH"] = lib + (os.pathsep + env["LD_LIBRARY_PATH"] if env.get("LD_LIBRARY_PATH") else "")
    return run_in_subprocess("steepland.cosim.ecos_run", "Ecos", ssp, stop_time, out, scenario, timeout, env)


if __name__ == "__main__":
    sys.exit(run_and_save(run_ecos, sys.argv[1:], read=str))
