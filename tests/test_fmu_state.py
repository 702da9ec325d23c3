"""Saved FMU states: a data-only format (steepland/runtime/state_codec.py). A state moves
between instances bit for bit; a pickled, crafted, truncated, foreign or code-carrying
state gives fmi2Error naming the problem, and no code of it runs."""

from __future__ import annotations

import ctypes
import os
import pickle
import struct
import zlib

import numpy as np
import pytest
from fmi_host import Host

from steepland.runtime import state_codec

ERROR = 3


def _outputs(h: Host) -> list[int]:
    return [v.valueReference for v in h.md.modelVariables if v.causality == "output" and v.type == "Real"]


def _run(h: Host, t: float, n: int) -> tuple[float, list]:
    step = float(h.md.defaultExperiment.stepSize)
    out, vrs = [], _outputs(h)
    for _ in range(n):
        h.fmu.doStep(t, step)
        t += step
        out.append(h.fmu.getReal(vrs))
    return t, out


@pytest.mark.parametrize("name", ["aircraft", "wind", "mls_sensors", "autopilot"])
def test_a_serialised_state_continues_bit_for_bit_in_another_instance(built_fmu, name):
    a = Host(built_fmu(name), "a")
    a.start()
    t, _ = _run(a, 0.0, 15)
    blob = a.fmu.serializeFMUstate(a.fmu.getFMUstate())
    assert bytes(blob[:len(state_codec.MAGIC)]) == state_codec.MAGIC
    _, first = _run(a, t, 25)
    b = Host(built_fmu(name), "b")
    b.start()
    b.fmu.setFMUstate(b.fmu.deSerializeFMUstate(blob))
    _, second = _run(b, t, 25)
    assert np.array_equal(np.array(first), np.array(second), equal_nan=True)
    assert first[0] != first[-1]
    a.free()
    b.free()


class _TouchFile:
    """A pickle that, when loaded, runs a shell command."""

    def __init__(self, path):
        self.path = path

    def __reduce__(self):
        return os.system, (f"touch {self.path}",)


def _deserialize(h: Host, data: bytes) -> int:
    buf = (ctypes.c_char * len(data)).from_buffer_copy(data)
    state = ctypes.c_void_p()
    return h.fmu._functions["fmi2DeSerializeFMUstate"](h.fmu.component, buf, len(data), ctypes.byref(state))


def _framed(payload: bytes, h: Host, ident: str | None = None, version: int = 1) -> bytes:
    """payload behind a header that is right in every field (so the payload is what is judged)."""
    return _framed_header(payload, ident or h.md.coSimulation.modelIdentifier, h.md.guid, version)


def _framed_header(payload: bytes, ident: str, guid: str, version: int = 1) -> bytes:
    ident_b, guid_b = ident.encode(), guid.encode()
    return (state_codec.MAGIC + struct.pack("<IH", version, len(ident_b)) + ident_b +
            struct.pack("<H", len(guid_b)) + guid_b + struct.pack("<QI", len(payload), zlib.crc32(payload)) + payload)


@pytest.fixture
def wind_host(hosts):
    return lambda: hosts("wind")


def test_a_pickle_that_runs_code_is_refused_and_runs_nothing(wind_host, tmp_path):
    marker = tmp_path / "pwned"
    evil = pickle.dumps({"_turb": _TouchFile(marker)})
    assert not marker.exists()
    pickle.loads(evil)  # the payload is live: loading it does touch the file
    assert marker.exists()
    marker.unlink()
    for data, why in ((evil, "bad magic"), (_framed(evil, wind_host()), "unknown value tag")):
        h = wind_host()
        assert _deserialize(h, data) == ERROR
        assert "fmi2DeSerializeFMUstate" in h.last() and why in h.last(), h.messages
        assert not marker.exists()
        assert all(s < 4 for s, _ in h.messages)


