"""FMI Cross-Check files of the autopilot FMU and the README's I/O table.

steepland_autopilot_in.csv is the autopilot's input (the sensor FMU's outputs) recorded
at its 0.1 s steps from an in-process closed-loop run of the default scenario (30 deg
intercept, 10 kt crosswind, average turbulence): the first 30 s, filter-only flight and
the engagement of localizer and glideslope capture at about 21 s. The reference is the
FMU's response (fmpy.simulate_fmu). Regenerate the three files and the README table
after a deliberate change with

    STEEPLAND_REGEN_REF=1 .venv/bin/python -m pytest tests/test_autopilot_crosscheck.py
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
from cross_machine import assert_series_close
from fmi_host import HIDE_STEEPLAND, write_csv
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file, validate_result

from steepland_autopilot.autopilot import Autopilot
from steepland_autopilot.interface import FLAG_NAMES, MEAS_NAMES

HERE = Path(__file__).resolve().parents[1] / "fmus" / "autopilot"
IN_CSV = HERE / "steepland_autopilot_in.csv"
REF_CSV = HERE / "steepland_autopilot_ref.csv"
REF_OPT = HERE / "steepland_autopilot_ref.opt"
README = HERE / "README.md"
STOP = 30.0
REGEN = bool(os.environ.get("STEEPLAND_REGEN_REF"))


def make_input() -> np.ndarray:
    from steepland.cosim.closed_loop import Scenario, fly
    run = fly(Scenario(t_max=STOP + 0.2))
    rows = [(t, m) for t, m in run.ap_inputs if t <= STOP + 1e-9]
    dtype = [("time", float)] + [(n, float) for n in MEAS_NAMES] + [(n, bool) for n in FLAG_NAMES]
    out = np.zeros(len(rows), dtype=dtype)
    for i, (t, m) in enumerate(rows):
        out[i] = (round(t, 10),) + tuple(float(m[n]) for n in MEAS_NAMES) + tuple(bool(m[n]) for n in FLAG_NAMES)
    return out


def read_input(path: Path) -> np.ndarray:
    """The input CSV with the validity flags as Booleans (fmpy sets them with SetBoolean)."""
    raw = read_csv(path)
    dtype = [(n, bool if n in FLAG_NAMES else float) for n in raw.dtype.names]
    out = np.zeros(len(raw), dtype=dtype)
    for n in raw.dtype.names:
        out[n] = raw[n] != 0 if n in FLAG_NAMES else raw[n]
    return out


def output_names(fmu: str) -> list[str]:
    md = read_model_description(fmu)
    return [v.name for v in md.modelVariables if v.causality == "output"]


def simulate(fmu: str, inputs: np.ndarray, opts: dict) -> np.ndarray:
    names = output_names(fmu)
    res = simulate_fmu(fmu, start_time=opts["StartTime"], stop_time=opts["StopTime"],
                       output_interval=opts["StepSize"], input=inputs, output=names)
    cols = ["time"] + names
    out = np.zeros(len(res), dtype=[(n, float) for n in cols])
    for n in cols:
        out[n] = res[n].astype(float)
    return out


def io_table(fmu: str) -> str:
    md = read_model_description(fmu)
    lines = ["| Name | Causality | Type | Unit | Start | Description |",
             "| :--- | :--- | :--- | :--- | ---: | :--- |"]
    for v in md.modelVariables:
        start = "" if v.start is None else str(v.start)
        lines.append(f"| `{v.name}` | {v.causality} | {v.type} | {v.unit or ''} | {start} | {v.description} |")
    return "\n".join(lines)


def test_input_file_is_a_closed_loop_recording():
    if REGEN:
        write_csv(IN_CSV, make_input())
    got = read_input(IN_CSV)
    want = make_input()
    assert got.dtype.names == want.dtype.names
    assert len(got) == len(want) == int(STOP / 0.1) + 1
    # recorded on another CPU: the closed loop carries the last-digit differences of the
    # wind's Dryden discretisation (LAPACK) and of numpy's per-CPU kernels on, to at most 3.2e-10 of a channel's largest
    # value over 30 s (fy_accel_meas; phi_meas 8e-11, mls_range 1e-13, session 26)
    for n in want.dtype.names:
        assert_series_close(got[n].astype(float), want[n].astype(float), n)


def test_resimulation_matches_reference(built_fmu):
    fmu = built_fmu("autopilot")
    if REGEN:
        REF_OPT.write_text(f"StartTime,0.0\nStopTime,{STOP}\nStepSize,0.1\nRelTol,1e-06\n")
        write_csv(REF_CSV, simulate(fmu, read_input(IN_CSV), read_ref_opt_file(REF_OPT)))
    opts = read_ref_opt_file(REF_OPT)
    md = read_model_description(fmu)
    assert opts["StepSize"] == float(md.defaultExperiment.stepSize)
    assert opts["StopTime"] == float(md.defaultExperiment.stopTime)
    ref = read_csv(REF_CSV)
    assert list(ref.dtype.names) == ["time"] + output_names(fmu)
    res = simulate(fmu, read_input(IN_CSV), opts)
    assert len(res) == len(ref) == 301
    assert validate_result(res, ref, stop_time=opts["StopTime"]) == 0
    for n in ref.dtype.names:
        assert np.allclose(res[n], ref[n], rtol=1e-9, atol=1e-12), n
    # what the reference shows: the filters start at once, capture engages at ~21 s
    assert ref["filter_initialized"][1:].all()
    eng = np.flatnonzero(ref["localizer_engaged"] == 1)
    assert 15.0 < ref["time"][eng[0]] < 25.0
    assert np.abs(ref["aileron_cmd"][: eng[0]]).max() == 0.0


def test_fmu_equals_in_process_autopilot(built_fmu):
    """The FMU and the in-process Autopilot give the same outputs for the same inputs."""
    ref = read_csv(REF_CSV)
    inp = read_input(IN_CSV)
    ap = Autopilot()
    for k in range(len(inp) - 1):
        m = {n: inp[n][k] for n in inp.dtype.names if n != "time"}
        out = ap.step(float(inp["time"][k]), m)
        # the result row k+1 (time t_k + 0.1) holds what the step at t_k computed
        for n in ("aileron_cmd", "elevator_cmd", "rudder_rate_cmd", "throttle_rate_cmd", "y_est",
                  "height_est", "wind_y_est", "vertical_mode"):
            assert abs(float(out[n]) - ref[n][k + 1]) <= 1e-9 * max(1.0, abs(ref[n][k + 1])), (n, k)


def test_reference_reproduced_without_steepland(built_fmu, tmp_path):
    """A fresh interpreter where no steepland package can be imported re-simulates the
    input file and reproduces the reference."""
    fmu = built_fmu("autopilot")
    script = tmp_path / "replay.py"
    script.write_text(HIDE_STEEPLAND + textwrap.dedent(f"""
        import numpy as np
        from fmpy import read_model_description, simulate_fmu
        from fmpy.util import read_csv
        flags = {list(FLAG_NAMES)!r}
        raw = read_csv({str(IN_CSV)!r})
        inp = np.zeros(len(raw), dtype=[(n, bool if n in flags else float) for n in raw.dtype.names])
        for n in raw.dtype.names:
            inp[n] = raw[n] != 0 if n in flags else raw[n]
        md = read_model_description({fmu!r})
        names = [v.name for v in md.modelVariables if v.causality == "output"]
        res = simulate_fmu({fmu!r}, stop_time={STOP}, output_interval=0.1, input=inp, output=names)
        ref = read_csv({str(REF_CSV)!r})
        worst = max(float(np.max(np.abs(res[n].astype(float) - ref[n]))) for n in names)
        try:
            import steepland
        except ImportError:
            print("steepland hidden")
        print("worst", worst)
    """))
    out = subprocess.run([sys.executable, "-I", str(script)], capture_output=True, text=True,
                         timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "steepland hidden" in out.stdout
    assert float(out.stdout.split("worst")[1].split()[0]) <= 1e-9


def test_readme_io_table_matches_model_description(built_fmu):
    fmu = built_fmu("autopilot")
    table = io_table(fmu)
    text = README.read_text()
    start, end = "<!-- io-table -->", "<!-- /io-table -->"
    if REGEN:
        text = re.sub(re.escape(start) + r".*?" + re.escape(end), start + "\n" + table + "\n" + end,
                      text, flags=re.S)
        README.write_text(text)
    body = text.split(start)[1].split(end)[0].strip()
    assert body == table
