"""Nonlinear six-degree-of-freedom B-737 model (flat earth, body axes).

Frames (as the paper's Section III.A): the runway frame has its origin at the
GPIP on the centerline, x along the centerline in the landing direction, y to
the right, z down. Euler angles (psi, theta, phi) rotate the runway frame into
body axes (x forward, y right wing, z down). Velocities u, v, w and rates p, q, r
are inertial, in body axes.

Aerodynamics use the derivative set of steepland/data/b737_landing.toml on the
motion relative to the air (paper eqs 6-8, 21-26): the air-relative velocity is
the inertial velocity minus the steady wind and shear (given in the runway frame)
minus the translational gusts (body axes); the air-relative rates are the body
rates minus the rotational gusts.

Sign conventions (see docs/aircraft.md): positive elevator and stabilizer give a
nose-down moment; positive aileron rolls right (right wing down) and raises the
right spoilers (delta_sp = k delta_A, eq 16, k = spoiler_aileron_gearing: 1.73); positive rudder yaws the nose
left; throttle is a lever angle in rad, thrust in N.
"""

from __future__ import annotations

import math
from bisect import bisect_right as _bisect_right
from dataclasses import dataclass

from steepland.runtime.frames import euler_to_dcm

from .ground_effect import GroundEffect

# bound once: the equations call these ~8 times per evaluation
_cos, _sin, _sqrt, _atan2, _asin = math.cos, math.sin, math.sqrt, math.atan2, math.asin

G0 = 9.80665  # m/s^2, standard gravity
_NEG_G0 = -G0  # (a global is not folded: -G0 * x would negate at every call)

# state vector layout: rigid body, engine thrust, then the actuator positions
X, Y, Z, U, V, W, PHI, THETA, PSI, P, Q, R, THRUST, AIL, ELEV, RUD, STAB, THR = range(18)
N_STATE = 18
SURFACES = {"aileron": AIL, "elevator": ELEV, "rudder": RUD, "stabilizer": STAB, "throttle": THR}


@dataclass
class Commands:
    """What the autopilot commands; held constant over a communication step."""

    aileron: float = 0.0          # rad, position command
    elevator: float = 0.0         # rad, position command
    rudder_rate: float = 0.0      # rad/s (eq 17)
    stabilizer_rate: float = 0.0  # rad/s (eq 36)
    throttle_rate: float = 0.0    # rad/s (eq 35)


@dataclass
class Air:
    """What the air does: steady wind + shear (runway frame) and gusts (body axes)."""

    wx: float = 0.0
    wy: float = 0.0
    wz: float = 0.0
    ug: float = 0.0
    vg: float = 0.0
    wg: float = 0.0
    pg: float = 0.0
    qg: float = 0.0
    rg: float = 0.0


def _clip(x: float, lo: float, hi: float) -> float:
    return lo if x < lo else hi if x > hi else x


def _rate_at_limit(pos: float, rate: float, lo: float, hi: float) -> float:
    """An integrating actuator at its stop moves only away from it."""
    if (pos >= hi and rate > 0.0) or (pos <= lo and rate < 0.0):
        return 0.0
    return rate