def test_truncated_foreign_and_other_version_states_are_refused(wind_host, built_fmu):
    h = wind_host()
    blob = bytes(h.fmu.serializeFMUstate(h.fmu.getFMUstate()))
    _, _, payload = state_codec.read_header(blob)
    guid_at = blob.index(h.md.guid.encode())
    other_guid = blob[:guid_at + 1] + (b"0" if blob[guid_at + 1:guid_at + 2] != b"0" else b"1") + blob[guid_at + 2:]
    flipped = bytearray(blob)
    flipped[-3] ^= 0x40
    cases = [
        (blob[:-7], "truncated"),
        (blob[:30], "truncated header"),
        (_framed(bytes(payload), h, version=2), "format version 2"),
        (other_guid, "is not this FMU's"),
        (bytes(flipped), "CRC-32"),
        (_framed(bytes(payload), h, ident="steepland_aircraft"), "a state of FMU 'steepland_aircraft'"),
    ]
    ac = Host(built_fmu("aircraft"), "ac")
    ac.start()
    cases_other_fmu = bytes(ac.fmu.serializeFMUstate(ac.fmu.getFMUstate()))
    ac.free()
    cases.append((cases_other_fmu, "a state of FMU 'steepland_aircraft'"))
    for data, why in cases:
        h = wind_host()
        assert _deserialize(h, data) == ERROR, why
        assert why in h.last(), (why, h.messages)


def test_crafted_payloads_are_refused_by_name(wind_host):
    h = wind_host()
    blob = bytes(h.fmu.serializeFMUstate(h.fmu.getFMUstate()))
    _, _, payload = state_codec.read_header(blob)
    def text(t: str) -> bytes:
        return struct.pack("<I", len(t)) + t.encode()

    foreign_class = b"o" + text("subprocess") + text("Popen") + b"d" + struct.pack("<I", 0)
    own_unloaded = b"o" + text("steepland_wind_fmu.nothing") + text("Popen") + b"d" + struct.pack("<I", 0)
    object_array = b"a" + text("|O8") + b"\x01" + struct.pack("<QQ", 1, 8) + b"\0" * 8
    cases = [
        (foreign_class, "class subprocess.Popen"),
        (own_unloaded, "no such class loaded"),
        (b"d" + struct.pack("<I", 1) + b"s" + text("x") + object_array, "dtype '|O8'"),
        (bytes(payload)[:-1], "truncated"),
        (bytes(payload) + b"N", "1 bytes after"),
        (b"l" + struct.pack("<I", 2**31), "longer than the data"),
        (b"r" + struct.pack("<I", 5), "back-reference"),
    ]
    for data, why in cases:
        h = wind_host()
        assert _deserialize(h, _framed(data, h)) == ERROR, why
        assert why in h.last(), (why, h.messages)
        assert all(s < 4 for s, _ in h.messages)


def test_plain_containers_round_trip_and_unhashable_set_members_are_refused():
    value = {"logged": {3, 1, 2}, "frozen": frozenset({"a", "b"}), "empty": set(),
             "nested": [(1.5, -0.0), {"k": [True, None]}]}
    blob = state_codec.encode(value, "m", "g")
    guid, back = state_codec.decode(blob, "m", frozenset())
    assert back == value and type(back["logged"]) is set and type(back["frozen"]) is frozenset
    # a set whose member is a list (unhashable) cannot come from encode: crafted
    crafted = b"e" + struct.pack("<I", 1) + b"l" + struct.pack("<I", 0)
    with pytest.raises(state_codec.StateError, match="unhashable"):
        state_codec.decode(_framed_header(crafted, "m", "g"), "m", frozenset())



def test_a_set_shared_by_two_owners_stays_shared():
    shared = {1, 2}
    _, back = state_codec.decode(state_codec.encode({"a": shared, "b": shared}, "m", "g"), "m", frozenset())
    assert back["a"] == {1, 2} and back["a"] is back["b"]
