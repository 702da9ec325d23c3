"""Three masters on the same .ssp: ours through FMI, ours in-process without FMI, libcosim.

Every recorded signal must be identical to 1e-9 relative; the test asks for more and
gets it: the three agree bit for bit, because they run the same exchange scheme
(libcosim's fixed-step algorithm) and the FMUs integrate on their declared step.
"""

from __future__ import annotations

import numpy as np
import pytest
from test_master import SCENARIO, _types

from steepland.cosim.crosscheck import run_libcosim_in_subprocess
from steepland.cosim.master import Master
from steepland.fmi.builder import available_fmus
from steepland.ssp.pack import pack, system_files
from steepland.ssp.system import COMPONENTS, ssv_text

pytest.importorskip("libcosimpy")


@pytest.fixture(scope="module")
def system_ssp(built_fmu, tmp_path_factory):
    names = {"steepland_aircraft": "aircraft", "steepland_wind": "wind",
             "steepland_mls_sensors": "mls_sensors", "steepland_autopilot": "autopilot"}
    specs = tuple(s for s in COMPONENTS if names[s.fmu] in available_fmus())
    for s in specs:
        built_fmu(names[s.fmu])
    build = __import__("pathlib").Path(built_fmu("aircraft")).parent
    d = tmp_path_factory.mktemp("xssp")
    (d / "scenarios").mkdir()
    (d / "SystemStructure.ssd").write_text(system_files(build, specs))
    (d / "scenarios" / "default.ssv").write_text(ssv_text("default", SCENARIO, _types(SCENARIO),
                                                          {k: None for k in SCENARIO}))
    return pack(build, d, d / "system.ssp", specs)


def _compare(a: dict, b, label: str) -> None:
    assert set(a) - {"time"} <= set(b.keys()), label
    for key, va in a.items():
        if key == "time":
            continue
        vb = np.asarray(b[key][1:] if len(b[key]) == len(va) + 1 else b[key], dtype=float)
        scale = np.maximum(np.abs(va), np.abs(vb))
        diff = np.abs(va - vb)
        assert np.all(diff <= 1e-9 * scale + 1e-300), (label, key, float(np.max(diff)))
        assert np.array_equal(va, vb), (label, key, float(np.max(diff)))  # bit for bit


def test_libcosim_and_our_master_agree_bit_for_bit(system_ssp, tmp_path):
    stop = 10.0
    lc = run_libcosim_in_subprocess(system_ssp, stop, tmp_path / "lc.npz")
    with Master(system_ssp) as m:
        ours = m.run(stop, stop_on=None)
    assert np.array_equal(lc["time"], ours.time[1:])
    assert len(lc) > 80
    _compare({k: v for k, v in lc.items()}, ours, "libcosim vs fmpy master")


def test_in_process_models_agree_with_fmi(system_ssp):
    with Master(system_ssp) as m:
        fmi = m.run(10.0, stop_on=None)
    with Master(system_ssp, backend="python") as m:
        py = m.run(10.0, stop_on=None)
    _compare({k: fmi[k] for k in fmi.keys()}, py, "FMI vs in-process")