class Airframe:
    """Mass, geometry, aerodynamic and propulsion data as plain floats; with `tables` (the data
    set's ground-effect tables, steepland.runtime.aircraft_data.load_tables) and a nonzero
    `ground_effect` scale, the ground effect of ground_effect.py."""

    def __init__(self, data: dict[str, float], rho: float = 1.225, tables: dict | None = None,
                 ground_effect: float = 0.0):
        d = data
        self.data = dict(data)
        if ground_effect != 0.0 and tables is None:
            raise ValueError(f"ground_effect = {ground_effect!r} needs the ground-effect tables")
        self.ground_effect = (GroundEffect(tables, d, ground_effect) if ground_effect != 0.0
                              else None)
        # aerodynamic reference point (where the ground-effect forces act and whose height
        # sets h/b) and the horizontal tail's aerodynamic centre, body axes from the CG
        self.aero_ref = (d["x_aero_ref"], d["z_aero_ref"])
        self.htail = (d["x_aero_ref"] - d["x_tail_arm"], d["z_aero_ref"] - d["z_htail_above_aero_ref"])
        # the CG's offset along body x from the data's moment reference (dispersion.py)
        self.cg_dx = d.get("cg_dx", 0.0)
        self.m = d["mass"]
        self.Ixx, self.Iyy, self.Izz, self.Ixz = d["Ixx"], d["Iyy"], d["Izz"], d["Ixz"]
        self.S, self.b, self.cbar = d["S"], d["b"], d["cbar"]
        self.rho = rho
        self.U0 = d["design_airspeed_mps"]          # the reference speed of the u-derivatives
        self.k_spoiler = d["spoiler_aileron_gearing"]  # eq 16: spoiler per aileron
        det = self.Ixx * self.Izz - self.Ixz ** 2
        # inverse of [[Ixx, -Ixz], [-Ixz, Izz]] for the roll/yaw pair
        self.i_xx, self.i_xz, self.i_zz = self.Izz / det, self.Ixz / det, self.Ixx / det
        self.gear = (d["x_main_gear"], d["y_main_gear"], d["z_main_gear"])
        self.nose_gear = (d["x_nose_gear"], 0.0, d["z_nose_gear"])
        self.accel = (d["x_accel"], d["y_accel"], d["z_accel"])
        self.thrust_arm = (d["x_thrust"], d["z_thrust"])
        self.eps_t = d["thrust_angle"]
        self.ce, self.se = math.cos(self.eps_t), math.sin(self.eps_t)
        self.thrust_idle, self.thrust_max = d["thrust_idle"], d["thrust_max"]
        self.tau_engine = d["engine_time_constant"]
        # steady-state thrust per rad of throttle: eq 34, dT = 0.298/0.5 klbf per degree
        # the ODE gain is engine_gain N/s per degree, so per rad in steady state:
        self.k_throttle = d["engine_gain"] * self.tau_engine * (180.0 / math.pi)
        self.throttle_min = math.radians(d["throttle_min_deg"])
        self.throttle_max = math.radians(d["throttle_max_deg"])
        self.dsp_max = d["dsp_max"]
        self.da_max, self.da_rate = d["da_max"], d["da_rate_max"]
        self.dr_max, self.dr_rate = d["dr_max"], d["dr_rate_max"]
        self.de_min, self.de_max, self.de_rate = d["de_min"], d["de_max"], d["de_rate_max"]
        self.ds_min, self.ds_max, self.ds_rate = d["ds_min"], d["ds_max"], d["ds_rate_max"]
        self.th_rate = math.radians(d["throttle_rate_max"])
        # aileron and elevator servos: first-order with a rate limit (time constant from the data)
        self.servo_tau = d["servo_time_constant"]


# The aerodynamic coefficients the equations use, in the order Aircraft._coef holds them.
_COEFFICIENTS = (
    "CL_0", "CL_alpha", "CL_alphadot", "CL_q", "CL_de", "CL_ds", "CL_u",
    "CD_0", "CD_k", "CL_mindrag", "CD_de", "CD_ds", "CD_u",
    "Cm_0", "Cm_alpha", "Cm_alphadot", "Cm_q", "Cm_de", "Cm_ds", "Cm_u",
    "CY_beta", "CY_p", "CY_r", "CY_da", "CY_dsp", "CY_dr",
    "Cl_beta", "Cl_p", "Cl_r", "Cl_da", "Cl_dsp", "Cl_dr",
    "Cn_beta", "Cn_p", "Cn_r", "Cn_da", "Cn_dsp", "Cn_dr", "de_ref", "ds_ref")

# what derivatives(..., out=...) reports, in the order Aircraft.eom(full=True) returns it
_OUT_KEYS = ("airspeed", "alpha", "beta", "alphadot", "fx", "fy", "fz", "mx", "my", "mz",
             "ax", "ay", "az", "udot", "vdot", "wdot", "pdot", "qdot", "rdot", "cl", "cd", "cm",
             "spoiler")


def air_tuple(air: Air) -> tuple:
    """The nine air values in the order Aircraft.eom unpacks them."""
    return (air.wx, air.wy, air.wz, air.ug, air.vg, air.wg, air.pg, air.qg, air.rg)


