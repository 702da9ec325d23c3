"""`steepland aircraft` and `steepland build --aircraft NAME|FILE [DEST]`: the aircraft data
sets steepland knows, and the FMUs and system for one of them.

One data file drives the build: the aircraft FMU and the wind FMU ship it (resources/data/,
their parameter defaults come from it), `steepland design` designs the autopilot for it
(design point, trim, limits; steepland.design.pipeline.aircraft_config for the weights) and
the autopilot FMU ships those gains; the system's scenarios are the paper's, flown at the
aircraft's design airspeed and started where its own eq 111 and glideslope criterion engage.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..design.pipeline import GAINS_FILE, dumps, gains_dict, run_design
from ..glideslope import check_flyable
from ..runtime import aircraft_data


def aircraft_lines() -> list[str]:
    """One line per known data set: name first, then the airplane, the design point, the file."""
    out = []
    for name, path in aircraft_data.known().items():
        meta = aircraft_data.read_meta(path)
        data = aircraft_data.load(path)
        out.append(f"{name}  {meta['aircraft']}: {data['mass']:.0f} kg, {meta['design_airspeed_mps']:.2f} m/s, "
                   f"{meta['design_gamma_rad'] * 57.29577951308232:.1f} deg ({path.name})")
    return out


def build_aircraft(aircraft: str, dest: Path | None = None) -> list[Path]:
    """Build the four FMUs and steepland.ssp for `aircraft` (a known name or a data file) into
    dest (default build/<name>); return what was written, the gains file first. Raises
    ValueError naming the file and field for bad data (a design flight path the autopilot
    cannot fly among them), DesignError naming the axis when the design cannot be stabilized,
    before any FMU is built."""
    from ..fmi.builder import build_all
    from ..ssp.system_build import build_system
    path = aircraft_data.resolve(aircraft)
    meta = aircraft_data.read_meta(path)
    design = run_design(aircraft=path)      # loads and checks the whole data file first
    dest = Path(dest) if dest is not None else Path("build") / meta["name"]
    text = dumps(gains_dict(design))
    check_flyable(path, json.loads(text))    # its flare path exists on the design's glideslope
    dest.mkdir(parents=True, exist_ok=True)
    gains_path = dest / GAINS_FILE
    gains_path.write_text(text)
    data = path.read_bytes()
    files = {"aircraft": {path.name: data}, "wind": {path.name: data},
             "autopilot": {GAINS_FILE: text.encode()}}
    built = [gains_path, *build_all(dest, data=files)]
    built.append(build_system(dest, dest / "ssp", json.loads(text)))
    return built


def aircraft_main(args) -> int:
    print("\n".join(aircraft_lines()))
    return 0
