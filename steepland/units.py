"""Units a scenario or campaign file may write a value in, converted to the SI unit its
FMU variable declares (every FMU interface is SI, angles in radians).

    [wind]
    wind_from = { value = 270.0, unit = "deg" }    # stored as 4.712 rad

A converted value remembers the SI unit it was converted to (`Quantity.si_unit`), so
that a unit of the wrong kind (knots for an angle) is refused against the variable's
declared unit instead of being scaled silently.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

#: unit a file may use -> (factor to SI, the SI unit it converts to; None: any)
CONVERSIONS: dict[str, tuple[float, str | None]] = {
    "m": (1.0, "m"), "ft": (0.3048, "m"),
    "m/s": (1.0, "m/s"), "kt": (1852.0 / 3600.0, "m/s"), "ft/s": (0.3048, "m/s"),
    "rad": (1.0, "rad"), "deg": (math.pi / 180.0, "rad"),
    "rad/s": (1.0, "rad/s"), "deg/s": (math.pi / 180.0, "rad/s"),
    "s": (1.0, "s"), "1": (1.0, "1"),
}


class UnitError(ValueError):
    pass


class Quantity(float):
    """A float in SI, converted from `text` (the value as the file wrote it)."""

    si_unit: str
    text: str

    def __new__(cls, value: float, unit: str):
        factor, si = CONVERSIONS[unit]
        q = super().__new__(cls, float(value) * factor)
        q.si_unit, q.text = si, f"{value!r} {unit}"
        return q

    def __reduce__(self):  # pickles (Dask) and copies as the plain SI float
        return float, (float(self),)


def known() -> str:
    return ", ".join(CONVERSIONS)


def quantity(entry: dict, where: str) -> Quantity:
    """`{ value = 270.0, unit = "deg" }` -> Quantity; anything else in the table is an error."""
    extra = set(entry) - {"value", "unit"}
    if extra or "value" not in entry or "unit" not in entry:
        raise UnitError(f"{where} = {entry!r}: expected {{ value = NUMBER, unit = UNIT }}")
    value, unit = entry["value"], entry["unit"]
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise UnitError(f"{where}: value = {value!r}: not a finite number")
    if unit not in CONVERSIONS:
        raise UnitError(f"{where}: unit = {unit!r}: not one of {known()}")
    return Quantity(value, unit)


def check_kind(value, declared: str | None, where: str) -> None:
    """A Quantity must have been converted to the variable's declared unit."""
    si = getattr(value, "si_unit", None)
    if si is not None and si != (declared or "1"):
        raise UnitError(f"{where}: {value.text} is not a quantity in {declared or 'no unit'}")


# ---- units in result files ----------------------------------------------------------------

def csv_metadata_path(csv: str | Path) -> Path:
    """Where a CSV's units are: CSVW's default location for a table's metadata."""
    return Path(f"{csv}-metadata.json")


def write_csv_metadata(csv: str | Path, columns: list[str], units: dict[str, str | None],
                       text: tuple[str, ...] = ()) -> Path:
    """A CSV on the Web (W3C CSVW) metadata file beside `csv`: one entry per column, a
    number's unit as schema.org's unitText ("1" where dimensionless), the `text` columns
    strings without a unit; the CSV itself stays a plain table that any reader takes."""
    csv = Path(csv)

    def column(c: str) -> dict:
        if c in text:
            return {"name": c, "titles": c, "datatype": "string"}
        return {"name": c, "titles": c, "datatype": "double", "schema:unitText": units.get(c) or "1"}
    meta = {"@context": ["http://www.w3.org/ns/csvw", {"schema": "http://schema.org/"}],
            "url": csv.name, "tableSchema": {"columns": [column(c) for c in columns]}}
    path = csv_metadata_path(csv)
    path.write_text(json.dumps(meta, indent=1) + "\n")
    return path


def read_csv_units(csv: str | Path) -> dict[str, str]:
    """column -> unit, from the metadata file write_csv_metadata wrote beside `csv`."""
    meta = json.loads(csv_metadata_path(csv).read_text())
    return {c["name"]: c["schema:unitText"] for c in meta["tableSchema"]["columns"] if "schema:unitText" in c}


def arrow_table(columns: dict, units: dict[str, str | None]):
    """A pyarrow Table whose every field carries {b"unit": ...} in its metadata
    ("1" where dimensionless; no entry for a column whose unit is not known)."""
    import pyarrow as pa
    arrays = {k: pa.array(v) for k, v in columns.items()}
    fields = [pa.field(k, a.type, metadata={"unit": units.get(k) or "1"} if k in units else None)
              for k, a in arrays.items()]
    return pa.Table.from_arrays(list(arrays.values()), schema=pa.schema(fields))


def write_csv_metadata_of(csv: str | Path, schema) -> Path:
    """write_csv_metadata for a CSV written from a pyarrow table: each field's b"unit"
    metadata, string fields as text."""
    import pyarrow as pa
    units = {f.name: (f.metadata or {}).get(b"unit", b"1").decode() for f in schema}
    text = tuple(f.name for f in schema if pa.types.is_string(f.type))
    return write_csv_metadata(csv, list(schema.names), units, text)
