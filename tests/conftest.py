"""Shared fixtures: FMUs are built once per test session into a temporary folder."""

from __future__ import annotations

import pytest

from steepland.fmi.builder import FMUS, build_fmu


@pytest.fixture(scope="session")
def fmu_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("fmus")


@pytest.fixture(scope="session")
def built_fmu(fmu_dir):
    """built_fmu('wind') -> path of the .fmu, built once per session."""
    cache: dict[str, str] = {}

    def get(name: str) -> str:
        if name not in cache:
            cache[name] = str(build_fmu(FMUS[name], fmu_dir))
        return cache[name]

    return get


@pytest.fixture(scope="session")
def built_system(built_fmu, tmp_path_factory):
    """The four FMUs and the SSP system made of them (the .ssp path), built once per session."""
    from pathlib import Path

    from steepland.ssp.system_build import build_system

    for name in ("aircraft", "wind", "mls_sensors", "autopilot"):
        built_fmu(name)
    return build_system(Path(built_fmu("aircraft")).parent, tmp_path_factory.mktemp("ssp"))


@pytest.fixture
def hosts(built_fmu):
    """hosts('wind') -> a fresh fmi_host.Host of that FMU, initialised unless start=False;
    every one is freed after the test."""
    from fmi_host import Host

    made = []

    def make(name: str = "wind", start: bool = True):
        h = Host(built_fmu(name), f"{name}{len(made)}")
        if start:
            h.start()
        made.append(h)
        return h

    yield make
    for h in made:
        h.free()


@pytest.fixture(scope="session")
def system_ssp(built_system):
    """The session's steepland.ssp (built_system), under the name older tests use: one build
    per session, not two."""
    return built_system


@pytest.fixture(scope="module")
def robustness(built_system):
    """campaigns/robustness.toml resolved on the session's system: .parameters(run) gives a
    run's full parameter set (for in-process replays, steepland.campaign.replay)."""
    from pathlib import Path

    from steepland.campaign.spec import ResolvedCampaign, load
    return ResolvedCampaign(load(Path(__file__).resolve().parents[1] / "campaigns" / "robustness.toml"),
                            built_system)
