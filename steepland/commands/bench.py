"""`steepland bench`: one approach through every master, timed in one run, side by side.

1. our master through FMI (fmpy's FMU2Slave, ctypes fast path);
2. the same models stepped in-process without FMI (the master's python backend:
   the FMUs' own slave objects, called as pythonfmu's binary calls them);
3. libcosim (libcosimpy) on the same .ssp, in this process;
4. fmpy.ssp.simulate_ssp, if it runs (not a usable master: it ignores the parameter
   bindings and feeds 0.0 to every input on the first step; shown for completeness);
5. with `--baseline DIR`, masters 1 and 2 of the steepland package in DIR (an older
   checkout, e.g. `git archive main steepland | tar -x -C DIR`), on the same FMUs.

Each master flies the same approach once untimed (imports, first instantiation), then
`repeat` times, the repeats of all masters interleaved so that a change in the machine's load (a shared machine: +-30 % between
runs) hits every master alike; the table gives min and median of the wall time, and the
least CPU time of the process (which waiting for a core does not count). A pure-Python
calibration loop, timed between the repeats, says how fast this machine runs Python
right now: the `/ calibr.` column (a master's CPU time per step over the loop's) can be
compared between machines.
"""

from __future__ import annotations

import importlib
import importlib.util
import math
import os
import statistics
import sys
import time
from pathlib import Path

from ..cosim.flight import DEFAULT_SSP, resolve_scenario, seeded
from ..cosim.master import STEP_NS, Master

# ---- the calibration loop ---------------------------------------------------------------------
# A rigid aircraft's 12 states (body velocities and rates, Euler angles, position), linear
# stability-derivative aerodynamics (35 coefficient terms), gravity and constant thrust,
# integrated by classical RK4 with two 25 ms sub-steps per 0.05 s step: the arithmetic
# shape of the aircraft FMU's step, in plain Python floats, without FMI or numpy. Only a
# yardstick of the machine: the coefficients are of a B-737-size transport in landing
# configuration (orders of magnitude, not the steepland aircraft model).
_MASS, _IXX, _IYY, _IZZ, _IXZ = 40_000.0, 7.0e5, 3.3e6, 3.8e6, 1.0e5
_S, _B, _C, _RHO, _G, _THRUST = 91.0, 28.4, 3.4, 1.225, 9.80665, 6.0e4
_CX = (-0.10, 0.60, 0.0, -0.02)            # CX0, CX_alpha, CX_q, CX_de
_CZ = (-0.80, -5.0, -8.0, -0.40, -1.5)     # CZ0, CZ_alpha, CZ_q, CZ_de, CZ_alphadot
_CM = (0.02, -1.2, -20.0, -1.3, -5.0)      # Cm0, Cm_alpha, Cm_q, Cm_de, Cm_alphadot
_CY = (-0.9, 0.2, 0.4, 0.0, 0.16)          # CY_beta, CY_p, CY_r, CY_da, CY_dr
_CL = (-0.15, -0.45, 0.15, 0.10, 0.01)     # Cl_beta, Cl_p, Cl_r, Cl_da, Cl_dr
_CN = (0.15, -0.03, -0.25, -0.005, -0.09)  # Cn_beta, Cn_p, Cn_r, Cn_da, Cn_dr
_CD = (0.02, 0.05, 0.3, 0.01, 0.02, 0.03)  # CD0, CD_alpha, CD_alpha2, CD_de, spoiler, gear


