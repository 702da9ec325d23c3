"""One campaign run flown again in process (steepland.cosim.closed_loop), from the run's
parameter set (ResolvedCampaign.parameters): to look inside a run the campaign only
reports by its touchdown, with every signal of the four models at every step.

    from steepland.campaign import ResolvedCampaign, load
    from steepland.campaign.replay import loop_scenario
    from steepland.cosim.closed_loop import fly
    params = ResolvedCampaign(load("campaigns/robustness.toml"), "build/steepland.ssp").parameters(5)
    run = fly(loop_scenario(params))

The in-process loop steps the same models with the same exchange scheme as the FMU master
but not bit for bit the same arithmetic: a replay lands close to the campaign's run, not
exactly there (robustness runs 1, 5, 32, 97, 116 and 203: within 0.2-3.6 m and 0.01 m/s
of the campaign's touchdown, run 0 within 9 m), and a flight that is lost in turbulence
can diverge differently.
"""

from __future__ import annotations

from ..cosim.closed_loop import Scenario

#: the aircraft FMU's initial-state parameters -> closed_loop's explicit start point
_START = {"aircraft.x0_rwy": "x0", "aircraft.y0_rwy": "y0", "aircraft.height0": "height0",
          "aircraft.psi0": "psi0"}
_WIND = {"wind.turbulence_level": "turbulence_level", "wind.wind_speed": "wind_speed",
         "wind.wind_from": "wind_from", "wind.shear_profile": "shear_profile", "wind.seed": "seed"}


def loop_scenario(params: dict, t_max: float = 400.0) -> Scenario:
    """The closed-loop scenario for a campaign run's parameters {component.variable: value}."""
    start, aircraft, sensors, autopilot, fields = {}, {}, {}, {}, {}
    for name, value in params.items():
        comp, _, var = name.partition(".")
        if name in _START:
            start[_START[name]] = float(value)
        elif name in _WIND:
            fields[_WIND[name]] = value
        elif name == "aircraft.airspeed0":
            fields["airspeed"] = float(value)
        elif name == "aircraft.gamma0":
            if float(value) != 0.0:
                raise ValueError(f"{name} = {value!r}: the in-process loop starts in level flight only")
        elif comp == "aircraft":
            aircraft[var] = value
        elif name == "sensors.seed":
            fields["sensor_seed"] = int(value)
        elif comp == "sensors":
            sensors[var] = value
        elif comp == "autopilot":
            autopilot[var] = value
        else:
            raise ValueError(f"campaign parameter {name} = {value!r}: the in-process loop has no such input")
    missing = sorted(set(_START.values()) - set(start))
    if missing:
        raise ValueError(f"campaign parameters: no {', '.join(missing)} (aircraft.x0_rwy, y0_rwy, height0, psi0)")
    return Scenario(start=start, aircraft_params=aircraft, sensor_params=sensors, autopilot_params=autopilot,
                    t_max=t_max, **fields)


def table2_scenario(row: int, seed: int, t_max: float = 400.0) -> Scenario:
    """Table 2 row `row` (1-20) as a closed-loop scenario with the wind's and the sensors'
    seeds that `steepland.fly(..., seed=seed)` gives them (cosim.flight.SEEDED): the same
    draws as `steepland table2`'s landing of that row and seed."""
    from ..cosim.flight import SEEDED
    from ..ssp.scenarios import TABLE2

    p = dict(TABLE2[row - 1].parameters())
    p.update({f"{c}.seed": seed + SEEDED[c] for c in ("wind", "sensors")})
    return loop_scenario(p, t_max)
