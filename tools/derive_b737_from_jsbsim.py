#!/usr/bin/env python3
"""Derive the B-737 landing-configuration data set from JSBSim's public 737 model.

What it does
------------
1. Copies JSBSim's ``aircraft/737`` into a temporary directory with the
   top-level ``<input>`` elements removed, and also calls
   ``fdm.disable_input()`` before the first ``run_ic()``: the model opens no
   sockets (JSBSim's 737 XML opens TCP/UDP input sockets on all interfaces at
   every run_ic() otherwise).
2. Sets the landing configuration: flaps full (fcs/flap-cmd-norm = 1), gear
   down, 83,000 lb empty + 7,000 lb fuel (3,500 lb in each wing tank, centre
   tank empty) = 90,000 lb, and trims (JSBSim full trim) at the design point:
   61.73 m/s true airspeed, flight-path angle -6 deg, ISA sea level
   (rho = 1.225 kg/m^3; the terrain is put 500 ft below sea level so the
   aircraft is out of JSBSim's ground-effect tables).
3. Re-evaluates the ``<aerodynamics>`` functions of 737.xml in Python (a small
   evaluator for the elements the file uses: product, table, property,
   value), checks that it reproduces JSBSim's own force and moment outputs at
   the trim point, transfers the moments from the aerodynamic reference point
   to the centre of gravity as JSBSim does, and takes small central
   differences in alpha, beta, p, q, r, alphadot, speed and the surfaces.
4. Fills the derivatives 737.xml does not have (CL_q, CL_alphadot, CY_p, CY_r,
   CY_da, CY_dr, Cn_p, Cn_da, stabilizer and spoiler derivatives) with the
   handbook estimates documented in docs/b737-data.md and in each entry's
   ``source`` string.
5. Writes steepland/data/b737_landing.toml (``--write``) or prints it.

The same steps derive other JSBSim transports with the 737's XML structure; what differs is
the airframe's ``Profile`` (PROFILES: model, loading, design speed, gear contact names and the
texts of the figures its XML lacks). ``--aircraft md11`` writes
steepland/data/md11_landing.toml (docs/md11-data.md).

Usage::

    .venv/bin/python tools/derive_b737_from_jsbsim.py            # print the B-737's
    .venv/bin/python tools/derive_b737_from_jsbsim.py --write    # write file
    .venv/bin/python tools/derive_b737_from_jsbsim.py --aircraft md11 --write
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import jsbsim

# ----------------------------------------------------------------------------
# Units (exact definitions)
# ----------------------------------------------------------------------------
FT = 0.3048                      # m
IN = 0.0254                      # m
LBF = 4.4482216152605            # N
G0 = 9.80665                     # m/s^2
LBM = 0.45359237                 # kg
SLUG = LBF / FT                  # kg  (1 lbf s^2/ft)
SLUG_FT2 = SLUG * FT * FT        # kg m^2
SLUG_FT3 = SLUG / FT ** 3        # kg/m^3
KT = 1852.0 / 3600.0             # m/s
DEG = math.pi / 180.0

# ----------------------------------------------------------------------------
# Design point and configuration
# ----------------------------------------------------------------------------
RHO_DESIGN = 1.225               # kg/m^3 (ISA sea level)
H_SL_FT = 0.0                    # ISA sea level ...
TERRAIN_FT = -500.0              # ... with the ground 500 ft below: no ground effect
C_SPA = 1.73                     # paper eq (16): delta_sp = 1.73 delta_A
AILERON_SHARE = 0.5              # share of JSBSim's roll power given to the ailerons
K_ADVERSE_YAW = -0.15            # Nelson's empirical aileron-yaw factor K (Cn_da = 2 K CL Cl_da)
SPOILER_YAW_RATIO = 0.1          # Cn_dsp / Cl_dsp (small proverse yaw, assumption)

# The height of the horizontal tail's aerodynamic centre above JSBSim's AERORP (the XML has no
# tail height) is the profile's htail_above_rp (estimate, not from a drawing)
AERORP_MAC_FRACTION = 0.25       # assumption: 737.xml's AERORP is the quarter-chord point of the MAC
GROUND_EFFECT_TABLES = ("aero/function/kCLge", "aero/function/kCDge")

PAPER_ENGINE_POLE = 0.5          # 1/s, paper eq (34)
PAPER_ENGINE_GAIN_KLBF = 0.298   # 1000 lbf / (deg s), paper eq (34)

SCRIPT = "tools/derive_b737_from_jsbsim.py"
REPO = Path(__file__).resolve().parents[1]


class Profile:
    """What differs between the airframes this tool derives: which JSBSim model, its loading
    and design speed, the names of its gear contacts, and the texts of the figures that are
    not in its XML (each an assumption with its reason)."""

    def __init__(self, **kw):
        self.__dict__.update(kw)

    @property
    def xml(self):
        return f"{self.model}.xml"

    @property
    def jsb(self):
        return f"JSBSim {jsbsim.__version__} aircraft/{self.model}/{self.model}.xml"


PROFILES = {
    "b737": Profile(
        name="b737", aircraft="B-737", model="737", engine="CFM56", v_design=61.73, gamma_deg=-6.0,
        v_design_text="61.73 m/s", fuel_lbs=(3500.0, 3500.0, 0.0), weight_lbs=90000.0,
        contacts=("Left Main Gear", "Right Main Gear", "Nose Gear"), ground_effect_model="737",
        fin_arm_ft=None, fin_arm_text="",
        mass_text="emptywt 83,000 lb + 7,000 lb fuel (tanks 0/1 = 3,500 lb each, centre 0), "
                  "inertia/mass-slugs = {mass_slug:.3f} slug at trim (JSBSim's 737 trims on -6 deg only near "
                  "90,000 lb; at its default 107,000 lb the elevator saturates)",
        mass_min=(83000.0, "{jsb}: emptywt 83,000 lb, the empty weight of the data's airplane (the aircraft "
                           "FMU's lowest mass)"),
        mass_max=(114000.0, "the 737-300's maximum landing weight, 114,000 lb / 51,709 kg (Boeing 737 Classic "
                            "operations manual, Limitations)"),
        htail_above_rp=2.0,
        htail_text="estimate (737.xml gives no tail height): height of the horizontal tail's aerodynamic centre "
                   "above AERORP in body axes; the 737's stabilizer sits near the fuselage centreline and its low "
                   "wing at the fuselage bottom, about half the 3.76 m (12 ft 4 in) fuselage depth lower; used only "
                   "by the ground-effect downwash at the tail",
        gearing_text="paper eq (16): delta_sp = 1.73 delta_A (the TCV B-737's flight spoilers slaved to the wheel)",
        ds_text="assumption: Boeing 737 FCOM (737NG, D6-27370, 9.20 Flight Controls) gives stabilizer trim in "
                "units (manual trim -0.20 to 16.9 units; AMM task 27-41-00 travel 0 to 17 units); 1 unit taken as "
                "1 deg and the 17 deg travel centred on ds_ref (placement unknown)",
        ds_rate_text="assumption: order of the B-737 electric stabilizer trim rate with flaps extended, 0.4 deg/s; "
                     "no citable Boeing figure found",
        header="B-737 (NASA TCV) landing-configuration data set for steepland.", doc="docs/b737-data.md",
        description=(
            "NASA TCV B-737 steep-approach autoland: aircraft data set at the design point (landing flaps, gear "
            "down, 61.73 m/s true airspeed, -6 deg flight path, ISA sea level), derived from JSBSim's public 737 "
            "model with handbook estimates for the derivatives that model lacks. Every figure carries its source."),
        derivation_tail=(
            "No published NASA/Boeing B-737 derivative set could be read "
            "(NASA/CR-2004-213021, B-737 Linear Autoland Simulink Model, was found but its tables were not "
            "accessible)."),
    ),
    "md11": Profile(
        name="md11", aircraft="MD-11", model="MD11", engine="CF6-80C2", v_design=65.70, gamma_deg=-5.3,
        v_design_text="65.70 m/s",
        fuel_lbs=(7500.0, 7500.0, 7500.0, 7500.0), weight_lbs=408300.0,
        contacts=("LEFT_MLG", "RIGHT_MLG", "NOSE_LG"), ground_effect_model="737",
        fin_arm_ft="htailarm",
        fin_arm_text="MD11.xml gives vtailarm = 0 (not set): the fin arm l_v is taken as its htailarm "
                     "(assumption: fin and tailplane sit at about the same distance aft)",
        mass_text="emptywt 378,300 lb + 30,000 lb fuel (7,500 lb in each of the 4 tanks, all at the CG), "
                  "inertia/mass-slugs = {mass_slug:.3f} slug at trim (assumption: a landing with about "
                  "30,000 lb of fuel left)",
        mass_min=(378300.0, "{jsb}: emptywt 378,300 lb, the empty weight of the data's airplane (the aircraft "
                            "FMU's lowest mass)"),
        mass_max=(481500.0, "the MD-11's maximum design landing weight, 481,500 lb (basic passenger version, "
                            "as McDonnell Douglas' airport-planning characteristics give it; not read from the "
                            "document here)"),
        htail_above_rp=3.0,
        htail_text="estimate (MD11.xml gives no tail height): height of the horizontal tail's aerodynamic "
                   "centre above AERORP in body axes; the MD-11's tailplane sits on the rear fuselage near its "
                   "centreline, the low wing at the fuselage bottom, about half the 6.0 m fuselage diameter "
                   "lower; used only by the ground-effect downwash at the tail",
        gearing_text="assumption: the paper's eq (16) gearing delta_sp = 1.73 delta_A of the TCV B-737 (no MD-11 "
                     "figure; the roll power is split as for the B-737, see Cl_da)",
        ds_text="assumption (no MD-11 figure found; MD11.xml has no stabilizer): the B-737's stabilizer trim "
                "travel, 17 units taken as 17 deg centred on ds_ref",
        ds_rate_text="assumption (no MD-11 figure found): the B-737's 0.4 deg/s stabilizer trim rate",
        header="MD-11 landing-configuration data set for steepland.", doc="docs/md11-data.md",
        description=(
            "MD-11 (three-engine wide-body transport) on its 5.3 deg steep approach: aircraft data set at the "
            "design point (landing flaps, gear down, 65.70 m/s true airspeed, -5.3 deg flight path, ISA sea level, "
            "408,300 lb), derived by the same tool as the B-737's from JSBSim's public MD11 model, with the same "
            "handbook estimates for the derivatives that model lacks. Every figure carries its source."),
        derivation_tail=(
            "The design airspeed is the model's 1-g stall speed in landing configuration (CL_max = the CLalpha "
            "table's peak plus dCLflap, at 408,300 lb) times 1.1541, the ratio of the paper's 61.73 m/s to the "
            "same stall speed of JSBSim's 737. The flight path is the steepest (to 0.1 deg) on which the model "
            "keeps the B-737's idle-thrust margin from its approach speed to 10 m/s above it "
            "(tools/idle_margin_speed.py --glideslope); docs/md11-data.md."),
    ),
}
P = PROFILES["b737"]       # the airframe being derived (main() sets it)
#: the paper's 61.73 m/s over the 1-g stall speed of JSBSim's 737 in landing configuration
#: (53.488 m/s, stall_speed at 90,000 lb; printed in the diagnostics): the other airframes fly
#: their approach with the same margin
V_OVER_VS_737 = 1.1541
#: the B-737 data's throttle travel, deg ((thrust_max - thrust_idle) / the paper's eq 34 static gain)
THROTTLE_RANGE_737 = 57.57453


# ----------------------------------------------------------------------------
# JSBSim set-up and trim
# ----------------------------------------------------------------------------
def _stripped_aircraft_dir(root: Path) -> Path:
    """A temporary aircraft directory whose model XML has no top-level <input>."""
    tmp = Path(tempfile.mkdtemp(prefix=f"{P.name}_jsbsim_"))
    shutil.copytree(root / "aircraft" / P.model, tmp / P.model)
    xml_path = tmp / P.model / P.xml
    tree = ET.parse(xml_path)
    top = tree.getroot()
    for element in list(top.findall("input")):
        top.remove(element)
    tree.write(xml_path)
    return tmp


def trim_jsbsim():
    """Load the model, set the landing configuration and trim at the design point."""
    root = Path(jsbsim.get_default_root_dir())
    aircraft_dir = _stripped_aircraft_dir(root)
    fdm = jsbsim.FGFDMExec(str(root))
    fdm.set_debug_level(0)
    fdm.set_aircraft_path(str(aircraft_dir))
    fdm.set_engine_path(str(root / "engine"))
    fdm.set_systems_path(str(root / "systems"))
    try:
        if not fdm.load_model(P.model):
            raise RuntimeError(f"JSBSim could not load the {P.model}")
    finally:
        shutil.rmtree(aircraft_dir, ignore_errors=True)   # everything is loaded by now
    fdm.disable_input()  # belt and braces: no <input> left, and no sockets either

    for i, lbs in enumerate(P.fuel_lbs):
        fdm[f"propulsion/tank[{i}]/contents-lbs"] = lbs
    fdm["ic/terrain-elevation-ft"] = TERRAIN_FT
    fdm["ic/h-sl-ft"] = H_SL_FT
    fdm["ic/vt-kts"] = P.v_design / KT
    fdm["ic/gamma-deg"] = P.gamma_deg
    fdm["ic/beta-deg"] = 0.0
    fdm["ic/phi-deg"] = 0.0
    fdm["ic/psi-true-deg"] = 0.0
    fdm["fcs/flap-cmd-norm"] = 1.0
    fdm["gear/gear-cmd-norm"] = 1.0
    fdm["propulsion/set-running"] = -1
    fdm.run_ic()
    fdm["simulation/do_simple_trim"] = 1  # full trim; raises if it fails

    checks = {
        "fcs/flap-pos-norm": 1.0,
        "gear/gear-pos-norm": 1.0,
        "inertia/weight-lbs": P.weight_lbs,
    }
    for prop, want in checks.items():
        if abs(fdm[prop] - want) > 1e-6 * max(1.0, abs(want)):
            raise RuntimeError(f"after trim {prop} = {fdm[prop]}, expected {want}")
    if abs(fdm["velocities/vt-fps"] * FT - P.v_design) > 1e-3:
        raise RuntimeError("trim airspeed differs from the design airspeed")
    if abs(fdm["flight-path/gamma-deg"] - P.gamma_deg) > 1e-3:
        raise RuntimeError(f"trim flight-path angle differs from {P.gamma_deg:g} deg")
    return fdm, root


# ----------------------------------------------------------------------------
# A small evaluator for the JSBSim functions used by 737.xml
# ----------------------------------------------------------------------------
class Table:
    """JSBSim 1-D or 2-D table: linear interpolation, clamped at the ends."""

    def __init__(self, element: ET.Element):
        self.vars = [(iv.get("lookup", "row"), iv.text.strip())
                     for iv in element.findall("independentVar")]
        rows = [r.split() for r in element.find("tableData").text.strip().splitlines()
                if r.strip()]
        if len(self.vars) == 1:
            self.x = [float(r[0]) for r in rows]
            self.y = [float(r[1]) for r in rows]
        elif len(self.vars) == 2:
            self.cols = [float(c) for c in rows[0]]
            self.x = [float(r[0]) for r in rows[1:]]
            self.z = [[float(c) for c in r[1:]] for r in rows[1:]]
        else:
            raise NotImplementedError("3-D tables are not used by the 737")

    @staticmethod
    def _locate(grid, v):
        if v <= grid[0]:
            return 0, 0.0
        if v >= grid[-1]:
            return len(grid) - 2, 1.0
        for i in range(len(grid) - 1):
            if grid[i] <= v <= grid[i + 1]:
                return i, (v - grid[i]) / (grid[i + 1] - grid[i])
        raise AssertionError

    def value(self, props):
        if len(self.vars) == 1:
            i, f = self._locate(self.x, props[self.vars[0][1]])
            return self.y[i] + f * (self.y[i + 1] - self.y[i])
        row = dict(self.vars)["row"]
        col = dict(self.vars)["column"]
        i, f = self._locate(self.x, props[row])
        j, g = self._locate(self.cols, props[col])
        z = self.z
        top = z[i][j] + g * (z[i][j + 1] - z[i][j])
        bot = z[i + 1][j] + g * (z[i + 1][j + 1] - z[i + 1][j])
        return top + f * (bot - top)


def evaluate(element: ET.Element, props: dict) -> float:
    tag = element.tag
    if tag == "function":
        children = list(element.findall("./*"))
        children = [c for c in children if c.tag != "description"]
        if len(children) != 1:
            raise NotImplementedError(f"function {element.get('name')} has {len(children)} operands")
        return evaluate(children[0], props)
    if tag == "product":
        out = 1.0
        for c in element:
            if c.tag != "description":
                out *= evaluate(c, props)
        return out
    if tag == "sum":
        return sum(evaluate(c, props) for c in element if c.tag != "description")
    if tag == "property":
        name = element.text.strip()
        if name.startswith("-"):
            return -props[name[1:]]
        return props[name]
    if tag == "value":
        return float(element.text)
    if tag == "table":
        return Table(element).value(props)
    raise NotImplementedError(f"JSBSim element <{tag}> is not supported by this evaluator")


class AeroModel:
    """The <aerodynamics> section of 737.xml, evaluated outside JSBSim."""

    AXES = ("DRAG", "SIDE", "LIFT", "ROLL", "PITCH", "YAW")

    def __init__(self, xml_path: Path):
        top = ET.parse(xml_path).getroot()
        aero = top.find("aerodynamics")
        self.named = list(aero.findall("function"))           # aero/function/*
        self.axes = {a.get("name"): list(a.findall("function")) for a in aero.findall("axis")}
        for name, funcs in self.axes.items():
            if name not in self.AXES:
                raise NotImplementedError(f"axis {name}")
            for f in funcs:
                if f.get("apply_at_cg") == "true":
                    raise NotImplementedError("apply_at_cg functions are not handled")
        self.properties = sorted({p.text.strip().lstrip("-") for p in aero.iter("property")}
                                 | {iv.text.strip() for iv in aero.iter("independentVar")})

    def axis_values(self, props: dict) -> dict:
        """Per-function values (lbf or lbf ft) and axis sums; fills aero/cl-squared."""
        props = dict(props)
        for f in self.named:
            props[f.get("name")] = evaluate(f, props)
        out = {}
        lift = 0.0
        for f in self.axes["LIFT"]:
            v = evaluate(f, props)
            out[f.get("name")] = v
            lift += v
        qs = props["aero/qbar-psf"] * props["metrics/Sw-sqft"]
        props["aero/cl-squared"] = (lift / qs) ** 2
        sums = {"LIFT": lift}
        for axis in ("DRAG", "SIDE", "ROLL", "PITCH", "YAW"):
            s = 0.0
            for f in self.axes.get(axis, []):
                v = evaluate(f, props)
                out[f.get("name")] = v
                s += v
            sums[axis] = s
        return out, sums, props


def tw2b(alpha, beta):
    """JSBSim's wind-to-body matrix (FGAuxiliary)."""
    ca, sa, cb, sb = math.cos(alpha), math.sin(alpha), math.cos(beta), math.sin(beta)
    return ((ca * cb, -ca * sb, -sa),
            (sb, cb, 0.0),
            (sa * cb, -sa * sb, ca))


