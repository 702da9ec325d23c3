"""Run a steepland .ssp in libcosim (libcosimpy), an independent master, for comparison.

`python -m steepland.cosim.crosscheck SSP OUT.npz STOP [SCENARIO]` runs libcosim in its own
process (a crash there cannot take the caller with it) and saves every output of every
component after every base step, named component.variable, plus `time`.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np

STEP_NS = 50_000_000


def libcosim_execution(ssp: str | Path, scenario: dict | None = None):
    """A libcosim execution of the .ssp with the parameters our master would apply,
    and, per slave, its index and its output variables by type."""
    from libcosimpy.CosimEnums import CosimVariableCausality, CosimVariableType
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level

    from .master import Master

    log_output_level(CosimLogLevel.WARNING)
    with Master(ssp, scenario) as m:
        parameters = {k: v for k, (_, v) in m.parameters.items()}
    ex = CosimExecution.from_ssp_file(str(ssp), step_size=STEP_NS)
    slaves = {}
    for info in ex.slave_infos():
        name, index = info.name.decode(), info.index
        variables = {v.name.decode(): v for v in ex.slave_variables(index)}
        for key, value in parameters.items():
            comp, _, var = key.partition(".")
            if comp != name:
                continue
            v = variables[var]
            if v.type == CosimVariableType.REAL.value:
                ex.real_initial_value(index, v.reference, float(value))
            elif v.type == CosimVariableType.INTEGER.value:
                ex.integer_initial_value(index, v.reference, int(value))
            elif v.type == CosimVariableType.BOOLEAN.value:
                ex.boolean_initial_value(index, v.reference, bool(value))
        outs = [v for v in variables.values() if v.causality == CosimVariableCausality.OUTPUT.value]
        slaves[name] = (index, {
            "real": [v for v in outs if v.type == CosimVariableType.REAL.value],
            "int": [v for v in outs if v.type == CosimVariableType.INTEGER.value],
            "bool": [v for v in outs if v.type == CosimVariableType.BOOLEAN.value]})
    return ex, slaves


def run_libcosim(ssp: str | Path, stop_time: float, scenario: dict | None = None) -> dict[str, np.ndarray]:
    from libcosimpy.CosimObserver import CosimObserver

    ex, slaves = libcosim_execution(ssp, scenario)
    observer = CosimObserver.create_last_value()
    ex.add_observer(observer)
    n = round(stop_time * 1e9 / STEP_NS)
    rows: dict[str, list] = {"time": []}
    for k in range(n):
        if not ex.step(1):
            raise RuntimeError(f"libcosim failed at step {k}")
        rows["time"].append((k + 1) * STEP_NS / 1e9)
        for name, (index, o) in slaves.items():
            for kind, getter in (("real", observer.last_real_values), ("int", observer.last_integer_values),
                                 ("bool", observer.last_boolean_values)):
                if not o[kind]:
                    continue
                values = getter(index, [v.reference for v in o[kind]])
                for v, x in zip(o[kind], values):
                    rows.setdefault(f"{name}.{v.name.decode()}", []).append(float(x))
    return {k: np.array(v) for k, v in rows.items()}


def run_libcosim_in_subprocess(ssp: str | Path, stop_time: float, out: str | Path,
                               scenario: str | Path | None = None, timeout: float = 600) -> dict[str, np.ndarray]:
    return run_in_subprocess("steepland.cosim.crosscheck", "libcosim", ssp, stop_time, out, scenario, timeout)


def run_in_subprocess(module: str, label: str, ssp: str | Path, stop_time: float, out: str | Path,
                      scenario: str | Path | None = None, timeout: float = 600,
                      env: dict | None = None) -> dict[str, np.ndarray]:
    """`python -m module SSP OUT.npz STOP [SCENARIO]` (a master that may crash runs in a
    process of its own) and its recorded signals."""
    cmd = [sys.executable, "-m", module, str(ssp), str(out), repr(stop_time)]
    if scenario is not None:
        cmd.append(str(scenario))
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, env=env)
    if res.returncode != 0:
        raise RuntimeError(f"{label} run failed ({res.returncode}):\n{res.stderr[-4000:]}")
    with np.load(out) as z:
        return {k: z[k] for k in z.files}


def run_and_save(run, argv: list[str], read=None) -> int:
    """The command line of run_in_subprocess: run(ssp, stop, read(SCENARIO)) saved to
    OUT.npz; read defaults to steepland.cosim.master.read_scenario."""
    ssp, out, stop = argv[0], argv[1], float(argv[2])
    scenario = None
    if len(argv) > 3:
        if read is None:
            from .master import read_scenario as read
        scenario = read(argv[3])
    np.savez(Path(out), **run(ssp, stop, scenario))
    return 0


if __name__ == "__main__":
    sys.exit(run_and_save(run_libcosim, sys.argv[1:]))