class Aircraft:
    """The equations of motion, evaluated on scalars (numpy overhead would dominate).

    Speed matters here: the FMU evaluates the equations 5 times per 50 ms step (the four
    RK4 stages and the outputs). So `eom` takes every constant from two tuples bound at
    construction (one unpack instead of ~70 dict and attribute lookups per call), and
    the state should hold Python floats (numpy scalars make every operation about twice
    as slow; Vehicle converts). The constants are read once: to change the data, build
    a new Aircraft. `eom` inlines euler_to_dcm, air_data and engine_thrust_command with
    their exact operation order, so it gives the same bits as they do.
    """

    def __init__(self, airframe: Airframe):
        self.af = airframe
        d = airframe.data
        self.k = {k: d[k] for k in _COEFFICIENTS}
        af = airframe
        # the constants eom unpacks, in its order
        self._coef = tuple(self.k[k] for k in _COEFFICIENTS)
        xt, zt = af.thrust_arm
        self._frame = (0.5 * af.rho, af.S, af.b, af.cbar, af.U0, af.dsp_max, af.m, af.ce, af.se,
                       zt * af.ce + xt * af.se,  # thrust moment arm about the CG (y axis)
                       af.Ixx, af.Iyy, af.Izz, af.Ixz, af.i_xx, af.i_xz, af.i_zz,
                       af.thrust_idle, af.k_throttle, af.throttle_min, af.thrust_max, af.tau_engine, af.k_spoiler)
        # ground effect (None when off: eom then runs the free-air equations only)
        ge = af.ground_effect
        # (the tail's offset from AERORP in body axes: dz follows from the attitude)
        # (_ge_at: what decides whether the block runs, and the height it needs)
        self._ge_at = None if ge is None else (ge.h_max, *af.aero_ref)
        self._ge = None if ge is None else (af.htail[0] - af.aero_ref[0],
                                            af.htail[1] - af.aero_ref[1], *ge.constants)
        self._cg_dx = af.cg_dx
        # the actuator limits clip_commands and rk4_tuples unpack, in their order
        self._cmd_limits = (-af.da_max, af.da_max, af.de_min, af.de_max, -af.dr_rate, af.dr_rate,
                            -af.ds_rate, af.ds_rate, -af.th_rate, af.th_rate)
        self._act = (af.servo_tau, af.da_rate, af.de_rate, -af.dr_max, af.dr_max, af.ds_min,
                     af.ds_max, af.throttle_min, af.throttle_max)

    def engine_thrust_command(self, throttle: float) -> float:
        af = self.af
        t = af.thrust_idle + af.k_throttle * (throttle - af.throttle_min)
        return min(max(t, af.thrust_idle), af.thrust_max)

    def air_data(self, s, air: Air):
        """Air-relative velocity (body), airspeed, alpha, beta and the DCM rows.
        (A reference form for tools; `eom` computes the same inline.)"""
        l1, l2, l3 = euler_to_dcm(s[PHI], s[THETA], s[PSI])
        wx, wy, wz = air.wx, air.wy, air.wz
        wbx = l1[0] * wx + l1[1] * wy + l1[2] * wz
        wby = l2[0] * wx + l2[1] * wy + l2[2] * wz
        wbz = l3[0] * wx + l3[1] * wy + l3[2] * wz
        ua = s[U] - wbx - air.ug
        va = s[V] - wby - air.vg
        wa = s[W] - wbz - air.wg
        vt = math.sqrt(ua * ua + va * va + wa * wa)
        alpha = math.atan2(wa, ua)
        beta = math.asin(va / vt)
        return ua, va, wa, vt, alpha, beta, (l1, l2, l3), (wbx, wby, wbz)

    def actuator_rates(self, s, cmd: Commands):
        """Rates of the five actuator states: aileron and elevator are rate-limited
        first-order servos on position commands, rudder, stabilizer and throttle
        integrate rate commands; all stop at their position limits."""
        af = self.af
        tau = af.servo_tau
        da_c = _clip(cmd.aileron, -af.da_max, af.da_max)
        de_c = _clip(cmd.elevator, af.de_min, af.de_max)
        dda = _clip((da_c - s[AIL]) / tau, -af.da_rate, af.da_rate)
        dde = _clip((de_c - s[ELEV]) / tau, -af.de_rate, af.de_rate)
        ddr = _rate_at_limit(s[RUD], _clip(cmd.rudder_rate, -af.dr_rate, af.dr_rate), -af.dr_max, af.dr_max)
        dds = _rate_at_limit(s[STAB], _clip(cmd.stabilizer_rate, -af.ds_rate, af.ds_rate),
                             af.ds_min, af.ds_max)
        dth = _rate_at_limit(s[THR], _clip(cmd.throttle_rate, -af.th_rate, af.th_rate),
                             af.throttle_min, af.throttle_max)
        return dda, dde, ddr, dds, dth

    def derivatives(self, s, cmd: Commands, air: Air, out: dict | None = None,
                    actuators: bool = True):
        """ds/dt for state s; fills `out` with forces and air data when given. With
        actuators=False the actuator rates are left at zero (rk4 solves them exactly)."""
        if out is None:
            rates = self.eom(s, air_tuple(air))
        else:
            rates, extra, _ = self.eom(s, air_tuple(air), True)
            out.update(zip(_OUT_KEYS, extra))
        return rates + (self.actuator_rates(s, cmd) if actuators else _NO_RATES)

    def eom(self, s, air: tuple, full: bool = False):
        """The 13 rates of the rigid body and the engine at state s (18 values) in the air
        `air` (the tuple of air_tuple); the actuator rates are not needed by rk4, which
        solves the actuators exactly. With full=True also the _OUT_KEYS values and the
        third column of L_BE (runway z in body axes: gravity, gear height), as
        (rates, extra, (l13, l23, l33))."""
        (CL_0, CL_alpha, CL_alphadot, CL_q, CL_de, CL_ds, CL_u,
         CD_0, CD_k, CL_mindrag, CD_de, CD_ds, CD_u,
         Cm_0, Cm_alpha, Cm_alphadot, Cm_q, Cm_de, Cm_ds, Cm_u,
         CY_beta, CY_p, CY_r, CY_da, CY_dsp, CY_dr,
         Cl_beta, Cl_p, Cl_r, Cl_da, Cl_dsp, Cl_dr,
         Cn_beta, Cn_p, Cn_r, Cn_da, Cn_dsp, Cn_dr, de_ref, ds_ref) = self._coef
        (half_rho, S, b, cbar, U0, dsp_max, m, ce, se, thrust_arm, Ixx, Iyy, Izz, Ixz,
         i_xx, i_xz, i_zz, t_idle, k_throttle, throttle_min, t_max, tau_engine, k_spoiler) = self._frame
        _, _, z, u, v, w, phi, theta, psi, p, q, r, thrust, ail, elev, rud, stab, thr = s
        wx, wy, wz, ug, vg, wg, pg, qg, rg = air

        # L_BE (runway -> body), as euler_to_dcm; the rows are l1*, l2*, l3*
        cf, sf = _cos(phi), _sin(phi)
        ct, st = _cos(theta), _sin(theta)
        cp, sp = _cos(psi), _sin(psi)
        sfst, cfst = sf * st, cf * st
        l11, l12, l13 = ct * cp, ct * sp, -st
        l21, l22, l23 = sfst * cp - cf * sp, sfst * sp + cf * cp, sf * ct
        l31, l32, l33 = cfst * cp + sf * sp, cfst * sp - sf * cp, cf * ct

        # motion relative to the air (as air_data)
        wbx = l11 * wx + l12 * wy + l13 * wz
        wby = l21 * wx + l22 * wy + l23 * wz
        wbz = l31 * wx + l32 * wy + l33 * wz
        ua = u - wbx - ug
        va = v - wby - vg
        wa = w - wbz - wg
        ua2, wa2 = ua * ua, wa * wa  # (each product is computed once and reused: the same bits)
        vt = _sqrt(ua2 + va * va + wa2)
        alpha = _atan2(wa, ua)
        beta = _asin(va / vt)
        pa, qa, ra = p - pg, q - qg, r - rg
        qbar_s = half_rho * vt * vt * S
        two_vt = 2.0 * vt  # float literals: int-float arithmetic is slower, same result
        ph, qh, rh = pa * b / two_vt, qa * cbar / two_vt, ra * b / two_vt
        du = vt / U0 - 1.0
        de, ds = elev - de_ref, stab - ds_ref
        dsp = k_spoiler * ail  # slaved spoilers, eq 16, clipped as _clip does
        dsp = -dsp_max if dsp < -dsp_max else dsp_max if dsp > dsp_max else dsp
        ca, sa = _cos(alpha), _sin(alpha)

        # Lift and moment without the alpha-dot terms; those are solved for below.
        cl_alpha = CL_0 + CL_alpha * alpha  # the first partial sum of cl, left to right
        cl = cl_alpha + CL_q * qh + CL_de * de + CL_ds * ds + CL_u * du
        cl_md = cl - CL_mindrag
        cd = CD_0 + CD_k * cl_md ** 2 + CD_de * de + CD_ds * ds + CD_u * du
        cm = Cm_0 + Cm_alpha * alpha + Cm_q * qh + Cm_de * de + Cm_ds * ds + Cm_u * du
        cy = CY_beta * beta + CY_p * ph + CY_r * rh + CY_da * ail + CY_dsp * dsp + CY_dr * rud
        cll = Cl_beta * beta + Cl_p * ph + Cl_r * rh + Cl_da * ail + Cl_dsp * dsp + Cl_dr * rud
        cn = Cn_beta * beta + Cn_p * ph + Cn_r * rh + Cn_da * ail + Cn_dsp * dsp + Cn_dr * rud
        ge_at = self._ge_at
        # ground effect (ground_effect.py): below h_max, the height of the aerodynamic reference
        # point at which JSBSim's tables end; runway z is down
        if ge_at is not None:
            h_max, x_ref, z_ref = ge_at
            h_ref = -(z + l13 * x_ref + l33 * z_ref)
        if ge_at is not None and h_ref < h_max:
            (dx_tail, dz_tail, xs, ge_cl, ge_cd, segments, bv2,
             two_h_max, deps_dalpha, ge_scale, neg_cm_tail) = self._ge
            # kCL - 1 and kCD - 1 (scaled) at h/b, kCD held at 0 or above
            hb = h_ref / b
            if hb >= xs[-1]:
                kcl1 = kcd1 = 0.0
            elif hb <= xs[0]:
                kcl1, kcd1 = ge_cl[0], ge_cd[0]
            else:
                x0, cl0, cl_slope, cd0, cd_slope = segments[_bisect_right(xs, hb) - 1]
                dhb = hb - x0
                kcl1, kcd1 = cl0 + cl_slope * dhb, cd0 + cd_slope * dhb
            if kcd1 < -1.0:
                kcd1 = -1.0
            # image ratio at the tail, dz above the reference point, relative to its value at
            # h_max (a reference point below the runway counts as on it)
            dz = -(l13 * dx_tail + l33 * dz_tail)
            top = (2.0 * h_ref if h_ref > 0.0 else 0.0) + dz
            top_max = two_h_max + dz
            img = (bv2 + 4.0 * dz * dz) * (1.0 / (bv2 + 4.0 * top * top) - 1.0 / (bv2 + 4.0 * top_max * top_max))
            img = ge_scale * img if img > 0.0 else 0.0
            d_eps = deps_dalpha * alpha * ((1.0 + kcl1) * (1.0 - img) - 1.0)
            dcl = kcl1 * cl_alpha
            cl_ge = cl + dcl
            # the lift change moves along the polar; the factor kCD scales CD_k CL^2
            dcd = CD_k * dcl * (2.0 * cl_md + dcl) + kcd1 * CD_k * cl_ge * cl_ge
            cl, cd = cl_ge, cd + dcd
            # both act at the reference point: their moment about the CG, plus the tail's
            cm += neg_cm_tail * d_eps + (z_ref * (dcl * sa - dcd * ca) + x_ref * (dcl * ca + dcd * sa)) / cbar

        gx, gy, gz = _NEG_G0 * st, G0 * sf * ct, G0 * cf * ct

        # Body forces. CY is the body-axis side-force coefficient and already holds the
        # side component of the drag (data file), so lift and drag act in the x-z plane
        # of the stability axes. The induced-drag change from the alpha-dot lift is
        # neglected (second order): only the lift moves with alpha-dot.
        drag, lift, side = qbar_s * cd, qbar_s * cl, qbar_s * cy
        fx0 = -drag * ca + lift * sa + thrust * ce
        fz0 = -drag * sa - lift * ca - thrust * se
        # alpha-dot enters lift and moment: CL_ad * alphadot * cbar/(2V)
        c_ad = cbar / two_vt
        lift_per_ad = qbar_s * CL_alphadot * c_ad  # lift per unit alphadot
        dfx_dad = lift_per_ad * sa
        dfz_dad = -lift_per_ad * ca
        qw, rv, pv, qu = q * w, r * v, p * v, q * u
        udot0 = fx0 / m + gx - qw + rv
        wdot0 = fz0 / m + gz - pv + qu
        # alpha = atan2(wa, ua). The steady wind turns in body axes as the aircraft
        # rotates (d/dt L_BE w = -omega x L_BE w); gust rates of change are left out.
        den = ua2 + wa2
        rot_x = q * wbz - r * wby
        rot_z = p * wby - q * wbx
        a0 = (ua * (wdot0 + rot_z) - wa * (udot0 + rot_x)) / den
        a1 = (ua * dfz_dad - wa * dfx_dad) / (m * den)
        alphadot = a0 / (1.0 - a1)

        lift_ad = lift_per_ad * alphadot
        fx = fx0 + lift_ad * sa
        fz = fz0 - lift_ad * ca
        cm += Cm_alphadot * alphadot * c_ad

        # moments about the CG, body axes
        qbar_s_b = qbar_s * b
        mx = qbar_s_b * cll
        my = qbar_s * cbar * cm + thrust * thrust_arm
        mz = qbar_s_b * cn
        cg_dx = self._cg_dx
        if cg_dx != 0.0:
            # aerodynamic moments from the data's reference to the CG: M - r x F, r = (dx, 0, 0)
            my += cg_dx * (fz + thrust * se)
            mz -= cg_dx * side

        ru, pw = r * u, p * w
        udot = fx / m + gx - qw + rv
        vdot = side / m + gy - ru + pw
        wdot = fz / m + gz - pv + qu
        # J*omegadot = M - omega x (J*omega), J with the product of inertia Ixz
        hx = Ixx * p - Ixz * r
        hy = Iyy * q
        hz = Izz * r - Ixz * p
        rx = mx - (q * hz - r * hy)
        ry = my - (r * hx - p * hz)
        rz = mz - (p * hy - q * hx)
        pdot = i_xx * rx + i_xz * rz
        rdot = i_xz * rx + i_zz * rz
        qdot = ry / Iyy

        q_sf_r_cf = q * sf + r * cf
        phidot = p + q_sf_r_cf * (st / ct)
        thetadot = q * cf - r * sf
        psidot = q_sf_r_cf / ct
        # runway-frame velocity = L_BE^T * body velocity
        xdot = l11 * u + l21 * v + l31 * w
        ydot = l12 * u + l22 * v + l32 * w
        zdot = l13 * u + l23 * v + l33 * w
        # engine: first-order lag on the thrust command (as engine_thrust_command)
        t_cmd = t_idle + k_throttle * (thr - throttle_min)
        t_cmd = t_idle if t_cmd < t_idle else t_max if t_cmd > t_max else t_cmd
        thrustdot = (t_cmd - thrust) / tau_engine

        rates = (xdot, ydot, zdot, udot, vdot, wdot, phidot, thetadot, psidot, pdot, qdot, rdot,
                 thrustdot)
        if not full:
            return rates
        extra = (vt, alpha, beta, alphadot, fx, side, fz, mx, my, mz,
                 udot + qw - rv, vdot + ru - pw, wdot + pv - qu,
                 udot, vdot, wdot, pdot, qdot, rdot,
                 cl + CL_alphadot * alphadot * c_ad, cd, cm, dsp)
        return rates, extra, (l13, l23, l33)

    def actuator_positions(self, s, cmd: Commands, t: float):
        """Exact actuator positions t seconds after state s with cmd held: the servos
        ramp at their rate limit, then close exponentially; the integrating actuators
        ramp until their stops. Solving them exactly keeps the integrator's accuracy
        where a command or a rate limit kinks their trajectory."""
        af = self.af
        return (_servo(s[AIL], _clip(cmd.aileron, -af.da_max, af.da_max), af.da_rate, af.servo_tau, t),
                _servo(s[ELEV], _clip(cmd.elevator, af.de_min, af.de_max), af.de_rate, af.servo_tau, t),
                _ramp(s[RUD], cmd.rudder_rate, af.dr_rate, -af.dr_max, af.dr_max, t),
                _ramp(s[STAB], cmd.stabilizer_rate, af.ds_rate, af.ds_min, af.ds_max, t),
                _ramp(s[THR], cmd.throttle_rate, af.th_rate, af.throttle_min, af.throttle_max, t))

    def clip_commands(self, cmd: tuple) -> tuple:
        """The five commands (in the order of cmd_tuple) clipped as actuator_positions clips
        them: the servo position commands to their travel, the rate commands to their rate
        limits. They hold over a communication step, so a step clips them once."""
        aileron, elevator, rudder_rate, stabilizer_rate, throttle_rate = cmd
        a_lo, a_hi, e_lo, e_hi, r_lo, r_hi, s_lo, s_hi, t_lo, t_hi = self._cmd_limits
        return (a_lo if aileron < a_lo else a_hi if aileron > a_hi else aileron,
                e_lo if elevator < e_lo else e_hi if elevator > e_hi else elevator,
                r_lo if rudder_rate < r_lo else r_hi if rudder_rate > r_hi else rudder_rate,
                s_lo if stabilizer_rate < s_lo else s_hi if stabilizer_rate > s_hi else stabilizer_rate,
                t_lo if throttle_rate < t_lo else t_hi if throttle_rate > t_hi else throttle_rate)

    def rk4(self, s, c: Commands, air: Air, h: float):
        """One RK4 step of the rigid body and engine; actuators are solved exactly."""
        return self.rk4_tuples(s, self.clip_commands(cmd_tuple(c)), air_tuple(air), h)

    def rk4_tuples(self, s, cc: tuple, a: tuple, h: float, k1: tuple | None = None):
        """rk4 with the commands as clip_commands(...) and the air as air_tuple(air); k1, if
        given, must be eom(s, a) (a caller that has it already saves an evaluation).

        The stages and their combination are written out per state on unpacked locals,
        and the actuator positions at h/2 and h (as actuator_positions gives them: the
        same operations) are computed here: a sub-step is hot enough for that to matter."""
        eom = self.eom
        tau, da_rate, de_rate, dr_lo, dr_hi, ds_lo, ds_hi, th_lo, th_hi = self._act
        da_c, de_c, dr, ds, dth = cc
        x, y, z, u, v, w, phi, theta, psi, p, q, r, thrust, ail, elev, rud, stab, thr = s
        hh = 0.5 * h
        # the actuators at the two middle stages (1) and their exact positions at the end (2);
        # the middle value is the one with which RK4's weights (1, 4, 1)/6 integrate the
        # actuator's exact trajectory over the step exactly (_servo_step, _ramp_step)
        ail1, ail2 = _servo_step(ail, da_c, da_rate, tau, h)
        elev1, elev2 = _servo_step(elev, de_c, de_rate, tau, h)
        rud1, rud2 = _ramp_step(rud, dr, dr_lo, dr_hi, h, hh)
        stab1, stab2 = _ramp_step(stab, ds, ds_lo, ds_hi, h, hh)
        thr1, thr2 = _ramp_step(thr, dth, th_lo, th_hi, h, hh)

        if k1 is None:
            k1 = eom(s, a)
        a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11, a12 = k1
        k2 = eom((x + hh * a0, y + hh * a1, z + hh * a2, u + hh * a3, v + hh * a4, w + hh * a5,
                  phi + hh * a6, theta + hh * a7, psi + hh * a8, p + hh * a9, q + hh * a10,
                  r + hh * a11, thrust + hh * a12, ail1, elev1, rud1, stab1, thr1), a)
        b0, b1, b2, b3, b4, b5, b6, b7, b8, b9, b10, b11, b12 = k2
        k3 = eom((x + hh * b0, y + hh * b1, z + hh * b2, u + hh * b3, v + hh * b4, w + hh * b5,
                  phi + hh * b6, theta + hh * b7, psi + hh * b8, p + hh * b9, q + hh * b10,
                  r + hh * b11, thrust + hh * b12, ail1, elev1, rud1, stab1, thr1), a)
        c0, c1, c2, c3, c4, c5, c6, c7, c8, c9, c10, c11, c12 = k3
        k4 = eom((x + h * c0, y + h * c1, z + h * c2, u + h * c3, v + h * c4, w + h * c5,
                  phi + h * c6, theta + h * c7, psi + h * c8, p + h * c9, q + h * c10,
                  r + h * c11, thrust + h * c12, ail2, elev2, rud2, stab2, thr2), a)
        d0, d1, d2, d3, d4, d5, d6, d7, d8, d9, d10, d11, d12 = k4
        # s + h/6 (k1 + 2 k2 + 2 k3 + k4). (2.0, not 2: the same product, without
        # converting an int at every use.)
        h6 = h / 6.0
        return [x + h6 * (a0 + 2.0 * b0 + 2.0 * c0 + d0), y + h6 * (a1 + 2.0 * b1 + 2.0 * c1 + d1),
                z + h6 * (a2 + 2.0 * b2 + 2.0 * c2 + d2), u + h6 * (a3 + 2.0 * b3 + 2.0 * c3 + d3),
                v + h6 * (a4 + 2.0 * b4 + 2.0 * c4 + d4), w + h6 * (a5 + 2.0 * b5 + 2.0 * c5 + d5),
                phi + h6 * (a6 + 2.0 * b6 + 2.0 * c6 + d6),
                theta + h6 * (a7 + 2.0 * b7 + 2.0 * c7 + d7),
                psi + h6 * (a8 + 2.0 * b8 + 2.0 * c8 + d8), p + h6 * (a9 + 2.0 * b9 + 2.0 * c9 + d9),
                q + h6 * (a10 + 2.0 * b10 + 2.0 * c10 + d10),
                r + h6 * (a11 + 2.0 * b11 + 2.0 * c11 + d11),
                thrust + h6 * (a12 + 2.0 * b12 + 2.0 * c12 + d12),
                ail2, elev2, rud2, stab2, thr2]