def matvec(m, v):
    return tuple(sum(m[i][j] * v[j] for j in range(3)) for i in range(3))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


class Airframe:
    """Coefficients about the CG as functions of the state, from 737.xml."""

    def __init__(self, fdm, xml_path: Path):
        self.xml_path = xml_path
        self.model = AeroModel(xml_path)
        self.base = {p: fdm[p] for p in self.model.properties}
        self.rho_slug = fdm["atmosphere/rho-slugs_ft3"]
        self.a_fps = fdm["atmosphere/a-fps"]
        self.S = fdm["metrics/Sw-sqft"]
        self.b = fdm["metrics/bw-ft"]
        self.c = fdm["metrics/cbarw-ft"]
        # aerodynamic reference point relative to the CG, body axes (ft),
        # exactly as FGMassBalance::StructuralToBody does it
        rp = self._location(xml_path, "metrics", "AERORP")
        cg = (fdm["inertia/cg-x-in"], fdm["inertia/cg-y-in"], fdm["inertia/cg-z-in"])
        self.r_rp = ((cg[0] - rp[0]) / 12.0, (rp[1] - cg[1]) / 12.0, (cg[2] - rp[2]) / 12.0)
        self.trim_state = dict(
            alpha=fdm["aero/alpha-rad"], beta=fdm["aero/beta-rad"],
            V=fdm["velocities/vt-fps"], p=fdm["velocities/p-aero-rad_sec"],
            q=fdm["velocities/q-aero-rad_sec"], r=fdm["velocities/r-aero-rad_sec"],
            alphadot=fdm["aero/alphadot-rad_sec"], de=fdm["fcs/elevator-pos-rad"],
            da=fdm["fcs/left-aileron-pos-rad"], dr=fdm["fcs/rudder-pos-rad"])

    @staticmethod
    def _location(xml_path, section, name):
        top = ET.parse(xml_path).getroot()
        for loc in top.find(section).findall("location"):
            if loc.get("name") == name:
                assert loc.get("unit") == "IN"
                return tuple(float(loc.find(k).text) for k in ("x", "y", "z"))
        raise KeyError(name)

    def props(self, s):
        p = dict(self.base)
        V = s["V"]
        p["aero/alpha-rad"] = s["alpha"]
        p["aero/beta-rad"] = s["beta"]
        p["aero/qbar-psf"] = 0.5 * self.rho_slug * V * V
        p["velocities/mach"] = V / self.a_fps
        p["aero/bi2vel"] = self.b / (2.0 * V)
        p["aero/ci2vel"] = self.c / (2.0 * V)
        p["velocities/p-aero-rad_sec"] = s["p"]
        p["velocities/q-aero-rad_sec"] = s["q"]
        p["velocities/r-aero-rad_sec"] = s["r"]
        p["aero/alphadot-rad_sec"] = s["alphadot"]
        p["fcs/elevator-pos-rad"] = s["de"]
        p["fcs/mag-elevator-pos-rad"] = abs(s["de"])
        p["fcs/left-aileron-pos-rad"] = s["da"]
        p["fcs/rudder-pos-rad"] = s["dr"]
        return p

    def forces_moments(self, s):
        """Body-axis aero force (lbf) and moment about the CG (lbf ft)."""
        per_function, sums, props = self.model.axis_values(self.props(s))
        f_wind = (-sums["DRAG"], sums["SIDE"], -sums["LIFT"])
        f_body = matvec(tw2b(s["alpha"], s["beta"]), f_wind)
        m_rp = (sums["ROLL"], sums["PITCH"], sums["YAW"])
        m_cg = tuple(a + b for a, b in zip(m_rp, cross(self.r_rp, f_body)))
        return f_body, m_cg, sums, per_function, props

    def coefficients(self, s):
        f_body, m_cg, sums, _, props = self.forces_moments(s)
        qs = props["aero/qbar-psf"] * self.S
        return dict(
            CL=sums["LIFT"] / qs,       # wind axes = stability axes at beta = 0
            CD=sums["DRAG"] / qs,
            CY=f_body[1] / qs,          # body axes
            Cl=m_cg[0] / (qs * self.b),  # body axes, about the CG
            Cm=m_cg[1] / (qs * self.c),
            Cn=m_cg[2] / (qs * self.b),
        )

    def derivative(self, var, h, scale=1.0):
        """Central difference of every coefficient w.r.t. state variable ``var``.

        ``scale`` converts the variable to the nondimensional one: the result is
        dC / d(var * scale).
        """
        up = dict(self.trim_state)
        dn = dict(self.trim_state)
        up[var] += h
        dn[var] -= h
        cu, cd = self.coefficients(up), self.coefficients(dn)
        out = {k: (cu[k] - cd[k]) / (2.0 * h * scale) for k in cu}
        # round-off of the differences (|d| ~ 1e-14) is reported as an exact zero
        return {k: (0.0 if abs(v) < 1e-10 else v) for k, v in out.items()}


