"""The autopilot: MLS preprocessing, the two constant-gain Kalman filters, the guidance
modes and the digital LQR law of eq 109. numpy only; used in-process by tools and tests
and wrapped by fmu.py.

Timing (docs/autopilot.md, "Timing"): `step(t, m)` is called every 0.1 s with the sensor
FMU's outputs m, which describe the aircraft at t - 0.05 s (the sensor FMU samples its
inputs at the start of its 0.05 s step and holds the sample); the commands it returns
reach the aircraft at the next 0.05 s communication point, i.e. 0.1 s after the instant
the measurements describe. So the filter's sample instants are s_k = t_k - 0.05, the
command computed at step k is applied over [s_k+1, s_k+2), and the law applies its
gains to the one-step prediction X^_k+1 of eq 88 (a one-sample computation delay).

The step's matrix products are `ndarray.dot`, not `@`: the same BLAS call and bits, without
the matmul ufunc's dispatch cost (filters.py's docstring).
"""

from __future__ import annotations

import json
import math
import operator
import os

import numpy as np

from steepland.runtime.mls import MlsGeometry, mls_position

from . import guidance as gd
from .approach_speed import approach_speed, trim_offset
from .elevation_bias import ElevationBias
from .filters import _PACK_INTO, AxisFilter
from .flare_control import FlareControl
from .glideslope_gust import GlideslopeGust
from .ground_effect_model import GroundEffectModel
from .innovation_gate import GATE_SIGMA, MEAS_LIMITS, InnovationGate, implausible
from .interface import ESTIMATE_OUTPUTS, MEAS_NAMES, PARAMETER_DEFAULTS
from .kinematics import Kinematics
from .qbar_schedule import DynamicPressureSchedule
from .saturation_gain import SaturationGain
from .turbulence_level import TurbulenceLevel

GAINS_FILE = "autopilot_gains.json"
#: m: the most height above the flare path at its engagement the law corrects by itself
FLARE_LATE_HEIGHT = 5.0
#: s after the filters start before the heading hold engages (the filters converge first)
HOLD_DELAY = 5.0
DEG = math.pi / 180.0

#: filter channels that depend on each input (for the coasting and the warnings)
_LAT_CH = {"phi": ("phi_meas",), "psi": ("psi_meas",), "p_b": ("p_meas",), "r_b": ("r_meas",),
           "y": ("mls_range", "mls_azimuth"), "fy": ("fy_accel_meas",)}
_LON_CH = {"theta": ("theta_meas",), "q": ("q_meas",), "x": ("mls_range", "mls_azimuth"),
           "z": ("mls_range", "mls_azimuth", "mls_elevation"), "fx": ("fx_accel_meas", "fz_accel_meas"),
           "fz": ("fx_accel_meas", "fz_accel_meas"), "airspeed": ("airspeed_meas",),
           "baro_h": ("baro_altitude",), "baro_sink": ("baro_sink_rate",), "radar": ("radar_altitude",)}
_FLAG_OF = {"mls_range": "mls_range_valid", "mls_azimuth": "mls_azimuth_valid",
            "mls_elevation": "mls_elevation_valid", "radar_altitude": "radar_altitude_valid"}
#: what Autopilot._read checks per input, in MEAS_NAMES order: (name, flag or None, lo, hi)
_READ_PLAN = tuple((n, _FLAG_OF.get(n), *MEAS_LIMITS[n]) for n in MEAS_NAMES)
#: _read's usual step: the inputs' values and their flags out of the mapping in one C call
#: each, and the limits in MEAS_NAMES order
_MEAS_VALUES = operator.itemgetter(*MEAS_NAMES)
_FLAG_VALUES = operator.itemgetter(*_FLAG_OF.values())
#: (lo, hi) of every input in MEAS_NAMES order, flattened (_read unpacks its 16 values' limits)
_READ_BOUNDS = tuple(b for n in MEAS_NAMES for b in MEAS_LIMITS[n])
if len(MEAS_NAMES) != 16:
    raise ImportError(f"autopilot: Autopilot._read checks 16 measurement inputs, MEAS_NAMES has {len(MEAS_NAMES)}")
#: the filters' channels in the order of their measurement vectors (Autopilot._measurements)
_LAT_MEAS = ("phi", "psi", "p_b", "r_b", "y", "fy")
_LON_MEAS = ("theta", "q", "x", "z", "fx", "fz", "airspeed", "baro_h", "baro_sink", "radar")
#: Autopilot._read's validity map of the usual step, every input good: one shared object (no
#: caller changes it), so that the step's later tests are `ok is _ALL_GOOD`, not 16 lookups
_ALL_GOOD = dict.fromkeys(MEAS_NAMES, True)


class _Frozen:
    """Configuration shared by copies of an Autopilot (FMU state save/restore deep-copies
    the instance: the gains are not state)."""

    def __init__(self, value):
        self.value = value

    def __deepcopy__(self, memo):
        return self


_GAINS_CACHE: dict[str, dict] = {}


def default_gains_path() -> str:
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), GAINS_FILE)


def load_gains(path: str | None = None) -> dict:
    path = path or default_gains_path()
    g = _GAINS_CACHE.get(path)
    if g is None:
        with open(path) as f:
            g = json.load(f)
        if g.get("format") != "steepland-autopilot-gains/1":
            raise ValueError(f"{path}: not a steepland autopilot gains file")
        _GAINS_CACHE[path] = g
    return g


def _rate_within(rate: float, rate_max: float, room_low: float, room_high: float, T: float) -> float:
    """A rate command that stops the actuator at its travel limits within one sample
    (room_low, room_high: the travel left below and above the estimated position) and is
    never beyond +-rate_max, also when the estimate lies outside the travel (the aircraft
    FMU refuses a rate input beyond its physical range)."""
    # min(max(...)) written out as the builtins decide (max(a, b) is b only if b > a, min(a, b)
    # b only if b < a: the same value, NaN included): four builtin calls a command cost more
    if room_low <= room_high:
        lo, hi = room_low / T, room_high / T
        r = lo if lo > rate else rate
        r = hi if hi < r else r
    else:
        r = rate
    r = -rate_max if -rate_max > r else r
    return rate_max if rate_max < r else r


class _Preprocessing:
    """Constants of the measurement preprocessing and the estimate outputs, as Python floats
    (they are read every step; the gains file's nested lists cost a lookup chain each)."""

    def __init__(self, g: dict, gravity: float, lat_index: dict, lon_index: dict):
        d = g["design"]
        a0, g0 = d["alpha0"], d["gamma0"]
        self.ca, self.sa = math.cos(a0), math.sin(a0)
        self.g_sin_g0, self.g_cos_g0 = gravity * math.sin(g0), gravity * math.cos(g0)
        self.D_fy = g["lateral"]["law"]["D"][2][0]
        D9 = g["longitudinal"]["D9"]
        self.D_fx_u, self.D_fx_a = D9[1][0], D9[1][1]
        self.D_fz_u, self.D_fz_a = D9[2][0], D9[2][1]
        self.Cw_beta = tuple(g["lateral"]["law"]["Cw"][0][:6])
        self.i_u_g, self.i_v1, self.i_w1 = lon_index["u_g"], lat_index["v1"], lon_index["w1"]
        # index of each bias output's state (None: a bias the design left out)
        self._b_lat = (lat_index.get("b_phi"), lat_index.get("b_fy"))
        self._b_lon = tuple(lon_index.get(n) for n in ("b_theta", "b_fx", "b_fz", "b_baro", "b_radar"))

    def biases(self, xl: list, xo: list) -> tuple:
        """(b_phi, b_theta, b_fx, b_fy, b_fz, b_baro, b_radar) from the states as lists, 0 for
        a bias the design left out."""
        i_phi, i_fy = self._b_lat
        i_th, i_fx, i_fz, i_baro, i_radar = self._b_lon
        return (0.0 if i_phi is None else xl[i_phi], 0.0 if i_th is None else xo[i_th],
                0.0 if i_fx is None else xo[i_fx], 0.0 if i_fy is None else xl[i_fy],
                0.0 if i_fz is None else xo[i_fz], 0.0 if i_baro is None else xo[i_baro],
                0.0 if i_radar is None else xo[i_radar])

    def beta_aero(self, xl: list, xi_beta: float) -> float:
        """The aerodynamic sideslip: inertial + the lateral wind states' (x[7:13]) + the
        steady-wind xi; the sum in `sum`'s order (0.0 first), so the bits are its."""
        c0, c1, c2, c3, c4, c5 = self.Cw_beta
        return xl[2] + (0.0 + c0 * xl[7] + c1 * xl[8] + c2 * xl[9] + c3 * xl[10] + c4 * xl[11]
                        + c5 * xl[12]) + xi_beta


def _a(x) -> np.ndarray:
    return np.asarray(x, dtype=float)


def _dot6(c: tuple, w: list) -> float:
    """The product of a row of six and the six wind states, on Python floats (two numpy calls
    cost more than the six multiplications; summed left to right, not numpy's way: since issue
    15's session 23, bounded in tests/test_filter_fusion.py)."""
    c0, c1, c2, c3, c4, c5 = c
    w0, w1, w2, w3, w4, w5 = w
    return c0 * w0 + c1 * w1 + c2 * w2 + c3 * w3 + c4 * w4 + c5 * w5


class _StateMemo:
    """What one step has worked out of one filter state (Autopilot._state_memo): the states
    as lists of Python floats (tolist is one C call; numpy scalars read one by one cost more
    than the arithmetic on them), and, once computed, its velocity / U0 (from _eta), its
    estimates (_estimates), the wind states' u' (_wind_u), and the ground-effect forcing
    (_eta) with the steady-wind xi it was computed with, the throttle lever
    (_throttle_lever), from the flare on, the gear height (_vertical_path, for outputs), and
    the six longitudinal wind states xo[9:15] (`w`: the path, the law and outputs read them;
    one slice a step, not four)."""

    __slots__ = ("Xl", "Xo", "xl", "xo", "vel", "est", "wind_u", "ge", "ge_xi", "lever", "gear", "w")

    def __init__(self, Xl, Xo, xl: list, xo: list):
        self.Xl, self.Xo = Xl, Xo
        self.xl, self.xo = xl, xo
        self.vel = self.est = self.wind_u = self.ge = self.ge_xi = self.lever = self.gear = self.w = None


