"""Loader and schema of an aircraft landing-configuration data set (steepland/data/*_landing.toml;
the B-737's is b737_landing.toml, the MD-11's md11_landing.toml).

Standard library only (tomllib), so that it can be vendored into FMUs.

The file holds one TOML table per quantity, ``[name]`` with ``value`` (SI,
angles in rad), ``unit`` and ``source``; a ``[meta]`` table (the design point and
text); an optional ``[jsbsim_trim]`` table of plain numbers with one ``source``
string (and an optional ``units`` inline table), loaded under the keys
``jsbsim_trim.<name>``; and 1-D tables (``[kCLge]``, ``[kCDge]``: the ground-effect
factors) with ``h_over_b`` and ``factor`` arrays, ``unit`` and ``source``, which
`load` leaves out and `load_tables` returns.

Every field is declared in FIELDS (unit, accepted range, meaning; docs/aircraft-data.md
is generated from it): a file with a missing, unknown, non-numeric, non-finite,
out-of-range or wrongly united field is refused with a ValueError naming the file,
the field and the value, before anything is built from it.

    >>> from steepland.runtime.aircraft_data import load
    >>> d = load()                      # the B-737 (DEFAULT_PATH)
    >>> d["CL_alpha"], d["design_airspeed_mps"]

Sign conventions and axes are described in the file's ``[meta]`` table and in
docs/aircraft-data.md. Stability/body axis conversions are done by the callers.
"""

from __future__ import annotations

import difflib
import math
import tomllib
from bisect import bisect_right
from pathlib import Path

DATA_DIR = Path(__file__).resolve().parent.parent / "data"
DEFAULT_PATH = DATA_DIR / "b737_landing.toml"
#: the name every data set's file ends with (steepland/data/<name>_landing.toml)
SUFFIX = "_landing.toml"

META = "meta"
TRIM = "jsbsim_trim"
#: The 1-D tables of the data set and the names of their argument and value arrays.
TABLES: dict[str, tuple[str, str]] = {"kCLge": ("h_over_b", "factor"), "kCDge": ("h_over_b", "factor")}
#: accepted range of the table entries: (argument, value)
TABLE_RANGES = {"h_over_b": (0.0, 10.0), "factor": (0.0, 3.0)}