# ----------------------------------------------------------------------------
# Engine (CFM56.xml through FGTurbine's trim-phase thrust formula)
# ----------------------------------------------------------------------------
def engine_thrust_lbf(root: Path, fdm, throttle: float) -> float:
    """Thrust of one engine at the current Mach and density altitude.

    FGTurbine::Trim(): thrust = (idle + (Mil - idle) * MilLookup * th^2) * (1 - bleed)
    with idle = Mil * IdleLookup; the N2 spool settles to the same value in
    steady running (FGTurbine::Run with N2norm = throttle).
    """
    top = ET.parse(root / "engine" / f"{P.engine}.xml").getroot()
    mil = float(top.find("milthrust").text)
    bleed = float(top.findtext("bleed", "0"))   # FGTurbine's default: no bleed
    tables = {f.get("name"): Table(f.find("table")) for f in top.findall("function")}
    props = {"velocities/mach": fdm["velocities/mach"],
             "atmosphere/density-altitude": fdm["atmosphere/density-altitude"]}
    idle = mil * tables["IdleThrust"].value(props)
    milthrust = (mil - idle) * tables["MilThrust"].value(props)
    return (idle + milthrust * throttle * throttle) * (1.0 - bleed)


# ----------------------------------------------------------------------------
# The data set
# ----------------------------------------------------------------------------
class DataSet:
    def __init__(self):
        self.entries = {}   # name -> (value, unit, source)

    def add(self, name, value, unit, source):
        if name in self.entries:
            raise KeyError(f"duplicate {name}")
        value = float(value)
        if not math.isfinite(value):
            raise ValueError(f"{name} = {value}")
        self.entries[name] = (value, unit, source)

    def __getitem__(self, name):
        return self.entries[name][0]


def _fn(top, name: str) -> ET.Element:
    for f in top.find("aerodynamics").iter("function"):
        if f.get("name") == f"aero/coefficient/{name}":
            return f
    raise KeyError(f"{P.xml} has no aero/coefficient/{name}")


def xml_value(top, name: str) -> float:
    """The constant factor (<value>) of the aero function aero/coefficient/<name>."""
    return float(_fn(top, name).find(".//value").text)


def xml_table(top, name: str) -> Table:
    return Table(_fn(top, name).find(".//table"))


def control_range(top, name: str) -> tuple[float, float]:
    """The <range> of the <flight_control> component named `name`."""
    for c in top.find("flight_control").iter():
        if c.get("name") == name and c.find("range") is not None:
            return float(c.find("range/min").text), float(c.find("range/max").text)
    raise KeyError(f"{P.xml} has no flight-control component {name!r} with a range")


def stall_speed(air, weight_lbf: float) -> float:
    """1-g stall speed (m/s) in the landing configuration: CL_max = the CLalpha table's peak plus
    the flap and gear lift terms at the trim configuration, elevator 0 (the model's own CL_max)."""
    top = ET.parse(air.xml_path).getroot()
    table = xml_table(top, "CLalpha")
    i = max(range(len(table.y)), key=lambda k: table.y[k])
    cl_max = air.coefficients(dict(air.trim_state, alpha=table.x[i], de=0.0, q=0.0, alphadot=0.0))["CL"]
    rho = air.rho_slug * SLUG_FT3
    return math.sqrt(2.0 * weight_lbf * LBF / (rho * air.S * FT * FT * cl_max))


