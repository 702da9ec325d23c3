"""The paper's linear perturbation models, built from the stability derivatives.

Lateral (paper eqs 4-8, 13, 16-20 and the Appendix A, B, D):

    x = (phi, psi, beta, p, r, y', delta_R)     u = (delta_A, delta_R_dot)
    w = (beta_w, p_w, r_w)                      dx/dt = A x + B u + D w (+ eta)

Longitudinal (paper eqs 21-37 and the Appendix a_l, b_l, d_l):

    x = (theta_p, u', alpha, q, x', z', delta_T, delta_th, delta_s)
    u = (delta_e, delta_s_dot, delta_th_dot)    w = (u'_w, alpha_w, q_w)

Everything is SI: angles in rad, rates in rad/s, thrust in N, the normalised
positions x' = x/U0, y' = y/U0, z' = z/U0 in s. Velocities (beta, alpha, u') are
the inertial ones normalised by U0, in stability axes; the wind inputs are what
the wind adds to the aerodynamic variables (beta + beta_w, p + p_w, ...), as in
eqs 6-8 and 24-26. The nonlinear forcing terms eta (eqs 14, 32, 33) are not part
of A, B, D. Each element is derived from first principles where the OCR'd paper
is garbled; docs/linear-models.md lists every reading and correction.

Conventions of the derivative set (steepland/data/b737_landing.toml): derivatives
per rad; rate derivatives per p b/2V, q cbar/2V, r b/2V, alpha-dot cbar/2V;
u-derivatives per unit u/U_design; lateral derivatives and inertias in BODY axes
(rotated here to the stability axes of the trim, at alpha0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Mapping

import numpy as np
import scipy.linalg
import scipy.optimize

G0 = 9.80665            # m/s^2, the value the nonlinear model uses
KLBF = 4448.2216152605  # N per 1000 lbf (the paper's unit of delta_T)

U0_DEFAULT = 61.73                  # m/s (120 kt)
GAMMA0_DEFAULT = math.radians(-6.0)
RHO_DEFAULT = 1.225                 # kg/m^3

# the paper's engine, eq 34, converted: dT/dt = -0.5 dT + 0.298 klbf/s per degree of throttle
PAPER_ENGINE_TIME_CONSTANT = 2.0                      # s (eigenvalue -0.5)
PAPER_ENGINE_RATE_GAIN = 0.298 * KLBF * 180 / math.pi  # N/s per rad of throttle

LATERAL_STATES = (("phi", "rad"), ("psi", "rad"), ("beta", "rad"), ("p", "rad/s"), ("r", "rad/s"),
                  ("y'", "s"), ("delta_R", "rad"))
LATERAL_INPUTS = (("delta_A", "rad"), ("delta_R_dot", "rad/s"))
LATERAL_WINDS = (("beta_w", "rad"), ("p_w", "rad/s"), ("r_w", "rad/s"))

LONGITUDINAL_STATES = (("theta_p", "rad"), ("u'", "1"), ("alpha", "rad"), ("q", "rad/s"),
                       ("x'", "s"), ("z'", "s"), ("delta_T", "N"), ("delta_th", "rad"),
                       ("delta_s", "rad"))
LONGITUDINAL_INPUTS = (("delta_e", "rad"), ("delta_s_dot", "rad/s"), ("delta_th_dot", "rad/s"))
LONGITUDINAL_WINDS = (("u'_w", "1"), ("alpha_w", "rad"), ("q_w", "rad/s"))


# --------------------------------------------------------------------------- trim

@dataclass(frozen=True)
class TrimPoint:
    """The steady state the perturbation models are taken about."""

    airspeed: float    # m/s, U0
    gamma: float       # rad, flight-path angle gamma0
    alpha: float       # rad, alpha0 (body x-axis to the velocity)
    theta: float       # rad, theta0 = alpha0 + gamma0
    elevator: float    # rad
    stabilizer: float  # rad
    thrust: float      # N
    rho: float = RHO_DEFAULT
    source: str = "approx_trim"


def _check_gamma(gamma0: float) -> None:
    if not math.isfinite(gamma0) or abs(gamma0) > 0.5 * math.pi:
        raise ValueError(f"gamma0 = {gamma0!r}: the flight-path angle is in rad (-6 deg is {GAMMA0_DEFAULT:.5f})")


def _u_design(data: Mapping[str, float]) -> float:
    return float(data["design_airspeed_mps"])


def _thrust_arm(data: Mapping[str, float]) -> float:
    """Pitching moment (N m, nose up +) per N of thrust: thrust along (cos eps, 0, -sin eps)
    in body axes (eps > 0 tilts it nose up), acting at (x_thrust, 0, z_thrust) from the CG
    (z down): M = z F_x - x F_z = z cos eps + x sin eps."""
    eps = data.get("thrust_angle", 0.0)
    return data.get("z_thrust", 0.0) * math.cos(eps) + data.get("x_thrust", 0.0) * math.sin(eps)


def static_coefficients(data: Mapping[str, float], alpha: float, elevator: float, stabilizer: float,
                        airspeed: float) -> tuple[float, float, float]:
    """CL, CD, Cm of the derivative set in steady flight (q = alpha-dot = 0):
    CL = CL_0 + CL_alpha a + CL_de (de - de_ref) + CL_ds (ds - ds_ref) + CL_u (V/U_design - 1),
    CD = CD_0 + CD_k (CL - CL_mindrag)^2 + CD_de (..) + CD_ds (..) + CD_u (..), Cm like CL."""
    de = elevator - data.get("de_ref", 0.0)
    ds = stabilizer - data.get("ds_ref", 0.0)
    du = airspeed / _u_design(data) - 1.0
    g = data.get
    cl = data["CL_0"] + data["CL_alpha"] * alpha + g("CL_de", 0.0) * de + g("CL_ds", 0.0) * ds \
        + g("CL_u", 0.0) * du
    cd = data["CD_0"] + data["CD_k"] * (cl - g("CL_mindrag", 0.0)) ** 2 + g("CD_de", 0.0) * de \
        + g("CD_ds", 0.0) * ds + g("CD_u", 0.0) * du
    cm = data["Cm_0"] + data["Cm_alpha"] * alpha + g("Cm_de", 0.0) * de + g("Cm_ds", 0.0) * ds \
        + g("Cm_u", 0.0) * du
    return cl, cd, cm


def approx_trim(data: Mapping[str, float], U0: float = U0_DEFAULT, gamma0: float = GAMMA0_DEFAULT,
                rho: float = RHO_DEFAULT, elevator: float | None = None) -> TrimPoint:
    """Steady straight flight from the derivative set alone (no equations of motion):

        wind-axis x:  T cos(alpha + eps) - D - W sin(gamma0) = 0
        wind-axis z:  T sin(alpha + eps) + L - W cos(gamma0) = 0
        pitch:        q0 S cbar Cm + T (z_T cos eps + x_T sin eps) = 0

    solved for alpha, stabilizer and thrust, the elevator held at de_ref (the
    stabilizer is the B-737's trim surface). Still air, rho as given."""
    _check_gamma(gamma0)
    m, S, cbar = data["mass"], data["S"], data["cbar"]
    W = m * G0
    q0 = 0.5 * rho * U0 * U0
    eps = data.get("thrust_angle", 0.0)
    arm = _thrust_arm(data)
    de = data.get("de_ref", 0.0) if elevator is None else elevator

    def res(x):
        a, ds, t = x[0], x[1], x[2] * W
        cl, cd, cm = static_coefficients(data, a, de, ds, U0)
        return [(t * math.cos(a + eps) - q0 * S * cd - W * math.sin(gamma0)) / W,
                (t * math.sin(a + eps) + q0 * S * cl - W * math.cos(gamma0)) / W,
                (q0 * S * cbar * cm + t * arm) / (W * cbar)]

    a_guess = (W * math.cos(gamma0) / (q0 * S) - data["CL_0"]) / data["CL_alpha"]
    x0 = [a_guess, data.get("ds_ref", 0.0), 0.05]
    sol, info, ier, msg = scipy.optimize.fsolve(res, x0, full_output=True, xtol=1e-13)
    # fsolve may stop short of xtol on a solution that is exact to rounding ("not making
    # good progress", residuals ~1e-18): the residual, not its flag, says whether it trims
    if max(abs(r) for r in res(sol)) > 1e-9:
        raise ValueError(f"approx_trim: no trim at {U0} m/s, gamma {math.degrees(gamma0):.2f} deg: {msg}")
    a, ds, t = float(sol[0]), float(sol[1]), float(sol[2] * W)
    return TrimPoint(U0, gamma0, a, a + gamma0, de, ds, t, rho, "approx_trim")


def steady_coefficients(data: Mapping[str, float], tr: TrimPoint) -> tuple[float, float, float]:
    """Aerodynamic CL0, CD0, Cm0 of the steady state from its force and moment balance
    (so they hold for a trim of any source): L + T sin(a0+eps) = W cos g0,
    T cos(a0+eps) - D = W sin g0, aerodynamic moment = -thrust moment."""
    qS = 0.5 * tr.rho * tr.airspeed ** 2 * data["S"]
    W = data["mass"] * G0
    eps = data.get("thrust_angle", 0.0)
    T0, a0, g0 = tr.thrust, tr.alpha, tr.gamma
    CL0 = (W * math.cos(g0) - T0 * math.sin(a0 + eps)) / qS
    CD0 = (T0 * math.cos(a0 + eps) - W * math.sin(g0)) / qS
    Cm0 = -T0 * _thrust_arm(data) / (qS * data["cbar"])
    return CL0, CD0, Cm0


def _as_trim(trim: Any, data: Mapping[str, float], U0: float, gamma0: float, rho: float) -> TrimPoint:
    """Accept None (compute approx_trim), a TrimPoint, a mapping or any object with
    alpha, theta, elevator, stabilizer, thrust (e.g. steepland_aircraft.trim.Trim)."""
    if trim is None:
        return approx_trim(data, U0, gamma0, rho)
    if isinstance(trim, TrimPoint):
        return trim
    get = trim.get if isinstance(trim, Mapping) else (lambda k, d=None: getattr(trim, k, d))
    alpha, theta = float(get("alpha")), float(get("theta"))
    gamma = theta - alpha
    if abs(gamma - gamma0) > 1e-6:
        raise ValueError(f"trim theta - alpha = {math.degrees(gamma):.4f} deg but gamma0 = "
                         f"{math.degrees(gamma0):.4f} deg")
    airspeed = float(get("airspeed", U0) or U0)
    if abs(airspeed - U0) > 1e-6 * U0:
        raise ValueError(f"trim airspeed {airspeed} m/s but U0 = {U0} m/s")
    return TrimPoint(U0, gamma, alpha, theta, float(get("elevator")), float(get("stabilizer")),
                     float(get("thrust")), rho, str(get("source", type(trim).__name__)))


# --------------------------------------------------------------------------- model

@dataclass(frozen=True)
class Mode:
    """One mode: an oscillatory pair, a real pole or an integrator."""

    name: str
    kind: str                    # "oscillatory", "real" or "integrator"
    eigenvalue: complex          # the one with Im >= 0
    omega_n: float               # rad/s, |lambda|
    zeta: float                  # damping ratio, -Re/|lambda| (1 or -1 for a real pole)
    omega_d: float               # rad/s, Im lambda
    time_constant: float         # s, -1/lambda for a stable real pole, else nan
    time_to_double: float        # s, ln 2 / Re lambda for an unstable mode, else nan
    participation: dict[str, float] = field(default_factory=dict)  # state -> share (sums to 1)

    @property
    def dominant(self) -> tuple[str, ...]:
        ranked = sorted(self.participation.items(), key=lambda kv: -kv[1])
        return tuple(k for k, v in ranked if v >= 0.15) or (ranked[0][0],)


@dataclass
class LinearModel:
    name: str
    A: np.ndarray
    B: np.ndarray
    D: np.ndarray
    states: tuple[tuple[str, str], ...]
    inputs: tuple[tuple[str, str], ...]
    winds: tuple[tuple[str, str], ...]
    trim: TrimPoint
    params: dict[str, float] = field(default_factory=dict)

    @property
    def state_names(self) -> tuple[str, ...]:
        return tuple(n for n, _ in self.states)

    @property
    def input_names(self) -> tuple[str, ...]:
        return tuple(n for n, _ in self.inputs)

    @property
    def wind_names(self) -> tuple[str, ...]:
        return tuple(n for n, _ in self.winds)

    def index(self, name: str) -> int:
        return self.state_names.index(name)

    def eigen(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eigenvalues, right eigenvectors (columns) and left eigenvectors (columns,
        w^H A = lambda w^H) of A."""
        lam, vl, vr = scipy.linalg.eig(self.A, left=True, right=True)
        return lam, vr, vl

    def participation(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Eigenvalues, a mask of the structural zeros, and the participation factors
        P[k, i] = |v_ki w_ki / (w_i^H v_i)| normalised per mode (columns sum to 1).
        Participation factors do not depend on the scaling of the states (N, rad, s...).
        The zero eigenvalues (integrators, some in Jordan chains) get one shared column,
        the diagonal of their spectral projector I - sum of the other modes' projectors."""
        lam, vr, vl = self.eigen()
        n = len(lam)
        zero = np.abs(lam) < 1e-7
        P = np.zeros((n, n))
        proj_rest = np.zeros((n, n), dtype=complex)
        for i in np.flatnonzero(~zero):
            v, w = vr[:, i], vl[:, i]
            den = np.conj(w) @ v
            Pi = np.outer(v, np.conj(w)) / den
            proj_rest += Pi
            d = np.abs(np.diag(Pi))
            P[:, i] = d / d.sum()
        p0 = np.real(np.diag(np.eye(n) - proj_rest))
        for i in np.flatnonzero(zero):
            P[:, i] = np.clip(p0, 0.0, None)
        return lam, zero, P

    def modes(self) -> list[Mode]:
        return _identify(self)


def _mode(name: str, lam: complex, share: np.ndarray, states: tuple[str, ...], kind: str | None = None) -> Mode:
    lam = complex(lam.real, abs(lam.imag))
    wn = abs(lam)
    if kind is None:
        kind = "oscillatory" if lam.imag > 1e-9 else "real"
    zeta = -lam.real / wn if wn > 0 else math.nan
    tau = -1.0 / lam.real if kind == "real" and lam.real < 0 else math.nan
    t2 = math.log(2.0) / lam.real if lam.real > 1e-12 else math.nan
    part = {s: float(v) for s, v in zip(states, share / max(share.sum(), 1e-300))}
    return Mode(name, kind, lam, wn, zeta, lam.imag, tau, t2, part)


INTEGRATOR_NAMES = {
    "psi": "heading integrator", "y'": "lateral position integrator", "delta_R": "rudder integrator",
    "x'": "along-track position integrator", "z'": "height integrator",
    "delta_th": "throttle integrator", "delta_s": "stabilizer integrator",
}


def _identify(model: LinearModel) -> list[Mode]:
    """Name the modes from the participation factors (not from the ordering)."""
    states = model.state_names
    lam, zero, P = model.participation()
    ix = {s: i for i, s in enumerate(states)}

    def share(i, *names):
        return sum(P[ix[s], i] for s in names if s in ix)

    pairs = [i for i in range(len(lam)) if not zero[i] and lam[i].imag > 1e-9]
    reals = [i for i in range(len(lam)) if not zero[i] and abs(lam[i].imag) <= 1e-9]
    out: list[Mode] = []

    def take(cands, score, name, need=0.0, kind=None):
        if not cands:
            return None
        best = max(cands, key=score)
        if score(best) < need:
            return None
        cands.remove(best)
        out.append(_mode(name, lam[best], P[:, best], states, kind))
        return best

    if model.name == "lateral":
        # Dutch roll: the oscillation in sideslip and yaw rate; a second pair, if any,
        # would be a coupled roll-spiral ("lateral phugoid") oscillation.
        dr = take(pairs, lambda i: share(i, "beta", "r") - share(i, "p", "phi"), "Dutch roll", need=-0.2)
        take(pairs, lambda i: share(i, "p", "phi"), "roll-spiral oscillation")
        if not any(m.name == "roll-spiral oscillation" for m in out):
            take(reals, lambda i: share(i, "p"), "roll subsidence")
            take(reals, lambda i: share(i, "phi") + share(i, "psi"), "spiral")
        if dr is None:  # an overdamped Dutch roll: two real poles in beta/r
            take(reals, lambda i: share(i, "beta", "r"), "Dutch roll (real)")
            take(reals, lambda i: share(i, "beta", "r"), "Dutch roll (real)")
    else:
        take(pairs, lambda i: share(i, "alpha", "q") - share(i, "u'", "theta_p"), "short period", need=0.0)
        take(pairs, lambda i: share(i, "u'", "theta_p"), "phugoid")
        take(reals, lambda i: share(i, "delta_T"), "engine lag", need=0.5)
        names = {m.name for m in out}
        for nm, keys in (("short period", ("alpha", "q")), ("phugoid", ("u'", "theta_p"))):
            if nm not in names:  # split into real poles
                take(reals, lambda i, k=keys: share(i, *k), nm + " (real)")
                take(reals, lambda i, k=keys: share(i, *k), nm + " (real)")
    for i in reals + pairs:  # anything left
        dom = states[int(np.argmax(P[:, i]))]
        out.append(_mode(f"mode in {dom}", lam[i], P[:, i], states))

    # integrators: one per state whose spectral-projector diagonal is ~1
    zi = list(np.flatnonzero(zero))
    if zi:
        p0 = P[:, zi[0]]
        owners = [states[k] for k in np.argsort(-p0, kind="stable") if p0[k] > 0.5][:len(zi)]
        owners.sort(key=states.index)
        for j in range(len(zi)):
            if j < len(owners):
                s = owners[j]
                e = np.zeros(len(states))
                e[ix[s]] = 1.0
                out.append(_mode(f"{INTEGRATOR_NAMES.get(s, 'integrator')} ({s})", 0j, e, states, "integrator"))
            else:
                out.append(_mode("integrator", 0j, p0, states, "integrator"))
    return out


# --------------------------------------------------------------------------- axes

def stability_axes(data: Mapping[str, float], alpha0: float) -> dict[str, float]:
    """Inertias and lateral derivatives rotated from body to stability axes.

    Stability axes are the body axes turned by alpha0 about y (x_s along the steady
    velocity). A vector transforms as (x_s, z_s) = (c x_b + s z_b, -s x_b + c z_b) with
    c = cos alpha0, s = sin alpha0. The inertia tensor (with -Ixz off the diagonal) gives
        Ixx_s = Ixx c^2 + Izz s^2 - Ixz sin 2a,  Izz_s = Ixx s^2 + Izz c^2 + Ixz sin 2a,
        Ixz_s = (Ixx - Izz) s c + Ixz cos 2a.
    Rolling and yawing moments transform like the vector (Cl_s = c Cl + s Cn,
    Cn_s = -s Cl + c Cn); the rates too, inversely (p_b = c p_s - s r_s,
    r_b = s p_s + c r_s; the same b/2V normalisation), so the rate derivatives are
        C_p_s = c C_p + s C_r,  C_r_s = -s C_p + c C_r   (for CY, and for Cl_s, Cn_s)."""
    c, s = math.cos(alpha0), math.sin(alpha0)
    Ixx, Izz, Ixz = data["Ixx"], data["Izz"], data["Ixz"]
    out = {
        "Ixx_s": Ixx * c * c + Izz * s * s - Ixz * 2 * s * c,
        "Izz_s": Ixx * s * s + Izz * c * c + Ixz * 2 * s * c,
        "Ixz_s": (Ixx - Izz) * s * c + Ixz * (c * c - s * s),
    }
    g = data.get
    for x in ("beta", "da", "dsp", "dr"):
        out[f"CY_{x}"] = g(f"CY_{x}", 0.0)
        cl, cn = g(f"Cl_{x}", 0.0), g(f"Cn_{x}", 0.0)
        out[f"Cl_{x}"] = c * cl + s * cn
        out[f"Cn_{x}"] = -s * cl + c * cn
    # rate derivatives: first the rates, then the moments
    for C in ("CY", "Cl", "Cn"):
        cp, cr = g(f"{C}_p", 0.0), g(f"{C}_r", 0.0)
        out[f"_{C}_p"], out[f"_{C}_r"] = c * cp + s * cr, -s * cp + c * cr
    out["CY_p"], out["CY_r"] = out.pop("_CY_p"), out.pop("_CY_r")
    for x in ("p", "r"):
        cl, cn = out.pop(f"_Cl_{x}"), out.pop(f"_Cn_{x}")
        out[f"Cl_{x}"] = c * cl + s * cn
        out[f"Cn_{x}"] = -s * cl + c * cn
    return out


# --------------------------------------------------------------------------- lateral

def lateral_model(data: Mapping[str, float], U0: float = U0_DEFAULT, gamma0: float = GAMMA0_DEFAULT,
                  rho: float = RHO_DEFAULT, trim: Any = None) -> LinearModel:
    """The lateral perturbation model, eq 20, with the Appendix A, B, D from the data."""
    _check_gamma(gamma0)
    tr = _as_trim(trim, data, U0, gamma0, rho)
    a0, th0, g0 = tr.alpha, tr.theta, tr.gamma
    m, S, b = data["mass"], data["S"], data["b"]
    q0 = 0.5 * rho * U0 * U0
    st = stability_axes(data, a0)
    f1 = st["Ixx_s"] / (q0 * S * b)
    f2 = st["Izz_s"] / (q0 * S * b)
    f3 = st["Ixz_s"] / (q0 * S * b)
    f4 = f1 * f2 - f3 * f3
    f5 = m * U0 / (q0 * S)
    sh = b / (2 * U0)  # rate derivatives are per p b/2V, r b/2V

    def cl_cn(cl, cn):  # (p-dot, r-dot) per unit of a rolling/yawing moment coefficient pair
        pd = (cl * f2 + f3 * cn) / f4
        return pd, (cn + f3 * pd) / f2

    n = len(LATERAL_STATES)
    PHI, PSI, BETA, P, R, YP, DR = range(n)
    A = np.zeros((n, n))
    B = np.zeros((n, len(LATERAL_INPUTS)))
    D = np.zeros((n, len(LATERAL_WINDS)))
    # eqs 4, 5: body Euler angles, stability-axis rates (p_b = c p - s r, r_b = s p + c r)
    A[PHI, P] = math.cos(g0) / math.cos(th0)
    A[PHI, R] = math.sin(g0) / math.cos(th0)
    A[PSI, P] = math.sin(a0) / math.cos(th0)
    A[PSI, R] = math.cos(a0) / math.cos(th0)
    # eq 6: side force; gravity g sin(phi) cos(theta) along y_s = y_b. CY_beta is the
    # body-axis derivative of the net side force: the wind-axis side force plus the drag,
    # which acts along the relative wind (-CD beta). The data file's value holds -CD_ref;
    # at another trim the drag part follows that trim's CD0 (zero change at CD_ref).
    _, CD0, _ = steady_coefficients(data, tr)
    CY_beta = st["CY_beta"] + data.get("CD_ref", CD0) - CD0
    A[BETA, PHI] = G0 * math.cos(th0) / U0
    A[BETA, BETA] = CY_beta / f5
    A[BETA, P] = st["CY_p"] * sh / f5
    A[BETA, R] = st["CY_r"] * sh / f5 - 1.0
    A[BETA, DR] = st["CY_dr"] / f5
    # eqs 7, 8 (Cn_T_beta = 0: the data has no thrust moment with sideslip)
    for col, key, k in ((BETA, "beta", 1.0), (P, "p", sh), (R, "r", sh), (DR, "dr", 1.0)):
        A[P, col], A[R, col] = cl_cn(st[f"Cl_{key}"] * k, st[f"Cn_{key}"] * k)
    # eq 13
    A[YP, PHI] = -math.sin(a0)
    A[YP, PSI] = math.cos(a0 - th0)
    A[YP, BETA] = 1.0
    # controls: spoiler slaved to the aileron (eq 16), rudder rate command (eq 17)
    k_sp = data["spoiler_aileron_gearing"]
    B[BETA, 0] = (st["CY_da"] + k_sp * st["CY_dsp"]) / f5
    B[P, 0], B[R, 0] = cl_cn(st["Cl_da"] + k_sp * st["Cl_dsp"], st["Cn_da"] + k_sp * st["Cn_dsp"])
    B[DR, 1] = 1.0
    # winds: the aerodynamic part of the beta, p, r columns (not the kinematic -1 in beta-dot)
    D[BETA, 0], D[BETA, 1], D[BETA, 2] = A[BETA, BETA], A[BETA, P], st["CY_r"] * sh / f5
    D[P, :] = A[P, [BETA, P, R]]
    D[R, :] = A[R, [BETA, P, R]]
    params = dict(q0=q0, CD0=CD0, CY_beta_trim=CY_beta, f1=f1, f2=f2, f3=f3, f4=f4, f5=f5, alpha0=a0, theta0=th0, gamma0=g0, **st)
    return LinearModel("lateral", A, B, D, LATERAL_STATES, LATERAL_INPUTS, LATERAL_WINDS, tr, params)


# --------------------------------------------------------------------------- longitudinal

def engine_coefficients(data: Mapping[str, float]) -> tuple[float, float]:
    """(a, k) of d(delta_T)/dt = -a delta_T + k delta_th with delta_T in N and delta_th in rad.
    engine_gain is read as the paper's 0.298 (klbf/s per degree) in N/s per degree, as the
    nonlinear model does (steady thrust per degree = engine_gain * engine_time_constant);
    absent keys fall back to the paper's values."""
    tau = data.get("engine_time_constant", PAPER_ENGINE_TIME_CONSTANT)
    k = data["engine_gain"] * 180.0 / math.pi if "engine_gain" in data else PAPER_ENGINE_RATE_GAIN
    return 1.0 / tau, k


def longitudinal_model(data: Mapping[str, float], U0: float = U0_DEFAULT, gamma0: float = GAMMA0_DEFAULT,
                       rho: float = RHO_DEFAULT, trim: Any = None) -> LinearModel:
    """The longitudinal perturbation model, eq 37, with the Appendix a_l, b_l, d_l."""
    _check_gamma(gamma0)
    tr = _as_trim(trim, data, U0, gamma0, rho)
    a0, g0 = tr.alpha, tr.gamma
    m, S, cbar, Iyy = data["mass"], data["S"], data["cbar"], data["Iyy"]
    g = data.get
    q0 = 0.5 * rho * U0 * U0
    qS = q0 * S
    eps = g("thrust_angle", 0.0)
    ch = cbar / (2 * U0)               # q and alpha-dot derivatives are per (.) cbar/2V
    ku = U0 / _u_design(data)          # u-derivatives per u/U_design -> per u' = u/U0

    CL0, CD0, Cm0 = steady_coefficients(data, tr)
    # drag derivatives: the polar CD_0 + CD_k (CL - CL_mindrag)^2 at the trim lift, plus the
    # direct terms, as the nonlinear model has them (fallback: the tabulated CD_alpha)
    if "CD_k" in data:
        kpol = 2.0 * data["CD_k"] * (CL0 - g("CL_mindrag", 0.0))
        CD_alpha = kpol * data["CL_alpha"]
        CD_de = g("CD_de", 0.0) + kpol * g("CL_de", 0.0)
        CD_ds = g("CD_ds", 0.0) + kpol * g("CL_ds", 0.0)
        CD_u = (g("CD_u", 0.0) + kpol * g("CL_u", 0.0)) * ku
    else:
        CD_alpha, CD_de, CD_ds, CD_u = g("CD_alpha", 0.0), g("CD_de", 0.0), g("CD_ds", 0.0), g("CD_u", 0.0) * ku
    CL_u, Cm_u = g("CL_u", 0.0) * ku, g("Cm_u", 0.0) * ku
    # thrust per N of delta_T, stability axes: the thrust line is alpha0 + eps above x_s
    CTx = math.cos(a0 + eps) / qS
    CTz = -math.sin(a0 + eps) / qS
    CmT = _thrust_arm(data) / (qS * cbar)
    # thrust does not vary with airspeed (eq 34 has no u'): C_Tx_u + 2 C_Tx0 = 0
    CTxu_2CTx0 = 0.0

    al1 = -m * G0 * math.cos(g0) / qS   # the Appendix's theta0 is the stability-axis pitch, gamma0
    al2 = -m * G0 * math.sin(g0) / qS
    al3 = m * U0 / qS
    al4 = 1.0 / (al3 + data["CL_alphadot"] * ch)
    al5 = Iyy / (qS * cbar)
    CLad, CLq = data["CL_alphadot"] * ch, data["CL_q"] * ch
    Cmad, Cmq = data["Cm_alphadot"] * ch, data["Cm_q"] * ch

    n = len(LONGITUDINAL_STATES)
    TH, UP, AL, Q, XP, ZP, DT, DTH, DS = range(n)
    A = np.zeros((n, n))
    B = np.zeros((n, len(LONGITUDINAL_INPUTS)))
    D = np.zeros((n, len(LONGITUDINAL_WINDS)))
    A[TH, Q] = 1.0
    # eq 21
    Xu = -CD_u - 2 * CD0 + CTxu_2CTx0
    Xa = CL0 - CD_alpha
    A[UP, TH] = al1 / al3
    A[UP, UP] = Xu / al3
    A[UP, AL] = Xa / al3
    A[UP, DT] = CTx / al3
    A[UP, DS] = -CD_ds / al3
    B[UP, 0] = -CD_de / al3
    D[UP, 0], D[UP, 1] = Xu / al3, Xa / al3
    # eq 22, alpha-dot solved: (al3 + CL_ad) alpha-dot = ... ; aero alpha-dot = alpha-dot - q_w
    Zu = CL_u + 2 * CL0
    Za = data["CL_alpha"] + CD0
    A[AL, TH] = al4 * al2
    A[AL, UP] = -al4 * Zu
    A[AL, AL] = -al4 * Za
    A[AL, Q] = al4 * (al3 - CLq)
    A[AL, DT] = al4 * CTz
    A[AL, DS] = -al4 * g("CL_ds", 0.0)
    B[AL, 0] = -al4 * g("CL_de", 0.0)
    D[AL, 0], D[AL, 1], D[AL, 2] = A[AL, UP], A[AL, AL], al4 * (CLad - CLq)
    # eq 23 with the alpha-dot row substituted
    direct = np.zeros(n)
    direct[UP] = Cm_u + 2 * Cm0
    direct[AL] = data["Cm_alpha"]          # + Cm_T_alpha = 0
    direct[Q] = Cmq
    direct[DT] = CmT
    direct[DS] = g("Cm_ds", 0.0)
    A[Q, :] = (direct + Cmad * A[AL, :]) / al5
    B[Q, 0] = (g("Cm_de", 0.0) + Cmad * B[AL, 0]) / al5
    D[Q, 0] = (direct[UP] + Cmad * D[AL, 0]) / al5
    D[Q, 1] = (direct[AL] + Cmad * D[AL, 1]) / al5
    D[Q, 2] = (Cmq + Cmad * (D[AL, 2] - 1.0)) / al5
    # eqs 30, 31 (z' down)
    A[XP, TH], A[XP, UP], A[XP, AL] = -math.sin(g0), math.cos(g0), math.sin(g0)
    A[ZP, TH], A[ZP, UP], A[ZP, AL] = -math.cos(g0), -math.sin(g0), math.cos(g0)
    # eqs 34-36
    a_eng, k_eng = engine_coefficients(data)
    A[DT, DT], A[DT, DTH] = -a_eng, k_eng
    B[DS, 1] = 1.0
    B[DTH, 2] = 1.0
    params = dict(q0=q0, alpha1=al1, alpha2=al2, alpha3=al3, alpha4=al4, alpha5=al5, alpha0=a0,
                  theta0=tr.theta, gamma0=g0, CL0=CL0, CD0=CD0, Cm0=Cm0, CD_alpha=CD_alpha,
                  CD_de=CD_de, CD_ds=CD_ds, CD_u=CD_u, CL_u=CL_u, Cm_u=Cm_u, CTx=CTx, CTz=CTz,
                  CmT=CmT, engine_a=a_eng, engine_k=k_eng)
    return LinearModel("longitudinal", A, B, D, LONGITUDINAL_STATES, LONGITUDINAL_INPUTS,
                       LONGITUDINAL_WINDS, tr, params)