# eom and rk4_tuples spell the state layout out (13 integrated states, then the 5 actuators)
# instead of looping over it
assert (THRUST, AIL, N_STATE) == (12, 13, 18)


def cmd_tuple(cmd: Commands) -> tuple:
    """The five commands in the order Aircraft.clip_commands unpacks them."""
    return (cmd.aileron, cmd.elevator, cmd.rudder_rate, cmd.stabilizer_rate, cmd.throttle_rate)


_NO_RATES = (0.0, 0.0, 0.0, 0.0, 0.0)
_exp, _expm1, _copysign = math.exp, math.expm1, math.copysign


def _servo(pos: float, cmd: float, rate: float, tau: float, t: float) -> float:
    """Position of a first-order servo (time constant tau) with a rate limit: it ramps at
    the limit until the error is rate * tau, then closes exponentially."""
    err = cmd - pos
    if err == 0.0:
        return cmd - err
    mag = abs(err)
    if mag > rate * tau:
        t_ramp = (mag - rate * tau) / rate
        if t <= t_ramp:
            return pos + _copysign(rate * t, err)
        return cmd - _copysign(rate * tau, err) * _exp(-(t - t_ramp) / tau)
    return cmd - err * _exp(-t / tau)


# Why the middle stages do not take the actuator position at h/2. An actuator enters the
# equations as an input u(t) known in closed form over the step, and RK4 integrates it with
# Simpson's weights: h/6 (u(0) + 4 u_mid + u(h)). With u_mid = u(h/2) that quadrature errs on
# a curved or kinked trajectory, and the servo's is both (its time constant is one 20 Hz step:
# Simpson's error on e^-t over [0, 1] is 3.4e-4 of the integral). That error was the largest
# part of the integrator's (p_body after an aileron reversal). With u_mid = (6/h I - u(0) -
# u(h)) / 4, I the exact integral of u over the step, the quadrature of the input is exact; for
# a smooth input the two choices differ by O(h^4), so the method stays fourth order.