def derive():
    fdm, root = trim_jsbsim()
    xml_path = root / "aircraft" / P.model / P.xml   # the original (same <aerodynamics>)
    air = Airframe(fdm, xml_path)
    ts = air.trim_state

    # --- the evaluator must reproduce JSBSim at the trim point ---------------
    f_body, m_cg, sums, per_function, _ = air.forces_moments(ts)
    jsb_f = (fdm["forces/fbx-aero-lbs"], fdm["forces/fby-aero-lbs"], fdm["forces/fbz-aero-lbs"])
    jsb_m = (fdm["moments/l-aero-lbsft"], fdm["moments/m-aero-lbsft"], fdm["moments/n-aero-lbsft"])
    for name, value in per_function.items():
        if abs(value - fdm[name]) > 1e-6 * max(1.0, abs(fdm[name])):
            raise RuntimeError(f"evaluator disagrees with JSBSim on {name}: {value} vs {fdm[name]}")
    for a, b in zip(f_body + m_cg, jsb_f + jsb_m):
        if abs(a - b) > 1e-4 * max(1.0, abs(b)) + 1e-3:
            raise RuntimeError(f"evaluator force/moment {a} differs from JSBSim {b}")
    verification = max(abs(a - b) for a, b in zip(f_body + m_cg, jsb_f + jsb_m))

    V = ts["V"]                       # ft/s
    S, b, c = air.S, air.b, air.c     # ft^2, ft, ft
    alpha0 = ts["alpha"]
    de0 = ts["de"]
    ref = air.coefficients(ts)
    qbar_psf = 0.5 * air.rho_slug * V * V
    mach = fdm["velocities/mach"]

    d_alpha = air.derivative("alpha", 1e-4)
    d_beta = air.derivative("beta", 1e-4)
    d_u = air.derivative("V", 1e-3 * V, scale=1.0 / V)            # per unit u/U0
    d_p = air.derivative("p", 1e-3, scale=b / (2 * V))
    d_q = air.derivative("q", 1e-3, scale=c / (2 * V))
    d_r = air.derivative("r", 1e-3, scale=b / (2 * V))
    d_adot = air.derivative("alphadot", 1e-3, scale=c / (2 * V))
    d_de = air.derivative("de", 1e-4)
    d_da = air.derivative("da", 1e-4)
    d_dr = air.derivative("dr", 1e-4)

    # Derivatives 737.xml does not model must come out as zero here.
    absent = {"CL_q": d_q["CL"], "CL_alphadot": d_adot["CL"], "CY_p": d_p["CY"],
              "CY_r": d_r["CY"], "CY_da": d_da["CY"], "CY_dr": d_dr["CY"],
              "Cn_p": d_p["Cn"], "Cn_da": d_da["Cn"]}
    for k, v in absent.items():
        if abs(v) > 1e-9:
            raise RuntimeError(f"{k} = {v}: expected absent from {P.xml}")

    # --- the polar: CD = CD_0 + CD_k (CL - CL_mindrag)^2 over alpha in [0, 0.22] ---
    cls, cds = [], []
    for i in range(23):
        st = dict(ts, alpha=0.01 * i, de=0.0)
        co = air.coefficients(st)
        cls.append(co["CL"])
        cds.append(co["CD"])
    a2, a1, a0 = _polyfit2(cls, cds)
    cd_k = a2
    cl_md = -a1 / (2 * a2)
    cd_0 = a0 - a2 * cl_md ** 2
    polar_resid = max(abs(cd_0 + cd_k * (x - cl_md) ** 2 - y) for x, y in zip(cls, cds))
    cm_alpha0_true = air.coefficients(dict(ts, alpha=0.0, de=0.0))["Cm"]

    # --- mass, inertia, geometry -------------------------------------------------
    mass_slug = fdm["inertia/mass-slugs"]
    ixx, iyy, izz = (fdm[f"inertia/{a}-slugs_ft2"] for a in ("ixx", "iyy", "izz"))
    # JSBSim's inertia/ixz-slugs_ft2 is the tensor element J13 = -(integral of x z dm);
    # check it against the components before using it.
    ixz_int = _ixz_integral(xml_path, fdm)
    if abs(ixz_int + fdm["inertia/ixz-slugs_ft2"]) > 1e-6 * abs(ixz_int):
        raise RuntimeError(f"Ixz sign check failed: {ixz_int} vs {fdm['inertia/ixz-slugs_ft2']}")
    cg = (fdm["inertia/cg-x-in"], fdm["inertia/cg-y-in"], fdm["inertia/cg-z-in"])

    def body(loc):   # structural inches -> body metres from the CG
        return ((cg[0] - loc[0]) * IN, (loc[1] - cg[1]) * IN, (cg[2] - loc[2]) * IN)

    top = ET.parse(xml_path).getroot()
    contacts = {ct.get("name"): tuple(float(ct.find("location").find(k).text) for k in "xyz")
                for ct in top.find("ground_reactions").findall("contact")}
    thrusters = [tuple(float(e.find("thruster/location").find(k).text) for k in "xyz")
                 for e in top.find("propulsion").findall("engine")]
    pitch_orient = [float(e.find("thruster/orient/pitch").text)
                    for e in top.find("propulsion").findall("engine")]
    left, right, nose_name = P.contacts
    main_r = body(contacts[right])
    main_l = body(contacts[left])
    nose = body(contacts[nose_name])
    # the mean thrust point (the engines' y offsets cancel, checked below)
    mean = tuple(sum(t[k] for t in thrusters) / len(thrusters) for k in range(3))
    if abs(mean[1]) > 1e-9:
        raise RuntimeError(f"the engines' y offsets do not cancel: mean y {mean[1]} in")
    eng = body(mean)
    metrics = top.find("metrics")
    ht_area = float(metrics.find("htailarea").text)
    ht_arm = float(metrics.find("htailarm").text)
    vt_area = float(metrics.find("vtailarea").text)
    vt_arm = float(metrics.find("vtailarm").text)

    # --- propulsion ----------------------------------------------------------------
    thr_trim = fdm["fcs/throttle-pos-norm[0]"]
    t_trim_1 = engine_thrust_lbf(root, fdm, thr_trim)
    if abs(t_trim_1 - fdm["propulsion/engine[0]/thrust-lbs"]) > 1e-6 * t_trim_1:
        raise RuntimeError("engine formula does not reproduce JSBSim's trim thrust")
    n_eng = len(thrusters)
    t_idle = n_eng * engine_thrust_lbf(root, fdm, 0.0) * LBF
    t_max = n_eng * engine_thrust_lbf(root, fdm, 1.0) * LBF
    t_trim = sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n_eng)) * LBF
    static_gain = PAPER_ENGINE_GAIN_KLBF / PAPER_ENGINE_POLE * 1000.0 * LBF   # N/deg
    throttle_range_deg = (t_max - t_idle) / static_gain
    if P.name != "b737":
        # the paper's gain is the B-737's: another airframe keeps the B-737's lever travel and
        # its eq 34 gain scales with its idle-to-max thrust
        throttle_range_deg = THROTTLE_RANGE_737
        static_gain = (t_max - t_idle) / throttle_range_deg
    rate_gain = static_gain * PAPER_ENGINE_POLE

    # ------------------------------------------------------------------------------
    ds = DataSet()
    at_trim = (f"{SCRIPT}: central difference at the JSBSim trim point "
               f"(alpha {alpha0:.5f} rad, {P.v_design_text}, gamma {P.gamma_deg:g} deg, ISA SL, flaps 1, gear down, "
               f"{P.weight_lbs:,.0f} lb), moments about the trim CG")
    X = P.xml
    top = ET.parse(xml_path).getroot()
    mb = top.find("mass_balance")

    # mass and inertia
    ds.add("mass", mass_slug * SLUG, "kg", f"{P.jsb}: " + P.mass_text.format(mass_slug=mass_slug))
    ds.add("mass_min", P.mass_min[0] * LBM, "kg", P.mass_min[1].format(jsb=P.jsb))
    ds.add("mass_max", P.mass_max[0] * LBM, "kg", P.mass_max[1].format(jsb=P.jsb))
    for key, val in (("Ixx", ixx), ("Iyy", iyy), ("Izz", izz)):
        xml = f"{float(mb.find(key.lower()).text):g}"
        ds.add(key, val * SLUG_FT2, "kg*m^2",
               f"{P.jsb}: <mass_balance> {key.lower()} = {xml} slug ft^2 (empty) plus the fuel tanks as point "
               f"masses about the total CG; JSBSim inertia/{key.lower()}-slugs_ft2 = {val:.1f} at trim")
    ds.add("Ixz", ixz_int * SLUG_FT2, "kg*m^2",
           f"{P.jsb}: <mass_balance negated_crossproduct_inertia='true'> ixz = {float(mb.findtext('ixz', '0')):g} "
           f"slug ft^2 is the tensor "
           f"element{'' if mb.find('ixz') is not None else ' (absent: 0)'}, i.e. integral(x z dm) = "
           f"{0.0 - float(mb.findtext('ixz', '0')):g} for the empty aircraft; with fuel, JSBSim "
           f"inertia/ixz-slugs_ft2 = {fdm['inertia/ixz-slugs_ft2']:.1f} (= -integral, checked against the "
           f"point masses by {SCRIPT}). Value = integral(x z dm), body axes x forward, z down, about the CG")

    # geometry
    ds.add("S", S * FT ** 2, "m^2", f"{P.jsb}: <metrics> wingarea {S:.1f} ft^2")
    ds.add("b", b * FT, "m", f"{P.jsb}: <metrics> wingspan {b:.2f} ft")
    ds.add("cbar", c * FT, "m", f"{P.jsb}: <metrics> chord {c:.2f} ft (mean aerodynamic chord)")
    g = contacts[right]
    mains = "'Left/Right Main Gear'" if left == "Left Main Gear" else f"'{left}'/'{right}'"
    gear_src = (f"{P.jsb}: <ground_reactions> contact {mains} at structural "
                f"({g[0]:g}, +/-{g[1]:g}, {g[2]:g}) in (JSBSim contact point = bottom of the tyre, strut uncompressed), "
                f"minus the trim CG ({cg[0]:.2f}, {cg[1]:.2f}, {cg[2]:.2f}) in, structural->body axes")
    ds.add("x_main_gear", main_r[0], "m", gear_src)
    ds.add("y_main_gear", main_r[1], "m", gear_src + "; gear at +/- this y")
    assert abs(main_l[1] + main_r[1]) < 1e-12
    ds.add("z_main_gear", main_r[2], "m", gear_src)
    g = contacts[nose_name]
    nose_src = (f"{P.jsb}: <ground_reactions> contact '{nose_name}' at structural ({g[0]:g}, {g[1]:g}, {g[2]:g}) in, "
                f"minus the trim CG, body axes")
    ds.add("x_nose_gear", nose[0], "m", nose_src)
    ds.add("z_nose_gear", nose[2], "m", nose_src)
    for k in ("x_accel", "y_accel", "z_accel"):
        ds.add(k, 0.0, "m", f"no data: {X} and the paper give no accelerometer position; "
               "0 (accelerometers taken at the CG)")
    if len(thrusters) == 2 and thrusters[0][0::2] == thrusters[1][0::2]:
        t0 = thrusters[0]
        where = f"({t0[0]:g}, +/-{abs(t0[1]):g}, {t0[2]:g}) in structural"
        which = "both engines; their y offsets cancel"
    else:
        where = ", ".join(f"({t[0]:g}, {t[1]:g}, {t[2]:g})" for t in thrusters) + " in structural, their mean"
        which = f"all {len(thrusters)} engines; their y offsets cancel"
    eng_src = (f"{P.jsb}: <propulsion> thruster locations {where}, minus the trim "
               f"CG, body axes ({which})")
    ds.add("x_thrust", eng[0], "m", eng_src)
    ds.add("z_thrust", eng[2], "m", eng_src)
    ds.add("thrust_angle", pitch_orient[0] * DEG, "rad",
           f"{P.jsb}: <thruster><orient> pitch = {pitch_orient[0]:g} deg for "
           + ("both engines" if len(thrusters) == 2 else f"all {len(thrusters)} engines"))
    if len(set(pitch_orient)) != 1:
        raise RuntimeError(f"the engines' pitch orientations differ: {pitch_orient}")
    ds.add("x_tail_arm", ht_arm * FT, "m", f"{P.jsb}: <metrics> htailarm {ht_arm:.2f} ft")
    rp = Airframe._location(xml_path, "metrics", "AERORP")
    rp_src = (f"{P.jsb}: <metrics> AERORP at structural ({rp[0]:g}, {rp[1]:g}, {rp[2]:g}) in, minus the trim CG "
              f"({cg[0]:.2f}, {cg[1]:.2f}, {cg[2]:.2f}) in, structural->body axes: the point at which "
              f"JSBSim applies the aerodynamic forces and whose height over the span is aero/h_b-mac-ft, the "
              f"argument of the ground-effect tables")
    ds.add("x_aero_ref", air.r_rp[0] * FT, "m", rp_src)
    ds.add("z_aero_ref", air.r_rp[2] * FT, "m", rp_src)
    ds.add("z_htail_above_aero_ref", P.htail_above_rp, "m", P.htail_text)
    ds.add("cg_mac_ref", AERORP_MAC_FRACTION + (cg[0] - rp[0]) / (c * 12.0), "1",
           f"{P.jsb}: trim CG x {cg[0]:.2f} in, AERORP x {rp[0]:g} in, MAC {c:.2f} ft = {c * 12:.2f} in; assumption: AERORP "
           f"is the quarter-chord point of the MAC ({X} does not say where the MAC lies), so the trim "
           f"CG is at 0.25 + ({cg[0]:.2f} - {rp[0]:g})/{c * 12:.2f} of the MAC")

    # longitudinal ------------------------------------------------------------------
    cl_table = xml_table(top, "CLalpha")
    v = {n: xml_value(top, n) for n in ("CLde", "CDi", "CDflap", "CDgear", "CDde", "dCLflap", "Cmalpha",
                                        "Cmadot", "Cmq", "CYb", "Clb", "Cnb", "Clp", "Clr", "Cnr", "Cldr", "Cndr")}
    cd0_table = xml_table(top, "CD0")
    cmde_table = xml_table(top, "Cmde")
    clda_table = xml_table(top, "Clda")
    cl_at0 = cl_table.value({cl_table.vars[0][1]: 0.0})
    i_peak = max(range(len(cl_table.y)), key=lambda i: cl_table.y[i])
    ds.add("alpha_stall", cl_table.x[i_peak], "rad",
           f"{P.jsb}: the CLalpha table peaks at alpha {cl_table.x[i_peak]:g} rad (CL {cl_table.y[i_peak]:g}) and "
           f"falls beyond it: the end of the linear CL_alpha, above which no trim is accepted")
    ds.add("alpha_ref", alpha0, "rad", f"{P.jsb}: JSBSim trim (simulation/do_simple_trim = 1), aero/alpha-rad; "
           f"{X} has no wing incidence, so this is the body angle of attack")
    ds.add("CL_ref", ref["CL"], "1", f"{P.jsb}: LIFT axis sum / (qbar S) at trim (CLalpha table + dCLflap {v['dCLflap']:g} + "
           f"CLde {v['CLde']:g}*de), evaluated by {SCRIPT}")
    ds.add("CD_ref", ref["CD"], "1", f"{P.jsb}: DRAG axis sum / (qbar S) at trim (CD0 table + {v['CDi']:g} CL^2 + "
           f"CDflap {v['CDflap']:g} + CDgear {v['CDgear']:g} + CDde {v['CDde']:g}|de|), evaluated by {SCRIPT}")
    ds.add("Cm_ref", ref["Cm"], "1", f"{P.jsb}: PITCH axis about AERORP plus the AERORP->CG transfer of the "
           f"aero force (r x F, as FGAerodynamics does) at trim; equals minus the thrust pitching moment")
    ds.add("de_ref", 0.0, "rad", "reference elevator position of CL_0/Cm_0 (chosen as 0, brief)")
    ds.add("ds_ref", 0.0, "rad", "reference stabilizer position of CL_0/Cm_0: 0 = the fixed tail of "
           f"JSBSim's {P.model} ({X} has no movable stabilizer)")
    cl_a, cd_a, cm_a = d_alpha["CL"], d_alpha["CD"], d_alpha["Cm"]
    ds.add("CL_0", ref["CL"] - cl_a * alpha0 - d_de["CL"] * de0, "1",
           f"{P.jsb}: CLalpha table value {cl_at0:.2f} at alpha = 0 + dCLflap {v['dCLflap']:g} (flaps full); equals the "
           f"linearisation intercept CL_ref - CL_alpha alpha_ref - CL_de de_trim")
    ds.add("CL_alpha", cl_a, "1/rad", f"{P.jsb}: CLalpha table slope ({cl_table.y[i_peak]:.2f}-{cl_at0:.2f})/"
           f"{cl_table.x[i_peak]:g} per rad; {at_trim}")
    ds.add("CL_u", d_u["CL"], "1", f"{P.jsb}: no Mach or speed dependence of lift below M 0.79; {at_trim}")
    ds.add("CL_de", d_de["CL"], "1/rad", f"{P.jsb}: CLde = {v['CLde']:g} per rad of fcs/elevator-pos-rad; {at_trim}")

    # Tail relations (Etkin & Reid 1996 ch. 5; Nelson 1998 ch. 3): CL_q = 2 eta V_H a_t,
    # Cm_q(tail) = -2 eta V_H a_t l_t/cbar, CL_adot = 2 eta V_H a_t deps/dalpha,
    # Cm_adot = -2 eta V_H a_t (l_t/cbar) deps/dalpha, with eta*a_t implied by JSBSim's Cm_q.
    v_h = ht_area * ht_arm / (S * c)
    cm_q = d_q["Cm"]
    cm_adot = d_adot["Cm"]
    eta_at = -cm_q / (2.0 * v_h * ht_arm / c)
    tail_src = (f"handbook tail relations (Etkin & Reid, Dynamics of Flight 3rd ed. ch. 5; Nelson, Flight "
                f"Stability and Automatic Control 2nd ed. ch. 3) with V_H = S_t l_t/(S cbar) = {v_h:.4f} "
                f"({X} htailarea {ht_area:g} ft^2, htailarm {ht_arm:.2f} ft) and eta*a_t = {eta_at:.3f}/rad implied by "
                f"JSBSim's Cmq = {v['Cmq']:g} (tail-dominated pitch damping)")
    ds.add("CL_q", -cm_q * c / ht_arm, "1",
           f"estimate, absent from {X}: CL_q = 2 eta V_H a_t = -Cm_q cbar/l_t; {tail_src}")
    ds.add("CL_alphadot", -cm_adot * c / ht_arm, "1",
           f"estimate, absent from {X}: CL_alphadot = 2 eta V_H a_t deps/dalpha = -Cm_alphadot cbar/l_t "
           f"(implied deps/dalpha = {cm_adot / cm_q:.3f}); {tail_src}")
    ds.add("CL_ds", eta_at * ht_area / S, "1/rad",
           f"estimate ({X} has no movable stabilizer): all-moving-tail incidence derivative "
           f"CL_ih = eta a_t S_t/S; {tail_src}")

    ds.add("CD_0", cd_0, "1", f"{P.jsb}: exact quadratic fit CD = CD_0 + CD_k (CL - CL_mindrag)^2 of the "
           f"{X} polar for alpha in [0, 0.22] rad, flaps full, gear down, de = 0 (max residual "
           f"{polar_resid:.1e}); CD_0 is the drag at CL_mindrag, NOT the zero-lift drag")
    ds.add("CD_k", cd_k, "1", f"{P.jsb}: CDi factor {v['CDi']:g} (exactly recovered by the fit; no ground effect)")
    ds.add("CL_mindrag", cl_md, "1", f"{P.jsb}: from the fit; negative because the CD0 table rises "
           f"linearly with alpha > 0 ({cd0_table.value({cd0_table.vars[0][1]: 0.0}):.3f} at 0 to "
           f"{cd0_table.value({cd0_table.vars[0][1]: 0.26}):.3f} at 0.26 rad); valid for alpha in "
           f"[0, {cl_table.x[i_peak]:g}] rad only")
    ds.add("CD_alpha", cd_a, "1/rad", f"{P.jsb}: dCD/dalpha of the polar at alpha_ref "
           f"(= (2 CD_k (CL_ref - CL_mindrag)) CL_alpha); {at_trim}")
    cd_de_direct = d_de["CD"] - 2.0 * cd_k * (ref["CL"] - cl_md) * d_de["CL"]
    ds.add("CD_de", cd_de_direct, "1/rad",
           f"{P.jsb}: the DIRECT term of the polar CD = CD_0 + CD_k (CL - CL_mindrag)^2 + CD_de de, chosen so "
           f"that the polar reproduces JSBSim's total dCD/dde at constant alpha, {d_de['CD']:.5f} = CD_de + "
           f"2 CD_k (CL_ref - CL_mindrag) CL_de. {X}'s own direct term is CDde = {v['CDde']:g} |de| "
           f"(fcs/mag-elevator-pos-rad, slope taken at the trim de = {de0:+.5f} rad; it flips sign for de < 0); "
           f"the difference is the alpha-dependent CD0 table, which the polar folds into CL; {at_trim}")
    ds.add("CD_ds", 0.0, "1/rad", "assumption: direct (profile) drag term of the stabilizer neglected; its "
           "induced drag follows from the polar through CL_ds (total dCD/dds = 2 CD_k (CL_ref - CL_mindrag) CL_ds); "
           f"{X} has no stabilizer")
    ds.add("CD_u", d_u["CD"], "1", f"{P.jsb}: no Mach dependence below M 0.79; {at_trim}")

    ds.add("Cm_0", ref["Cm"] - cm_a * alpha0 - d_de["Cm"] * de0, "1",
           f"linearisation intercept Cm_ref - Cm_alpha alpha_ref - Cm_de de_trim (so the linear model "
           f"reproduces Cm_ref at trim). {X}'s own Cm at alpha = 0, de = 0 about the CG is "
           f"{cm_alpha0_true:.5f} (the drag acts at AERORP, {-air.r_rp[2] * 12:.0f} in above the CG, so Cm is not exactly "
           f"linear in alpha)")
    ds.add("Cm_alpha", cm_a, "1/rad",
           f"{P.jsb}: Cmalpha = {v['Cmalpha']:g} about AERORP ({rp[0]:g} in) plus the transfer of lift and drag from AERORP "
           f"(r = ({air.r_rp[0]:.4f}, 0, {air.r_rp[2]:.4f}) ft from the CG, body) to the trim CG; {at_trim}")
    ds.add("Cm_alphadot", cm_adot, "1", f"{P.jsb}: Cmadot = {v['Cmadot']:.1f} (per alphadot cbar/2V); {at_trim}")
    ds.add("Cm_q", cm_q, "1", f"{P.jsb}: Cmq = {v['Cmq']:.1f} (per q cbar/2V); {at_trim}")
    ds.add("Cm_de", d_de["Cm"], "1/rad", f"{P.jsb}: Cmde Mach table ({cmde_table.y[0]:.2f} at M {cmde_table.x[0]:g}, "
           f"{cmde_table.y[-1]:.2f} at M {cmde_table.x[-1]:g}) at M {mach:.4f}, "
           f"plus the transfer of CLde/CDde from AERORP; {at_trim}")
    ds.add("Cm_ds", -eta_at * v_h, "1/rad",
           f"estimate ({X} has no movable stabilizer): all-moving-tail incidence derivative "
           f"Cm_ih = -eta a_t V_H (ratio to JSBSim's Cm_de gives elevator effectiveness tau = "
           f"{d_de['Cm'] / (-eta_at * v_h):.2f}); {tail_src}")
    ds.add("Cm_u", d_u["Cm"], "1", f"{P.jsb}: only the Mach dependence of Cmde times the trim elevator; {at_trim}")

    # lateral (body axes) -------------------------------------------------------------
    cy_b, cl_b, cn_b = d_beta["CY"], d_beta["Cl"], d_beta["Cn"]
    ds.add("CY_beta", cy_b, "1/rad", f"{P.jsb}: CYb = {v['CYb']:g} (wind axes) resolved into body axes (adds -CD_ref); "
           f"{at_trim}")
    ds.add("Cl_beta", cl_b, "1/rad", f"{P.jsb}: Clb = {v['Clb']:g} about AERORP plus the rolling moment of the side "
           f"force acting at AERORP, {-air.r_rp[2] * 12:.1f} in above the CG; {at_trim}")
    ds.add("Cn_beta", cn_b, "1/rad", f"{P.jsb}: Cnb = {v['Cnb']:g} about AERORP plus the transfer of the side force "
           f"({air.r_rp[0] * 12:.2f} in ahead of the CG); {at_trim}")
    cl_p, cl_r, cn_r = d_p["Cl"], d_r["Cl"], d_r["Cn"]
    cl_dr, cn_dr = d_dr["Cl"], d_dr["Cn"]
    ds.add("Cl_p", cl_p, "1", f"{P.jsb}: Clp = {v['Clp']:g} (per p b/2V, body axes); {at_trim}")
    ds.add("Cl_r", cl_r, "1", f"{P.jsb}: Clr = {v['Clr']:g} (per r b/2V); {at_trim}")
    ds.add("Cn_r", cn_r, "1", f"{P.jsb}: Cnr = {v['Cnr']:g} (per r b/2V); bare airframe: JSBSim's yaw damper "
           f"(rudder = r, M > 0.11) is a control law and is not included; {at_trim}")
    ds.add("Cl_dr", cl_dr, "1/rad", f"{P.jsb}: Cldr = {v['Cldr']:g} (fcs/rudder-pos-rad); {at_trim}")
    ds.add("Cn_dr", cn_dr, "1/rad", f"{P.jsb}: Cndr = {v['Cndr']:.2f} (fcs/rudder-pos-rad); {at_trim}")

    # Fin strip relations (Etkin & Reid ch. 5, Nelson ch. 3, USAF DATCOM 7.4): body axes,
    # fin side force per unit local sideslip CYb_v = -eta_v a_v S_v/S acting at
    # (-l_v, 0, -z_v) from the CG.  eta_v a_v implied by JSBSim's Cn_r (wing part neglected),
    # z_v implied by JSBSim's Cl_dr/Cn_dr ratio.
    l_v = vt_arm if P.fin_arm_ft is None else ht_arm
    if l_v <= 0.0:
        raise RuntimeError(f"{X}: vtailarm {vt_arm} ft: the fin arm needs a profile fin_arm_ft")
    fin_arm = (f"l_v = {X} vtailarm {vt_arm:g} ft" if P.fin_arm_ft is None
               else f"l_v = {l_v:g} ft ({P.fin_arm_text})")
    eta_av = -cn_r / (2.0 * (vt_area / S) * (l_v / b) ** 2)
    cyb_v = -eta_av * vt_area / S
    z_v = l_v * cl_dr / (-cn_dr)
    fin_src = (f"fin strip relations in body axes (Etkin & Reid 3rd ed. ch. 5; Nelson 2nd ed. ch. 3; USAF "
               f"DATCOM sec. 7.4): fin CYbeta_v = -eta_v a_v S_v/S = {cyb_v:.4f} with eta_v a_v = "
               f"{eta_av:.3f}/rad implied by JSBSim's Cnr = {v['Cnr']:g} (Cn_r = -2 eta_v a_v (S_v/S)(l_v/b)^2, wing "
               f"part neglected), {fin_arm}, S_v = vtailarea {vt_area:g} ft^2, fin height "
               f"z_v = l_v Cl_dr/(-Cn_dr) = {z_v:.2f} ft implied by JSBSim's rudder derivatives")
    ds.add("CY_p", 2.0 * cyb_v * z_v / b, "1",
           f"estimate, absent from {X}: CY_p = 2 CYbeta_v z_v/b; {fin_src}")
    ds.add("CY_r", -2.0 * cyb_v * l_v / b, "1",
           f"estimate, absent from {X}: CY_r = -2 CYbeta_v l_v/b; {fin_src}")
    cn_p_fin = -(l_v / b) * 2.0 * cyb_v * z_v / b
    cn_p_wing = -ref["CL"] / 8.0
    ds.add("Cn_p", cn_p_wing + cn_p_fin, "1",
           f"estimate, absent from {X}: wing Cn_p = -CL_ref/8 (Nelson 2nd ed. ch. 3 / Etkin strip "
           f"theory) = {cn_p_wing:.4f}, plus fin -(l_v/b) CY_p = {cn_p_fin:.4f}; the stability-to-body "
           f"rotation terms (sin alpha (Cl_p - Cn_r) ~ {math.sin(alpha0) * (cl_p - cn_r):.4f}) are below "
           f"the accuracy of the estimate and are not applied; {fin_src}")
    ds.add("CY_dr", -cn_dr * b / l_v, "1/rad",
           f"estimate, absent from {X}: the rudder side force consistent with JSBSim's Cndr = {v['Cndr']:.2f} "
           f"acting at the fin arm: CY_dr = -Cn_dr b/l_v (Nelson: CY_dr = (S_v/S) eta tau a_v, "
           f"Cn_dr = -V_v eta tau a_v), {fin_arm.replace(X + ' ', '')}")

    cl_da_total = d_da["Cl"]
    cl_da = AILERON_SHARE * cl_da_total
    cl_dsp = (1.0 - AILERON_SHARE) * cl_da_total / C_SPA
    clda0, clda_slope = clda_table.y[0], (clda_table.y[0] - clda_table.y[-1]) / (clda_table.x[-1] - clda_table.x[0])
    split_src = (f"{X} has one roll control, Clda = {clda0:g} - {clda_slope:.4g} M per rad of fcs/left-aileron-pos-rad "
                 f"(= {cl_da_total:.5f} at M {mach:.4f}), and no roll spoilers. It is taken as the TOTAL roll "
                 f"power of the {P.aircraft} wheel (ailerons + flight spoilers) and split {AILERON_SHARE:.0%} aileron / "
                 f"{1 - AILERON_SHARE:.0%} spoiler, so that with the paper's eq (16) delta_sp = 1.73 delta_A "
                 f"the combined Cl_da + 1.73 Cl_dsp equals JSBSim's roll power (split: assumption)")
    ds.add("Cl_da", cl_da, "1/rad", f"{P.jsb}: aileron share of the roll power; {split_src}")
    ds.add("Cl_dsp", cl_dsp, "1/rad",
           f"per rad of (right-wing-up) spoiler deflection: spoiler share / 1.73; {split_src}")
    ds.add("CY_da", 0.0, "1/rad", "handbook: aileron side force negligible, taken as 0 (e.g. the Boeing 747-200 "
           "power-approach set of Roskam, Airplane Flight Dynamics and Automatic Flight Controls Part I, "
           f"Appendix B, lists CY_da = 0); absent from {X}")
    ds.add("CY_dsp", 0.0, "1/rad", f"handbook: spoiler side force negligible, taken as 0; absent from {X}")
    ds.add("Cn_da", 2.0 * K_ADVERSE_YAW * ref["CL"] * cl_da, "1/rad",
           f"estimate, absent from {X}: adverse yaw Cn_da = 2 K CL_ref Cl_da (Nelson 2nd ed. ch. 3, "
           f"empirical factor K of his aileron-yaw chart, Fig. 3.12), K = {K_ADVERSE_YAW} ASSUMED for "
           f"aspect ratio {b * b / S:.2f} with outboard ailerons (the chart itself was not available here; "
           f"uncertainty +/-50 %), applied to the aileron share of the roll power only")
    ds.add("spoiler_aileron_gearing", C_SPA, "1", P.gearing_text)
    ds.add("Cn_dsp", SPOILER_YAW_RATIO * cl_dsp, "1/rad",
           f"assumption: small proverse yaw of the roll spoiler (its profile drag outweighs the induced-drag "
           f"reduction on the same wing), Cn_dsp = {SPOILER_YAW_RATIO} Cl_dsp; no {P.aircraft} figure found")

    # propulsion -------------------------------------------------------------------------
    eng_xml = ET.parse(root / "engine" / f"{P.engine}.xml").getroot()
    n_eng = len(thrusters)
    eng_src2 = (f"JSBSim engine/{P.engine}.xml (milthrust {float(eng_xml.findtext('milthrust')):,.0f} lbf, "
                f"bleed {float(eng_xml.findtext('bleed', '0')):g}, IdleThrust/MilThrust tables) "
                f"through FGTurbine's thrust formula at M {mach:.4f}, density altitude 0, "
                f"{ {2: 'two', 3: 'three', 4: 'four'}.get(n_eng, str(n_eng)) } engines; "
                f"JSBSim's thrust = idle + (max - idle) * throttle^2")
    ds.add("thrust_max", t_max, "N", f"{eng_src2}; throttle 1")
    ds.add("thrust_idle", t_idle, "N", f"{eng_src2}; throttle 0")
    ds.add("thrust_trim", t_trim, "N", "JSBSim trim thrust, " + ("both engines" if n_eng == 2 else f"all {n_eng} engines")
           + f" (propulsion/engine[i]/thrust-lbs), "
           f"throttle {thr_trim:.5f}")
    ds.add("engine_time_constant", 1.0 / PAPER_ENGINE_POLE, "s",
           "paper eq (34): d(dT)/dt = -0.5 dT + 0.298 dth -> time constant 1/0.5 s"
           + ("" if P.name == "b737" else f" (the B-737's engine lag, assumed for the {P.aircraft}: no figure found)"))
    if P.name == "b737":
        ds.add("engine_gain", PAPER_ENGINE_GAIN_KLBF * 1000.0 * LBF, "N/(deg*s)",
               "paper eq (34): 0.298 (1000 lbf per deg of throttle) per second, i.e. 0.298 * 4448.2216 N/(deg s); "
               "the static gain is engine_gain * engine_time_constant")
        ds.add("engine_static_gain", static_gain, "N/deg",
               "paper eq (34) steady state: 0.298/0.5 = 0.596 klbf per deg of throttle")
    else:
        scaled = (f"derived: the paper's eq (34) engine is the B-737's (0.298 klbf/(deg s), 2 s); with the "
                  f"B-737 data's lever travel, {THROTTLE_RANGE_737:g} deg, spanning this airframe's idle-to-max "
                  f"thrust ({t_idle:.0f} to {t_max:.0f} N), the static gain is (thrust_max - thrust_idle)/"
                  f"{THROTTLE_RANGE_737:g} deg")
        ds.add("engine_gain", rate_gain, "N/(deg*s)", f"{scaled}; engine_gain = static gain / "
               f"engine_time_constant")
        ds.add("engine_static_gain", static_gain, "N/deg", scaled)
    ds.add("throttle_min_deg", 0.0, "deg", "throttle lever angle at idle, taken as the origin of the paper's "
           "delta-th (eq 34)")
    ds.add("throttle_max_deg", throttle_range_deg, "deg",
           f"derived: (thrust_max - thrust_idle) / engine_static_gain, i.e. the lever travel over which "
           f"the paper's linear eq (34) gain spans JSBSim's idle-to-max thrust; no {P.aircraft} figure found"
           if P.name == "b737" else f"the B-737 data's lever travel (see engine_static_gain); no {P.aircraft} figure found")
    ds.add("throttle_deg_range", throttle_range_deg, "deg", "throttle_max_deg - throttle_min_deg (see there)")

    # limits and rates -------------------------------------------------------------------
    de_lo, de_hi = control_range(top, "Elevator Control")
    da_lo, da_hi = control_range(top, "Left Aileron Control")
    dr_lo, dr_hi = control_range(top, "Rudder Control")
    if da_lo != -da_hi or dr_lo != -dr_hi:
        raise RuntimeError(f"{X}: aileron range ({da_lo}, {da_hi}) or rudder range ({dr_lo}, {dr_hi}) not symmetric")
    ds.add("de_min", de_lo, "rad", f"{P.jsb}: <flight_control> 'Elevator Control' range {de_lo:g} rad (trailing edge up)")
    ds.add("de_max", de_hi, "rad", f"{P.jsb}: <flight_control> 'Elevator Control' range {de_hi:+g} rad (trailing edge down)")
    ds.add("da_max", da_hi, "rad", f"{P.jsb}: <flight_control> 'Left/Right Aileron Control' range +/-{da_hi:g} rad")
    ds.add("dr_max", dr_hi, "rad", f"{P.jsb}: <flight_control> 'Rudder Control' range +/-{dr_hi:g} rad")
    ds.add("dsp_max", C_SPA * da_hi, "rad", f"paper eq (16) delta_sp = 1.73 delta_A at da_max = {da_hi:g} rad "
           f"(JSBSim); no separate {P.aircraft} spoiler limit used")
    ds.add("ds_min", -8.5 * DEG, "rad", P.ds_text)
    ds.add("ds_max", 8.5 * DEG, "rad", "assumption: see ds_min")
    rate_src = (f"assumption (no {P.aircraft} actuator figure found; {X} has no actuators): typical hydraulic "
                "transport-category surface rate")
    ds.add("de_rate_max", 40.0 * DEG, "rad/s", rate_src + ", 40 deg/s")
    ds.add("da_rate_max", 40.0 * DEG, "rad/s", rate_src + ", 40 deg/s")
    ds.add("dr_rate_max", 40.0 * DEG, "rad/s", rate_src + ", 40 deg/s")
    ds.add("ds_rate_max", 0.4 * DEG, "rad/s", P.ds_rate_text)
    ds.add("servo_time_constant", 0.05, "s",
           "assumption: the paper neglects the elevator lag (Sec. II.B); first-order servo with 20 rad/s "
           "bandwidth for the aileron and elevator position servos, the value Stevens & Lewis (Aircraft "
           "Control and Simulation, 2nd ed., 2003, F-16 model) use for a hydraulic surface actuator "
           "(20.2 rad/s); it makes the actuator part of the integrated state so step refinement converges")
    ds.add("throttle_rate_max", 10.0, "deg/s",
           "assumption: autothrottle servo rate, 10 deg/s (about 6 s idle to max over throttle_max_deg); "
           f"no {P.aircraft} figure found")

    trim = {
        "alpha": fdm["aero/alpha-rad"],
        "theta": fdm["attitude/theta-rad"],
        "gamma": fdm["flight-path/gamma-rad"],
        "elevator": fdm["fcs/elevator-pos-rad"],
        "pitch_trim_cmd_norm": fdm["fcs/pitch-trim-cmd-norm"],
        "throttle": thr_trim,
        "thrust_lbf": sum(fdm[f"propulsion/engine[{i}]/thrust-lbs"] for i in range(n_eng)),
        "weight_lbf": fdm["inertia/weight-lbs"],
        "fuel_lbf": sum(fdm[f"propulsion/tank[{i}]/contents-lbs"] for i in range(len(P.fuel_lbs))),
        "vtrue_mps": fdm["velocities/vt-fps"] * FT,
        "rho_kgm3": fdm["atmosphere/rho-slugs_ft3"] * SLUG_FT3,
        "h_sl_ft": fdm["position/h-sl-ft"],
        "h_agl_ft": fdm["position/h-agl-ft"],
        "cg_x_in": cg[0],
        "cg_z_in": cg[2],
    }
    trim_units = {"alpha": "rad", "theta": "rad", "gamma": "rad", "elevator": "rad",
                  "pitch_trim_cmd_norm": "1", "throttle": "1", "thrust_lbf": "lbf",
                  "weight_lbf": "lbf", "fuel_lbf": "lbf", "vtrue_mps": "m/s", "rho_kgm3": "kg/m^3",
                  "h_sl_ft": "ft", "h_agl_ft": "ft", "cg_x_in": "in", "cg_z_in": "in"}
    # Independent check through JSBSim itself (after everything has been read from the
    # trimmed state): re-initialise at perturbed alpha and beta and read JSBSim's moments.
    xcheck = crosscheck_with_jsbsim(fdm, {"Cm_alpha": cm_a, "Cl_beta": cl_b, "Cn_beta": cn_b,
                                          "CY_beta": cy_b}, v["Cmadot"])
    ge_xml = root / "aircraft" / P.ground_effect_model / f"{P.ground_effect_model}.xml"
    tables = ground_effect_tables(ge_xml, v["CDi"])
    # the tables are the model's own only if they come from its XML: then JSBSim checks them
    ge_check = crosscheck_ground_effect(fdm, air, tables) if ge_xml == xml_path else None
    v_stall = stall_speed(air, P.weight_lbs)
    if P.name != "b737" and abs(P.v_design - V_OVER_VS_737 * v_stall) > 0.01:
        raise RuntimeError(f"design airspeed {P.v_design} m/s is not {V_OVER_VS_737} x the model's stall speed "
                           f"{v_stall:.4f} m/s = {V_OVER_VS_737 * v_stall:.3f} m/s")
    info = dict(verification=verification, ground_effect_check=ge_check, polar_resid=polar_resid, eta_at=eta_at, v_h=v_h,
                crosscheck=xcheck,
                eta_av=eta_av, z_v=z_v, cl_da_total=cl_da_total, qbar_psf=qbar_psf, mach=mach,
                r_rp=air.r_rp, v_stall_mps=v_stall, v_over_v_stall=P.v_design / v_stall)
    return ds, trim, trim_units, tables, info


