"""What one landing gives: `Flight`, the one result type of a landing.

`Master.run` returns it, `steepland.fly` returns it (with the scenario and seed it flew),
and the in-process loop (closed_loop.fly) wraps one in its `Run`, with the same
component.variable names. A campaign stores each landing as one row of its table:
`Flight.row` is that row.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path

import numpy as np

#: the touchdown record of the aircraft FMU: its outputs td_<name> (units: TOUCHDOWN_UNITS); the
#: first contact of the airframe with the runway plane, a landing or an impact: `contact` says
#: which part touched (1 a main gear, 2 the nose gear, 3 the airframe: fmus/aircraft/vehicle.py CONTACT_*)
TOUCHDOWN = ("time", "x_rwy", "y_rwy", "sink_rate", "theta", "phi", "psi", "speed", "contact")
TOUCHDOWN_UNITS = {"time": "s", "x_rwy": "m", "y_rwy": "m", "sink_rate": "m/s", "theta": "rad",
                   "phi": "rad", "psi": "rad", "speed": "m/s", "contact": None}
#: the component whose outputs `touchdown` and td_* make the touchdown record
TOUCHDOWN_COMPONENT = "aircraft"


class Flight(Mapping):
    """One landing's recorded signals, a read-only mapping component.variable -> array over
    `time` (s); `units[name]` is each signal's unit as its FMU declares it (None:
    dimensionless or not a Real). `scenario` is the parameters it flew (component.variable
    -> value, seeds included), `seed` the seed `fly` derived them from (None: the
    scenario's own), `meta` what the master records about the run (archive, step, stop)."""

    def __init__(self, time: np.ndarray, columns: dict[str, np.ndarray], meta: dict | None = None,
                 units: dict[str, str | None] | None = None, scenario: dict | None = None,
                 seed: int | None = None):
        self.time = time
        self.columns = columns
        self.meta = meta if meta is not None else {}
        self.units = units if units is not None else {}
        self.scenario = scenario if scenario is not None else {}
        self.seed = seed

    def __getitem__(self, key: str) -> np.ndarray:
        return self.columns[key]

    def __contains__(self, key) -> bool:
        return key in self.columns

    def __iter__(self):
        return iter(self.columns)

    def __len__(self) -> int:
        return len(self.columns)

    def keys(self):
        return self.columns.keys()

    # Mapping's value comparison is ambiguous for arrays: one landing equals only itself
    __eq__ = object.__eq__
    __hash__ = object.__hash__

    @property
    def result(self) -> Flight:
        """The flight itself: code written when Flight wrapped a separate `Result` reads this."""
        return self

    def component(self, name: str) -> dict[str, np.ndarray]:
        """One component's signals, variable -> array (the same arrays, not copies)."""
        prefix = name + "."
        return {k[len(prefix):]: v for k, v in self.columns.items() if k.startswith(prefix)}

    @property
    def landed(self) -> bool:
        key = f"{TOUCHDOWN_COMPONENT}.touchdown"
        return key in self.columns and bool(self.columns[key][-1])

    @property
    def touchdown(self) -> dict[str, float]:
        """Touchdown record of the aircraft FMU (NaN if it did not touch down, and for a field a
        recording that names its signals left out)."""
        if not self.landed:
            return {k: math.nan for k in TOUCHDOWN}
        cols, prefix = self.columns, f"{TOUCHDOWN_COMPONENT}.td_"
        return {k: float(cols[prefix + k][-1]) if prefix + k in cols else math.nan for k in TOUCHDOWN}

    def row(self, final: list[str] = ()) -> dict:
        """The landing as one row of a campaign's table: landed, td_<name> (the touchdown),
        stopped_at (s) and final.<signal> (its last value; NaN if not recorded)."""
        out = {"landed": self.landed, **{f"td_{k}": v for k, v in self.touchdown.items()},
               "stopped_at": float(self.time[-1])}
        out.update({f"final.{r}": float(self.columns[r][-1]) if r in self.columns else math.nan
                    for r in final})
        return out

    def to_dataframe(self):
        """A pandas DataFrame, time first (pandas is not a dependency: install it to use this)."""
        import pandas as pd
        return pd.DataFrame({"time": self.time, **self.columns})

    def write_csv(self, path: str | Path, units: dict[str, str | None] | None = None) -> Path:
        """The signals as CSV: one header row of names (time first, then component.variable),
        one row per step; their units (`units`, default the flight's) in PATH-metadata.json
        beside it (CSVW: tableSchema.columns[i]["schema:unitText"]), none if there are none."""
        path = Path(path)
        units = self.units if units is None else units
        names = list(self.columns)
        data = np.column_stack([self.time] + [self.columns[n].astype(float) for n in names])
        header = ",".join(['"time"'] + [f'"{n}"' for n in names])
        np.savetxt(path, data, delimiter=",", header=header, comments="", fmt="%.17g")
        if units:
            from ..units import write_csv_metadata
            write_csv_metadata(path, ["time", *names], {"time": "s", **units})
        return path

    def write_parquet(self, path: str | Path, units: dict[str, str | None] | None = None) -> Path:
        """The signals as Parquet, each field's unit (`units`, default the flight's) in its
        metadata (field.metadata[b"unit"]), `meta` in the schema's metadata."""
        import pyarrow.parquet as pq

        from ..units import arrow_table
        units = self.units if units is None else units
        table = arrow_table({"time": self.time, **self.columns}, {"time": "s", **units})
        table = table.replace_schema_metadata({k: str(v) for k, v in self.meta.items()})
        pq.write_table(table, path)
        return Path(path)


def signal_units(components, names=None) -> dict[str, str | None]:
    """component.variable -> unit (None: dimensionless or not Real) of every variable of the
    master's components (name -> Component with its model description), or of `names` only."""
    units = {f"{name}.{v.name}": v.unit for name, c in components.items() for v in c.md.modelVariables}
    return units if names is None else {k: units.get(k) for k in names}
