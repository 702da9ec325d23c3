"""FMI Cross-Check files of the aircraft FMU (fmus/aircraft/steepland_aircraft_*.csv/.opt).

steepland_aircraft_in.csv holds every input at 0.5 s points over the 20 s of the FMU's
DefaultExperiment (fmpy interpolates between them): an aileron doublet, an elevator pulse,
rudder-rate, stabilizer-rate and throttle-rate pulses, a steady wind that turns and grows,
and translational and rotational gusts. The reference is the FMU's response with its
default parameters (level flight at 300 m, 61.73 m/s), every output at every 0.05 s step.
Regenerate the files after a deliberate model change with

    STEEPLAND_REGEN_REF=1 .venv/bin/python -m pytest tests/test_aircraft_crosscheck.py
"""

from __future__ import annotations

import csv
import math
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
from fmi_host import HIDE_STEEPLAND, write_csv
from fmpy import read_model_description, simulate_fmu
from fmpy.util import read_csv, read_ref_opt_file, validate_result

HERE = Path(__file__).resolve().parents[1] / "fmus" / "aircraft"
IN_CSV = HERE / "steepland_aircraft_in.csv"
REF_CSV = HERE / "steepland_aircraft_ref.csv"
REF_OPT = HERE / "steepland_aircraft_ref.opt"
REGEN = bool(os.environ.get("STEEPLAND_REGEN_REF"))
STOP, STEP = 20.0, 0.05


def _pulse(t, start, end, value):
    return np.where((t >= start) & (t < end), value, 0.0)


def make_input() -> np.ndarray:
    t = np.arange(0.0, STOP + 0.25, 0.5)
    cols = {
        "aileron_cmd": _pulse(t, 2.0, 4.0, 0.05) - _pulse(t, 4.0, 6.0, 0.05),
        "elevator_cmd": _pulse(t, 7.0, 9.0, -0.02),
        "rudder_rate_cmd": _pulse(t, 10.0, 10.5, 0.02) - _pulse(t, 11.0, 11.5, 0.02),
        "stabilizer_rate_cmd": _pulse(t, 12.0, 14.0, 0.002),
        "throttle_rate_cmd": _pulse(t, 15.0, 16.0, 0.05) - _pulse(t, 17.0, 18.0, 0.05),
        "wind_x_rwy": -5.0 + 0.1 * t,
        "wind_y_rwy": 3.0 * np.cos(0.1 * t),
        "wind_z_rwy": 0.2 * np.sin(0.3 * t),
        "u_gust_body": np.sin(1.1 * t),
        "v_gust_body": 0.8 * np.cos(0.9 * t),
        "w_gust_body": 0.5 * np.sin(1.7 * t),
        "p_gust_body": 0.01 * np.sin(2.1 * t),
        "q_gust_body": 0.005 * np.cos(1.3 * t),
        "r_gust_body": 0.008 * np.sin(0.5 * t),
    }
    out = np.zeros(len(t), dtype=[("time", float)] + [(n, float) for n in cols])
    out["time"] = t
    for n, v in cols.items():
        out[n] = np.round(v, 9)
    return out


def output_names(fmu: str) -> list[str]:
    return [v.name for v in read_model_description(fmu).modelVariables if v.causality == "output"]


def replay(fmu: str, opts: dict) -> np.ndarray:
    names = output_names(fmu)
    res = simulate_fmu(fmu, start_time=opts["StartTime"], stop_time=opts["StopTime"],
                       output_interval=opts["StepSize"], input=read_csv(IN_CSV), output=names)
    out = np.zeros(len(res), dtype=[(n, float) for n in ["time"] + names])
    for n in out.dtype.names:
        out[n] = res[n].astype(float)
    return out


def test_input_file_is_the_documented_manoeuvre():
    if REGEN:
        write_csv(IN_CSV, make_input())
    got, want = read_csv(IN_CSV), make_input()
    assert got.dtype.names == want.dtype.names
    for n in want.dtype.names:
        np.testing.assert_array_equal(got[n], want[n], err_msg=n)


def test_resimulation_matches_reference(built_fmu):
    fmu = built_fmu("aircraft")
    if REGEN:
        REF_OPT.write_text(f"StartTime,0.0\nStopTime,{STOP}\nStepSize,{STEP}\nRelTol,1e-06\n")
        write_csv(REF_CSV, replay(fmu, read_ref_opt_file(REF_OPT)))
    opts = read_ref_opt_file(REF_OPT)
    md = read_model_description(fmu)
    assert (opts["StopTime"], opts["StepSize"]) == (float(md.defaultExperiment.stopTime),
                                                    float(md.defaultExperiment.stepSize))
    ref = read_csv(REF_CSV)
    assert list(ref.dtype.names) == ["time"] + output_names(fmu)
    res = replay(fmu, opts)
    assert len(res) == len(ref) == round(STOP / STEP) + 1
    assert validate_result(res, ref, stop_time=opts["StopTime"]) == 0
    for n in ref.dtype.names:
        np.testing.assert_allclose(res[n], ref[n], rtol=1e-9, atol=1e-12, err_msg=n)
    # what the reference shows: the doublet rolls the aircraft both ways, the gusts move it
    assert ref["phi"].max() > 0.02 and ref["phi"].min() < -0.02
    assert np.ptp(ref["airspeed_true"]) > 1.0 and not ref["touchdown"].any()


def test_reference_reproduced_without_steepland(built_fmu, tmp_path):
    """A fresh interpreter in which no steepland package can be imported replays the input
    file and reproduces the reference (numpy and fmpy only)."""
    fmu = built_fmu("aircraft")
    script = tmp_path / "replay.py"
    script.write_text(HIDE_STEEPLAND + textwrap.dedent(f"""
        import numpy as np
        from fmpy import read_model_description, simulate_fmu
        from fmpy.util import read_csv
        md = read_model_description({fmu!r})
        names = [v.name for v in md.modelVariables if v.causality == "output"]
        res = simulate_fmu({fmu!r}, stop_time={STOP}, output_interval={STEP},
                           input=read_csv({str(IN_CSV)!r}), output=names)
        ref = read_csv({str(REF_CSV)!r})
        worst = max(float(np.max(np.abs(res[n].astype(float) - ref[n]))) for n in names)
        try:
            import steepland
        except ImportError:
            print("steepland hidden")
        print("rows", len(res), "worst", worst)
    """))
    out = subprocess.run([sys.executable, "-I", str(script)], capture_output=True, text=True,
                         timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    assert "steepland hidden" in out.stdout
    assert out.stdout.split("rows")[1].split()[0] == str(round(STOP / STEP) + 1)
    assert float(out.stdout.split("worst")[1].split()[0]) <= 1e-9


def test_fmpy_simulate_runs_with_the_default_experiment(built_fmu, tmp_path):
    """`fmpy simulate steepland_aircraft.fmu` with no option: the DefaultExperiment's step is
    kept as the output interval (fmpy doubles it above 1000 steps, which the FMU refuses)."""
    out = subprocess.run([sys.executable, "-m", "fmpy", "simulate", built_fmu("aircraft"),
                          "--output-file", str(tmp_path / "out.csv")],
                         capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    # fmpy writes the Boolean output as True/False, which its own read_csv does not read back
    with open(tmp_path / "out.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == round(STOP / STEP) + 1
    assert float(rows[-1]["time"]) == STOP
    # default parameters: trimmed level flight, which it holds
    assert math.isclose(float(rows[-1]["height_cg"]), 300.0, abs_tol=0.5)
