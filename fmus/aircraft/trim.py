"""Trim of the nonlinear model in steady straight flight, and numerical linearization."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .model import (
    ELEV,
    N_STATE,
    PHI,
    PSI,
    STAB,
    THETA,
    THR,
    THRUST,
    Air,
    Aircraft,
    Commands,
    Q,
    U,
    V,
    W,
    X,
    Y,
    Z,
    euler_to_dcm,
)


class TrimError(ValueError):
    pass


@dataclass
class Trim:
    airspeed: float
    gamma: float
    alpha: float
    theta: float
    elevator: float
    stabilizer: float
    thrust: float
    throttle: float
    state: list[float]
    commands: Commands
    residual: float  # max |d(u,v,w,p,q,r,T)/dt| in SI units
    iterations: int


def _trim_state(ac: Aircraft, airspeed: float, gamma: float, psi: float, alpha: float, thrust: float,
                pos: tuple[float, float, float], air: Air, elevator: float, stabilizer: float
                ) -> list[float]:
    s = [0.0] * N_STATE
    s[ELEV], s[STAB], s[THR] = elevator, stabilizer, throttle_for(ac, thrust)
    s[X], s[Y], s[Z] = pos
    theta = alpha + gamma
    s[THETA], s[PSI], s[PHI] = theta, psi, 0.0
    # air-relative velocity along the flight path, plus the wind, in body axes
    ca, sa = math.cos(alpha), math.sin(alpha)
    s[U], s[W] = airspeed * ca, airspeed * sa
    s[THRUST] = thrust
    l1, l2, l3 = euler_to_dcm(0.0, theta, psi)
    s[U] += l1[0] * air.wx + l1[1] * air.wy + l1[2] * air.wz
    s[V] += l2[0] * air.wx + l2[1] * air.wy + l2[2] * air.wz
    s[W] += l3[0] * air.wx + l3[1] * air.wy + l3[2] * air.wz
    return s


def throttle_for(ac: Aircraft, thrust: float) -> float:
    af = ac.af
    return af.throttle_min + (thrust - af.thrust_idle) / af.k_throttle


def trim(ac: Aircraft, airspeed: float, gamma: float, psi: float = 0.0,
         position: tuple[float, float, float] = (0.0, 0.0, -100.0), air: Air | None = None,
         elevator: float | None = None, tol: float = 1e-11, max_iter: int = 50) -> Trim:
    """Solve alpha, stabilizer and thrust for steady straight flight at `airspeed`
    (true, relative to the air) on flight-path angle `gamma` (relative to the air).

    The stabilizer is the trim surface (as on the B-737); the elevator stays at
    its reference unless given."""
    # trimmed in the steady wind: turbulence is a disturbance, not part of the trim
    air = Air(air.wx, air.wy, air.wz) if air is not None else Air()
    de = ac.k["de_ref"] if elevator is None else elevator
    af = ac.af
    weight = af.m * 9.80665
    # start from the linear lift and moment balance
    alpha = ac.af.data.get("alpha_ref", 0.1)
    ds = ac.k["ds_ref"]
    thrust = min(max(weight * 0.1, af.thrust_idle), af.thrust_max)
    x = np.array([alpha, ds, thrust / weight])

    def residual(xv):
        a, stab, t = xv[0], xv[1], xv[2] * weight
        s = _trim_state(ac, airspeed, gamma, psi, a, t, position, air, de, stab)
        c = Commands(elevator=de)
        d = ac.derivatives(s, c, air)
        return np.array([d[U] / 9.80665, d[W] / 9.80665, d[Q]]), s, c, d

    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 (the count is returned in Trim)
        r, s, c, d = residual(x)
        if np.max(np.abs(r)) < tol:
            break
        J = np.empty((3, 3))
        for j in range(3):
            h = 1e-7 * max(1.0, abs(x[j]))
            xp, xm = x.copy(), x.copy()
            xp[j] += h
            xm[j] -= h
            J[:, j] = (residual(xp)[0] - residual(xm)[0]) / (2 * h)
        x = x - np.linalg.solve(J, r)
    r, s, c, d = residual(x)
    res = max(abs(d[i]) for i in range(3, N_STATE) if i not in (PHI, THETA, PSI))
    thrust = x[2] * weight
    # a thrust the engine cannot give leaves the thrust lag unbalanced: say that, not "no trim"
    if np.all(np.isfinite(x)) and not af.thrust_idle <= thrust <= af.thrust_max:
        raise TrimError(f"trim thrust {thrust:.0f} N at airspeed {airspeed} m/s, gamma "
                        f"{math.degrees(gamma):.3f} deg is outside [{af.thrust_idle:.0f}, "
                        f"{af.thrust_max:.0f}] N")
    if not np.all(np.isfinite(x)) or res > 1e-6:
        raise TrimError(f"no trim at airspeed {airspeed} m/s, gamma {math.degrees(gamma):.3f} deg "
                        f"(residual {res:.3g})")
    where = f"at airspeed {airspeed} m/s, gamma {math.degrees(gamma):.3f} deg, mass {af.m:.0f} kg"
    if not af.ds_min <= x[1] <= af.ds_max:
        raise TrimError(f"trim stabilizer {math.degrees(x[1]):.2f} deg {where} is outside its travel "
                        f"[{math.degrees(af.ds_min):.2f}, {math.degrees(af.ds_max):.2f}] deg")
    alpha_stall = af.data.get("alpha_stall", math.inf)
    if x[0] > alpha_stall:
        raise TrimError(f"trim angle of attack {math.degrees(x[0]):.2f} deg {where} is beyond the "
                        f"data's stall angle {math.degrees(alpha_stall):.2f} deg")
    return Trim(airspeed, gamma, x[0], x[0] + gamma, de, x[1], thrust, s[THR], s, c, res, it)


# inputs of the linearization, in order (the FMU's commands)
INPUTS = ("aileron", "elevator", "rudder_rate", "stabilizer_rate", "throttle_rate")


def linearize(ac: Aircraft, tr: Trim, air: Air | None = None, rel: float = 1e-6):
    """Central-difference Jacobians A = df/dx (18x18) and B = df/du (18x5) at a trim."""
    air = air or Air()
    s0 = list(tr.state)
    c0 = tr.commands
    f0 = np.array(ac.derivatives(s0, c0, air))
    n = len(s0)
    A = np.empty((n, n))
    for j in range(n):
        h = rel * max(1.0, abs(s0[j]))
        sp, sm = list(s0), list(s0)
        sp[j] += h
        sm[j] -= h
        A[:, j] = (np.array(ac.derivatives(sp, c0, air)) - np.array(ac.derivatives(sm, c0, air))) / (2 * h)
    B = np.empty((n, len(INPUTS)))
    for j, name in enumerate(INPUTS):
        h = rel
        cp = Commands(**{**c0.__dict__, name: getattr(c0, name) + h})
        cm = Commands(**{**c0.__dict__, name: getattr(c0, name) - h})
        B[:, j] = (np.array(ac.derivatives(s0, cp, air)) - np.array(ac.derivatives(s0, cm, air))) / (2 * h)
    return A, B, f0