def _servo_step(pos: float, cmd: float, rate: float, tau: float, h: float):
    """(u_mid, u(h)) of the servo of _servo over a step h (see above). At rest on the command
    (err = +-0) both are cmd - err, the position, unchanged."""
    err = cmd - pos
    if err == 0.0:
        return cmd - err, cmd - err
    mag = abs(err)
    if mag > rate * tau:
        t_ramp = (mag - rate * tau) / rate
        if h <= t_ramp:  # a straight ramp the whole step: the midpoint is exact
            return pos + _copysign(rate * (0.5 * h), err), pos + _copysign(rate * h, err)
        # the ramp to t_ramp, then the exponential from cmd -+ rate tau
        e_tau = _copysign(rate * tau, err)
        decay = _exp(-(h - t_ramp) / tau)
        end = cmd - e_tau * decay
        integral = (t_ramp * (pos + _copysign(0.5 * rate * t_ramp, err))
                    + cmd * (h - t_ramp) - e_tau * tau * (1.0 - decay))
        return (6.0 * integral / h - pos - end) * 0.25, end
    # the exponential alone: u = cmd - err e^(-t/tau), so u_mid = cmd - err m
    x = h / tau
    decay = _exp(-x)
    m = (-6.0 * _expm1(-x) / x - 1.0 - decay) * 0.25
    return cmd - err * m, cmd - err * decay


def _ramp_step(pos: float, rate: float, lo: float, hi: float, h: float, hh: float):
    """(u_mid, u(h)) of an integrating actuator at `rate` (clipped already) over a step h
    (hh = h/2) that stops at lo and hi (see above _servo_step). Without a stop inside the
    step the trajectory is straight and u_mid is the clipped position at h/2."""
    end = pos + rate * h
    if lo <= end <= hi:
        return pos + rate * hh, end
    stop = lo if end < lo else hi
    t_stop = (stop - pos) / rate if rate != 0.0 else 0.0
    if t_stop <= 0.0:  # at the stop already (pushing into it)
        return stop, stop
    integral = t_stop * (pos + 0.5 * rate * t_stop) + stop * (h - t_stop)
    return (6.0 * integral / h - pos - stop) * 0.25, stop


def _ramp(pos: float, rate_cmd: float, rate: float, lo: float, hi: float, t: float) -> float:
    """An integrating actuator: rate command clipped to its limit, stopping at lo and hi."""
    return _clip(pos + _clip(rate_cmd, -rate, rate) * t, lo, hi)