def crosscheck_with_jsbsim(fdm, mine: dict, cmadot: float, h: float = 1e-4) -> dict:
    """Re-derive Cm_alpha, Cl_beta, Cn_beta, CY_beta with JSBSim's own model.

    run_ic() at alpha +/- h (resp. beta +/- h) evaluates JSBSim's aerodynamics at
    the perturbed state (twice, since aero/cl-squared is taken from the previous
    evaluation); it also produces an alphadot from the lift imbalance,
    whose Cmadot term is removed so that the static derivative is compared.
    Raises if JSBSim and the evaluator differ by more than 1e-4.
    """
    vt, a0 = fdm["velocities/vt-fps"], fdm["aero/alpha-rad"]
    S, b, c = fdm["metrics/Sw-sqft"], fdm["metrics/bw-ft"], fdm["metrics/cbarw-ft"]

    def coeffs():
        qs = fdm["aero/qbar-psf"] * S
        cm_adot = cmadot * fdm["aero/ci2vel"] * fdm["aero/alphadot-rad_sec"]  # the XML's Cmadot
        return dict(Cm=fdm["moments/m-aero-lbsft"] / (qs * c) - cm_adot,
                    Cl=fdm["moments/l-aero-lbsft"] / (qs * b),
                    Cn=fdm["moments/n-aero-lbsft"] / (qs * b),
                    CY=fdm["forces/fby-aero-lbs"] / qs)

    def at(alpha, beta):
        fdm["ic/vt-fps"] = vt
        fdm["ic/alpha-rad"] = alpha
        fdm["ic/beta-rad"] = beta
        fdm.run_ic()
        fdm.run_ic()   # aero/cl-squared lags one evaluation: let it settle
        if abs(fdm["fcs/flap-pos-norm"] - 1.0) > 1e-9:
            raise RuntimeError("flaps moved during the cross-check")
        return coeffs()

    up, dn = at(a0 + h, 0.0), at(a0 - h, 0.0)
    jsb = {"Cm_alpha": (up["Cm"] - dn["Cm"]) / (2 * h)}
    up, dn = at(a0, h), at(a0, -h)
    jsb.update(Cl_beta=(up["Cl"] - dn["Cl"]) / (2 * h), Cn_beta=(up["Cn"] - dn["Cn"]) / (2 * h),
               CY_beta=(up["CY"] - dn["CY"]) / (2 * h))
    diffs = {k: jsb[k] - mine[k] for k in mine}
    for k, dlt in diffs.items():
        if abs(dlt) > 1e-4:
            raise RuntimeError(f"JSBSim cross-check of {k}: JSBSim {jsb[k]} vs evaluator {mine[k]}")
    return {k: float(f"{v:.1e}") for k, v in diffs.items()}