_INF = math.inf
#: Every quantity of a data set: name -> (unit, lowest, highest accepted value, meaning).
#: The ranges are those of a fixed-wing transport in landing configuration (wide on purpose:
#: they catch a wrong unit, a sign slip or a typo, not an unusual airplane). Sign conventions
#: are in the file's [meta] conventions; the ranges of the control derivatives enforce them.
#: The names are an interface: never rename.
FIELDS: dict[str, tuple[str, float, float, str]] = {
    # mass and inertia
    "mass": ("kg", 1.0e3, 1.0e6, "mass at the design point"),
    "mass_min": ("kg", 1.0e3, 1.0e6, "lowest mass the aircraft FMU accepts (its parameter `mass`)"),
    "mass_max": ("kg", 1.0e3, 1.0e6, "highest mass the aircraft FMU accepts (maximum landing weight)"),
    "Ixx": ("kg*m^2", 1.0e3, 1.0e9, "roll moment of inertia, body axes, about the CG"),
    "Iyy": ("kg*m^2", 1.0e3, 1.0e9, "pitch moment of inertia"),
    "Izz": ("kg*m^2", 1.0e3, 1.0e9, "yaw moment of inertia"),
    "Ixz": ("kg*m^2", -1.0e8, 1.0e8, "product of inertia, integral of x z dm (body x forward, z down)"),
    # geometry
    "S": ("m^2", 5.0, 1000.0, "wing reference area"),
    "b": ("m", 5.0, 100.0, "wing span"),
    "cbar": ("m", 0.5, 20.0, "mean aerodynamic chord"),
    "x_main_gear": ("m", -20.0, 20.0, "main-gear tyre bottom, body x from the CG (forward +)"),
    "y_main_gear": ("m", 0.5, 20.0, "main-gear tyre, body y (the gear is at +/- this)"),
    "z_main_gear": ("m", 0.0, 10.0, "main-gear tyre bottom, body z from the CG (down +)"),
    "x_nose_gear": ("m", 0.0, 60.0, "nose-gear tyre bottom, body x from the CG"),
    "z_nose_gear": ("m", 0.0, 10.0, "nose-gear tyre bottom, body z from the CG"),
    "x_accel": ("m", -50.0, 50.0, "accelerometer position, body x from the CG"),
    "y_accel": ("m", -10.0, 10.0, "accelerometer position, body y"),
    "z_accel": ("m", -10.0, 10.0, "accelerometer position, body z"),
    "x_thrust": ("m", -50.0, 50.0, "thrust point (mean of the engines), body x from the CG"),
    "z_thrust": ("m", -10.0, 10.0, "thrust point, body z from the CG (down +; above the CG < 0)"),
    "thrust_angle": ("rad", -0.2, 0.2, "thrust line pitch relative to body x (nose up +)"),
    "x_tail_arm": ("m", 1.0, 80.0, "horizontal-tail arm, aerodynamic reference point to the tail's aerodynamic centre"),
    "x_aero_ref": ("m", -10.0, 10.0, "aerodynamic reference point (where the ground-effect forces act), body x from the CG"),
    "z_aero_ref": ("m", -10.0, 10.0, "aerodynamic reference point, body z from the CG"),
    "z_htail_above_aero_ref": ("m", -10.0, 20.0, "height of the horizontal tail's aerodynamic centre above the aerodynamic reference point"),
    "cg_mac_ref": ("1", -0.5, 1.0, "trim CG as a fraction of the mean aerodynamic chord aft of its leading edge"),
    # longitudinal aerodynamics
    "alpha_ref": ("rad", -0.2, 0.4, "angle of attack of the reference (trim) point"),
    "alpha_stall": ("rad", 0.05, 0.5, "end of the linear lift curve: no trim is accepted above it"),
    "CL_ref": ("1", 0.0, 4.0, "lift coefficient at the reference point (stability axes)"),
    "CD_ref": ("1", 0.0, 1.0, "drag coefficient at the reference point"),
    "Cm_ref": ("1", -0.5, 0.5, "aerodynamic pitching-moment coefficient about the CG at the reference point"),
    "de_ref": ("rad", -0.5, 0.5, "elevator position of the intercepts CL_0, CD_0, Cm_0"),
    "ds_ref": ("rad", -0.5, 0.5, "stabilizer position of the intercepts"),
    "CL_0": ("1", -1.0, 4.0, "lift intercept: CL = CL_0 + CL_alpha alpha + ..."),
    "CL_alpha": ("1/rad", 0.5, 10.0, "lift-curve slope"),
    "CL_alphadot": ("1", -30.0, 30.0, "lift per alpha-dot cbar/(2V)"),
    "CL_q": ("1", -40.0, 40.0, "lift per q cbar/(2V)"),
    "CL_de": ("1/rad", -2.0, 2.0, "lift per rad of elevator"),
    "CL_ds": ("1/rad", -5.0, 5.0, "lift per rad of stabilizer"),
    "CL_u": ("1", -2.0, 2.0, "lift per unit u/U0"),
    "CD_0": ("1", 0.0, 1.0, "drag of the polar CD = CD_0 + CD_k (CL - CL_mindrag)^2 + ... at CL_mindrag"),
    "CD_k": ("1", 0.0, 0.5, "induced-drag factor of the polar"),
    "CL_mindrag": ("1", -2.0, 2.0, "lift coefficient of least drag"),
    "CD_alpha": ("1/rad", -5.0, 5.0, "slope of the polar at alpha_ref (used where the polar is not)"),
    "CD_de": ("1/rad", -2.0, 2.0, "direct drag per rad of elevator"),
    "CD_ds": ("1/rad", -2.0, 2.0, "direct drag per rad of stabilizer"),
    "CD_u": ("1", -2.0, 2.0, "drag per unit u/U0"),
    "Cm_0": ("1", -2.0, 2.0, "pitching-moment intercept"),
    "Cm_alpha": ("1/rad", -10.0, 2.0, "pitch stiffness about the CG"),
    "Cm_alphadot": ("1", -60.0, 60.0, "pitching moment per alpha-dot cbar/(2V)"),
    "Cm_q": ("1", -100.0, 0.0, "pitch damping per q cbar/(2V)"),
    "Cm_de": ("1/rad", -10.0, 0.0, "elevator power (trailing edge down +, nose down: negative)"),
    "Cm_ds": ("1/rad", -20.0, 0.0, "stabilizer power (leading edge up +, nose down: negative)"),
    "Cm_u": ("1", -2.0, 2.0, "pitching moment per unit u/U0"),
    # lateral-directional aerodynamics (body axes)
    "CY_beta": ("1/rad", -5.0, 1.0, "side force per rad of sideslip"),
    "CY_p": ("1", -5.0, 5.0, "side force per p b/(2V)"),
    "CY_r": ("1", -5.0, 5.0, "side force per r b/(2V)"),
    "CY_da": ("1/rad", -2.0, 2.0, "side force per rad of aileron"),
    "CY_dsp": ("1/rad", -2.0, 2.0, "side force per rad of spoiler"),
    "CY_dr": ("1/rad", -2.0, 2.0, "side force per rad of rudder (trailing edge left +)"),
    "Cl_beta": ("1/rad", -2.0, 1.0, "dihedral effect"),
    "Cl_p": ("1", -2.0, 0.0, "roll damping per p b/(2V)"),
    "Cl_r": ("1", -2.0, 2.0, "rolling moment per r b/(2V)"),
    "Cl_da": ("1/rad", 0.0, 2.0, "aileron roll power (positive aileron rolls right)"),
    "Cl_dsp": ("1/rad", 0.0, 2.0, "spoiler roll power (right-wing spoilers up +)"),
    "Cl_dr": ("1/rad", -1.0, 1.0, "rolling moment per rad of rudder"),
    "Cn_beta": ("1/rad", -1.0, 2.0, "weathercock stability"),
    "Cn_p": ("1", -2.0, 2.0, "yawing moment per p b/(2V)"),
    "Cn_r": ("1", -5.0, 0.5, "yaw damping per r b/(2V)"),
    "Cn_da": ("1/rad", -1.0, 1.0, "aileron yaw"),
    "Cn_dsp": ("1/rad", -1.0, 1.0, "spoiler yaw"),
    "Cn_dr": ("1/rad", -2.0, 0.0, "rudder power (trailing edge left +, nose left: negative)"),
    "spoiler_aileron_gearing": ("1", 0.0, 5.0, "spoiler deflection per aileron deflection (paper eq 16: 1.73)"),
    # propulsion
    "thrust_max": ("N", 1.0e3, 5.0e6, "total thrust at the throttle's upper stop, design point"),
    "thrust_idle": ("N", 0.0, 1.0e6, "total thrust at idle, design point"),
    "thrust_trim": ("N", 0.0, 5.0e6, "total thrust of the source model's trim (a check, not an input)"),
    "engine_time_constant": ("s", 0.1, 10.0, "first-order engine lag (paper eq 34)"),
    "engine_gain": ("N/(deg*s)", 1.0, 1.0e6, "engine rate gain of eq 34: thrust rate per degree of throttle"),
    "engine_static_gain": ("N/deg", 1.0, 1.0e7, "steady thrust per degree of throttle (engine_gain x engine_time_constant)"),
    "throttle_min_deg": ("deg", -90.0, 90.0, "throttle lever angle at idle"),
    "throttle_max_deg": ("deg", 0.0, 180.0, "throttle lever angle at maximum thrust"),
    "throttle_deg_range": ("deg", 1.0, 180.0, "throttle_max_deg - throttle_min_deg"),
    # limits and rates
    "da_max": ("rad", 0.01, 1.0, "aileron travel (+/-)"),
    "da_rate_max": ("rad/s", 0.01, 5.0, "aileron rate limit"),
    "dsp_max": ("rad", 0.0, 1.5, "spoiler travel"),
    "dr_max": ("rad", 0.01, 1.0, "rudder travel (+/-)"),
    "dr_rate_max": ("rad/s", 0.01, 5.0, "rudder rate limit"),
    "de_min": ("rad", -1.0, 0.0, "elevator travel, trailing edge up"),
    "de_max": ("rad", 0.0, 1.0, "elevator travel, trailing edge down"),
    "de_rate_max": ("rad/s", 0.01, 5.0, "elevator rate limit"),
    "ds_min": ("rad", -0.5, 0.0, "stabilizer travel, lower end"),
    "ds_max": ("rad", 0.0, 0.5, "stabilizer travel, upper end"),
    "ds_rate_max": ("rad/s", 1.0e-4, 1.0, "stabilizer rate limit"),
    "throttle_rate_max": ("deg/s", 0.1, 100.0, "throttle servo rate limit"),
    "servo_time_constant": ("s", 0.001, 1.0, "first-order lag of the aileron and elevator position servos"),
}
#: [meta] numbers: the design point every tool designs and flies at
META_NUMBERS: dict[str, tuple[str, float, float, str]] = {
    "design_airspeed_mps": ("m/s", 20.0, 150.0, "approach (design) true airspeed U0"),
    "design_gamma_rad": ("rad", -0.3, 0.0, "flight-path angle gamma0 of the design point (the glideslope, negative)"),
    "design_rho_kgm3": ("kg/m^3", 0.3, 1.5, "air density of the design point"),
}
#: [meta] texts
META_TEXTS: dict[str, str] = {
    "name": "short name of the data set (the name `steepland aircraft` lists, `build --aircraft` takes)",
    "aircraft": "the airplane, as FMU descriptions name it (e.g. 'B-737')",
    "description": "one paragraph: what the data set is",
    "flaps": "the flap setting of the data",
    "gear": "the gear position of the data",
    "derivation": "how the figures were obtained",
    "conventions": "axes, signs and units of the coefficients",
}
#: [jsbsim_trim] numbers (optional table: the source model's own trim, kept for checks)
TRIM_FIELDS: tuple[str, ...] = (
    "alpha", "theta", "gamma", "elevator", "pitch_trim_cmd_norm", "throttle", "thrust_lbf",
    "weight_lbf", "fuel_lbf", "vtrue_mps", "rho_kgm3", "h_sl_ft", "h_agl_ft", "cg_x_in", "cg_z_in")