def _derivatives(s: list, de: float, da: float, dr: float) -> list:
    u, v, w, p, q, r, phi, theta, psi, _, _, _ = s
    vt = math.sqrt(u * u + v * v + w * w)
    alpha, beta = math.atan2(w, u), math.asin(v / vt)
    qbar = 0.5 * _RHO * vt * vt
    qs, ch, bh = qbar * _S, _C / (2.0 * vt), _B / (2.0 * vt)
    cd = _CD[0] + _CD[1] * alpha + _CD[2] * alpha * alpha + _CD[3] * de + _CD[4] * 0.0 + _CD[5]
    cx = _CX[0] + _CX[1] * alpha + _CX[2] * q * ch + _CX[3] * de - cd
    cz = _CZ[0] + _CZ[1] * alpha + _CZ[2] * q * ch + _CZ[3] * de + _CZ[4] * 0.0
    cm = _CM[0] + _CM[1] * alpha + _CM[2] * q * ch + _CM[3] * de + _CM[4] * 0.0
    cy = _CY[0] * beta + _CY[1] * p * bh + _CY[2] * r * bh + _CY[3] * da + _CY[4] * dr
    cl = _CL[0] * beta + _CL[1] * p * bh + _CL[2] * r * bh + _CL[3] * da + _CL[4] * dr
    cn = _CN[0] * beta + _CN[1] * p * bh + _CN[2] * r * bh + _CN[3] * da + _CN[4] * dr
    sph, cph, sth, cth = math.sin(phi), math.cos(phi), math.sin(theta), math.cos(theta)
    sps, cps = math.sin(psi), math.cos(psi)
    fx = qs * cx + _THRUST - _MASS * _G * sth
    fy = qs * cy + _MASS * _G * cth * sph
    fz = qs * cz + _MASS * _G * cth * cph
    lm, mm, nm = qs * _B * cl, qs * _C * cm, qs * _B * cn
    du = fx / _MASS + r * v - q * w
    dv = fy / _MASS + p * w - r * u
    dw = fz / _MASS + q * u - p * v
    gam = _IXX * _IZZ - _IXZ * _IXZ
    dp = (_IZZ * (lm + _IXZ * p * q - (_IZZ - _IYY) * q * r) + _IXZ * (nm - (_IYY - _IXX) * p * q - _IXZ * q * r)) / gam
    dq = (mm - (_IXX - _IZZ) * p * r - _IXZ * (p * p - r * r)) / _IYY
    dr_ = (_IXX * (nm - (_IYY - _IXX) * p * q - _IXZ * q * r) + _IXZ * (lm + _IXZ * p * q - (_IZZ - _IYY) * q * r)) / gam
    tth = sth / cth
    dphi = p + (q * sph + r * cph) * tth
    dtheta = q * cph - r * sph
    dpsi = (q * sph + r * cph) / cth
    dx = u * cth * cps + v * (sph * sth * cps - cph * sps) + w * (cph * sth * cps + sph * sps)
    dy = u * cth * sps + v * (sph * sth * sps + cph * cps) + w * (cph * sth * sps - sph * cps)
    dz = -u * sth + v * sph * cth + w * cph * cth
    return [du, dv, dw, dp, dq, dr_, dphi, dtheta, dpsi, dx, dy, dz]


def _rk4(s: list, h: float, de: float, da: float, dr: float) -> list:
    k1 = _derivatives(s, de, da, dr)
    k2 = _derivatives([x + 0.5 * h * k for x, k in zip(s, k1)], de, da, dr)
    k3 = _derivatives([x + 0.5 * h * k for x, k in zip(s, k2)], de, da, dr)
    k4 = _derivatives([x + h * k for x, k in zip(s, k3)], de, da, dr)
    return [x + h / 6.0 * (a + 2.0 * b + 2.0 * c + d) for x, a, b, c, d in zip(s, k1, k2, k3, k4)]


def calibration(steps: int = 400) -> tuple[float, float]:
    """(wall s, CPU s) per 0.05 s step (two RK4 sub-steps) of the calibration loop, one timing."""
    s = [62.0, 0.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.05, 0.0, -3000.0, 0.0, -300.0]
    start = _clocks()
    for k in range(steps):
        de, da, dr = -0.05 + 0.002 * math.sin(0.1 * k), 0.01 * math.sin(0.05 * k), 0.0
        for _ in range(2):
            s = _rk4(s, 0.025, de, da, dr)
    wall, cpu = _since(start)
    if not all(math.isfinite(x) for x in s):
        raise RuntimeError(f"calibration loop diverged: {s}")
    return wall / steps, cpu / steps


