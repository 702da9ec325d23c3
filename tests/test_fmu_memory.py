"""Instantiate/free cycles do not grow the host: the resident set size of a fresh Python
host grows by less than 0.5 MiB over 1000 fmi2Instantiate + fmi2FreeInstance cycles of
each FMU (benchmarks/instance_memory.py prints the figures)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from instance_memory import measure  # noqa: E402


@pytest.mark.parametrize("name", ["aircraft", "wind", "mls_sensors", "autopilot"])
def test_rss_growth_over_1000_cycles_is_below_half_a_mib(built_fmu, name):
    r = measure(Path(built_fmu(name)), 1000)
    assert r["errors"] == 0
    assert r["after"] - r["before"] < 0.5 * 2**20, r


def test_a_reused_instance_carries_its_own_name(built_fmu):
    import ctypes

    from fmi_host import Host
    from fmpy.fmi2 import fmi2CallbackFunctions

    h = Host(built_fmu("wind"), "first")
    f = h.fmu._functions
    f["fmi2FreeInstance"](h.fmu.component)  # the binary stays loaded; its pythonfmu half is kept
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = h._cb
    f["fmi2Instantiate"].restype = ctypes.c_void_p
    c = f["fmi2Instantiate"](b"second", 1, h.md.guid.encode(), f"file://{h.dir}/resources".encode(),
                             ctypes.byref(callbacks), 0, 0)
    assert c
    h.fmu.component = ctypes.c_void_p(c)
    h.start()
    h.fmu.setReal([h.vr["height_cg"]], [float("nan")])
    assert h.status("fmi2DoStep", 0.0, 0.05, 1) == 3
    assert "(second)" in h.last() and "height_cg" in h.last(), h.messages
    h.free()