#: Every quantity a data set must provide (kept for callers; all of FIELDS).
REQUIRED_KEYS: tuple[str, ...] = tuple(FIELDS)
#: Entries of the [meta] table.
REQUIRED_META: tuple[str, ...] = tuple(META_TEXTS) + tuple(META_NUMBERS)


def _resolve(path) -> Path:
    return DEFAULT_PATH if path is None else Path(path)


def _number(path: Path, key: str, value) -> float:
    # bool is an int subclass in Python: refuse it explicitly
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{path}: key {key!r}: value {value!r} is not a number")
    v = float(value)
    if not math.isfinite(v):
        raise ValueError(f"{path}: key {key!r}: value {value!r} is not finite")
    return v


def _in_range(path: Path, key: str, value: float, lo: float, hi: float, unit: str) -> float:
    if not lo <= value <= hi:
        raise ValueError(f"{path}: key {key!r}: value {value!r} {unit} is outside its accepted range "
                         f"[{lo:g}, {hi:g}] (docs/aircraft-data.md)")
    return value


def _source(path: Path, key: str, value, source) -> str:
    if not isinstance(source, str) or not source.strip():
        raise ValueError(f"{path}: key {key!r} (value {value!r}) has no source")
    return source


def _unknown(path: Path, where: str, keys, known) -> None:
    """ValueError for the first key not in `known`, naming the closest known one and saying
    whether that one is missing (a misspelt field is both unknown and missing)."""
    extra = sorted(set(keys) - set(known))
    if extra:
        name = extra[0] if not where else f"{where}.{extra[0]}"
        missing = [k for k in known if k not in keys]
        close = (difflib.get_close_matches(extra[0], missing, n=1, cutoff=0.3)
                 or difflib.get_close_matches(extra[0], list(known), n=1, cutoff=0.5))
        hint = ""
        if close:
            hint = f"; did you mean {close[0]!r}" + (" (missing)?" if close[0] not in keys else "?")
        raise ValueError(f"{path}: key {name!r} is unknown (value: {extra[0]!r}){hint} "
                         f"(known fields: docs/aircraft-data.md)")


