"""`steepland build`, system part: write the .ssd and one .ssv per scenario and pack
build/steepland.ssp from the FMUs just built. The repository's ssp/ folder holds the same
files, committed (tests/test_scenarios.py checks they equal what the build writes)."""

from __future__ import annotations

import tempfile
from pathlib import Path

from fmpy import read_model_description

from .pack import pack, system_files
from .scenarios import ALL, for_aircraft
from .system import COMPONENTS, parameter_set, ssv_text

#: the committed copy in a source checkout (compared by the tests; never written by a build)
REPO_SSP = Path(__file__).resolve().parents[2] / "ssp"


def variable_table(build: Path, specs) -> tuple[dict[str, str], dict[str, str | None]]:
    types, units = {}, {}
    for spec in specs:
        md = read_model_description(str(build / f"{spec.fmu}.fmu"))
        for v in md.modelVariables:
            types[f"{spec.name}.{v.name}"] = v.type
            units[f"{spec.name}.{v.name}"] = v.unit if v.type == "Real" else None
    return types, units


def write_ssp_folder(build: Path, ssp_dir: Path, gains: dict | None = None) -> tuple:
    """Write ssp_dir/SystemStructure.ssd and ssp_dir/scenarios/*.ssv for the built FMUs;
    return the component specs in the system. Every scenario is also bound inline to each
    component it sets, as a parameter set named after the scenario (the default first).
    gains: the autopilot's (another aircraft's): every scenario is flown at its design
    airspeed (offsets such as Figure 19's kept) and starts where its eq 111 engages."""
    specs = tuple(s for s in COMPONENTS if (build / f"{s.fmu}.fmu").exists())
    names = {s.name for s in specs}
    (ssp_dir / "scenarios").mkdir(parents=True, exist_ok=True)
    types, units = variable_table(build, specs)
    scenarios = sorted(ALL.values(), key=lambda sc: sc.name != "default")
    if gains is not None:
        scenarios = [for_aircraft(sc, gains) for sc in scenarios]
    component_sets: dict[str, list[str]] = {s.name: [] for s in specs}
    for scenario in scenarios:
        values = {k: v for k, v in scenario.parameters(gains).items() if k.split(".")[0] in names}
        missing = [k for k in values if k not in types]
        if missing:
            raise KeyError(f"scenario {scenario.name}: {', '.join(missing)} not in the built FMUs")
        (ssp_dir / "scenarios" / f"{scenario.name}.ssv").write_text(
            ssv_text(scenario.name, values, types, units))
        for comp in component_sets:
            mine = {k: v for k, v in values.items() if k.split(".")[0] == comp}
            if mine:
                component_sets[comp].append(parameter_set(scenario.name, mine, types, units, f"{comp}."))
    (ssp_dir / "SystemStructure.ssd").write_text(system_files(build, specs, component_sets=component_sets))
    return specs


def build_system(build: Path, ssp_dir: Path | None = None, gains: dict | None = None) -> Path:
    """Pack build/steepland.ssp; its .ssd and .ssv files are written to ssp_dir if given,
    else to a temporary folder (the archive holds them: nothing is written outside build)."""
    if ssp_dir is None:
        with tempfile.TemporaryDirectory(prefix="steepland-ssp-") as tmp:
            return build_system(build, Path(tmp), gains)
    specs = write_ssp_folder(build, ssp_dir, gains)
    return pack(build, ssp_dir, build / "steepland.ssp", specs)