def ground_effect_tables(xml_path: Path, cdi: float) -> dict:
    """JSBSim's ground-effect factors as read from the XML: name -> (h/b, factor, source).
    xml_path may be another model's (the airframe's own XML has none): the source says so."""
    model = xml_path.stem
    jsb = f"JSBSim {jsbsim.__version__} aircraft/{model}/{model}.xml"
    borrowed = "" if model == P.model else (
        f" ({P.xml} has no ground-effect tables: the {model}'s, functions of h/b, taken for it "
        f"(assumption; a wing's ground effect depends on h/b to first order))")
    aero = ET.parse(xml_path).getroot().find("aerodynamics")
    out = {}
    for f in aero.findall("function"):
        name = f.get("name")
        if name not in GROUND_EFFECT_TABLES:
            continue
        table = Table(f.find("table"))
        if table.vars != [("row", "aero/h_b-mac-ft")]:
            raise RuntimeError(f"{name}: expected a 1-D table of aero/h_b-mac-ft, got {table.vars}")
        short = name.rsplit("/", 1)[1]
        use = {"kCLge": "multiplies the CLalpha table and dCLflap terms of the LIFT axis (not CLde)",
               "kCDge": f"multiplies the induced drag CDi = {cdi:g} CL^2 of the DRAG axis"}[short]
        out[short] = (table.x, table.y,
                      f"{jsb}: <function name='{name}'> ({f.findtext('description').strip()}), table of "
                      f"aero/h_b-mac-ft = height of AERORP above the ground / wingspan; {use}; JSBSim "
                      f"clamps the table at its ends; read by {SCRIPT}{borrowed}")
    if set(out) != {n.rsplit("/", 1)[1] for n in GROUND_EFFECT_TABLES}:
        raise RuntimeError(f"ground-effect tables missing from {model}.xml: found {sorted(out)}")
    return out