def read_meta(path=None) -> dict:
    """The [meta] table as it is in the file (text and numbers), checked."""
    path = _resolve(path)
    return _meta(path, _read(path))


def _meta(path: Path, doc: dict) -> dict:
    meta = doc.get(META)
    if not isinstance(meta, dict):
        raise ValueError(f"{path}: key {META!r} is missing (value: {meta!r})")
    _unknown(path, META, meta, REQUIRED_META)
    for key in REQUIRED_META:
        if key not in meta:
            raise ValueError(f"{path}: key {META + '.' + key!r} is missing (value: none)")
    for key in META_TEXTS:
        if not isinstance(meta[key], str) or not meta[key].strip():
            raise ValueError(f"{path}: key {META + '.' + key!r}: value {meta[key]!r} is not a text")
    for key, (unit, lo, hi, _) in META_NUMBERS.items():
        _in_range(path, f"{META}.{key}", _number(path, f"{META}.{key}", meta[key]), lo, hi, unit)
    return dict(meta)


#: path -> (the file's bytes, its parsed document). fmi2Reset makes the aircraft and wind
#: FMUs build their models again, which read the data file five times between them: parsing
#: the TOML was about 25 of the 30-35 ms a campaign run's reset of the four FMUs took. The
#: bytes are read and compared every time, so an edited file is parsed again.
_PARSED: dict[Path, tuple[bytes, dict]] = {}


