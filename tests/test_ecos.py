"""A third master: Ecos (ecospy) runs build/steepland.ssp with a scenario and agrees with
our master.

Measured (default and fig17_headwind_shear, 10 s): every output of the aircraft, the
wind and the sensors is bit for bit the same at every 0.05 s base step. The autopilot
(0.1 s step, osp:StepSizeHint) is compared at its own communication points: bit for bit
in fig17 (no turbulence); with the default's turbulence its filter estimates differ in
the last digits (largest 9.2e-14 relative; its commands, and so the aircraft, are
identical; the origin was not isolated), hence a relative 1e-12. Between its points Ecos
already reports the outputs of the step in progress, our master and libcosim those of
the last completed step, a difference of reporting, not of coupling. Ecos ignores the .ssd's system-level scenario binding and
chooses the scenario among the component-level parameter sets by its name.
"""

from __future__ import annotations

import importlib.util

import numpy as np
import pytest

from steepland.cosim.ecos_run import run_ecos_in_subprocess
from steepland.cosim.master import Master, read_scenario

# not imported here: its library needs LD_LIBRARY_PATH from the start of the process
if importlib.util.find_spec("ecospy") is None:
    pytest.skip("ecospy is not installed (pip install -e '.[test]')", allow_module_level=True)

STOP = 10.0


@pytest.fixture(scope="module")
def system(built_fmu, tmp_path_factory):
    """(the .ssp as `steepland build` makes it, the folder of its scenario .ssv files)"""
    from pathlib import Path

    from steepland.ssp.system_build import build_system

    build = Path(built_fmu("aircraft")).parent
    for name in ("wind", "mls_sensors", "autopilot"):
        built_fmu(name)
    ssp_dir = tmp_path_factory.mktemp("ecos_ssp")
    return build_system(build, ssp_dir), ssp_dir / "scenarios"


@pytest.mark.parametrize("scenario", ["default", "fig17_headwind_shear"])
def test_ecos_and_our_master_agree(system, tmp_path, scenario):
    ssp, ssv = system
    ecos = run_ecos_in_subprocess(ssp, STOP, tmp_path / "ecos.npz", scenario)  # the .ssd's own set
    with Master(ssp, read_scenario(ssv / f"{scenario}.ssv")) as m:
        ours = m.run(STOP, stop_on=None)
    assert np.allclose(ecos["time"], ours.time[1:], rtol=1e-12, atol=1e-12)
    # the scenario reached Ecos: its wind, not the FMU's start value (calm)
    assert np.array_equal(ecos["wind.steady_wind_speed"], np.asarray(ours["wind.steady_wind_speed"][1:]))
    assert np.min(ecos["wind.steady_wind_speed"]) > 1.0
    checked = 0
    for key, e in ecos.items():
        if key == "time":
            continue
        o = np.asarray(ours[key][1:], dtype=float)
        if key.startswith("autopilot."):
            e, o = e[1::2], o[1::2]  # its own 0.1 s communication points
            # (relative to the signal's largest value: a value crossing zero may differ by an ulp
            # of the values it was computed from)
            scale = max(float(np.max(np.abs(e))), float(np.max(np.abs(o))))
            assert np.all(np.abs(e - o) <= 1e-12 * scale + 1e-300), (key, float(np.max(np.abs(e - o))))
        else:
            assert np.array_equal(e, o), (key, float(np.max(np.abs(e - o))))
        checked += 1
    assert checked > 100


LIBCOSIM_BARE = """
import json, sys
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
log_output_level(CosimLogLevel.ERROR)
ex = CosimExecution.from_ssp_file(sys.argv[1], step_size=50_000_000)
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
out = {}
infos = {i.name.decode(): i.index for i in ex.slave_infos()}
for k in range(int(sys.argv[2])):
    ex.step(1)
for name in ("aircraft", "wind"):
    refs = {v.name.decode(): v.reference for v in ex.slave_variables(infos[name])}
    keys = sorted(k for k in refs if k in ("x_rwy", "y_rwy", "height_cg", "psi", "steady_wind_speed", "wind_y_rwy"))
    for key, value in zip(keys, obs.last_real_values(infos[name], [refs[k] for k in keys])):
        out[f"{name}.{key}"] = value
print(json.dumps(out))
"""


def test_libcosim_applies_the_default_set_when_none_is_chosen(system):
    """libcosim reads the same component-level sets and, given none by name, applies each
    component's first one: the default scenario, as the system-level binding says."""
    import json
    import subprocess
    import sys

    pytest.importorskip("libcosimpy")
    ssp, ssv = system
    res = subprocess.run([sys.executable, "-c", LIBCOSIM_BARE, str(ssp), str(round(STOP / 0.05))],
                         capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr[-2000:]
    lc = json.loads(res.stdout.strip().splitlines()[-1])
    with Master(ssp, read_scenario(ssv / "default.ssv")) as m:
        ours = m.run(STOP, stop_on=None)
    outputs = {k: v for k, v in lc.items() if k in ours}  # the aircraft's wind_y_rwy is an input
    assert len(outputs) == 6 and abs(outputs["wind.wind_y_rwy"]) > 1.0   # the default's crosswind
    for key, value in outputs.items():
        assert value == ours[key][-1], key
