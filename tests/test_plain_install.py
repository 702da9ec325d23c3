"""Issue 14: a plain (non-editable) `pip install .` works: `steepland build DEST` run from
another folder writes only under DEST, nothing is written into the installed package, and
the FMUs it builds are the ones a checkout builds (same GUID: the GUID hashes the content;
the autopilot's gains up to cross-machine rounding, tests/cross_machine.py, as the build
designs them here and the checkout's test build ships the committed ones).

Offline and quick: the source tree is copied to a temporary folder (pip builds in the tree
it is given), installed with --no-deps --no-build-isolation --no-index into a fresh venv
whose dependencies come from the test environment's site-packages (a .pth line), so the
only package that venv holds of its own is steepland.
"""

from __future__ import annotations

import os
import shutil
import site
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
from cross_machine import assert_same_fmu_contents

ROOT = Path(__file__).resolve().parents[1]
SKIP = shutil.ignore_patterns(".venv", "build", "results", "*.egg-info", ".git", "__pycache__", ".pytest_cache")


def files_under(folder: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in folder.rglob("*") if p.is_file()}


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("plain_install")
    src = tmp / "src"
    shutil.copytree(ROOT, src, ignore=SKIP)
    venv = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    purelib = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                                  check=True, capture_output=True, text=True).stdout.strip())
    (purelib / "test-deps.pth").write_text("\n".join(site.getsitepackages()) + "\n")
    r = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "--no-deps",
                        "--no-build-isolation", "--no-index", "-q", str(src)],
                       capture_output=True, text=True, timeout=600)
    if r.returncode != 0 and "No module named" in r.stderr:   # setuptools/wheel missing here
        pytest.skip(f"cannot build offline: {r.stderr.strip().splitlines()[-1]}")
    assert r.returncode == 0, r.stderr
    return venv, purelib


def test_installed_package_is_not_the_checkout(installed):
    venv, purelib = installed
    r = subprocess.run([str(venv / "bin" / "python"), "-c", "import steepland; print(steepland.__file__)"],
                       cwd=venv, capture_output=True, text=True, check=True)
    assert Path(r.stdout.strip()).is_relative_to(purelib)


def test_build_dest_from_another_folder_writes_only_under_dest(installed, tmp_path, built_system):
    venv, purelib = installed
    work = tmp_path / "elsewhere"
    work.mkdir()
    before_pkg, before_src = files_under(purelib), files_under(ROOT / "ssp") | files_under(ROOT / "fmus")
    # a Dask LocalCluster started earlier in this session leaves OMP/OPENBLAS/MKL_NUM_THREADS=1
    # in os.environ (its Nanny's pre-spawn-environ); the design's gains differ in their last
    # bits with the BLAS thread count (issue 14 note), so the build runs as from a fresh shell
    env = {k: v for k, v in os.environ.items() if not k.endswith("_NUM_THREADS")}
    r = subprocess.run([str(venv / "bin" / "steepland"), "build", "dest"], cwd=work, env=env,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    made = {p.relative_to(work) for p in files_under(work)}
    assert all(p.parts[0] == "dest" for p in made), made
    assert {p.name for p in made if p.parent == Path("dest")} == {
        "steepland.ssp", "autopilot_gains.json", "steepland_aircraft.fmu", "steepland_wind.fmu",
        "steepland_mls_sensors.fmu", "steepland_autopilot.fmu"}
    after_pkg = {p: t for p, t in files_under(purelib).items() if "__pycache__" not in p.parts}
    assert after_pkg == {p: t for p, t in before_pkg.items() if "__pycache__" not in p.parts}
    assert files_under(ROOT / "ssp") | files_under(ROOT / "fmus") == before_src
    # the same FMUs as the checkout's build (tests' session build)
    fmus = Path(built_system).parent
    for fmu in sorted((work / "dest").glob("*.fmu")):
        with zipfile.ZipFile(fmu) as a, zipfile.ZipFile(fmus / fmu.name) as b:
            assert_same_fmu_contents(a, b, fmu.name)


def test_design_writes_into_the_current_folder_when_installed(installed, tmp_path):
    venv, purelib = installed
    before = files_under(purelib)
    r = subprocess.run([str(venv / "bin" / "steepland"), "design"], cwd=tmp_path,
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert [p.name for p in tmp_path.iterdir()] == ["autopilot_gains.json"]
    after = files_under(purelib)
    assert {p for p in after if "__pycache__" not in p.parts} == {p for p in before if "__pycache__" not in p.parts}