class Autopilot:
    """One autopilot: `step(t, m)` once per 0.1 s with the sensor outputs m (a mapping of
    MEAS_NAMES and FLAG_NAMES); returns the outputs as a dict. Warnings of the step are in
    `self.warnings` (the FMU logs them)."""

    def __init__(self, gains: dict | None = None, params: dict | None = None, **overrides):
        g = gains if gains is not None else load_gains()
        p = dict(PARAMETER_DEFAULTS)
        unknown = (set(params or {}) | set(overrides)) - set(p)
        if unknown:
            raise KeyError(f"unknown autopilot parameters {sorted(unknown)}")
        p.update(params or {})
        p.update(overrides)
        self.params = p
        self._g = _Frozen(g)
        d = g["design"]
        self.U0, self.T, self.gamma0 = d["U0"], d["T"], d["gamma0"]
        self.alpha0, self.theta0 = d["alpha0"], d["theta0"]
        self.tan_g0 = math.tan(self.gamma0)
        # the approach speed for this gross weight, as u' (the law's speed reference)
        if p["gross_weight"] is None:         # the FMU's start value: the design's mass
            p["gross_weight"] = d["mass"]
        self.v_app = approach_speed(float(p["gross_weight"]), self.U0, d)
        self.du_app = self.v_app / self.U0 - 1.0
        # the control surfaces' moments go as the dynamic pressure: their commands are
        # scaled by (U0 / V_app)^2 so that the loop gains stay the designed ones (1 at the
        # design mass; the schedule holds that factor, or follows the airspeed estimate)
        self.qbar = DynamicPressureSchedule(self.U0, self.v_app, float(p["qbar_schedule_time"]), self.T)
        self.k_qbar = self.qbar.k
        # this mass's own trim in the design model's 3D-law state (u', delta_T, delta_th), and
        # the model's forces there (1 / s, the u', alpha and q rows), which the aircraft does
        # not feel: off the filter's forcing and onto the fx, fz measurements (sec. 8.6)
        du_m, dT_m = trim_offset(float(p["gross_weight"]), d, g["aircraft"]["thrust_design"])
        A3 = _a(g["longitudinal"]["law"]["A"])
        S62 = float(g["guidance"]["eq_S"][6][2])
        self.x_trim3 = np.array([0.0, du_m, 0.0, 0.0, 0.0, dT_m, dT_m * S62, 0.0])
        f3 = A3 @ self.x_trim3
        self.force_offset = (float(f3[1]), float(f3[2]), float(f3[3]))
        self.kin = Kinematics(g, self.force_offset)
        # the data set's ground effect as the filter's known forcing below the tables' end
        # (ground_effect_model.py; absent from the gains file: the paper's filter), and how
        # much of its lift the flare's gust feed-forward takes, as the equivalent updraft
        # (guidance flare_ground_effect_feedforward; _flare_ground_effect)
        ge = g.get("ground_effect")
        self.ground_effect = (GroundEffectModel(ge, float(p["gross_weight"]), self.U0, d["g"])
                              if ge is not None else None)
        self.ge_law = float(g["guidance"].get("flare_ground_effect_feedforward", 0.0))
        self._ge_kappa, self._ge_qad = d["kappa_alpha"], d["q_per_alphadot"]
        # the model is evaluated only where the state's z' (Xo[5] = -h_cg / U0) is above this:
        # farther up it gives None whatever the attitude (GroundEffectModel.h_cg_above), so
        # the approach costs one comparison per state; without the model, never
        self._ge_z_min = (-self.ground_effect.h_cg_above / self.U0 if self.ground_effect is not None
                          else math.inf)
        lon_states = g["longitudinal"]["filter"]["states"]
        self._i_w1_rel = lon_states.index("w1") - 9
        # the alpha row's forcing per m/s of w1 (D C_w of the design model)
        self._dcw_al_w1 = float(_a(g["longitudinal"]["D9"])[2] @ _a(g["longitudinal"]["Cw9"])[:, self._i_w1_rel])
        self.lat = AxisFilter(g["lateral"]["filter"])
        self.lon = AxisFilter(g["longitudinal"]["filter"])
        ll, lg = g["lateral"]["law"], g["longitudinal"]["law"]
        self.law_l = {k: _a(ll[k]) for k in ("He", "Hw", "Hz", "Hzeta", "A")}
        self.law_g = {k: _a(lg[k]) for k in ("He", "Hw", "Hz", "Hzeta", "A", "Az")}
        # eq 109 as one product per axis (_feedback), the desired path's zeta = zdot - A z
        # folded in: a numpy call costs more than these 2- and 3-row products (the sum rounds
        # differently from the separate products and sums, by ulps: tests/test_filter_fusion.py
        # bounds it)
        self._law_fused = {"lat": self._fused_law(self.law_l, self.law_l["A"], np.zeros(7)),
                           "lat_hold": self._fused_law(self.law_l, self.law_l["A"], np.zeros(7), (2, 5)),
                           "lon": self._fused_law(self.law_g, self.law_g["Az"], self.x_trim3)}
        # the lateral law flown from the decrab on, if the design has one (docs/autopilot.md 7.10)
        ld = g["lateral"].get("law_decrab")
        self.law_l_decrab = None if ld is None else {k: _a(ld[k]) for k in ("He", "Hw", "Hz", "Hzeta", "A")}
        self._lat_decrab = "lat"
        if ld is not None:
            self._law_fused["lat_decrab"] = self._fused_law(self.law_l_decrab, self.law_l_decrab["A"], np.zeros(7))
            self._lat_decrab = "lat_decrab"
        # the lateral law flown in localizer track once the capture path is flown in, if the
        # design has one (docs/autopilot.md 7.13)
        lt = g["lateral"].get("law_track")
        self.law_l_track = None if lt is None else {k: _a(lt[k]) for k in ("He", "Hw", "Hz", "Hzeta", "A")}
        self._lat_track = "lat"
        self._replan_times = gd.LOC_REPLAN_TIMES if lt is None else \
            tuple(k for k in gd.LOC_REPLAN_TIMES if k <= gd.LOC_TRACK_LAW_TIME)
        if lt is not None:
            self._law_fused["lat_track"] = self._fused_law(self.law_l_track, self.law_l_track["A"], np.zeros(7))
            self._lat_track = "lat_track"
        # the longitudinal law flown in glideslope track, if the design has one (docs/autopilot.md
        # 7.16): the approach law's model and path, a tighter glideslope error
        gt = g["longitudinal"].get("law_track")
        self.law_g_track = None if gt is None else {k: _a(gt[k]) for k in ("He", "Hw", "Hz", "Hzeta", "A", "Az")}
        self._lon_track = "lon"
        if gt is not None:
            self._law_fused["lon_track"] = self._fused_law(self.law_g_track, self.law_g_track["Az"], self.x_trim3)
            self._lon_track = "lon_track"
        self.Aw_lon = _a(lg["Aw"])
        self.Cw9 = _a(g["longitudinal"]["Cw9"])
        self._cw9_u, self._cw9_a = self.Cw9[0], self.Cw9[1]     # (the rows' views)
        # (as Python floats, for _dot6) the two rows and eq 116's z2dot = -Cw9[0] Aw W as one row
        self._cw9_u_row, self._cw9_a_row = tuple(self._cw9_u.tolist()), tuple(self._cw9_a.tolist())
        self._z2dot_row = tuple((-(self._cw9_u @ self.Aw_lon)).tolist())
        gu = g["guidance"]
        self.K_slip = _a(gu["K_slip"])
        self._k_slip = tuple(self.K_slip.tolist())      # (_decrab_z: element-wise, on floats)
        self.K_rates = _a(gu["K_rates"])
        self._k_rates = tuple(map(tuple, self.K_rates.tolist()))     # (_moving_path, on floats)
        self.eq_M_inv, self.eq_S = _a(gu["eq_M_inv"]), _a(gu["eq_S"])
        self.eq_a_u, self.eq_DCw = _a(gu["eq_a_u"]), _a(gu["eq_DCw"])
        self.eq_rows = list(gu["eq_rows"])
        # eta3's rows as one list slice when they are consecutive (the design's 1-4), else None
        r = self.eq_rows
        self._eq_span = (r[0], r[-1] + 1) if r == list(range(r[0], r[-1] + 1)) else None
        self._eq_S62 = float(self.eq_S[6, 2])     # (_vertical_path: a float, numpy's bits)
        # _equilibrium as one product: M_inv ([0, 0, 0, hdot6] - a_u u_d - DCw W - eta3[rows])
        # = [M_inv e4 | -M_inv a_u | -M_inv DCw | -M_inv] [hdot6; u_d; W; eta3[rows]]
        Mi = self.eq_M_inv
        self._eq_fused = np.hstack([Mi[:, 3:4], -(Mi @ self.eq_a_u)[:, None], -(Mi @ self.eq_DCw), -Mi])
        # the vectors of _feedback's and _equilibrium's products, by length, packed in place
        # (as the filters' products: filters._PACK_INTO); each is read only by its one product
        self._vec = {K.shape[1]: np.zeros(K.shape[1]) for K in (*self._law_fused.values(), self._eq_fused)}
        self.ratio_loc = gu["eq111_ratio"]
        self.ratio_gs = gu["gs_capture_ratio"]
        # the capture path's acceleration bound (m/s^2): the design's, else the guidance default
        self.gs_accel_max = (gu["gs_capture_accel_max_g"] * self.kin.g if "gs_capture_accel_max_g" in gu
                             else gd.CAPTURE_ACCEL_MAX)
        # the bumpless engagement's time constant (s; _engage_offset), the design's: absent, none
        self.engage_tau = float(gu.get("engage_offset_tau_s", 0.0))
        # the glideslope track law's start, in capture time constants after the glideslope
        # capture (absent: from the glideslope-track mode on); it flies to the flare
        self.gs_track_from = float(gu.get("gs_track_law_time", math.inf))
        self.decrab_tau, self.decrab_easy = gu["decrab_tau"], gu["decrab_easy_on"]
        self.bank_limit = gu["bank_limit"]
        self.flare_ctl = FlareControl(gu, self.T)
        self.gs_gust = GlideslopeGust(gu, self.T)
        self.dHw_lon = _a(lg.get("Hw_optimal", lg["Hw"])) - _a(lg["Hw"])   # the gust feed-forward left out

        ac = g["aircraft"]
        self.ac = ac
        # _limit's constants as one tuple of floats (one attribute read a step, not 13 lookups)
        self._limits = tuple(float(ac[k]) for k in (
            "aileron_max", "rudder_max", "rudder_rate_max", "elevator_min", "elevator_max",
            "stabilizer_design", "stabilizer_min", "stabilizer_max", "stabilizer_rate_max",
            "throttle_design", "throttle_min", "throttle_max", "throttle_rate_max"))
        self.elevator_gain = SaturationGain(ac["elevator_min"], ac["elevator_max"], self.T)
        self.thrust_unit = d["thrust_unit"]
        self.geometry = MlsGeometry.from_runway(
            p["runway_length"], p["gpip_from_threshold"], p["az_antenna_beyond_stop_end"],
            p["az_antenna_height"], p["el_antenna_x"], p["el_antenna_y"], p["el_antenna_height"],
            p["dme_offset_x"], p["dme_offset_y"], p["dme_offset_z"])
        if not self.geometry.xe > 0.0:
            raise ValueError(f"el_antenna_x = {p['el_antenna_x']!r}: the elevation antenna must lie "
                             f"before the azimuth antenna")
        self.gs = float(p["glideslope_angle"])
        self.tan_gs = math.tan(self.gs)
        # the path's end slope is the touchdown sink rate at the scheduled approach speed
        # (the ground speed in calm air), not at the design point's
        self.flare = gd.FlarePath(p["flare_height"], self.gs, p["touchdown_sink_rate"], gu["flare_aim_x"],
                                  self.kin.gear_offset(0.0, self.theta0 + gu["flare_touchdown_pitch_rise"]), self.v_app)
        self._flare_nominal = self.flare
        # the landing's margins for the turbulence measured on the glideslope (sec. 8.12); their
        # path at full level is built here once, so that a margin with no path is refused now
        self.turb = TurbulenceLevel(gu)
        if self.turb.active:
            h_f, v_td, aim = self.turb.landing(p["flare_height"], p["touchdown_sink_rate"], gu["flare_aim_x"], 1.0)
            try:
                gd.FlarePath(h_f, self.gs, v_td, aim, self.flare.gear_offset, self.v_app)
            except ValueError as err:
                raise ValueError(f"gains file [guidance] flare_turbulence_*: at full level {err}") from None
        # the filters' index maps
        li, oi = self.lat.index, self.lon.index
        self._i_wy = li["w_y"]
        self._i_wx = oi["w_x"]
        self._i_w1 = oi["w1"]
        self._gate_sd = (self.lat.innovation_sd(), self.lon.innovation_sd())
        self._pre = _Preprocessing(g, self.kin.g, li, oi)
        self.el_bias = ElevationBias()
        self.reset()

    @staticmethod
    def _fused_law(law: dict, A: np.ndarray, z_trim: np.ndarray, no_zeta=()) -> np.ndarray:
        """K of eq 109 as _feedback applies it: -He (x - z) - Hw W - Hz (z - z_trim) - Hzeta
        (zdot - A z - eta) = K [x; W; z; zdot; eta; 1], K = [-He | -Hw | He - Hz + Hzeta A |
        -Hzeta | Hzeta | Hz z_trim]; the rows no_zeta of zeta - eta left out (0)."""
        He, Hw, Hz = law["He"], law["Hw"], law["Hz"]
        Hzeta = law["Hzeta"].copy()
        Hzeta[:, list(no_zeta)] = 0.0
        return np.hstack([-He, -Hw, He - Hz + Hzeta @ A, -Hzeta, Hzeta, (Hz @ z_trim)[:, None]])

    # ---- state --------------------------------------------------------------------------

    def reset(self) -> None:
        self.initialized = False
        self.t = 0.0
        self.lat_mode = gd.LAT_ARMED
        self.vert_mode = gd.VERT_ARMED
        self.radar_mode = False            # MLS elevation replaced by the radar altimeter
        self.gain_set = "approach"
        # the commands as lists of Python floats: the filters' products pack them, _limit and
        # outputs() read them (an array each way cost a np.array and a tolist per command)
        self.u_lat = [0.0, 0.0]            # command applied over the current sample
        self.u_lat_prev = [0.0, 0.0]       # the one before (the accelerometers see it)
        self.u_lon = [0.0, 0.0, 0.0]
        self.u_lon_prev = [0.0, 0.0, 0.0]
        self.t_engage_lat = math.nan
        self.t_engage_vert = math.nan
        self.gs_e0 = 0.0                   # height below the glideslope at capture (m)
        self.gs_e0dot = 0.0                # and its rate (m/s)
        self.gs_tau = 1.0
        self.gs_plan = (0.0, 0.0, 0.0, 0.0, 1.0)  # the capture path's bounded-acceleration plan (gd.capture_plan)
        # the longitudinal law's bumpless engagement (_engage_offset): the elevator command's
        # offset at its first step (rad, before k_qbar) and that step's time
        self.lon_bump, self.t_lon_bump = math.nan, math.nan
        self.lon_flying = False       # the longitudinal law has computed a command
        self.loc_y0 = 0.0                  # lateral offset at localizer capture (m)
        self.loc_y0dot = 0.0               # and its rate (m/s)
        self.loc_tau = math.nan            # capture path time constant (NaN: no path)
        self.loc_tail = None               # (y0, y0dot, tau, the path's tail start) (_capture_z)
        self.loc_replan = None             # ((y0, y0dot, tau), re-plans made, time, start) (_replan_capture)
        self._replan_poles = None          # (loc_replan, its localizer_replan_coefficients) (_capture_state)
        self.parallel_logged = False       # the parallel-offset warning was given
        self.t_decrab = math.nan
        self.t_flare = math.nan
        self.flare_shift = 0.0             # m: flare path moved along x when engaged late
        self.t_final = math.nan
        self.long_elevator = 0.0           # rad: the long-landing protection's nose-down elevator
        self.head_gust = 0.0               # m/s: the along-runway wind estimate less its low-pass (sec. 8.20)
        self.psi_crab = 0.0
        self.psi_hold = math.nan           # heading held while the localizer is armed
        self.t_init = math.nan             # when the filters started
        self.h_hold = 0.0
        self.flare_ctl.reset()
        self.gs_gust.reset()
        self.turb.reset()
        self.flare = self._flare_nominal
        self.v_td = float(self.params["touchdown_sink_rate"])   # m/s: the flare path's end sink rate
        self.el_bias.reset()
        self.elevator_gain.reset()
        self.qbar.reset()
        self.k_qbar = self.qbar.k
        self.eta_pred = None               # (eta_lat, eta_lon, xi_lat, xi_lon) at X^_k
        self.X_out = None                  # the predicted state the outputs report
        self.eta_out = None                # and its eta
        self.last_valid = {n: math.nan for n in MEAS_NAMES}
        self.bad: dict[str, str] = {}      # input -> reason, while it is bad
        self.warnings: list[str] = []
        self.notes: list[str] = []         # mode changes (logged with status ok)
        self.z_lat = [0.0] * 7              # the desired states of the last law (lists of floats)
        self.z_lon = [0.0] * 8
        k = float(self.params["innovation_gate_sigma"])
        on, k = k > 0.0, k or GATE_SIGMA
        self.lat.gate = InnovationGate("lateral", self.lat.meas, _LAT_CH, self._gate_sd[0], k, on)
        self.lon.gate = InnovationGate("longitudinal", self.lon.meas, _LON_CH, self._gate_sd[1], k, on)
        self.h_cmd = math.nan
        self.n_steps = 0
        self.out: dict = {}
        # per state (Xl, Xo) the step running has seen: a _StateMemo; None outside a step
        # (_state_memo)
        self._memo: list | None = None

    # ---- helpers ------------------------------------------------------------------------

    @property
    def g(self) -> dict:
        return self._g.value

    def _state_memo(self, Xl, Xo) -> "_StateMemo":
        """What the step running has worked out of the state (Xl, Xo), made on first sight (a
        fresh one outside a step: a caller may then have changed a state in place). The
        entry holds the arrays themselves, so the same objects are the same state: no step
        changes a filter state in place, and the memo lives for one step only (`step`). A
        step sees three states (X-_k, X^_k+1 and the one its command is computed at) and
        asks for them about ten times (eta, estimates, the wind's u', outputs)."""
        memo = self._memo
        if memo is not None:
            for entry in memo:
                if entry.Xl is Xl and entry.Xo is Xo:
                    return entry
            # (the filters' lists of the states they made: AxisFilter.floats)
            entry = _StateMemo(Xl, Xo, self.lat.floats(Xl), self.lon.floats(Xo))
            memo.insert(0, entry)           # newest first: the law's calls are on the step's last state
            return entry
        return _StateMemo(Xl, Xo, Xl.tolist(), Xo.tolist())

    def _wind_u(self, entry: "_StateMemo") -> float:
        """Cw9[0] W: what the longitudinal wind states add to u' (_dot6), once per
        state a step (_vertical_path's eq 115 and outputs' airspeed read it)."""
        if entry.wind_u is None:
            entry.wind_u = _dot6(self._cw9_u_row, self._winds6(entry))
        return entry.wind_u

    @staticmethod
    def _winds6(entry: "_StateMemo") -> list:
        """The state's six longitudinal wind states xo[9:15] (its entry's `w`), sliced once. (The
        hot callers test `entry.w` themselves: a call costs more than the slice.)"""
        w = entry.w
        if w is None:
            w = entry.w = entry.xo[9:15]
        return w

    def _rate_head_wind(self, Xl, Xo) -> float:
        """The head wind along u (/U0) the flare's air-path pitch rate reads: eq 115's wind
        estimate split into its steady part (the w_x state's share of Cw9[0] W, and xi) and the
        gust states' rest, for FlareControl.rate_head_wind to choose and low-pass."""
        steady, gust = self._head_wind_parts(Xl, Xo)
        return self.flare_ctl.rate_head_wind(steady, gust)

    def _head_wind_parts(self, Xl, Xo) -> tuple[float, float]:
        """Eq 115's wind estimate along u (/U0, head wind positive) as its steady part (the
        w_x state's share of Cw9[0] W, and xi) and the gust states' rest."""
        xi_u = self.eta_pred[3][0]
        entry = self._state_memo(Xl, Xo)
        steady = xi_u + self._cw9_u_row[self._i_wx - 9] * entry.xo[self._i_wx]
        return steady, self._wind_u(entry) + xi_u - steady

    def _ground_effect(self, xl: list, xo: list, xi_o) -> tuple | None:
        """GroundEffectModel.forcing at the state (xl, xo) (Python floats) with the steady
        wind's xi_o; None off or above the tables' end. (The hot call sites test
        xo[5] > _ge_z_min before the call; a NaN fails it, and the model's answer to a NaN
        height is None too.)"""
        if not xo[5] > self._ge_z_min:
            return None
        U0 = self.U0
        return self.ground_effect.forcing(-xo[5] * U0, xl[0], self.theta0 + xo[0], self.alpha0 + xo[2] + xi_o[1],
                                          U0 * (1.0 + xo[1] + xi_o[0]), self._ge_kappa, self._ge_qad)

    def _eta(self, Xl, Xo, new: bool | tuple = False):
        """eta of the state (Xl, Xo), its ground-effect forcing and velocity kept in its memo
        entry. new: a state the running step has just made (no entry yet, the look-up skipped;
        the entry goes first in the memo, where step reads the last one), or its lists if the
        caller made them (advance_half's state: the filters keep no list of it)."""
        if new:
            xl, xo = (self.lat.floats(Xl), self.lon.floats(Xo)) if new is True else new
            entry = _StateMemo(Xl, Xo, xl, xo)
            self._memo.insert(0, entry)
        else:
            entry = self._state_memo(Xl, Xo)
        xl, xo = entry.xl, entry.xo                 # (the steady-wind states, as Python floats)
        e_l, e_o, xi_l, xi_o, entry.vel = self.kin.eta_and_velocity(xl, xo, xo[self._i_wx], xl[self._i_wy])
        entry.ge_xi = xi_o
        if xo[5] > self._ge_z_min:
            ge = entry.ge = self._ground_effect(xl, xo, xi_o)
            if ge is not None:
                e_o[1] += ge[0]
                e_o[2] += ge[1]
                e_o[3] += ge[2]
        return e_l, e_o, xi_l, xi_o

    def _z2dot(self, W: list) -> float:
        """Eq 116's z2dot = -Cw9[0] Aw W (W the six wind states, Python floats), as one row."""
        return _dot6(self._z2dot_row, W)

    def _x3d(self, x: list) -> list:
        # (Python floats: the same sums as numpy's scalars)
        return [x[0], x[1], x[2], x[3], x[5] + self.tan_g0 * x[4], x[6], x[7], x[8]]

    @property
    def last_valid(self) -> dict:
        """The last valid value of each input (MEAS_NAMES' order): a bad input's value is held at it.
        The usual step (every input good) only keeps its values' tuple (_read); they are merged
        in here, when the dict is read (_read_each, the warnings, tools)."""
        values = self._last_values
        if values is not None:
            self._last_values = None
            self._last_valid.update(zip(MEAS_NAMES, values))
        return self._last_valid

    @last_valid.setter
    def last_valid(self, d: dict) -> None:
        self._last_valid, self._last_values = d, None

    def _read(self, m) -> tuple[dict, dict]:
        """Values (a mapping by input name) and per-input validity (finite and, where flagged, flag
        true)."""
        # the usual step, every input there, a float within its limits and flagged valid: the
        # values alone (a missing input or flag, which the FMU never has, takes _read_each too)
        try:
            values, flags = _MEAS_VALUES(m), _FLAG_VALUES(m)
        except KeyError:
            return self._read_each(m)
        # `type(v) is float and lo <= v <= hi` for every input (false for NaN), the types first
        # (a comparison with another type may raise), as tests and chained comparisons of locals:
        # cheaper than C loops (map) of type and operator.le calls, a call a value each
        v0, v1, v2, v3, v4, v5, v6, v7, v8, v9, v10, v11, v12, v13, v14, v15 = values
        if not (type(v0) is float and type(v1) is float and type(v2) is float and type(v3) is float and
                type(v4) is float and type(v5) is float and type(v6) is float and type(v7) is float and
                type(v8) is float and type(v9) is float and type(v10) is float and type(v11) is float and
                type(v12) is float and type(v13) is float and type(v14) is float and
                type(v15) is float) or not all(flags):
            return self._read_each(m)
        (lo0, hi0, lo1, hi1, lo2, hi2, lo3, hi3, lo4, hi4, lo5, hi5, lo6, hi6, lo7, hi7, lo8, hi8, lo9, hi9,
         lo10, hi10, lo11, hi11, lo12, hi12, lo13, hi13, lo14, hi14, lo15, hi15) = _READ_BOUNDS
        if not (lo0 <= v0 <= hi0 and lo1 <= v1 <= hi1 and lo2 <= v2 <= hi2 and lo3 <= v3 <= hi3 and
                lo4 <= v4 <= hi4 and lo5 <= v5 <= hi5 and lo6 <= v6 <= hi6 and lo7 <= v7 <= hi7 and
                lo8 <= v8 <= hi8 and lo9 <= v9 <= hi9 and lo10 <= v10 <= hi10 and
                lo11 <= v11 <= hi11 and lo12 <= v12 <= hi12 and lo13 <= v13 <= hi13 and
                lo14 <= v14 <= hi14 and lo15 <= v15 <= hi15):
            return self._read_each(m)
        # every value is good: the step reads them from m itself (the same floats; the step only
        # reads it, by name), and the last valid values are merged in only when they are read
        # (last_valid): a tuple kept instead of 16 dict stores and a copy each step
        self._last_values = values
        return m, _ALL_GOOD

    def _read_each(self, m) -> tuple[dict, dict]:
        """_read, input by input, with the reason of each bad one."""
        vals, ok = {}, {}
        get, last_valid = m.get, self.last_valid
        for n, flag, lo, hi in _READ_PLAN:
            v = get(n, math.nan)
            if type(v) is not float:
                try:
                    v = float(v)
                except (TypeError, ValueError):
                    v = math.nan
            if flag is not None and not bool(get(flag, True)):
                reason = f"flagged invalid ({flag} false)"
            elif lo <= v <= hi:              # (false for NaN and +-inf: the limits are finite)
                vals[n] = last_valid[n] = v
                ok[n] = True
                continue
            elif not math.isfinite(v):
                reason = f"{v!r} (not a finite number)"
            else:
                reason = implausible(n, v)
            if reason[0] != "f":
                ok[n + "_fault"] = True     # not a finite number, or implausible: always warned
            vals[n] = last_valid[n]
            ok[n] = False
            ok[n + "_reason"] = reason
        return vals, ok

    # ---- initialisation -----------------------------------------------------------------

    def _try_initialize(self, v: dict, ok: dict) -> bool:
        need = ("mls_range", "mls_azimuth", "mls_elevation", "phi_meas", "theta_meas", "psi_meas",
                "p_meas", "q_meas", "r_meas", "airspeed_meas", "baro_sink_rate")
        if not all(ok[n] for n in need):
            return False
        U0 = self.U0
        x, y, z = self._mls_runway(v, use_el=True, h_est=None)
        phi, theta, psi = v["phi_meas"], v["theta_meas"], v["psi_meas"]
        ca, sa = math.cos(self.alpha0), math.sin(self.alpha0)
        pb, rb = v["p_meas"], v["r_meas"]
        Xl = np.zeros(len(self.lat.states))
        Xl[:7] = [phi, psi, 0.0, ca * pb + sa * rb, -sa * pb + ca * rb, y / U0, 0.0]
        Xl[self._i_wy] = self.params["initial_wind_y_est"]
        Xo = np.zeros(len(self.lon.states))
        wx = self.params["initial_wind_x_est"]
        Xo[self._i_wx] = wx
        V, sink = v["airspeed_meas"], v["baro_sink_rate"]
        u_w = float(self.Cw9[0] @ Xo[9:15])
        up = V / U0 - 1.0 - u_w
        Xo[:9] = [theta - self.theta0, up, 0.0, v["q_meas"], x / U0, z / U0, 0.0, 0.0, 0.0]
        xdot = math.sqrt(max(V * V - sink * sink, 0.0)) * math.cos(psi) + wx
        hdot6 = (sink + self.tan_g0 * xdot) / U0
        for _ in range(3):                      # steady flight: alpha, thrust, stabilizer
            eta_lat, eta_lon, _, _ = self.kin.eta(Xl[:7], Xo[:9], wx, float(Xl[self._i_wy]))
            e3 = self.kin.eta3d(eta_lon)
            vv = self._equilibrium(up, hdot6, Xo[9:15], e3)
            Xo[2] = vv[1]
            Xo[6], Xo[7], Xo[8] = vv[2], vv[2] * self.eq_S[6, 2], vv[3]
        self.lat.X = Xl
        self.lon.X = Xo
        self.eta_pred = self._eta(Xl, Xo)
        self.initialized = True
        self.t_init = self.t
        return True

    def _equilibrium(self, u_d: float, hdot6: float, W, eta3) -> np.ndarray:
        """(theta_p, alpha, delta_T, delta_s) of the steady flight with u' = u_d and the
        glideslope-error rate hdot6 (guidance.longitudinal_equilibrium)."""
        # one array from one list of floats (np.concatenate converts each part: slower); W a list
        # of floats or an array, eta3's rows a slice if they are consecutive (a comprehension is a call)
        span = self._eq_span
        rows = eta3[span[0]:span[1]] if span is not None else [eta3[i] for i in self.eq_rows]
        K = self._eq_fused
        n = K.shape[1]
        v = self._vec[n]
        _PACK_INTO[n](v, 0, hdot6, u_d, *W, *rows)
        return K.dot(v)

    # ---- preprocessing ------------------------------------------------------------------

    def _mls_runway(self, v: dict, use_el: bool, h_est: float | None):
        """Eqs 76-79 (steepland.runtime.mls.mls_position) -> runway frame. Without the elevation
        (radar mode, or elevation invalid) x comes from the range, the azimuth and the
        estimated height."""
        geo = self.geometry
        R, az = v["mls_range"], v["mls_azimuth"]
        if use_el:
            x0, y0, z0 = mls_position(R, az, v["mls_elevation"] - self.el_bias.e, geo)
        else:
            y0 = -R * math.sin(az)
            z0 = h_est - geo.h_az
            dy, dz = y0 - geo.dme_y, z0 - geo.dme_z
            x0 = geo.dme_x + math.sqrt(max(R * R - dy * dy - dz * dz, 0.0))
        return geo.x_az - x0, y0, -z0 - geo.h_az

    def _measurements(self, v: dict, ok: dict, h_est: float, xo: list):
        """Measurement vectors (lists of floats: the filters' products convert them for less than
        np.array costs) and validity masks (lists of bools) of both filters
        (eqs 80-86); xo: the longitudinal prediction X^_k as Python floats (lon.floats(lon.X))."""
        U0 = self.U0
        _, eta_lon, xi_lat, xi_lon = self.eta_pred
        use_el = not self.radar_mode
        if ok is _ALL_GOOD:
            # every input good (the usual step): every channel has its inputs
            have_y = True
            ml = [True] * len(_LAT_MEAS)
            mo = [True] * len(_LON_MEAS)
            mo[3] = use_el
        else:
            have = {k: all(ok[n] for n in chans) for k, chans in _LAT_CH.items()}
            haveo = {k: all(ok[n] for n in chans) for k, chans in _LON_CH.items()}
            if not use_el:
                haveo["z"] = False
            if haveo["x"] and not ok["mls_elevation"]:
                use_el = False                      # x from range, azimuth and estimated height
            have_y = have["y"]
            ml = [have[k] for k in _LAT_MEAS]
            mo = [haveo[k] for k in _LON_MEAS]
            mo[2] = mo[2] and have_y
            mo[3] = mo[3] and have_y and use_el
        x = y = z = math.nan
        if have_y:
            x, y, z = self._mls_runway(v, use_el, h_est)
            if mo[3] and ok["baro_altitude"] and self.params["elevation_bias_estimate"]:
                self._learn_elevation_bias(v, x, y, z)
        c = self._pre
        # lateral: phi, psi, p_b, r_b, y', F_y (less the steady-wind xi term, eq 84)
        yl = [v["phi_meas"], v["psi_meas"], v["p_meas"], v["r_meas"], y / U0,
              v["fy_accel_meas"] / U0 - c.D_fy * xi_lat[0]]
        # longitudinal
        ca, sa = c.ca, c.sa
        fx, fz = v["fx_accel_meas"], v["fz_accel_meas"]
        fxs = ca * fx + sa * fz
        fzs = -sa * fx + ca * fz
        c_u, c_al, _ = self.force_offset
        yfx = (fxs - c.g_sin_g0) / U0 - (c.D_fx_u * xi_lon[0] + c.D_fx_a * xi_lon[1]) + c_u
        yfz = (fzs + c.g_cos_g0) / U0 - (c.D_fz_u * xi_lon[0] + c.D_fz_a * xi_lon[1]) + c_al
        # eq 86: airspeed with the estimated aerodynamic sideslip and angle of attack
        lat = self.lat
        X, (a, xl) = lat.X, lat._x_floats           # (lat.floats(lat.X) without the call when it has them)
        if a is not X:
            xl = lat.floats(X)
        beta_a = c.beta_aero(xl, xi_lat[0])
        alpha_a = xo[2] + _dot6(self._cw9_a_row, xo[9:15]) + xi_lon[1]
        Vm = v["airspeed_meas"] / U0
        yV = math.sqrt(max(Vm * Vm - beta_a * beta_a - alpha_a * alpha_a, 0.0)) - 1.0 - xi_lon[0]
        if xo[5] > self._ge_z_min:
            ge = self._ground_effect(xl, xo, xi_lon)
            if ge is not None:                      # the lift the model now predicts, off the channels
                yfx -= ge[3]
                yfz -= ge[4]
        d_gear = self.kin.gear_offset(xl[0], self.theta0 + xo[0])
        yo = [v["theta_meas"] - self.theta0, v["q_meas"], x / U0, z / U0, yfx, yfz, yV,
              -v["baro_altitude"] / U0, v["baro_sink_rate"] / U0 - eta_lon[5],
              -(v["radar_altitude"] + d_gear) / U0]
        return yl, ml, yo, mo

    def _learn_elevation_bias(self, v: dict, x: float, y: float, z: float) -> None:
        """One sample of the elevation-bias estimate (elevation_bias.py): the height from the
        corrected elevation plus what the correction took out is the measured one; the new
        estimate corrects the next sample."""
        geo = self.geometry
        el = v["mls_elevation"]
        d = math.hypot(x - geo.x_el, y - geo.y_el)
        ce = math.cos(el)
        g = d / (ce * ce)
        eb = self.el_bias
        eb.update_at(-z + g * eb.e - v["baro_altitude"], g, math.sin(el))

    def _warn_inputs(self, ok: dict, used_lat: np.ndarray, used_lon: np.ndarray) -> None:
        """A warning when an input goes bad (NaN, +-inf or outside MEAS_LIMITS: always;
        flagged invalid: if the current mode uses it), and a note when it is good again."""
        if not self.bad and (ok is _ALL_GOOD or all(map(ok.__getitem__, MEAS_NAMES))):
            return                                  # every input good, and none was bad
        needed = set()
        for k, chans in _LAT_CH.items():
            if used_lat[self.lat.meas.index(k)]:
                needed.update(chans)
        for k, chans in _LON_CH.items():
            if used_lon[self.lon.meas.index(k)]:
                needed.update(chans)
        for n in MEAS_NAMES:
            if (n in needed or n + "_fault" in ok) and not ok[n]:
                if n not in self.bad:
                    reason = ok.get(n + "_reason", "invalid")
                    self.bad[n] = reason
                    self.warnings.append(
                        f"t = {self.t:.2f} s: measurement {n} = {reason}: the filter coasts on its "
                        f"prediction for the channels that use it; last valid value held "
                        f"({self.last_valid[n]!r})")
            elif n in self.bad and ok[n]:
                del self.bad[n]
                self.notes.append(f"t = {self.t:.2f} s: measurement {n} valid again")

    # ---- the step -----------------------------------------------------------------------

    def step(self, t: float, m, commands=None) -> dict:
        """One 0.1 s step with the sensor outputs m. `commands` = (lateral, longitudinal)
        forces the next commands instead of the law's (to run the filters alone along a
        recorded flight)."""
        self._memo = []                      # the states' memo lives for one step
        try:
            return self._step(t, m, commands)
        finally:
            self._memo = None

    def _step(self, t: float, m, commands) -> dict:
        self.t = float(t)
        self.warnings = []
        self.notes = []
        self.n_steps += 1
        v, ok = self._read(m)
        if not self.initialized:
            if not self._try_initialize(v, ok):
                missing = [n for n in MEAS_NAMES if not ok[n]]
                if not self.bad.get("_init"):
                    self.bad["_init"] = "waiting"
                    self.warnings.append(f"t = {self.t:.2f} s: filters not initialised yet: no valid "
                                         f"{', '.join(missing)}; commands held at trim")
                return self.outputs()
            self.bad.pop("_init", None)
        U0, T = self.U0, self.T
        xo_pred = self.lon.floats(self.lon.X)  # X^_k's as Python floats (float(X[i]), cheaper)
        h_est = -xo_pred[5] * U0
        # gain set of the longitudinal filter (radar blend / switch)
        radar_ok = ok["radar_altitude"]
        el_ok = ok["mls_elevation"] and ok["mls_range"] and ok["mls_azimuth"]
        self.gain_set = self._select_gain_set(h_est, radar_ok, el_ok)
        yl, ml, yo, mo = self._measurements(v, ok, h_est, xo_pred)
        if self.bad or ok is not _ALL_GOOD:       # (else _warn_inputs has nothing to say: not called)
            self._warn_inputs(ok, self.lat.used["approach"], self.lon.used[self.gain_set])
        # the commands, lists of Python floats, for the filters' products (AxisFilter: unpacking
        # an array's numpy scalars costs more than floats)
        ul, ul_prev, uo, uo_prev = self.u_lat, self.u_lat_prev, self.u_lon, self.u_lon_prev
        Xl = self.lat.update(yl, ml, ul_prev, "approach")
        Xo = self.lon.update(yo, mo, uo_prev, self.gain_set)
        lat_gate, lon_gate = self.lat.gate, self.lon.gate
        if lat_gate.events or lon_gate.events:      # (else neither has anything to report)
            self.warnings += lat_gate.report(self.t, v) + lon_gate.report(self.t, v)
        eta_lat, eta_lon, _, _ = self._eta(Xl, Xo, True)   # (update's X-_k: a new array)
        # guidance on the filtered estimates of this sample
        self._modes(Xl, Xo, self._memo[0])  # (X-_k's entry, from its _eta just above)
        if self.lat_mode == gd.LAT_ARMED and not math.isfinite(self.psi_hold) and \
                self.params["hold_while_armed"] and self.t - self.t_init >= HOLD_DELAY:
            # a real autopilot flies the intercept heading (HDG hold, localizer armed) until
            # the capture: in turbulence the free airframe wanders off the intercept track
            # and can miss eq 111; engaged once the filter has converged from its start
            self.psi_hold = float(Xl[1])
            self.notes.append(f"t = {self.t:.2f} s: heading hold {math.degrees(self.psi_hold):.1f} deg "
                              f"(localizer armed)")
            if self.params["altitude_hold_while_armed"] and self.vert_mode == gd.VERT_ARMED:
                # and ALT hold: the free airframe's phugoid drifts in severe turbulence, and a
                # capture far from the path's trim puts every surface at its stop for seconds
                # (docs/md11-data.md, session 24: MD-11 campaign run 122)
                self.vert_mode = gd.VERT_ALT_HOLD
                self.h_hold = self._estimates(Xl, Xo)["h"]
        # prediction to the next sample: the command computed last step applies over it (or,
        # when the master passes the outputs on at the end of the autopilot's step, over its
        # second half, the one before over its first half)
        hold = bool(self.params["outputs_at_step_end"])
        Xl1 = self.lat.predict(ul, eta_lat, ul_prev if hold else None)
        Xo1 = self.lon.predict(uo, eta_lon, uo_prev if hold else None)
        self.eta_pred = self._eta(Xl1, Xo1, True)
        # the state when the new command starts to act: s_k+1, or s_k+1 + T/2
        if hold:
            XlA = self.lat.advance_half(Xl1, ul, self.eta_pred[0])
            XoA = self.lon.advance_half(Xo1, uo, self.eta_pred[1])
            eta_next, self.eta_pred = self.eta_pred, self._eta(XlA, XoA, (XlA.tolist(), XoA.tolist()))
            t_app = self.t + 1.5 * T
        else:
            XlA, XoA, eta_next, t_app = Xl1, Xo1, self.eta_pred, self.t + T
        self.X_out = (XlA, XoA)
        self.eta_out = self.eta_pred         # eta at X_out (outputs() reports it)
        if self.qbar.on and self.out.get("filter_initialized"):   # (off, its k is constant: k_qbar)
            self.k_qbar = self.qbar.update(self.out["airspeed_est"])   # the last step's estimate
        # the command, from the prediction (eq 109), as Python floats (the products with
        # k_qbar are numpy's element-wise ones, the same IEEE multiplications)
        k = self.k_qbar
        entry = self._memo[0]               # (X_out's, from its _eta: the laws', the limits' and the outputs' state)
        u_lat_next = [0.0, 0.0]
        u_lon_next = [0.0, 0.0, 0.0]
        if self.lat_mode != gd.LAT_ARMED or math.isfinite(self.psi_hold):
            ail, rud = self._lateral_law(t_app, XlA, XoA, entry).tolist()
            u_lat_next = [ail * k, rud * k]
        if self.vert_mode != gd.VERT_ARMED:
            ele, stab, thr = self._longitudinal_law(t_app, XlA, XoA, entry).tolist()
            # elevator and stabilizer scaled (not the throttle)
            u_lon_next = [self.elevator_gain.apply(ele * k), stab * k, thr]
        self.eta_pred = eta_next             # the next sample's pseudo-measurements use it
        if commands is not None:
            u_lat_next = np.asarray(commands[0], float).tolist()
            u_lon_next = np.asarray(commands[1], float).tolist()
        else:
            u_lat_next, u_lon_next = self._limit(u_lat_next, u_lon_next, XlA, XoA, entry)
        self.u_lat_prev, self.u_lat = self.u_lat, u_lat_next
        self.u_lon_prev, self.u_lon = self.u_lon, u_lon_next
        return self.outputs(entry)

    # ---- modes --------------------------------------------------------------------------

    def _select_gain_set(self, h_est: float, radar_ok: bool, el_ok: bool) -> str:
        """The longitudinal filter's measurement set: the radar altimeter is blended in
        below radar_blend_height (its bias is then calibrated against the MLS height) and
        replaces the MLS elevation below radar_switch_height (latched: the paper's switch
        before the flare), or at once if the elevation is lost below the blend height."""
        p = self.params
        if not self.radar_mode and radar_ok and (h_est <= p["radar_switch_height"] or
                                                 (not el_ok and h_est <= p["radar_blend_height"])):
            self.radar_mode = True
            self.notes.append(f"t = {self.t:.2f} s: MLS elevation replaced by the radar altimeter "
                              f"(estimated height {h_est:.1f} m)")
        if self.radar_mode:
            return "flare"
        if radar_ok and h_est <= p["radar_blend_height"]:
            return "blend"
        return "approach"

    def _estimates(self, Xl, Xo) -> dict:
        """The estimates of the state (Xl, Xo) in runway-frame units. A step asks for them
        3 to 4 times (mode logic, both desired paths, outputs) on two states only, X-_k
        and the state its command is computed at: each is computed once per step
        (_state_memo)."""
        entry = self._state_memo(Xl, Xo)
        return entry.est or self._estimates_of(entry)

    def _estimates_of(self, entry: "_StateMemo") -> dict:
        """From the state's lists and its velocity / U0 as Kinematics.eta_and_velocity
        computed it (velocity()'s bits), if _eta has seen the state; kept in the entry
        (`entry.est or self._estimates_of(entry)`: the step's callers that have the entry)."""
        U0 = self.U0
        xl, xo, vel = entry.xl, entry.xo, entry.vel
        phi, psi, beta = xl[0], xl[1], xl[2]
        thp, up, al = xo[0], xo[1], xo[2]
        theta = self.theta0 + thp
        xd, yd, zd = vel if vel is not None else self.kin.velocity(phi, theta, psi, up, beta, al)
        entry.est = e = {"x": xo[4] * U0, "y": xl[5] * U0, "h": -xo[5] * U0, "vx": xd * U0,
                         "vy": yd * U0, "vz": zd * U0, "phi": phi, "theta": theta, "psi": psi,
                         "beta": beta, "alpha": al, "u": up, "gamma": math.atan2(-zd, math.hypot(xd, yd))}
        return e

    def _modes(self, Xl, Xo, entry: "_StateMemo | None" = None) -> None:
        """The mode logic on the state (Xl, Xo) and a note for each mode change. `entry`: the
        state's memo entry, if the caller has it (step)."""
        old = (self.lat_mode, self.vert_mode)
        self._mode_logic(Xl, Xo, entry)
        if (self.lat_mode, self.vert_mode) != old:
            e = self._estimates(Xl, Xo)
            for new, was, names in ((self.lat_mode, old[0], gd.LAT_MODE_NAMES),
                                    (self.vert_mode, old[1], gd.VERT_MODE_NAMES)):
                if new != was:
                    self.notes.append(f"t = {self.t:.2f} s: {names[new]} (x {e['x']:.0f} m, y {e['y']:.1f} m, "
                                      f"height {e['h']:.1f} m)")

    def _mode_logic(self, Xl, Xo, entry: "_StateMemo | None") -> None:
        if entry is None:
            entry = self._state_memo(Xl, Xo)
        e = entry.est or self._estimates_of(entry)
        xl, xo = entry.xl, entry.xo
        p = self.params
        t = self.t
        if self.lat_mode == gd.LAT_ARMED:
            # eq 111 on the yaw error of eq 109, psi - z2: the heading relative to the crab
            # heading the law would hold (0 in still air)
            wx, wy = xo[self._i_wx], xl[self._i_wy]     # (the steady-wind states)
            psi_crab, _ = self._crab(e, wx, wy)
            psi_rel = e["psi"] - psi_crab
            bank = float(p["localizer_capture_bank"])
            eq111 = gd.localizer_capture_criterion(e["y"], psi_rel, self.U0, self.ratio_loc)
            # a parallel offset never meets eq 111: the capture path flies it in, once the
            # crab heading it is measured from has had HOLD_DELAY to settle
            unmet_settled = not eq111 and not t - self.t_init < HOLD_DELAY   # (eq 111 not met)
            parallel = unmet_settled and gd.parallel_offset(e["y"], psi_rel)
            if parallel and bank <= 0.0 and not self.parallel_logged:
                self.parallel_logged = True
                self.warnings.append(
                    f"t = {t:.2f} s: localizer armed on a parallel offset (y {e['y']:.1f} m, heading "
                    f"{math.degrees(psi_rel):+.1f} deg from the crab): eq 111 cannot be met and "
                    f"localizer_capture_bank = 0 (no capture path): the localizer stays armed")
            elif unmet_settled and not self.parallel_logged and gd.parallel_heading(psi_rel) and \
                    abs(e["y"]) > gd.PARALLEL_OFFSET_MAX:
                # parallel, but farther out than the capture path flies in (a drift in a
                # crosswind takes a 300 m start beyond it by 5 s): say so, do not stay silent
                self.parallel_logged = True
                self.warnings.append(
                    f"t = {t:.2f} s: localizer armed parallel to the centerline {abs(e['y']):.1f} m off it, "
                    f"beyond the {gd.PARALLEL_OFFSET_MAX:.0f} m the capture path engages from: eq 111 "
                    f"cannot be met and the localizer stays armed")
            if (eq111 or (parallel and bank > 0.0)) and \
                    not t - self.t_init < p["capture_delay"]:     # (t_init NaN: state set directly)
                if parallel:
                    self.notes.append(f"t = {t:.2f} s: parallel offset (y {e['y']:.1f} m, heading "
                                      f"{math.degrees(psi_rel):+.1f} deg from the crab): eq 111 cannot be "
                                      f"met, the capture path flies the offset in")
                self.lat_mode = gd.LAT_CAPTURE
                self.t_engage_lat = t
                self.h_hold = e["h"]
                self.loc_y0, self.loc_y0dot = e["y"], e["vy"]
                if parallel:      # on estimates that have not converged yet: a smaller bank
                    bank = min(bank, gd.PARALLEL_CAPTURE_BANK)
                self.loc_tau = gd.localizer_capture_time_constant(
                    self.loc_y0, self.loc_y0dot, self.kin.g * math.tan(bank),
                    self.kin.g * math.tan(bank + gd.LOC_CAPTURE_BANK_MARGIN)) if bank > 0.0 else math.nan
        elif self.lat_mode == gd.LAT_CAPTURE:
            if abs(e["y"]) < 3.0 and abs(e["vy"]) < 0.5:
                self.lat_mode = gd.LAT_TRACK
        vm = self.vert_mode
        below = -e["x"] * self.tan_gs - e["h"]
        if self.lat_mode != gd.LAT_ARMED and vm in (gd.VERT_ARMED, gd.VERT_ALT_HOLD):
            if gd.glideslope_capture_criterion(below, e["gamma"], -self.gs, self.U0, self.ratio_gs):
                self.vert_mode = gd.VERT_GS_CAPTURE
                self.t_engage_vert = t
                self.gs_e0 = below
                self.gs_e0dot = -e["vx"] * self.tan_gs + e["vz"]      # d(below)/dt
                self.gs_tau = gd.capture_time_constant(self.gs_e0, self.gs_e0dot)
                self.gs_plan = gd.capture_plan(self.gs_e0, self.gs_e0dot, self.gs_tau, self.gs_accel_max)
                if self.gs_plan[0] > 0.0:
                    self.notes.append(f"t = {t:.2f} s: glideslope capture path asks "
                                      f"{gd.capture_accel0(self.gs_e0, self.gs_e0dot, self.gs_tau):+.2f} m/s^2 "
                                      f"({self.gs_e0:.1f} m below, {self.gs_e0dot:+.2f} m/s): "
                                      f"{self.gs_plan[1]:+.2f} m/s^2 for {self.gs_plan[0]:.1f} s first, then "
                                      f"its time constant {self.gs_plan[4]:.1f} s")
            elif vm == gd.VERT_ARMED:
                self.vert_mode = gd.VERT_ALT_HOLD
        elif vm == gd.VERT_GS_CAPTURE:
            if abs(below) < 1.0 and abs(e["vz"] - e["vx"] * self.tan_gs) < 0.3:
                self.vert_mode = gd.VERT_GS_TRACK
        if self.flare_ctl.head_wind_active and self.vert_mode >= gd.VERT_GS_TRACK:
            steady, gust = self._head_wind_parts(Xl, Xo)
            self.head_gust = self.flare_ctl.track_head_wind((steady + gust) * self.U0)
        turb = self.turb
        turb_active = turb.active
        if turb_active and self.vert_mode == gd.VERT_GS_TRACK:
            turb.update(xo[self._i_w1])       # (float(Xo[i]): the list's value)
        # (not active, its level is 0 and the flare height the nominal + height_rise * 0.0, the
        # nominal: height_rise is finite)
        if self.vert_mode in (gd.VERT_GS_CAPTURE, gd.VERT_GS_TRACK) and \
                e["h"] <= (turb.flare_height(p["flare_height"]) if turb_active else p["flare_height"]):
            self.vert_mode = gd.VERT_FLARE
            self.t_flare = t
            if self.turb.level > 0.0:   # (0 when not active: the nominal path)
                self._turbulence_flare_path()
            if self.flare_ctl.aim_head_wind_s != 0.0:
                self._head_wind_flare_path(self.flare_ctl.head_wind_lp)
            if self.flare_ctl.target_head_wind_s != 0.0:
                self.flare_ctl.target_for_head_wind(self.flare_ctl.head_wind_lp)
            # engaged late, far above the glideslope (a capture from above not completed):
            # the path is moved along x so that it asks for at most FLARE_LATE_HEIGHT m of
            # correction (it then lands that much longer) instead of a dive onto its
            # lower part
            late = e["x"] + e["h"] / self.tan_gs - FLARE_LATE_HEIGHT / self.tan_gs
            self.flare_shift = max(late, 0.0)
        if self.vert_mode == gd.VERT_FLARE and e["x"] - self.flare_shift >= self.flare.x_1:
            self.vert_mode = gd.VERT_FINAL
            self.t_final = t
            # a sink-rate command from where the aircraft is
            self._start_final(t, e)
        if self.vert_mode in (gd.VERT_FLARE, gd.VERT_FINAL):
            gear = self._gear_height(e)
            # the long-landing protection watches the final segment: on the flare path the
            # sink rate falls with the path's own curvature, and a prediction from it fired in
            # a third of Table 2's landings (docs/autopilot.md 8.8); there only a climb (a
            # balloon) is watched, so that the latch comes before the float (sec. 8.14)
            watch = self.vert_mode == gd.VERT_FINAL or (self.vert_mode == gd.VERT_FLARE and -e["vz"] > self.flare_ctl.long_climb
                                                         and gear <= self.flare_ctl.long_climb_gear_height)
            if watch and not self.flare_ctl.long_protect and \
                    self.flare_ctl.update_long_protection(e["x"] - self.flare_shift, gear, e["vz"], e["vx"]):
                self.notes.append(f"t = {t:.2f} s: long-landing protection at x {e['x']:.1f} m, gear "
                                  f"{gear:.2f} m, sink {e['vz']:.2f} m/s, ground speed {e['vx']:.1f} m/s")
                # its ramp again from here, at the protection's steeper sink rate
                self._start_final(t, e)
            if gear <= 0.0:
                if self.vert_mode == gd.VERT_FLARE:
                    # estimated on the ground before the flare path ended: the sink-rate
                    # command of the final segment starts here (not from a NaN time)
                    self.t_final = t
                    self._start_final(t, e)
                self.vert_mode = gd.VERT_TOUCHDOWN
        if self.lat_mode in (gd.LAT_CAPTURE, gd.LAT_TRACK) and e["h"] <= p["decrab_height"] and \
                self.vert_mode not in (gd.VERT_ARMED, gd.VERT_ALT_HOLD):
            self.lat_mode = gd.LAT_DECRAB
            self.t_decrab = t
            self.psi_crab = float(self.z_lat[1])

    def _turbulence_flare_path(self) -> None:
        """The flare path and touchdown sink rate for the turbulence level measured on the
        glideslope (turbulence_level.py, sec. 8.12), at the flare's engagement."""
        nominal = self._flare_nominal
        h_f, self.v_td, aim = self.turb.landing(nominal.h_f, float(self.params["touchdown_sink_rate"]), nominal.aim_x)
        self.flare = gd.FlarePath(h_f, self.gs, self.v_td, aim, nominal.gear_offset, self.v_app)
        self.flare_ctl.scale_integral(self.turb.integral_scale(), self.turb.level)
        self.flare_ctl.scale_turbulence_share(self.turb.gust_share_scale())
        self.notes.append(f"t = {self.t:.2f} s: turbulence measured {self.turb.rms:.3f} m/s rms (level "
                          f"{self.turb.level:.2f}): flare from {h_f:.1f} m, sink {self.v_td:.2f} m/s, aim {aim:.0f} m")

    def _head_wind_flare_path(self, head_wind: float) -> None:
        """The flare path re-aimed for the estimated steady head wind (m/s) at the flare's
        engagement (FlareControl.aim_for_head_wind, sec. 8.20); a path that cannot reach
        that aim keeps the one it had."""
        f = self.flare
        aim = self.flare_ctl.aim_for_head_wind(f.aim_x, head_wind)
        try:
            self.flare = gd.FlarePath(f.h_f, self.gs, f.v_td, aim, f.gear_offset, self.v_app)
        except ValueError as err:
            self.notes.append(f"t = {self.t:.2f} s: head wind {head_wind:+.2f} m/s: aim {aim:.0f} m refused ({err})")
            return
        self.notes.append(f"t = {self.t:.2f} s: head wind {head_wind:+.2f} m/s estimated: aim {aim:.1f} m")

    def _gear_height(self, e: dict) -> float:
        """The estimated height of the lower main-gear tyre above the runway (m), from the
        estimates e."""
        return e["h"] - self.kin.gear_offset(e["phi"], e["theta"])

    def _start_final(self, t: float, e: dict) -> None:
        """The final segment's constant sink-rate ramp, from the estimated height (sec. 8.3)."""
        gear = self._gear_height(e)
        v = self.flare_ctl.final_sink_rate(self.v_td, gear, e["x"] - self.flare_shift, e["vx"])
        self.flare_ctl.start_final(t, e["h"], v)

    def _steer_final(self, t: float, e: dict, gear: float) -> None:
        """The final segment's touchdown-point loop (sec. 8.10), from the estimates and the
        estimated gear height."""
        self.flare_ctl.steer_final(t, e["h"], e["vz"], self.v_td, gear, e["x"] - self.flare_shift, e["vx"])

    # ---- desired paths and the law --------------------------------------------------------

    def _horizontal_speed(self, e: dict) -> float:
        """Vh: the horizontal airspeed / U0 of the estimates e in still air and wings level,
        (1 + u') cos(theta - alpha0) + alpha' sin(theta - alpha0) (the crab, capture and
        decrab paths' heading and sideslip are solved at it)."""
        th = e["theta"] - self.alpha0
        return (1.0 + e["u"]) * math.cos(th) + e["alpha"] * math.sin(th)

    def _crab(self, e: dict, wx: float, wy: float) -> tuple[float, float]:
        """Desired heading and inertial sideslip for zero aerodynamic sideslip and zero
        cross-runway velocity (wings level): beta_d = -beta_s(psi), the steady-crosswind
        sideslip (paper: z3 = -beta_ws), psi_d from y-dot = 0."""
        U0 = self.U0
        Vh = self._horizontal_speed(e)
        psi = 0.0
        beta = 0.0
        for _ in range(4):
            beta = (math.cos(psi) * wy - math.sin(psi) * wx) / U0
            psi = math.atan2(-beta, Vh)
        return psi, beta

    def _capture_terms(self, e: dict, wx: float, wy: float) -> tuple:
        """What _capture_z's iteration takes from the estimates e and the steady wind (wx, wy),
        once per state: U0 Vh (_horizontal_speed) and Kinematics.velocity's body velocity and
        pitch terms, so that the iteration evaluates the velocity at heading 0 without the
        direction cosines: at psi = 0 they are exact in (phi, theta) (cos 0 = 1, sin 0 = 0: the
        products with them are the same floats), so (a, b) are velocity(phi, theta, 0, ...)'s
        bits. The 0 * vbx term is kept: a diverged (infinite) estimate still gives NaN, as
        there. Last, the first pass's (beta, R, delta) at psi = phi = +0.0, which do not depend
        on the time on the path: the same for both calls of a step (the same expressions)."""
        u, alpha = e["u"], e["alpha"]
        Vh = self._horizontal_speed(e)
        ca, sa = self.kin.ca, self.kin.sa
        vbx = (1.0 + u) * ca - alpha * sa
        vbz = (1.0 + u) * sa + alpha * ca
        ct, st = math.cos(e["theta"]), math.sin(e["theta"])
        b0 = ct * 0.0 * vbx
        cpsi, spsi, cf, sf = 1.0, 0.0, 1.0, 0.0
        beta = (cpsi * wy - spsi * wx) / self.U0
        a = ct * vbx + sf * st * beta + cf * st * vbz
        b = b0 + cf * beta - sf * vbz
        return self.U0 * Vh, vbx, vbz, ct, st, b0, (beta, math.hypot(a, b), math.atan2(b, a))

    def _capture_z(self, tc: float, e: dict, wx: float, wy: float, terms: tuple | None = None) -> list:
        """Desired lateral state tc seconds after the localizer capture, on its path: the
        offset y_d(t) of guidance.localizer_capture_path, the heading whose ground track (at the
        steady-crosswind sideslip, as _crab, and at the bank of the turn) has the path's
        cross-runway velocity, and the bank of the coordinated turn that follows the path's
        curvature. `terms`: _capture_terms(e, wx, wy), if the caller has it (both calls of a step)."""
        U0 = self.U0
        y0, y0dot, tau = self.loc_y0, self.loc_y0dot, self.loc_tau
        # the tail's start is fixed by the capture: made once, for the capture it belongs to
        tail = self.loc_tail
        if tail is None or tail[0] != (y0, y0dot, tau):
            tail = self.loc_tail = ((y0, y0dot, tau), gd.localizer_capture_tail_start(y0, y0dot, tau))
        y_d, ydot_d, yddot_d = self._capture_state(tc, tail[1])[:3]
        U0_Vh, vbx, vbz, ct, st, b0, first = terms or self._capture_terms(e, wx, wy)
        v = ydot_d / U0
        acc = yddot_d / U0
        g = self.kin.g
        cos, sin, atan2, hypot, asin, atan = math.cos, math.sin, math.atan2, math.hypot, math.asin, math.atan
        # the first pass (psi = phi = +0.0: cos and sin exactly 1 and 0, IEEE 754) is _capture_terms'
        beta, R, delta = first
        psi = phi = 0.0                     # the first pass's, as _capture_terms took them
        for k in range(4):
            # the ground velocity at heading 0 (a, b) for this bank and sideslip; the heading
            # rotates it: y' = a sin psi + b cos psi = R sin(psi + delta), delta = atan2(b, a).
            # The bank turns part of the velocity along body z (the angle of attack) sideways
            # (the -0.106 phi of the linear model's y row). Left out, the desired state flew 13 %
            # faster across the track than the path in the turn; the law got that inconsistency
            # through Hzeta (-5 to -7 deg of aileron), ran up to 10 m ahead of the path and then
            # trailed it by 2-4 m during the roll-out (docs/autopilot.md 7.6)
            if k:
                cpsi, spsi, cf, sf = cos(psi), sin(psi), cos(phi), sin(phi)
                beta = (cpsi * wy - spsi * wx) / U0
                # Kinematics.velocity(phi, theta, 0, u, beta, alpha)[:2] (see _capture_terms)
                a = ct * vbx + sf * st * beta + cf * st * vbz
                b = b0 + cf * beta - sf * vbz
                R, delta = hypot(a, b), atan2(b, a)
            c = v / R                       # (clipped to +-0.9 as min(max(c, -0.9), 0.9), NaN kept, no calls)
            if c < -0.9:
                c = -0.9
            elif c > 0.9:
                c = 0.9
            psi = asin(c) - delta
            psi_dot = acc / (R * cos(psi + delta))
            phi = atan(U0_Vh * psi_dot / g)
        return [phi, psi, beta, 0.0, 0.0, y_d / U0, 0.0]

    def _capture_state(self, tc: float, tail: tuple) -> tuple:
        """(offset, rate, acceleration, jerk) of the capture path tc seconds after the capture,
        on its last re-plan (_replan_capture) if one was made."""
        y0, y0dot, tau = self.loc_y0, self.loc_y0dot, self.loc_tau
        rp = self.loc_replan
        if rp is not None and rp[0] == (y0, y0dot, tau) and tc >= rp[2]:
            # the re-plan's pole coefficients made once per re-plan, not twice a step
            poles = self._replan_poles
            if poles is None or poles[0] is not rp:
                poles = self._replan_poles = (rp, gd.localizer_replan_coefficients(rp[3], tau))
            return gd.localizer_replanned_state(tc - rp[2], rp[3], tau, poles[1])
        return gd.localizer_capture_state(tc, y0, y0dot, tau, tail)

    def _replan_capture(self, tc: float, e: dict) -> None:
        """At the capture path's re-plan times (guidance.LOC_REPLAN_TIMES; with a track law
        those up to guidance.LOC_TRACK_LAW_TIME) start the rest of the path at the estimated
        offset and cross-track velocity, with the path's own acceleration and jerk
        (docs/autopilot.md 7.12, 7.13)."""
        key = (self.loc_y0, self.loc_y0dot, self.loc_tau)
        rp = self.loc_replan
        n = rp[1] if rp is not None and rp[0] == key else 0
        times = self._replan_times
        if n < len(times) and tc >= times[n] * self.loc_tau:
            tail = self.loc_tail[1] if self.loc_tail is not None and self.loc_tail[0] == key else None
            _, _, acc, jerk = self._capture_state(tc, tail)
            self.loc_replan = (key, n + 1, tc, (e["y"], e["vy"], acc, jerk))

    def _moving_path(self, z: list, z1: list) -> tuple[list, list]:
        """(z, z') of a desired lateral path known at this sample (z) and the next (z1), as
        lists of floats: the desired roll and yaw rates from (phi', psi') by eqs 4-5
        inverted. On floats: the difference quotient is numpy's element-wise subtraction and
        division (the same IEEE operations); the 2x2 rate product is a Python sum, which rounds
        differently from numpy's fused multiply-add by an ulp (tests/test_filter_fusion.py
        bounds what that moves over a landing)."""
        T = self.T
        # (the quotient element by element, written out: a comprehension is a call; the p and r
        # rows' rates are 0)
        zdot = [(z1[0] - z[0]) / T, (z1[1] - z[1]) / T, (z1[2] - z[2]) / T, 0.0, 0.0,
                (z1[5] - z[5]) / T, (z1[6] - z[6]) / T]
        (k_pf, k_pp), (k_rf, k_rp) = self._k_rates
        p, r = k_pf * zdot[0] + k_pp * zdot[1], k_rf * zdot[0] + k_rp * zdot[1]
        return [z[0], z[1], z[2], p, r, z[5], z[6]], zdot

    def _decrab_z(self, s: float, e: dict, wx: float, wy: float) -> list:
        U0 = self.U0
        Vh = self._horizontal_speed(e)
        psi = self.psi_crab * (1.0 - s)
        beta = -math.tan(psi) * Vh
        beta_s = (math.sin(psi) * wx - math.cos(psi) * wy) / U0
        b = beta + beta_s
        k_phi, _, k_dR = self._k_slip
        lim = self.bank_limit
        phi = min(max(k_phi * b, -lim), lim)
        return [phi, psi, beta, 0.0, 0.0, 0.0, k_dR * b]

    def _lateral_path(self, t: float, Xl, Xo, entry: "_StateMemo") -> tuple[list, list]:
        """The desired lateral state z and its rate zdot (lists of floats; the law takes zeta =
        zdot - A z from them, _fused_law), at the state (Xl, Xo) whose memo entry is `entry`
        (the law's one look-up: estimates, winds and state lists)."""
        e = entry.est or self._estimates_of(entry)
        wx, wy = entry.xo[self._i_wx], entry.xl[self._i_wy]     # (the steady-wind states)
        if self.lat_mode == gd.LAT_ARMED:
            # heading hold: wings level at the held heading; neither the lateral position
            # nor the sideslip is a goal yet (their desired values move with the estimates,
            # so that neither He nor zeta acts on them): the steady-wind estimate that a
            # sideslip goal would need is still converging (up to 10 m/s off in a 25 kt
            # head wind, and the aileron then went to its stop); zeta's rows 2 and 5 are the
            # law's (_lateral_law)
            xl = entry.xl
            z = [0.0, self.psi_hold, xl[2], 0.0, 0.0, xl[5], 0.0]
            zdot = [0.0] * 7
        elif self.lat_mode != gd.LAT_DECRAB and math.isfinite(self.loc_tau):
            tc = t - self.t_engage_lat
            self._replan_capture(tc, e)
            k = self._capture_terms(e, wx, wy)
            z, zdot = self._moving_path(self._capture_z(tc, e, wx, wy, k), self._capture_z(tc + self.T, e, wx, wy, k))
        elif self.lat_mode != gd.LAT_DECRAB:
            psi, beta = self._crab(e, wx, wy)
            z = [0.0, psi, beta, 0.0, 0.0, 0.0, 0.0]
            zdot = [0.0] * 7
        else:
            # the fraction of the crab removed, limited so that the bank stays within the limit
            beta_a1 = -wy / self.U0
            kphi = abs(self._k_slip[0] * beta_a1)
            s_max = 1.0 if kphi <= self.bank_limit else self.bank_limit / kphi
            T = self.T
            s0 = min(gd.decrab_fraction(t - self.t_decrab, self.decrab_tau, self.decrab_easy), s_max)
            s1 = min(gd.decrab_fraction(t + T - self.t_decrab, self.decrab_tau, self.decrab_easy), s_max)
            z, zdot = self._moving_path(self._decrab_z(s0, e, wx, wy), self._decrab_z(s1, e, wx, wy))
        self.z_lat = z
        return z, zdot

    def _vertical_path(self, t: float, Xl, Xo, entry: "_StateMemo"):
        """Desired path of the 3D longitudinal law: (z, zdot) of eqs 114-121 (lists of floats;
        the law takes zeta = zdot - Az z from them, _fused_law), at the state (Xl, Xo) whose
        memo entry is `entry`."""
        e = entry.est or self._estimates_of(entry)
        U0 = self.U0
        x, xdot = e["x"], e["vx"]
        vm = self.vert_mode
        q_d = 0.0
        gear = math.nan
        if vm >= gd.VERT_FLARE:      # (the final loop's and the flare's; outputs' too, at this state)
            gear = entry.gear = self._gear_height(e)
        if vm == gd.VERT_ALT_HOLD:
            h_d, hdot_d, gam = self.h_hold, 0.0, 0.0
        elif vm in (gd.VERT_GS_CAPTURE, gd.VERT_GS_TRACK):
            # the glideslope, approached along the capture path: the height below it decays
            # from its value at engagement with the time constant chosen then
            eb, ebdot = gd.bounded_capture_offset(t - self.t_engage_vert, self.gs_e0, self.gs_e0dot, self.gs_tau,
                                                  self.gs_plan)
            h_d = -x * self.tan_gs - eb
            hdot_d = -xdot * self.tan_gs - ebdot
            gam = math.atan2(hdot_d, max(xdot, 1.0))          # the path's angle (eq 117)
        elif vm == gd.VERT_FLARE:
            xs = x - self.flare_shift
            sl = self.flare.slope(xs)
            h_d, hdot_d, gam = self.flare.height(xs), sl * xdot, math.atan(sl)
            q_d = self.flare.curvature(xs) * xdot / (1.0 + sl * sl)
            if self.flare_ctl.air_path_rate:   # the wind estimate along u (eq 115's), as head wind
                q_d *= self.flare_ctl.pitch_rate_factor(xdot, self._rate_head_wind(Xl, Xo) * U0)
        else:  # final segment and after the (estimated) touchdown: constant sink rate
            if vm == gd.VERT_FINAL:
                self._steer_final(t, e, gear)
            v_td = self.flare_ctl.v_final
            h_d = self.flare_ctl.final_height(t)
            hdot_d = -v_td
            vg = max(math.hypot(e["vx"], e["vy"]), 1.0)
            gam = -math.asin(min(v_td / vg, 0.5))
        retard = False
        if vm >= gd.VERT_FLARE:
            h_d = self.flare_ctl.height_command(e["h"], h_d, gear, self.head_gust)
            retard = self.flare_ctl.update_retard(gear)
            self.long_elevator = self.flare_ctl.long_elevator(e["h"] - h_d, -hdot_d, e["vz"])
            if vm >= gd.VERT_FINAL:   # (the floor bounds the final segment's attitude, sec. 8.13)
                self.long_elevator = self.flare_ctl.pitch_floor(self.long_elevator, e["theta"], gear)
            # (the ceiling bounds the flare's attitude from the flare path on, sec. 8.19)
            self.long_elevator = self.flare_ctl.pitch_ceiling(self.long_elevator, e["theta"], gear)
            if self.flare_ctl.ceiling_on and self.flare_ctl.ceiling_relief:
                h_d = min(h_d, e["h"])
        self.h_cmd = h_d
        z5 = (-h_d + self.tan_g0 * x) / U0
        z5dot = (-hdot_d + self.tan_g0 * xdot) / U0                         # eq 121
        _, _, _, xi_lon = self.eta_pred
        W = entry.w
        if W is None:                                # (_winds6 without its call)
            W = entry.w = entry.xo[9:15]
        wind_u = entry.wind_u
        if wind_u is None:                           # (_wind_u without its call)
            wind_u = entry.wind_u = _dot6(self._cw9_u_row, W)
        z2 = self.du_app - (wind_u + xi_lon[0])   # eq 115 at V_app
        if retard:
            z2 = self.flare_ctl.speed_reference(z2, e["u"], U0)
        z2dot = self._z2dot(W)                                              # eq 116
        e3 = self.kin.eta3d(self.eta_pred[1])
        th_d, _, d_T, d_s = self._equilibrium(z2, z5dot, W, e3).tolist()
        a_d = self.kin.alpha_for_path(e["phi"], self.theta0 + th_d, e["psi"], z2, e["beta"], gam)  # eq 117
        z = [th_d, z2, a_d, q_d, z5, d_T, d_T * self._eq_S62, d_s]
        zdot = [q_d, z2dot, 0.0, 0.0, z5dot, 0.0, 0.0, 0.0]
        self.z_lon = z
        return z, zdot                                                      # (eq 120 for row 5)

    def _lateral_law(self, t, Xl, Xo, entry: "_StateMemo") -> np.ndarray:
        z, zdot = self._lateral_path(t, Xl, Xo, entry)
        # the law's eta (eq 109's zeta - eta): the paper's terms only, the position row's
        # kinematics and the steady-wind projection D xi. The exact Euler-rate, gravity and
        # second-order force terms of the phi, psi and beta rows (eq 93's extension, kept in
        # the filters' prediction) are functions of the estimated bank, rates and speed: fed
        # through Hzeta (aileron gains -12.9 and -15.2 on the psi and beta rows) they close
        # a loop the design never saw, and with a bank beyond about 15 deg, pitch and yaw
        # rates and a speed above U0 it rolled the aircraft over (docs/autopilot.md 7.3)
        e = self.eta_pred[0]
        xi_b = self.eta_pred[2][0]
        D0 = self.kin.D_lat0
        eta = [D0[0] * xi_b, D0[1] * xi_b, D0[2] * xi_b, e[3], e[4], e[5], e[6]]   # (eta_lat's 7 rows)
        # heading hold: sideslip and offset are not goals, so their rows' disturbances (the
        # steady-wind projection and the position row's kinematics, both from a steady-wind
        # estimate that is still converging: a 24 kt head wind read as 53 kt at 15 s) are not
        # fed forward either (zeta - eta = 0 there: "lat_hold"); fed forward, they put the
        # aileron at its stop and rolled the aircraft 23 deg off the held heading
        xl = entry.xl
        mode = self.lat_mode
        if mode == gd.LAT_ARMED:
            axis = "lat_hold"
        elif mode == gd.LAT_DECRAB:
            axis = self._lat_decrab
        elif t - self.t_engage_lat >= gd.LOC_TRACK_LAW_TIME * self.loc_tau:   # (False for a NaN tau)
            axis = self._lat_track
        else:
            axis = "lat"
        return self._feedback(axis, xl[:7], xl[7:13], z, zdot, eta)

    def _feedback(self, axis: str, x: list, W: list, z: list, zdot: list, eta: list) -> np.ndarray:
        """Eq 109, -He (x - z) - Hw W - Hz (z - z_trim) - Hzeta (zeta - eta) with zeta = zdot -
        A z, as one product (_fused_law) on [x; W; z; zdot; eta; 1] (lists of floats). What z,
        zdot and eta hold, in which mode, is the law's (above); only the products are fused
        here."""
        K = self._law_fused[axis]
        n = K.shape[1]
        v = self._vec[n]
        _PACK_INTO[n](v, 0, *x, *W, *z, *zdot, *eta, 1.0)
        return K.dot(v)

    def _longitudinal_law(self, t, Xl, Xo, entry: "_StateMemo") -> np.ndarray:
        z, zdot = self._vertical_path(t, Xl, Xo, entry)
        # the law's eta: the paper's terms only, as in the lateral law (eq 109 with eqs 30-33,
        # 56): the position rows' kinematics and the steady-wind projection D xi. The exact
        # Euler-rate, gravity and second-order force terms of the theta, u, alpha and q rows
        # stay in the filters' prediction; fed through Hzeta they close a loop the design never
        # saw (pitch rate, speed and bank estimates back to the elevator and throttle), and in
        # a tail wind or in turbulence near the ground it drove hard touchdowns with the
        # elevator at its stop (docs/autopilot.md 7.5)
        e = self.eta_pred[1]
        xi_u, xi_a, _ = self.eta_pred[3]
        kin = self.kin
        E0, E1 = kin.D_lon0, kin.D_lon1
        # rows 0-3 the paper's D xi, the rest Kinematics.eta3d's of eta_lon (written out: no copy,
        # loop or call; the same expressions)
        eta = [E0[0] * xi_u + E1[0] * xi_a, E0[1] * xi_u + E1[1] * xi_a, E0[2] * xi_u + E1[2] * xi_a,
               E0[3] * xi_u + E1[3] * xi_a, e[5] + kin.tan_g0 * e[4], e[6], e[7], e[8]]
        xo = entry.xo
        x3 = self._x3d(xo)
        # the law about this mass's trim (sec. 8.6): the design problem, its state and path
        # less the trim (the h_gs row has no u', delta_T or delta_th term, so its eta is the
        # same). About the design mass's origin with the trim's force as forcing instead, Hzeta
        # turned it into a steady elevator and throttle rate (-0.18 rad, +0.32 rad/s at 48 t
        # on the path): the speed ran 8 m/s above V_app (x_trim3 in _fused_law's "lon")
        vm = self.vert_mode
        axis = "lon"
        if vm == gd.VERT_GS_TRACK or (vm == gd.VERT_GS_CAPTURE and t - self.t_engage_vert >= self.gs_track_from * self.gs_tau):
            axis = self._lon_track
        u = self._feedback(axis, x3, entry.w, z, zdot, eta)   # (entry.w: _vertical_path's)
        gs_gust = self.gs_gust
        if gs_gust.k > 0.0:          # (off, its command is None: not asked)
            du = gs_gust.command(self.vert_mode in (gd.VERT_GS_CAPTURE, gd.VERT_GS_TRACK), self.dHw_lon, Xo[9:15])
            if du is not None:
                u = u + du
        # (once the law flies without a bumpless offset the offset is 0.0, and u[0] + 0.0 is u[0]
        # unless u[0] is -0.0 exactly: every term of its product zero, the command's sign of zero)
        if not self.lon_flying or self.lon_bump == self.lon_bump:
            u[0] += self._engage_offset(t, float(u[0]))
        if self.vert_mode >= gd.VERT_FLARE:
            gear = entry.gear if entry.gear is not None else math.nan   # (_vertical_path's)
            u = u + self.flare_ctl.gust_command(self.dHw_lon, Xo[9:15], self._flare_ground_effect(Xl, Xo), gear)
            u[0] += self.long_elevator
            if self.flare_ctl.ceiling_on:
                u[1] = self.flare_ctl.stabilizer_rate(float(u[1]))
            u[2] = self.flare_ctl.throttle_rate(float(u[2]), self._throttle_lever(entry) - self.ac["throttle_min"])
        return u

    def _engage_offset(self, t: float, ele: float) -> float:
        """The elevator offset of the longitudinal law's bumpless engagement (with the design's
        engage_offset_tau_s > 0: the MD-11's). When the law starts to fly (the vertical mode
        out of "armed", whose commands are 0) and its first elevator command lies beyond the
        elevator's stops, that command is continued from the one before by an offset that
        decays with engage_tau: the MD-11's campaign run 122 (the airframe free before, both
        captures in one step) jumped to 3-5.5 times the stop at once (docs/md11-data.md,
        session 25). A first command within the stops has none; the law's other outputs are
        rates (stabilizer, lever), whose positions are continuous anyway."""
        if not self.lon_flying:
            self.lon_flying = True
            k = self.k_qbar
            if self.engage_tau > 0.0 and not self._limits[3] < ele * k < self._limits[4]:   # (ele_min, ele_max)
                self.lon_bump, self.t_lon_bump = self.u_lon[0] / k - ele, t
                self.notes.append(f"t = {self.t:.2f} s: longitudinal law engaged with the elevator command "
                                  f"{math.degrees(ele * k):+.1f} deg beyond its stops: continued from "
                                  f"{math.degrees(self.u_lon[0]):+.1f} deg (offset decaying in "
                                  f"{self.engage_tau:.1f} s)")
        if self.lon_bump != self.lon_bump:     # (NaN: none)
            return 0.0
        return self.lon_bump * math.exp(-(t - self.t_lon_bump) / self.engage_tau)

    def _flare_ground_effect(self, Xl, Xo) -> np.ndarray | None:
        """With the ground effect in the filter's model (which then no longer reads the
        cushion's lift as an updraft), the wind state the flare's gust feed-forward takes for
        the lift: flare_ground_effect_feedforward times the model's lift increment as the
        vertical gust w1 whose alpha-row forcing it equals (docs/autopilot.md 8.7); None
        without the model."""
        if self.ge_law == 0.0 or self.ground_effect is None:
            return None
        W = np.zeros(6)
        entry, xi_o = self._state_memo(Xl, Xo), self.eta_pred[3]
        # (the step's eta_pred is the one at this state: its _eta has the forcing)
        ge = entry.ge if entry.ge_xi is xi_o else self._ground_effect(entry.xl, entry.xo, xi_o)
        if ge is not None:
            W[self._i_w1_rel] = self.ge_law * ge[1] / self._dcw_al_w1
        return W

    def _throttle_lever(self, entry: "_StateMemo") -> float:
        """The throttle lever position of the state (throttle_design + its throttle state),
        once per state a step: the flare's throttle law and _limit both read it."""
        if entry.lever is None:
            entry.lever = self._limits[9] + entry.xo[7]
        return entry.lever

    def _limit(self, ul, uo, Xl, Xo, entry: "_StateMemo | None" = None):
        """Actuator limits, applied to the commands before the filters see them (so the
        filters' actuator states follow what the aircraft does); returns lists of floats.
        `entry`: the state's memo entry, if the caller has it (step)."""
        T = self.T
        (ail_max, rud_max, rud_rate, ele_min, ele_max, stab_0, stab_min, stab_max, stab_rate,
         thr_0, thr_min, thr_max, thr_rate) = self._limits
        ail, rud = ul.tolist() if type(ul) is np.ndarray else ul      # (Python floats; the inputs untouched)
        ele, stab, thr = uo.tolist() if type(uo) is np.ndarray else uo
        # (min(max(...)) written out as the builtins decide, as in _rate_within: the same values)
        ail = -ail_max if -ail_max > ail else ail
        ail = ail_max if ail_max < ail else ail
        if entry is None:
            entry = self._state_memo(Xl, Xo)    # (its lists: X[i].item(), cheaper)
        dR = entry.xl[6]
        rud = _rate_within(rud, rud_rate, -rud_max - dR, rud_max - dR, T)
        ele = ele_min if ele_min > ele else ele
        ele = ele_max if ele_max < ele else ele
        ds = stab_0 + entry.xo[8]                       # (the stabilizer state)
        stab = _rate_within(stab, stab_rate, stab_min - ds, stab_max - ds, T)
        th = self._throttle_lever(entry)
        thr = _rate_within(thr, thr_rate, thr_min - th, thr_max - th, T)
        return [ail, rud], [ele, stab, thr]

    # ---- outputs ------------------------------------------------------------------------

    def outputs(self, entry: "_StateMemo | None" = None) -> dict:
        """The command and estimate outputs of the last step, by FMU output name. `entry`: the
        memo entry of X_out, if the caller has it (step)."""
        (ail, rud), (ele, stab, thr) = self.u_lat, self.u_lon
        lat_mode, vert_mode = self.lat_mode, self.vert_mode
        radar, init = self.radar_mode, self.initialized
        engaged = lat_mode != gd.LAT_ARMED
        # (int() and bool() only where the value is not one already, as a restored FMU state may
        # hold: a type test costs a fraction of the call)
        o = {"aileron_cmd": ail, "rudder_rate_cmd": rud,
             "elevator_cmd": ele, "stabilizer_rate_cmd": stab,
             "throttle_rate_cmd": thr,
             "lateral_mode": lat_mode if type(lat_mode) is int else int(lat_mode),
             "vertical_mode": vert_mode if type(vert_mode) is int else int(vert_mode),
             "engaged": engaged,
             "localizer_engaged": engaged,
             "glideslope_engaged": vert_mode >= gd.VERT_GS_CAPTURE,
             "decrab_active": lat_mode == gd.LAT_DECRAB,
             "flare_active": vert_mode >= gd.VERT_FLARE,
             "radar_altimeter_active": radar if type(radar) is bool else bool(radar),
             "filter_initialized": init if type(init) is bool else bool(init),
             "bad_measurements": len([k for k in self.bad if not k.startswith("_")]) if self.bad else 0}
        if not self.initialized:
            for n, _, _ in ESTIMATE_OUTPUTS:
                o[n] = 0.0
            self.out = o
            return o
        # the predicted state at the instant a master first reads these outputs: t_k + 0.1 s
        # (outputs passed on at the step end) or s_k+1 = t_k + 0.05 s (X-_k describes
        # s_k = t_k - 0.05 s); step() keeps its eta (the same call on the same state)
        if self.X_out is not None:
            (Xl, Xo), (_, _, xi_l, xi_o) = self.X_out, self.eta_out
        else:
            Xl, Xo = self.lat.X, self.lon.X
            _, _, xi_l, xi_o = self._eta(Xl, Xo)
        if entry is None:
            entry = self._state_memo(Xl, Xo)
        e = entry.est or self._estimates_of(entry)
        # the states as Python floats, read by index (tolist is one C call; reading numpy
        # scalars one by one cost more than the arithmetic): the same values as float(X[i])
        xl, xo = entry.xl, entry.xo
        c = self._pre
        U0 = self.U0
        wx, wy = xo[self._i_wx], xl[self._i_wy]     # (the steady-wind states)
        ca, sa = c.ca, c.sa
        beta_a = c.beta_aero(xl, xi_l[0])
        # (the estimates that are state elements read from the lists: the same floats, no dict look-up)
        phi, psi, beta, u, alpha = xl[0], xl[1], xl[2], xo[1], xo[2]
        x_e, h_e = e["x"], e["h"]
        w = entry.w or self._winds6(entry)        # (a list of six floats, never empty; set by _vertical_path)
        u_a = u + (entry.wind_u if entry.wind_u is not None else self._wind_u(entry)) + xi_o[0]
        a_a = alpha + _dot6(self._cw9_a_row, w) + xi_o[1]
        # products, not ** 2: a diverged filter's estimate must overflow to inf (published as 0)
        # rather than raise OverflowError from the float power
        u1 = 1.0 + u_a
        p_s, r_s = xl[3], xl[4]
        b_phi, b_theta, b_fx, b_fy, b_fz, b_baro, b_radar = c.biases(xl, xo)
        z_lat = self.z_lat
        # one store per output (a kwargs call builds a dict and merges it: about half as many
        # instructions again)
        o["x_est"] = x_e
        o["y_est"] = e["y"]
        o["height_est"] = h_e
        o["height_main_gear_est"] = entry.gear if entry.gear is not None else self._gear_height(e)
        o["vx_est"] = e["vx"]
        o["vy_est"] = e["vy"]
        o["vz_est"] = e["vz"]
        o["phi_est"] = phi
        o["theta_est"] = e["theta"]
        o["psi_est"] = psi
        o["p_est"] = ca * p_s - sa * r_s
        o["q_est"] = xo[3]
        o["r_est"] = sa * p_s + ca * r_s
        o["beta_est"] = beta
        o["alpha_est"] = self.alpha0 + alpha
        o["airspeed_est"] = U0 * math.sqrt(u1 * u1 + beta_a * beta_a + a_a * a_a)
        o["sideslip_aero_est"] = beta_a
        o["wind_x_est"] = wx
        o["wind_y_est"] = wy
        o["u_gust_est"] = xo[c.i_u_g]
        o["v_gust_est"] = xl[c.i_v1]
        o["w_gust_est"] = xo[c.i_w1]
        o["thrust_delta_est"] = xo[6] * self.thrust_unit
        o["stabilizer_est"] = self.ac["stabilizer_design"] + xo[8]
        o["rudder_est"] = xl[6]
        o["phi_bias_est"] = b_phi
        o["theta_bias_est"] = b_theta
        o["fx_bias_est"] = b_fx
        o["fy_bias_est"] = b_fy
        o["fz_bias_est"] = b_fz
        o["baro_bias_est"] = b_baro
        o["radar_bias_est"] = b_radar
        o["elevation_bias_est"] = self.el_bias.e
        o["glideslope_error_est"] = h_e + x_e * self.tan_gs
        o["height_cmd"] = float(self.h_cmd) if math.isfinite(self.h_cmd) else h_e
        o["psi_cmd"] = z_lat[1]
        o["phi_cmd"] = z_lat[0]
        o["beta_cmd"] = z_lat[2]
        self.out = o
        return o