def crosscheck_ground_effect(fdm, air, tables, heights_ft=(4.0, 9.0, 16.0, 40.0)) -> float:
    """Put JSBSim's 737 at several heights over the terrain and check that its aero/h_b-mac-ft is
    the AERORP's height over the span, computed from the CG height, the pitch attitude and the
    AERORP's body position as the aircraft FMU does, and that its kCLge and kCDge equal the
    tables read from the XML. Returns the largest difference (h/b and factors)."""
    worst = 0.0
    for h in heights_ft:
        fdm["ic/h-sl-ft"] = 0.0
        fdm["ic/terrain-elevation-ft"] = -h
        fdm.run_ic()
        fdm.run_ic()
        theta, phi = fdm["attitude/theta-rad"], fdm["attitude/phi-rad"]
        x, _, z = air.r_rp
        # runway-frame z (down) of the body vector (x, 0, z): -sin(theta) x + cos(phi) cos(theta) z
        hb = (fdm["position/h-agl-ft"] - (-math.sin(theta) * x + math.cos(phi) * math.cos(theta) * z)) / air.b
        diffs = [abs(hb - fdm["aero/h_b-mac-ft"])]
        for short, (xs, ys, _) in tables.items():
            mine = Table.__new__(Table)
            mine.vars, mine.x, mine.y = [("row", "h")], xs, ys
            diffs.append(abs(mine.value({"h": fdm["aero/h_b-mac-ft"]}) - fdm[f"aero/function/{short}"]))
        if max(diffs) > 1e-9:
            raise RuntimeError(f"ground-effect cross-check at {h} ft: differences {diffs}")
        worst = max(worst, max(diffs))
    return worst


