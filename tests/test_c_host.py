"""The FMUs in a host with no Python: tests/fmi_replay.c, compiled here with cc, dlopens
each FMU's binary in a clean environment (no LD_PRELOAD, no PYTHONPATH, no virtual
environment on PATH) and replays the FMU's FMI Cross-Check input file; the result must
equal the reference file. The shim loads libpython itself (recorded at build time, or
STEEPLAND_LIBPYTHON / STEEPLAND_PYTHON) and says what it tried when it cannot."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from cross_machine import assert_series_close
from fmpy import extract, read_model_description
from fmpy.util import read_csv, read_ref_opt_file

HERE = Path(__file__).resolve().parent
FMUS = HERE.parent / "fmus"
CLEAN_ENV = {"PATH": "/usr/bin:/bin", "HOME": "/nonexistent", "LANG": "C.UTF-8"}


def cross_check_files(name: str) -> tuple[Path, Path, Path] | None:
    """(in, ref, opt) of an FMU's cross-check files, None if it has none (yet)."""
    ident = f"steepland_{name}"
    files = tuple(FMUS / name / f"{ident}{suffix}" for suffix in ("_in.csv", "_ref.csv", "_ref.opt"))
    return files if all(f.exists() for f in files[1:]) else None


@pytest.fixture(scope="session")
def replay_host(tmp_path_factory) -> Path:
    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.fail("no C compiler: the FMU shim needs one too")
    exe = tmp_path_factory.mktemp("chost") / "fmi_replay"
    subprocess.run([cc, "-std=gnu11", "-O1", "-Wall", "-o", str(exe), str(HERE / "fmi_replay.c"), "-ldl", "-lm"],
                   check=True)
    return exe


def replay(host: Path, fmu: str, files, out: Path, env: dict) -> subprocess.CompletedProcess:
    in_csv, ref_csv, opt_file = files
    d = extract(fmu)
    md = read_model_description(d)
    by_name = {v.name: v for v in md.modelVariables}
    opts = read_ref_opt_file(str(opt_file))
    args = [str(host), d, md.coSimulation.modelIdentifier, md.guid, repr(opts["StartTime"]),
            repr(opts["StopTime"]), repr(opts["StepSize"])]
    inputs = read_csv(str(in_csv)).dtype.names[1:] if in_csv.exists() else ()
    args += [str(in_csv) if inputs else "-", str(out), str(len(inputs))]
    for n in inputs:
        v = by_name[n]
        linear = v.type == "Real" and v.variability not in ("discrete", "tunable")
        args += [str(v.valueReference), v.type[0], "l" if linear else "h", n]
    outputs = read_csv(str(ref_csv)).dtype.names[1:]
    args.append(str(len(outputs)))
    for n in outputs:
        args += [str(by_name[n].valueReference), by_name[n].type[0], n]
    return subprocess.run(args, capture_output=True, text=True, env=env, timeout=300)


@pytest.mark.parametrize("name", ["aircraft", "wind", "mls_sensors", "autopilot"])
def test_replays_the_cross_check_files_without_python_in_the_process(built_fmu, replay_host, tmp_path, name):
    files = cross_check_files(name)
    if files is None:
        pytest.skip(f"fmus/{name} has no cross-check files yet")
    out = tmp_path / "out.csv"
    res = replay(replay_host, built_fmu(name), files, out, CLEAN_ENV)
    assert res.returncode == 0, res.stderr[-3000:]
    got, ref = read_csv(str(out)), read_csv(str(files[1]))
    assert got.dtype.names == ref.dtype.names and len(got) == len(ref)
    worst = 0.0
    for n in ref.dtype.names:
        g, r = got[n].astype(float), ref[n].astype(float)
        assert_series_close(g, r, n)     # recorded on another CPU (tests/cross_machine.py)
        worst = max(worst, float(np.max(np.abs(g - r))))
    print(f"{name}: {len(ref)} rows x {len(ref.dtype.names) - 1} outputs, largest difference {worst:.3g}")


def test_a_missing_libpython_is_explained(built_fmu, replay_host, tmp_path):
    files = cross_check_files("wind")
    res = replay(replay_host, built_fmu("wind"), files, tmp_path / "o.csv",
                 {**CLEAN_ENV, "STEEPLAND_LIBPYTHON": "/nonexistent/libpython3.11.so.1.0"})
    assert res.returncode != 0
    assert "fmi2Instantiate" in res.stderr and "/nonexistent/libpython3.11.so.1.0" in res.stderr
    assert "cannot open shared object file" in res.stderr  # the dlerror text
    assert "Set STEEPLAND_LIBPYTHON" in res.stderr


def test_an_interpreter_without_numpy_is_explained(built_fmu, replay_host, tmp_path):
    bare = tmp_path / "bare"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(bare)], check=True)
    res = replay(replay_host, built_fmu("wind"), cross_check_files("wind"), tmp_path / "o.csv",
                 {**CLEAN_ENV, "STEEPLAND_PYTHON": str(bare / "bin" / "python")})
    assert res.returncode != 0
    assert "cannot import numpy" in res.stderr and str(bare) in res.stderr, res.stderr[-2000:]
    assert "No module named 'numpy'" in res.stderr and "Set STEEPLAND_PYTHON" in res.stderr
