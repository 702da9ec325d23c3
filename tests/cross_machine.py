"""Comparing figures computed here with figures recorded on another machine.

numpy's BLAS/LAPACK (OpenBLAS, DYNAMIC_ARCH) picks its kernels for the CPU it runs on, and
kernels for different vector widths sum in different orders: the design's Riccati solutions
and the wind FMU's Dryden discretisation (linalg.solve, cholesky) round differently in the last
digits from one CPU to the next, and a closed loop carries that on. Same seed, same machine
and software give the same bits (tests compare those exactly); across machines the project
promises agreement to RTOL (docs/develop.md, "Reproducibility across machines"). Measured in
session 26 on an AMD EPYC without AVX-512 against pins recorded on an AVX-512 machine: the
designed gains within 1e-11 of each matrix's largest entry, cross-check recordings within
1e-9 of each channel's largest value; RTOL leaves 10x to 1000x room above that and is far
below what any change of the models or the design moves (1e-6 and more).
"""

from __future__ import annotations

import json
import numbers
import re
import zipfile

import numpy as np

from steepland.design import GAINS_FILE

#: relative tolerance, element-wise, with a floor of RTOL times the array's largest magnitude
RTOL = 1e-8


def assert_series_close(got, ref, name: str, rtol: float = RTOL) -> None:
    """got equals the recorded ref element-wise within rtol, with an absolute floor of rtol
    times ref's largest magnitude: a backward-stable computation's rounding error scales with
    the size of the whole vector or matrix, so an entry near zero (a gust rate crossing zero, a
    gain that is mathematically 0) cannot be held to its own relative precision."""
    got, ref = np.asarray(got, float), np.asarray(ref, float)
    assert got.shape == ref.shape, (name, got.shape, ref.shape)
    scale = float(np.max(np.abs(ref))) if ref.size else 0.0
    np.testing.assert_allclose(got, ref, rtol=rtol, atol=rtol * scale, err_msg=name)


def _numeric(x) -> bool:
    """A number or a non-empty rectangular (nested) list of numbers, bools excluded."""
    if isinstance(x, list):
        if not x or not all(_numeric(v) for v in x):
            return False
        return len({np.shape(v) for v in x}) == 1
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def assert_same_up_to_rounding(got, ref, path: str = "", rtol: float = RTOL) -> None:
    """Two parsed JSON documents (dicts, lists, strings, numbers) with the same structure, every
    key, string, bool and integer the same, every float (array) within assert_series_close."""
    if isinstance(ref, dict):
        assert isinstance(got, dict) and got.keys() == ref.keys(), (path, sorted(got), sorted(ref))
        for k in ref:
            assert_same_up_to_rounding(got[k], ref[k], f"{path}/{k}", rtol)
    elif isinstance(ref, float) or (isinstance(ref, list) and _numeric(ref)):
        assert _numeric(got), (path, got)
        assert_series_close(got, ref, path, rtol)
    elif isinstance(ref, list):
        assert isinstance(got, list) and len(got) == len(ref), path
        for i, (g, r) in enumerate(zip(got, ref)):
            assert_same_up_to_rounding(g, r, f"{path}[{i}]", rtol)
    else:
        assert type(got) is type(ref) and got == ref, (path, got, ref)


def assert_gains_text_close(got: str, ref: str, rtol: float = RTOL) -> None:
    """A gains file's text against a recorded one: the same document up to rounding."""
    assert_same_up_to_rounding(json.loads(got), json.loads(ref), "", rtol)


def assert_same_fmu_contents(a: zipfile.ZipFile, b: zipfile.ZipFile, name: str) -> None:
    """Two builds of an FMU hold the same model description and the same bundled data files
    (resources/data/), the gains file up to rounding when one of them was designed on this
    machine. The GUID hashes the archive's contents, so it is compared only where no designed
    number enters it (the FMUs without a gains file)."""
    data = sorted(n for n in a.namelist() if n.startswith("resources/data/"))
    assert data == sorted(n for n in b.namelist() if n.startswith("resources/data/")), name
    md_a, md_b = a.read("modelDescription.xml"), b.read("modelDescription.xml")
    if any(n.endswith(GAINS_FILE) for n in data):
        md_a, md_b = (re.sub(rb'guid="[^"]*"', b'guid=""', md) for md in (md_a, md_b))
    assert md_a == md_b, name
    for n in data:
        if n.endswith(GAINS_FILE):
            assert_gains_text_close(a.read(n).decode(), b.read(n).decode())
        else:
            assert a.read(n) == b.read(n), (name, n)