def _copy(value):
    """A parsed document's tables and arrays copied (the cache's own stays untouched)."""
    if isinstance(value, dict):
        return {k: _copy(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_copy(v) for v in value]
    return value


def _read(path: Path) -> dict:
    try:
        data = Path(path).read_bytes()
    except FileNotFoundError:
        raise ValueError(f"{path}: file not found") from None
    hit = _PARSED.get(path)
    if hit is None or hit[0] != data:
        try:
            hit = _PARSED[path] = (data, tomllib.loads(data.decode()))
        except tomllib.TOMLDecodeError as e:
            raise ValueError(f"{path}: not valid TOML: {e}") from None
    return _copy(hit[1])


def _trim_entries(path: Path, table) -> dict[str, tuple[float, str, str]]:
    if not isinstance(table, dict):
        raise ValueError(f"{path}: key {TRIM!r}: value {table!r} is not a table")
    units = table.get("units", {})
    if not isinstance(units, dict):
        raise ValueError(f"{path}: key {TRIM + '.units'!r}: value {units!r} is not a table")
    numbers = {k: v for k, v in table.items() if k not in ("source", "units")}
    _unknown(path, TRIM, numbers, TRIM_FIELDS)
    out = {}
    for k, v in numbers.items():
        key = f"{TRIM}.{k}"
        out[key] = (_number(path, key, v), str(units.get(k, "")), _source(path, key, v, table.get("source")))
    return out


def _consistency(path: Path, out: dict) -> None:
    """Relations between fields that a single range cannot express."""
    v = {k: e[0] for k, e in out.items()}
    pairs = (("de_min", "de_ref"), ("de_ref", "de_max"), ("ds_min", "ds_max"), ("thrust_idle", "thrust_max"),
             ("throttle_min_deg", "throttle_max_deg"), ("mass_min", "mass"), ("mass", "mass_max"),
             ("alpha_ref", "alpha_stall"))
    for lo, hi in pairs:
        if not v[lo] <= v[hi]:
            raise ValueError(f"{path}: key {lo!r} (value {v[lo]!r}) must not exceed key {hi!r} (value {v[hi]!r})")
    span = v["throttle_max_deg"] - v["throttle_min_deg"]
    if abs(v["throttle_deg_range"] - span) > 1e-6 * max(1.0, span):
        raise ValueError(f"{path}: key 'throttle_deg_range': value {v['throttle_deg_range']!r} is not "
                         f"throttle_max_deg - throttle_min_deg = {span!r}")


def load_with_sources(path=None) -> dict[str, tuple[float, str, str]]:
    """name -> (value, unit, source) for every quantity of the data set.

    Raises ValueError naming the file, the key and the value for a missing or unknown
    key, a non-numeric, non-finite or out-of-range value, a wrong unit or a missing
    source, and for a [meta] table that is not complete (read_meta)."""
    path = _resolve(path)
    doc = _read(path)
    _meta(path, doc)
    out: dict[str, tuple[float, str, str]] = {}
    _unknown(path, "", [k for k in doc if k not in (META, TRIM) and k not in TABLES], FIELDS)
    for name, table in doc.items():
        if name == META or name in TABLES:
            continue
        if name == TRIM:
            out.update(_trim_entries(path, table))
            continue
        if not isinstance(table, dict):
            raise ValueError(f"{path}: key {name!r}: value {table!r} is not a table")
        _unknown(path, name, table, ("value", "unit", "source"))
        if "value" not in table:
            raise ValueError(f"{path}: key {name + '.value'!r} is missing (value: none)")
        unit_want, lo, hi, _ = FIELDS[name]
        value = _number(path, name, table["value"])
        source = _source(path, name, table["value"], table.get("source"))
        unit = table.get("unit")
        if unit != unit_want:
            raise ValueError(f"{path}: key {name!r} (value {table['value']!r}) has unit {unit!r}, "
                             f"expected {unit_want!r}")
        out[name] = (_in_range(path, name, value, lo, hi, unit), unit, source)
    for key in REQUIRED_KEYS:
        if key not in out:
            raise ValueError(f"{path}: key {key!r} is missing (value: none)")
    _consistency(path, out)
    return out


def load_tables(path=None) -> dict[str, tuple[tuple[float, ...], tuple[float, ...]]]:
    """name -> (argument values, table values) of every table in TABLES.

    Raises ValueError naming the file, the key and the value for a missing table or
    array, a non-numeric, non-finite or out-of-range entry, arrays of different lengths
    or fewer than two points, an argument that does not increase, or a missing source."""
    path = _resolve(path)
    doc = _read(path)
    out = {}
    for name, (xname, yname) in TABLES.items():
        table = doc.get(name)
        if not isinstance(table, dict):
            raise ValueError(f"{path}: key {name!r} is missing (value: {table!r})")
        _unknown(path, name, table, (xname, yname, "unit", "source"))
        arrays = []
        for arr in (xname, yname):
            key = f"{name}.{arr}"
            values = table.get(arr)
            if not isinstance(values, list):
                raise ValueError(f"{path}: key {key!r}: value {values!r} is not an array")
            lo, hi = TABLE_RANGES[arr]
            arrays.append(tuple(_in_range(path, key, _number(path, key, v), lo, hi, "") for v in values))
        xs, ys = arrays
        if len(xs) != len(ys) or len(xs) < 2:
            raise ValueError(f"{path}: key {name!r}: {len(xs)} {xname} values and {len(ys)} {yname} "
                             f"values (need the same number, at least 2)")
        if any(b <= a for a, b in zip(xs, xs[1:])):
            raise ValueError(f"{path}: key {name + '.' + xname!r}: value {list(xs)!r} does not increase")
        _source(path, name, list(ys), table.get("source"))
        out[name] = (xs, ys)
    return out



def table_value(table, x: float) -> float:
    """A table (argument values, table values) at x: linear, clamped at its ends (JSBSim's)."""
    xs, ys = table
    if x <= xs[0]:
        return float(ys[0])
    if x >= xs[-1]:
        return float(ys[-1])
    i = bisect_right(xs, x) - 1
    return ys[i] + (ys[i + 1] - ys[i]) * (x - xs[i]) / (xs[i + 1] - xs[i])


def ground_effect_factors(tables) -> tuple[list[float], list[float], list[float]]:
    """(h/b grid, kCLge, kCDge): both ground-effect tables on the union of their points, where
    both are still exactly linear between neighbours; the aircraft FMU's model and the
    autopilot's copy of it (steepland/design/ground_effect.py) are built from this one grid."""
    grid = sorted(set(tables["kCLge"][0]) | set(tables["kCDge"][0]))
    return (grid, [table_value(tables["kCLge"], x) for x in grid],
            [table_value(tables["kCDge"], x) for x in grid])

def load(path=None) -> dict[str, float]:
    """name -> value (SI) for every quantity and the [meta] design point
    (design_airspeed_mps, design_gamma_rad, design_rho_kgm3); the tables are checked too."""
    path = _resolve(path)
    out = {k: v for k, (v, _, _) in load_with_sources(path).items()}
    load_tables(path)
    meta = read_meta(path)
    out.update({k: float(meta[k]) for k in META_NUMBERS})
    return out


# ----------------------------------------------------------------------- the known data sets

def known() -> dict[str, Path]:
    """name -> data file of every data set steepland ships (steepland/data/*_landing.toml),
    the B-737 first."""
    files = sorted(DATA_DIR.glob("*" + SUFFIX), key=lambda p: (p != DEFAULT_PATH, p.name))
    return {p.name[: -len(SUFFIX)]: p for p in files}


def resolve(name_or_file) -> Path:
    """The data file of a known data set's name, or the given file. ValueError naming the
    argument if it is neither."""
    text = str(name_or_file)
    sets = known()
    if text in sets:
        return sets[text]
    p = Path(text)
    if p.suffix == ".toml" and p.is_file():
        return p
    raise ValueError(f"aircraft {text!r}: neither a known data set ({', '.join(sets)}) nor a .toml file")


def data_file_in(folder) -> Path | None:
    """The one *_landing.toml in `folder` (an FMU's resources/data), None if there is none."""
    found = sorted(Path(folder).glob("*" + SUFFIX))
    if len(found) > 1:
        raise ValueError(f"{folder}: more than one aircraft data file ({', '.join(p.name for p in found)})")
    return found[0] if found else None


def schema_markdown() -> str:
    """The field-by-field table of docs/aircraft-data.md (generated: a test compares them)."""
    rows = ["| field | unit | accepted range | meaning |", "|---|---|---|---|"]
    rows += [f"| `meta.{k}` | text | | {m} |" for k, m in META_TEXTS.items()]
    rows += [f"| `meta.{k}` | {u} | [{lo:g}, {hi:g}] | {m} |" for k, (u, lo, hi, m) in META_NUMBERS.items()]
    rows += [f"| `{k}` | {u} | [{lo:g}, {hi:g}] | {m} |" for k, (u, lo, hi, m) in FIELDS.items()]
    rows += [f"| `{k}.{x}`, `{k}.{y}` | 1 | [{TABLE_RANGES[x][0]:g}, {TABLE_RANGES[x][1]:g}], "
             f"[{TABLE_RANGES[y][0]:g}, {TABLE_RANGES[y][1]:g}] | ground-effect factor table (increasing h/b, "
             f"at least 2 points) |" for k, (x, y) in TABLES.items()]
    rows.append(f"| `{TRIM}.*` (optional) | as its `units` | finite | the source model's own trim: "
                f"{', '.join(TRIM_FIELDS)} |")
    return "\n".join(rows) + "\n"


__all__ = ["DATA_DIR", "DEFAULT_PATH", "FIELDS", "META_NUMBERS", "META_TEXTS", "REQUIRED_KEYS",
           "REQUIRED_META", "TABLES", "data_file_in", "known", "load", "load_tables", "load_with_sources",
           "read_meta", "resolve", "schema_markdown"]
