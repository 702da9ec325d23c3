"""The command and environment of a child run that callgrind counts, made repeatable.

The same tree counted up to 1.4 k instructions apart per autopilot step (0.2 %) from run to
run when only PYTHONHASHSEED was fixed (session 24, issue 15): numpy's OpenBLAS (and OpenMP)
start worker threads whose start-up and spinning callgrind counts too, so the child gets
one thread each. PYTHONHASHSEED=0 fixes the order of sets and the dict sizes that string
hashes decide, and ``setarch -R`` (when the machine has it; silently left out if not) turns
off address-space randomisation, which moves allocator and hash-of-address paths. With all
three, three runs of one tree counted exactly the same.
"""

from __future__ import annotations

import os
import shutil
import subprocess

FIXED_ENV = {"OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "PYTHONHASHSEED": "0"}


def _no_randomisation() -> list[str]:
    """``["setarch", "-R"]`` if setarch runs here, else nothing."""
    if shutil.which("setarch") is None:
        return []
    try:
        ok = subprocess.run(["setarch", "-R", "true"], capture_output=True).returncode == 0
    except OSError:
        return []
    return ["setarch", "-R"] if ok else []


def counted_command(cmd: list[str]) -> tuple[list[str], dict[str, str]]:
    """(the command to run, its environment) for `cmd` (valgrind and its arguments)."""
    return _no_randomisation() + cmd, {**os.environ, **FIXED_ENV}
