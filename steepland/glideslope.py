"""The glideslope angle of a design: one value, the aircraft data's meta.design_gamma_rad.

`steepland design` writes the data's design point into the gains file (design.gamma0, the
flight-path angle, negative), so everything that needs the glideslope reads it from the gains
of the autopilot it flies: the start state of a scenario (steepland.cosim.closed_loop.
initial_state), the autopilot's own path and flare path (its parameter glideslope_angle),
the system's parameter sets (steepland.ssp.scenarios), and the figures and plots made of a
flight (steepland.analysis).

The autopilot FMU declares glideslope_angle with a start value of 6 deg (6.0 * pi/180) and
accepts 1 to 12 deg (fmus/autopilot/interface.py); a design outside that range is refused
before anything is built (check_design_gamma). A design whose angle is the FMU's start value
to rounding (the B-737's, 6 deg) sets no parameter: its system is the one it always was.
"""

from __future__ import annotations

import math
from pathlib import Path

from steepland_autopilot.interface import PARAMETERS as AUTOPILOT_PARAMETERS

#: the autopilot FMU's glideslope_angle: start value and accepted range, rad (positive)
_, _, _, AUTOPILOT_DEFAULT, GLIDESLOPE_MIN, GLIDESLOPE_MAX = next(
    p for p in AUTOPILOT_PARAMETERS if p[0] == "glideslope_angle")
#: the 6 deg design's two spellings, math.radians(6) and 6 * (pi/180), differ by 1 ulp
_SAME = 1e-12


def check_design_gamma(source, gamma0: float) -> float:
    """gamma0 (the data's meta.design_gamma_rad, rad, negative: the path descends) if the
    autopilot can fly its glideslope, -gamma0, else ValueError naming source and the field."""
    gs = -float(gamma0)
    if not (math.isfinite(gs) and GLIDESLOPE_MIN <= gs <= GLIDESLOPE_MAX):
        raise ValueError(
            f"{source}: key 'meta.design_gamma_rad': value {gamma0!r} rad ({math.degrees(-gs):.3g} deg) is not "
            f"a glideslope the autopilot flies: it must lie in [{-GLIDESLOPE_MAX!r}, {-GLIDESLOPE_MIN!r}] rad "
            f"(-{math.degrees(GLIDESLOPE_MAX):g} to -{math.degrees(GLIDESLOPE_MIN):g} deg, the range of the "
            f"autopilot's parameter glideslope_angle)")
    return float(gamma0)


def glideslope_angle(gains: dict) -> float:
    """The glideslope (rad, positive) the gains were designed for: -design.gamma0."""
    return -check_design_gamma(Path("gains file"), gains["design"]["gamma0"])


def autopilot_parameters(gains: dict | None) -> dict[str, float]:
    """The autopilot parameters that fly the design's glideslope: {} if the FMU's start value
    is it (to rounding) or gains is None (the shipped B-737 autopilot), else glideslope_angle."""
    if gains is None:
        return {}
    gs = glideslope_angle(gains)
    return {} if abs(gs - AUTOPILOT_DEFAULT) <= _SAME else {"glideslope_angle": gs}


def check_flyable(source, gains: dict) -> None:
    """ValueError naming source if the autopilot of `gains` cannot be initialised on the
    design's glideslope with its FMU's default parameters: its flare path (from the flare
    height, 45 m, the paper's for 6 deg, to the aim point) does not exist on a path this
    shallow. A partner may still fly it with a lower flare_height (a parameter)."""
    from steepland_autopilot.autopilot import Autopilot
    try:
        Autopilot(gains, autopilot_parameters(gains))
    except ValueError as exc:
        gs = glideslope_angle(gains)
        raise ValueError(f"{source}: key 'meta.design_gamma_rad': value {-gs!r} rad ({math.degrees(gs):.3g} deg "
                         f"glideslope): the autopilot cannot fly it with its default parameters: {exc}") from None


#: where an aircraft FMU ships its data file, and where a system archive ships the aircraft FMU
_FMU_DATA = "resources/data/"
_SSP_AIRCRAFT = "resources/steepland_aircraft.fmu"


def design_point(archive) -> tuple[float, float]:
    """(design airspeed m/s, design flight-path angle gamma0 rad, negative) of the aircraft data
    an aircraft FMU ships in resources/data/, or of the aircraft FMU a system archive (.ssp)
    ships: the trim a hands-off descent of that aircraft starts from. ValueError naming the
    file if there is no data file or its meta table is not valid."""
    import io
    import tomllib
    import zipfile

    from .runtime.aircraft_data import _meta
    path = Path(archive)
    try:
        with zipfile.ZipFile(path) as z:
            names = set(z.namelist())
            if _SSP_AIRCRAFT in names:    # a system: its aircraft FMU, read in memory
                inner, where = zipfile.ZipFile(io.BytesIO(z.read(_SSP_AIRCRAFT))), f"{path}!/{_SSP_AIRCRAFT}"
                names = set(inner.namelist())
            else:
                inner, where = z, str(path)
            data = sorted(n for n in names if n.startswith(_FMU_DATA) and n.endswith(".toml"))
            if len(data) != 1:
                raise ValueError(f"{where}: expected one aircraft data file in {_FMU_DATA}, found {data}")
            source = Path(f"{where}!/{data[0]}")
            try:
                doc = tomllib.loads(inner.read(data[0]).decode())
            except tomllib.TOMLDecodeError as e:
                raise ValueError(f"{source}: not valid TOML: {e}") from None
    except (FileNotFoundError, zipfile.BadZipFile) as e:
        raise ValueError(f"{path}: not an aircraft FMU or system archive: {e}") from None
    meta = _meta(source, doc)
    return float(meta["design_airspeed_mps"]), check_design_gamma(source, meta["design_gamma_rad"])