# ---- the masters ---------------------------------------------------------------------------

def load_package(root: Path, alias: str):
    """The steepland package under `root`, imported as `alias` (its relative imports follow),
    so that an older checkout's master runs beside this one in the same process."""
    init = Path(root) / "steepland" / "__init__.py"
    if not init.exists():
        raise FileNotFoundError(f"{root}: no steepland/__init__.py (a checkout's root folder is expected)")
    spec = importlib.util.spec_from_file_location(alias, init, submodule_search_locations=[str(init.parent)])
    module = importlib.util.module_from_spec(spec)
    sys.modules[alias] = module
    spec.loader.exec_module(module)
    return module


def cosim_module(package, name: str):
    """The co-simulation module `name` (master, instances) of a package from load_package, in
    either layout: steepland/cosim/ now, steepland/ top level in checkouts before the split."""
    try:
        return importlib.import_module(f"{package.__name__}.cosim.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"{package.__name__}.cosim":
            raise
        return importlib.import_module(f"{package.__name__}.{name}")


def _clocks() -> tuple[float, float]:
    return time.perf_counter(), time.process_time()


def _since(start: tuple[float, float]) -> tuple[float, float]:
    """(wall s, CPU s of this process) since `start`."""
    wall, cpu = _clocks()
    return wall - start[0], cpu - start[1]


def _master_timer(master_cls, ssp: Path, scenario: dict, stop: float, backend: str):
    def run() -> tuple[float, float]:
        with master_cls(ssp, scenario, backend=backend) as m:
            start = _clocks()
            m.run(stop, stop_on=None)
            return _since(start)
    return run


def _libcosim_timer(ssp: Path, scenario: dict, stop: float):
    def run() -> tuple[float, float]:
        from ..cosim.crosscheck import libcosim_execution
        ex, _ = libcosim_execution(ssp, scenario)
        start = _clocks()
        if not ex.simulate_until(round(stop * 1e9)):
            raise RuntimeError("libcosim simulate_until failed")
        return _since(start)
    return run


def _time_simulate_ssp(ssp: Path, stop: float) -> tuple[float, float] | str:
    try:
        from fmpy.ssp.simulation import simulate_ssp
    except ImportError as exc:
        return f"not available ({exc})"
    start = _clocks()
    try:
        simulate_ssp(str(ssp), stop_time=stop, step_size=0.05)
    except Exception as exc:  # report why it does not run, as the benchmark's result
        return f"fails: {type(exc).__name__}: {str(exc).splitlines()[0][:120]}"
    return _since(start)


def bench(ssp: Path = DEFAULT_SSP, scenario: str = "default", stop: float = 100.0, repeat: int = 5,
          libcosim: bool = True, simulate_ssp: bool = True, baseline: Path | None = None) -> dict:
    """{master: [(wall s, CPU s) per repeat] or a string saying why it did not run},
    "calibration": [(wall s, CPU s) per step]."""
    values = resolve_scenario(scenario, ssp)
    with Master(ssp, {}) as m:
        values = seeded(values, 1, m.components)
        n_comp = len(m.components)
    n_steps = round(stop * 1e9 / STEP_NS)
    timers = {"steepland master, FMI": _master_timer(Master, ssp, values, stop, "fmi"),
              "same models in-process, no FMI": _master_timer(Master, ssp, values, stop, "python")}
    if baseline is not None:
        old = importlib.import_module(f"{load_package(baseline, 'steepland_baseline').__name__}.master").Master
        timers["baseline master, FMI"] = _master_timer(old, ssp, values, stop, "fmi")
        timers["baseline in-process, no FMI"] = _master_timer(old, ssp, values, stop, "python")
    if libcosim:
        timers["libcosim (libcosimpy)"] = _libcosim_timer(ssp, values, stop)
    walls: dict[str, list | str] = {name: [] for name in timers}
    walls["calibration"] = []
    for name, timer in timers.items():  # a warm-up, not timed: the FMUs' first import is paid here
        try:
            timer()
        except Exception as exc:  # noqa: BLE001 - a master that fails is a result of the benchmark
            walls[name] = f"fails: {type(exc).__name__}: {exc}"
    for _ in range(repeat):
        walls["calibration"].append(calibration())
        for name, timer in timers.items():
            if isinstance(walls[name], str):
                continue
            try:
                walls[name].append(timer())
            except Exception as exc:  # noqa: BLE001 - a master that fails is a result of the benchmark
                walls[name] = f"fails: {type(exc).__name__}: {exc}"
    if simulate_ssp:
        ran = _time_simulate_ssp(ssp, stop)
        walls["fmpy.ssp.simulate_ssp"] = ran if isinstance(ran, str) else [ran]

    cal = [w for w, _ in walls["calibration"]]
    cal_min, cal_med = min(cal) * 1e6, statistics.median(cal) * 1e6
    cal_cpu = min(c for _, c in walls["calibration"]) * 1e6
    cal_cpu_med = statistics.median(c for _, c in walls["calibration"]) * 1e6
    fmi = walls["steepland master, FMI"]
    ours = None if isinstance(fmi, str) else min(w for w, _ in fmi)
    print(f"steepland bench: {ssp}, scenario {scenario} (seed 1), {n_comp} components, {stop:g} s simulated "
          f"({n_steps} steps of 0.05 s), {repeat} repeats interleaved; load average "
          + ", ".join(f"{v:.2f}" for v in os.getloadavg()))
    print(f"calibration (pure-Python RK4 of a 12-state rigid body, 2 sub-steps per 0.05 s step): "
          f"min {cal_min:.1f} us, median {cal_med:.1f} us per step (CPU min {cal_cpu:.1f} us, "
          f"median {cal_cpu_med:.1f} us)")
    print(f"{'master':<32}{'wall s':>8}{'':>8}{'x real time':>12}{'':>8}{'CPU s':>8}{'':>8}{'CPU us':>8}"
          f"{'/ calibr.':>10}{'/ ours':>8}")
    print(f"{'':<32}{'min':>8}{'median':>8}{'min':>12}{'median':>8}{'min':>8}{'median':>8}{'/step':>8}"
          f"{'(CPU)':>10}{'(wall)':>8}")
    for name, w in walls.items():
        if name == "calibration":
            continue
        if isinstance(w, str):
            print(f"{name:<32}{w}")
            continue
        wall = [x for x, _ in w]
        lo, med = min(wall), statistics.median(wall)
        cpu, cpu_med = min(c for _, c in w), statistics.median(c for _, c in w)
        rel = f"{lo / ours:>8.2f}" if ours else f"{'':>8}"
        print(f"{name:<32}{lo:>8.3f}{med:>8.3f}{stop / lo:>12.1f}{stop / med:>8.1f}{cpu:>8.3f}{cpu_med:>8.3f}"
              f"{cpu / n_steps * 1e6:>8.1f}{cpu / n_steps * 1e6 / cal_cpu:>10.1f}{rel}")
    print("wall: the run after the system is opened (instantiation, initialization, every step), min and median "
          "of the repeats; CPU: this process's CPU time, min and median, which other jobs on a shared machine "
          "inflate far less than the wall time; CPU us/step and / calibr. (CPU per step over the calibration "
          "loop's) from the CPU min")
    return walls


def main(args) -> int:
    bench(Path(args.ssp), args.scenario, args.stop, args.repeat, not args.no_libcosim,
          baseline=Path(args.baseline) if args.baseline else None)
    return 0
