"""The aircraft as the FMU steps it: airframe, actuators, engine and touchdown.

One `step` advances one communication step with the commands and the air held
constant (zero-order hold), integrating rigid body, engine and actuators together
with RK4 on `substeps` equal sub-steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from .model import (
    G0,
    PHI,
    PSI,
    THETA,
    Air,
    Aircraft,
    Airframe,
    Commands,
    P,
    Q,
    R,
    U,
    V,
    W,
    X,
    Y,
    Z,
    air_tuple,
    cmd_tuple,
    euler_to_dcm,
)
from .trim import Trim, trim

_atan2, _hypot = math.atan2, math.hypot

#: RK4 steps per communication step by default (the FMU parameter substeps). One is enough:
#: with the actuators' exact quadrature (model._servo_step) its error is 3.0e-6 of a signal's
#: range against a 200-step reference (docs/aircraft.md, Integration).
SUBSTEPS = 1


def _crossing(h0: float, h1: float) -> float:
    """Fraction of a sub-step at which a height going from h0 to h1 <= 0 reaches 0, in [0, 1]."""
    f = h0 / (h0 - h1) if h0 > h1 else 1.0
    return 0.0 if f < 0.0 else 1.0 if f > 1.0 else f


def _dcm_column3(s) -> tuple[float, float, float]:
    """The third column of L_BE at state s, (l13, l23, l33) = (-sin theta, sin phi cos theta,
    cos phi cos theta): the same bits as euler_to_dcm's l1[2], l2[2], l3[2] and eom's l13,
    l23, l33, and the only column a height needs."""
    ct = math.cos(s[THETA])
    return -math.sin(s[THETA]), math.sin(s[PHI]) * ct, math.cos(s[PHI]) * ct


def _body_point_height(s, l13: float, l23: float, l33: float, x: float, y: float, z: float) -> float:
    """Height above the runway (m, up) of the body-fixed point (x, y, z) from the CG at state s,
    from the third column of L_BE: -(runway z), summed in point_position's order, so the same
    bits as -point_position(s, (x, y, z))[2]."""
    return -(s[Z] + l13 * x + l23 * y + l33 * z)


# what Vehicle.outputs reports, in the order of Vehicle.output_values
OUTPUT_NAMES = ("x_rwy", "y_rwy", "z_rwy", "vx_rwy", "vy_rwy", "vz_rwy", "u_body", "v_body",
                "w_body", "phi", "theta", "psi", "p_body", "q_body", "r_body", "airspeed_true",
                "alpha", "beta", "fx_accel_body", "fy_accel_body", "fz_accel_body", "height_cg",
                "height_main_gear", "sink_rate", "flight_path_angle", "thrust", "aileron",
                "spoiler", "elevator", "rudder", "stabilizer", "throttle")


#: which part of the airframe met the ground first (Touchdown.contact, the FMU's td_contact):
#: none yet; a main gear (a landing); the nose gear (nose first: an impact); the airframe itself,
#: the CG at or below the runway plane with no gear down first (an impact: the backstop that
#: ends every flight before the wind and sensors would be handed a negative height)
CONTACT_NONE, CONTACT_MAIN_GEAR, CONTACT_NOSE_GEAR, CONTACT_AIRFRAME = 0, 1, 2, 3


@dataclass
class Touchdown:
    """The first contact of the airframe with the runway plane (on or off the runway: the
    plane extends everywhere): when, where the CG was, its sink rate and speed relative to the
    runway (Vehicle.speed_relative_to_runway), the attitude and which part touched (CONTACT_*)."""
    happened: bool = False
    time: float = math.nan
    x: float = math.nan
    y: float = math.nan
    sink_rate: float = math.nan
    theta: float = math.nan
    phi: float = math.nan
    psi: float = math.nan
    speed: float = math.nan
    contact: int = CONTACT_NONE


@dataclass
class Vehicle:
    aircraft: Aircraft
    state: list[float]
    time: float = 0.0
    substeps: int = SUBSTEPS
    touchdown: Touchdown = field(default_factory=Touchdown)
    trim_point: Trim | None = None
    # (air, state, rates) of the last outputs() evaluation: the first RK4 stage of the next
    # step if it starts from that state in that air (calm or steady air); see step()
    _last_eval: tuple | None = field(default=None, init=False, repr=False, compare=False)

    # the CG height above which no gear can touch the runway, whatever the attitude (the
    # farther gear's distance from the CG, plus a metre that no rounding can eat); see step_tuples
    _gear_reach: float = field(default=math.inf, init=False, repr=False, compare=False)

    def __post_init__(self):
        # Python floats, not numpy scalars (the trim's Newton solve returns numpy.float64):
        # the same IEEE doubles, but scalar arithmetic on numpy.float64 is ~2x slower and
        # every RK4 stage would inherit it.
        self.state = [float(x) for x in self.state]
        af = self.aircraft.af
        self._gear_reach = max(math.hypot(*af.gear), math.hypot(*af.nose_gear)) + 1.0

    @classmethod
    def trimmed(cls, data: dict[str, float], airspeed: float, gamma: float, heading: float,
                position: tuple[float, float, float], air: Air | None = None,
                substeps: int = SUBSTEPS, rho: float = 1.225, tables: dict | None = None,
                ground_effect: float = 0.0) -> "Vehicle":
        ac = Aircraft(Airframe(data, rho, tables, ground_effect))
        tr = trim(ac, airspeed, gamma, heading, position, air)
        return cls(ac, list(tr.state), 0.0, substeps, Touchdown(), tr)

    # ---- geometry -----------------------------------------------------------

    def point_position(self, s, rb: tuple[float, float, float]):
        """Runway-frame position and velocity of a body-fixed point rb (from the CG)."""
        l1, l2, l3 = euler_to_dcm(s[PHI], s[THETA], s[PSI])
        x, y, z = rb
        px = s[X] + l1[0] * x + l2[0] * y + l3[0] * z
        py = s[Y] + l1[1] * x + l2[1] * y + l3[1] * z
        pz = s[Z] + l1[2] * x + l2[2] * y + l3[2] * z
        # velocity of the point in body axes: v + omega x r
        vb = (s[U] + s[Q] * z - s[R] * y, s[V] + s[R] * x - s[P] * z, s[W] + s[P] * y - s[Q] * x)
        vz = l1[2] * vb[0] + l2[2] * vb[1] + l3[2] * vb[2]
        return px, py, pz, vz

    def main_gear_height(self, s=None) -> tuple[float, float]:
        """Height above the runway of the lower main gear, and its sink rate (m/s, + down)."""
        s = self.state if s is None else s
        xg, yg, zg = self.aircraft.af.gear
        _, _, zl, vl = self.point_position(s, (xg, -yg, zg))
        _, _, zr, vr = self.point_position(s, (xg, yg, zg))
        return (-zl, vl) if zl > zr else (-zr, vr)

    def _gear_height(self, s, l13: float, l23: float, l33: float) -> float:
        """main_gear_height(s)[0] from the third column of L_BE (see _body_point_height),
        without the sink rates."""
        xg, yg, zg = self.aircraft.af.gear
        hl = _body_point_height(s, l13, l23, l33, xg, -yg, zg)
        hr = _body_point_height(s, l13, l23, l33, xg, yg, zg)
        return hl if hl < hr else hr

    # ---- stepping -----------------------------------------------------------

    def step(self, dt: float, cmd: Commands, air: Air) -> None:
        self.step_tuples(dt, cmd_tuple(cmd), air_tuple(air))

    def step_tuples(self, dt: float, cmd: tuple, a: tuple) -> None:
        """step with the commands as cmd_tuple(cmd) and the air as air_tuple(air) (the FMU
        reads its inputs straight into these tuples)."""
        h = dt / self.substeps
        ac = self.aircraft
        cc = ac.clip_commands(cmd)
        # outputs() evaluated the equations at this state; with the same air (the
        # commands do not enter them) that is exactly the first stage, bit for bit.
        # Turbulence changes the air every step, and then this never applies.
        last = self._last_eval
        k1 = last[2] if last is not None and last[0] == a and last[1] == self.state else None
        rk4, td, reach = ac.rk4_tuples, self.touchdown, self._gear_reach
        for i in range(self.substeps):
            before = self.state
            self.state = rk4(before, cc, a, h, k1)
            k1 = None
            # (the gear height is worked out only where a gear can reach the runway)
            if not td.happened and -self.state[Z] < reach:
                self._check_touchdown(before, self.time + i * h, h)
        self.time += dt

    def _check_touchdown(self, before, t0: float, h: float) -> None:
        """Record the first contact in the sub-step from `before` to self.state, if any: of a
        main gear, the nose gear or the CG (whichever crossed the runway plane earliest)."""
        s1 = self.state
        c1 = _dcm_column3(s1)
        h1 = self._gear_height(s1, *c1)
        nose = self.aircraft.af.nose_gear
        hn1 = _body_point_height(s1, *c1, *nose)
        if h1 > 0.0 and hn1 > 0.0 and s1[Z] < 0.0:
            return
        # each part below the runway at the sub-step's end, with its height at the start
        parts = []
        c0 = _dcm_column3(before)
        if h1 <= 0.0:
            parts.append((CONTACT_MAIN_GEAR, self._gear_height(before, *c0), h1))
        if hn1 <= 0.0:
            parts.append((CONTACT_NOSE_GEAR, _body_point_height(before, *c0, *nose), hn1))
        if s1[Z] >= 0.0:
            parts.append((CONTACT_AIRFRAME, -before[Z], -s1[Z]))
        # contact instant by linear interpolation of the height over the sub-step, never
        # outside it: a part already on or below the runway at its start touched at its start;
        # the earliest part is the contact (a tie goes to the main gear, then the nose gear)
        f, contact = min((_crossing(h0, h1), kind) for kind, h0, h1 in parts)
        s = [a + f * (b - a) for a, b in zip(before, self.state)]
        td = self.touchdown
        td.happened = True
        td.time = t0 + f * h
        td.x, td.y = s[X], s[Y]
        _, _, _, vz = self.point_position(s, (0.0, 0.0, 0.0))
        td.sink_rate = vz
        td.theta, td.phi, td.psi = s[THETA], s[PHI], s[PSI]
        td.speed = self.speed_relative_to_runway(s)
        td.contact = contact

    def speed_relative_to_runway(self, s) -> float:
        """The CG's speed relative to the runway (m/s): the length of its runway-frame velocity,
        the vertical component included (not the ground speed, its horizontal part). L_BE is
        orthonormal, so this is hypot(u, v, w) up to rounding; the rotation stays because
        td_speed's recorded values (tests/test_build_identity.py) are its bits."""
        l1, l2, l3 = euler_to_dcm(s[PHI], s[THETA], s[PSI])
        u, v, w = s[U], s[V], s[W]
        return math.hypot(*(l1[i] * u + l2[i] * v + l3[i] * w for i in range(3)))

    # ---- outputs --------------------------------------------------------------

    def outputs(self, air: Air, cmd: Commands) -> dict[str, float]:
        """Everything the FMU reports, from the current state.

        One evaluation of the equations gives the forces, the air data and the DCM
        column for gravity and the gear height. (The commands only drive the actuator
        rates, which no output needs; the argument stays for the callers.)"""
        return dict(zip(OUTPUT_NAMES, self.output_values(air_tuple(air))))

    def output_values(self, a: tuple) -> tuple:
        """The values of outputs(), in the order of OUTPUT_NAMES, with the air as
        air_tuple(air): a tuple, which the FMU unpacks into its attributes in one
        statement (cheaper than building and merging a dict)."""
        s = self.state
        ac = self.aircraft
        d, extra, (l13, l23, l33) = ac.eom(s, a, True)
        self._last_eval = (a, list(s), d)
        vx, vy, vz = d[0], d[1], d[2]
        (airspeed, alpha, beta, _, _, _, _, _, _, _, ax_cg, ay_cg, az_cg,
         _, _, _, pd, qd, rd, _, _, _, spoiler) = extra
        x, y, z, u, v, w, phi, theta, psi, p, q, r, thrust, ail, elev, rud, stab, thr = s
        # specific force at the accelerometer: a_point - g, body axes
        xa, ya, za = ac.af.accel
        # a_point = a_cg + omegadot x r + omega x (omega x r)
        wxr0, wxr1, wxr2 = q * za - r * ya, r * xa - p * za, p * ya - q * xa
        ax = ax_cg + (qd * za - rd * ya) + (q * wxr2 - r * wxr1)
        ay = ay_cg + (rd * xa - pd * za) + (r * wxr0 - p * wxr2)
        az = az_cg + (pd * ya - qd * xa) + (p * wxr1 - q * wxr0)
        return (x, y, z, vx, vy, vz, u, v, w, phi, theta, psi, p, q, r, airspeed, alpha, beta,
                ax - l13 * G0, ay - l23 * G0, az - l33 * G0, -z, self._gear_height(s, l13, l23, l33),
                vz, _atan2(-vz, _hypot(vx, vy)), thrust, ail, spoiler, elev, rud, stab, thr)