def _polyfit2(x, y):
    """Least-squares y = a2 x^2 + a1 x + a0 (normal equations, no numpy needed)."""
    s = [sum(xi ** k for xi in x) for k in range(5)]
    t = [sum(yi * xi ** k for xi, yi in zip(x, y)) for k in range(3)]
    m = [[s[4], s[3], s[2]], [s[3], s[2], s[1]], [s[2], s[1], s[0]]]
    rhs = [t[2], t[1], t[0]]
    # Gaussian elimination
    for i in range(3):
        piv = max(range(i, 3), key=lambda r: abs(m[r][i]))
        m[i], m[piv] = m[piv], m[i]
        rhs[i], rhs[piv] = rhs[piv], rhs[i]
        for r in range(i + 1, 3):
            f = m[r][i] / m[i][i]
            for k in range(i, 3):
                m[r][k] -= f * m[i][k]
            rhs[r] -= f * rhs[i]
    sol = [0.0, 0.0, 0.0]
    for i in (2, 1, 0):
        sol[i] = (rhs[i] - sum(m[i][k] * sol[k] for k in range(i + 1, 3))) / m[i][i]
    return tuple(sol)


def _ixz_integral(xml_path: Path, fdm) -> float:
    """integral(x z dm) in body axes about the current CG, from 737.xml + tank contents."""
    top = ET.parse(xml_path).getroot()
    mb = top.find("mass_balance")
    if mb.get("negated_crossproduct_inertia", "true") != "true":
        raise NotImplementedError
    ixz_elem = float(mb.findtext("ixz", "0"))   # tensor element = -integral (JSBSim: 0 if absent)
    empty_w = float(mb.find("emptywt").text)
    cg_e = tuple(float(mb.find("location").find(k).text) for k in "xyz")
    cg = (fdm["inertia/cg-x-in"], fdm["inertia/cg-y-in"], fdm["inertia/cg-z-in"])
    items = [(empty_w, cg_e)]
    for i, tank in enumerate(top.find("propulsion").findall("tank")):
        loc = tuple(float(tank.find("location").find(k).text) for k in "xyz")
        items.append((fdm[f"propulsion/tank[{i}]/contents-lbs"], loc))
    total = -ixz_elem
    for w, loc in items:
        x = (cg[0] - loc[0]) / 12.0
        z = (cg[2] - loc[2]) / 12.0
        total += w / (G0 / FT) * x * z      # lb -> slug with g = 32.174 ft/s^2
    return total


# ----------------------------------------------------------------------------
# TOML output
# ----------------------------------------------------------------------------
def _num(v: float) -> str:
    v = float(f"{v:.7g}")
    if v == 0.0:
        return "0.0"
    return repr(v)


def _str(s: str) -> str:
    return json.dumps(s, ensure_ascii=False)


def meta_derivation() -> str:
    return (f"tools/derive_b737_from_jsbsim.py trims JSBSim's {P.model} (flaps full, gear down, "
            f"{P.weight_lbs:,.0f} lb) at the design "
            f"point, re-evaluates the <aerodynamics> functions of {P.xml} in Python (checked against JSBSim's own "
            "force and moment outputs), transfers the moments from the aerodynamic reference point to the trim CG "
            f"as JSBSim does, and takes central differences. Derivatives absent from {P.xml} are handbook estimates "
            f"(see each source and {P.doc}). " + P.derivation_tail)

META_CONVENTIONS = (
    "SI units, angles in rad. Longitudinal coefficients CL, CD in stability (= wind at beta 0) axes, Cm "
    "about the CG; lateral coefficients CY, Cl, Cn in BODY axes about the CG; rates nondimensionalised "
    "as p b/(2V), q cbar/(2V), r b/(2V), alphadot cbar/(2V); u-derivatives per unit u/U0. Body axes: x "
    "forward, y right, z down, origin at the trim CG. Ixz = integral(x z dm) in body axes. Positive de "
    "(elevator trailing edge down) and positive ds (stabilizer leading edge up) give negative Cm (nose "
    "down). Positive dr (rudder trailing edge left) gives positive CY and negative Cn (nose left). Positive "
    "da (left aileron trailing edge down, right aileron trailing edge up, each by da) gives positive Cl "
    "(right wing down, roll right). dsp follows the aileron sign: positive when the right-wing spoilers "
    "are up, so Cl_dsp > 0; the paper slaves dsp = 1.73 da (eq 16). Stability/body conversions are done "
    "in steepland's code, not in this file. NOTE: the paper's C_L0, C_D0, C_M0 (Etkin's steady-state "
    "values) correspond to CL_ref, CD_ref, Cm_ref here, not to CL_0, CD_0, Cm_0.")

ORDER = [
    # mass and inertia
    "mass", "mass_min", "mass_max", "Ixx", "Iyy", "Izz", "Ixz",
    # geometry
    "S", "b", "cbar", "x_main_gear", "y_main_gear", "z_main_gear", "x_nose_gear", "z_nose_gear",
    "x_accel", "y_accel", "z_accel", "x_thrust", "z_thrust", "thrust_angle", "x_tail_arm",
    "x_aero_ref", "z_aero_ref", "z_htail_above_aero_ref", "cg_mac_ref",
    # longitudinal
    "alpha_ref", "alpha_stall", "CL_ref", "CD_ref", "Cm_ref", "de_ref", "ds_ref",
    "CL_0", "CL_alpha", "CL_alphadot", "CL_q", "CL_de", "CL_ds", "CL_u",
    "CD_0", "CD_k", "CL_mindrag", "CD_alpha", "CD_de", "CD_ds", "CD_u",
    "Cm_0", "Cm_alpha", "Cm_alphadot", "Cm_q", "Cm_de", "Cm_ds", "Cm_u",
    # lateral
    "CY_beta", "CY_p", "CY_r", "CY_da", "CY_dsp", "CY_dr",
    "Cl_beta", "Cl_p", "Cl_r", "Cl_da", "Cl_dsp", "Cl_dr",
    "Cn_beta", "Cn_p", "Cn_r", "Cn_da", "Cn_dsp", "Cn_dr", "spoiler_aileron_gearing",
    # propulsion
    "thrust_max", "thrust_idle", "thrust_trim", "engine_time_constant", "engine_gain",
    "engine_static_gain", "throttle_min_deg", "throttle_max_deg", "throttle_deg_range",
    # limits
    "da_max", "da_rate_max", "dsp_max", "dr_max", "dr_rate_max", "de_min", "de_max", "de_rate_max",
    "ds_min", "ds_max", "ds_rate_max", "throttle_rate_max", "servo_time_constant",
]

#: written with every digit: FMU parameter limits that must not move by a rounding
EXACT = ("mass_min", "mass_max")

SECTIONS = {"mass": "Mass and inertia (body axes, about the trim CG)",
            "S": "Geometry (positions in body axes from the trim CG: x forward, y right, z down)",
            "alpha_ref": "Longitudinal aerodynamics (stability axes; Cm about the CG)",
            "CY_beta": "Lateral-directional aerodynamics (body axes, about the CG)",
            "thrust_max": "Propulsion",
            "da_max": "Limits and rates"}


def to_toml(ds: DataSet, trim: dict, trim_units: dict, tables: dict) -> str:
    if set(ORDER) != set(ds.entries):
        raise RuntimeError(f"ORDER mismatch: {set(ORDER) ^ set(ds.entries)}")
    write = "--write" if P.name == "b737" else f"--aircraft {P.name} --write"
    out = [f"# {P.header}",
           f"# Generated by {SCRIPT} {write} with {P.jsb}. Do not edit by hand:",
           f"# change the script and regenerate. See {P.doc}.",
           "",
           "[meta]",
           f"name = {_str(P.name)}",
           f"aircraft = {_str(P.aircraft)}",
           f"description = {_str(P.description)}",
           f"design_airspeed_mps = {_num(P.v_design)}",
           f"design_gamma_rad = {repr(P.gamma_deg * DEG)}",
           f"design_rho_kgm3 = {_num(RHO_DESIGN)}",
           f"flaps = {_str('landing flaps, full (JSBSim fcs/flap-pos-norm = 1)')}",
           f"gear = {_str('down (JSBSim gear/gear-pos-norm = 1)')}",
           f"derivation = {_str(meta_derivation())}",
           f"conventions = {_str(META_CONVENTIONS)}",
           ""]
    for name in ORDER:
        if name in SECTIONS:
            out.append(f"# --- {SECTIONS[name]} ---")
        value, unit, source = ds.entries[name]
        out += [f"[{name}]", f"value = {repr(value) if name in EXACT else _num(value)}", f"unit = {_str(unit)}",
                f"source = {_str(source)}", ""]
    out.append("# --- Ground effect: factors on lift and induced drag vs h/b (JSBSim's tables) ---")
    for short, (xs, ys, source) in tables.items():
        out += [f"[{short}]", "h_over_b = [" + ", ".join(_num(v) for v in xs) + "]",
                "factor = [" + ", ".join(_num(v) for v in ys) + "]", 'unit = "1"',
                f"source = {_str(source)}", ""]
    out.append("# --- JSBSim trim at the design point ---")
    out.append("[jsbsim_trim]")
    for k, v in trim.items():
        out.append(f"{k} = {_num(v)}")
    out.append(f"source = {_str(f'{SCRIPT}: JSBSim {jsbsim.__version__} {P.model} full trim (simulation/do_simple_trim = 1), flaps full, gear down, {P.v_design_text} TAS, gamma {P.gamma_deg:g} deg, ISA sea level, terrain 500 ft below')}")
    out.append("units = { " + ", ".join(f"{k} = {_str(u)}" for k, u in trim_units.items()) + " }")
    out.append("")
    return "\n".join(out)


def main(argv=None):
    global P
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--aircraft", choices=sorted(PROFILES), default="b737",
                    help="which JSBSim airframe to derive (default b737)")
    ap.add_argument("--write", nargs="?", const="", default=None, metavar="PATH",
                    help="write the TOML file (default steepland/data/<aircraft>_landing.toml)")
    args = ap.parse_args(argv)
    P = PROFILES[args.aircraft]
    if args.write == "":
        args.write = str(REPO / "steepland" / "data" / f"{P.name}_landing.toml")
    # JSBSim's C++ banner goes to file descriptor 1: send it to stderr so that
    # stdout carries only the TOML text.
    sys.stdout.flush()
    saved = os.dup(1)
    os.dup2(2, 1)
    try:
        ds, trim, trim_units, tables, info = derive()
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
    text = to_toml(ds, trim, trim_units, tables)
    if args.write:
        path = Path(args.write)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
        print(f"wrote {path}", file=sys.stderr)
    else:
        sys.stdout.write(text)
    print("# diagnostics: " + ", ".join(f"{k}={v}" for k, v in info.items()), file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
